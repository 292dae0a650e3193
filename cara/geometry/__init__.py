"""Voxel grids, reachable volumes, distance queries and 2D footprints.

The reach names are loaded on first use (``cara.geometry.reach_volume``), so that importing
the grid types stays light (no trimesh / scipy import).
"""

from cara.geometry.grid import GridSpec, VoxelGrid

#: Names served lazily from :mod:`cara.geometry.reach`.
_REACH = (
    "ReachCache",
    "ReachOptions",
    "ReachVolume",
    "reach_volume",
    "reach_bounds",
    "cell_grid_spec",
)

__all__ = ["GridSpec", "VoxelGrid", *_REACH]


def __getattr__(name: str):
    if name in _REACH:
        from cara.geometry import reach

        return getattr(reach, name)
    raise AttributeError(f"module 'cara.geometry' has no attribute {name!r}")
