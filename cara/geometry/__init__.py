"""Voxel grids, reachable volumes, distance queries and 2D footprints."""

from cara.geometry.grid import GridSpec, VoxelGrid

__all__ = ["GridSpec", "VoxelGrid"]
