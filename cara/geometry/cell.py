"""The cell's assessment grid and what the assessment derives from it besides reach.

- :func:`assessment_grid_spec`: the one grid spec of a cell (``cara assess``, ``cara check``
  and ``cara scenarios``): the floor polygon and every robot's reach box, cut at the floor.
- :func:`above_floor`: a grid spec cut at z = 0 (nothing is below the solid floor).
- :func:`reach_leaves_grid`: whether a robot's reach box leaves the grid other than below
  the floor.
- :func:`cell_solids`: the fixed solids the collision-aware reach may not enter.
- :func:`footprint_hull`: the convex floor footprint of a voxel set.

Metres, cell frame (x, y on the floor, z up, floor at z = 0).
"""

from __future__ import annotations

import numpy as np

from cara.geometry.grid import GridSpec

__all__ = [
    "above_floor",
    "assessment_grid_spec",
    "reach_leaves_grid",
    "cell_solids",
    "joint_cell_options",
    "footprint_hull",
]


def above_floor(spec: GridSpec) -> GridSpec:
    """``spec`` cut at the floor (z = 0): nothing is below it, neither people nor the robot
    (the floor is solid), so voxels below it would only cost time. Voxel (i, j, k) of the
    result is voxel (i, j, k + k0) of ``spec`` (same x-y layout, same voxel size)."""
    k0 = int(round(-spec.origin[2] / spec.voxel_size))
    if k0 <= 0:
        return spec
    nz = max(spec.shape[2] - k0, 1)
    return GridSpec(
        (spec.origin[0], spec.origin[1], spec.origin[2] + k0 * spec.voxel_size),
        spec.voxel_size,
        (spec.shape[0], spec.shape[1], nz),
    )


def assessment_grid_spec(floor_xy, robots, voxel_size: float, *, bounds=None) -> GridSpec:
    """The grid of a cell's assessment: :func:`cara.geometry.reach.cell_grid_spec` of the
    floor polygon (n, 2) and every robot (``bounds``: their reach boxes, if already
    computed), cut at the floor (:func:`above_floor`). ``voxel_size`` in metres."""
    from cara.geometry.reach import cell_grid_spec

    return above_floor(
        cell_grid_spec(np.asarray(floor_xy, dtype=float), list(robots), voxel_size, bounds=bounds)
    )


def reach_leaves_grid(robot, spec: GridSpec) -> bool:
    """Whether the robot's conservative reach box (:func:`cara.geometry.reach.reach_bounds`)
    leaves the grid anywhere but below the floor."""
    from cara.geometry.reach import reach_bounds

    lo, hi = reach_bounds(robot)
    up = spec.upper
    org = spec.origin_array
    return bool(np.any(lo[:2] < org[:2] - 1e-9) or np.any(hi > up + 1e-9))


def cell_solids(lay, scene, spec: GridSpec):
    """The fixed solids the robots cannot penetrate (``cara.geometry.solids.CellSolids``:
    closed box objects and the floor under the grid), or None when the layout's
    ``assessment.reach_collisions`` is 'none' (the free-space reach). ``scene``: the
    layout's :func:`cara.access.scene_from_layout`."""
    from cara.geometry.solids import solids_from_obstacles

    if lay.assessment.reach_collisions == "none":
        return None
    lo, hi = spec.origin_array[:2], spec.upper[:2]
    return solids_from_obstacles(scene.obstacles, lo, hi, lay.assessment.contact_tolerance)


def joint_cell_options(lay):
    """The joint-space cell options (``configspace.CollisionOptions``) when the layout's
    ``assessment.reach_collisions`` is 'joint_cells', else None."""
    from cara.geometry.configspace import CollisionOptions

    return CollisionOptions() if lay.assessment.reach_collisions == "joint_cells" else None


def footprint_hull(grid) -> list[list[float]]:
    """Floor footprint of a voxel grid as one polygon exterior (the convex hull of the occupied
    columns, a superset), (n, 2) metres, cell frame; [] for an empty grid. Only each x row's
    first and last occupied column can be a hull vertex, so the hull is taken over their cell
    corners."""
    from shapely.geometry import MultiPoint

    cols = grid.occupancy.any(axis=2)
    rows = np.flatnonzero(cols.any(axis=1))
    if len(rows) == 0:
        return []
    first = cols[rows].argmax(axis=1)
    last = cols.shape[1] - 1 - cols[rows, ::-1].argmax(axis=1)
    ends = np.concatenate([np.stack([rows, first], 1), np.stack([rows, last], 1)])
    s = grid.spec.voxel_size
    o = grid.spec.origin_array[:2]
    corners = np.concatenate([ends, ends + [1, 0], ends + [0, 1], ends + [1, 1]]) * s + o
    hull = MultiPoint([tuple(p) for p in corners]).convex_hull
    if hull.geom_type != "Polygon":
        hull = hull.buffer(s / 2)
    return [[float(x), float(y)] for x, y in list(hull.exterior.coords)[:-1]]
