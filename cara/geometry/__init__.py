"""Voxel grids, reachable volumes, distance queries and 2D footprints.

The package exports the grid types only, so that importing it stays light (no trimesh / scipy
import); the reach names are imported from their module, :mod:`cara.geometry.reach`
(``from cara.geometry.reach import reach_volume``).
"""

from cara.geometry.grid import GridSpec, VoxelGrid

__all__ = ["GridSpec", "VoxelGrid"]
