"""Standing floor: rasterising floor polygons onto voxel columns, and the accessible floor of a
cell that gives no access areas (the cell floor minus what objects and fences close off).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from cara.access.scene import BARRIER_KINDS, Scene
from cara.geometry.grid import GridSpec

__all__ = ["polygon_columns", "derived_floor", "BODY_GAP_M"]

#: A full body passes gaps wider than this (standards.md §7, ISO 13857: gaps > 180 mm).
BODY_GAP_M = 0.180


def polygon_columns(polygon, spec: GridSpec) -> np.ndarray:
    """(nx, ny) bool: voxel columns whose floor square overlaps the polygon's interior.

    Conservative: a column is included as soon as any part of its square (more than 0.1 µm in,
    not just its boundary) lies in the polygon.
    """
    nx, ny, _ = spec.shape
    o, s = spec.origin_array, spec.voxel_size
    if polygon.is_empty:
        return np.zeros((nx, ny), dtype=bool)
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x0 = o[0] + s * ii.ravel()
    y0 = o[1] + s * jj.ravel()
    # shrunk by 0.1 µm so that rounding of the grid lines does not add a column that only
    # touches the polygon's edge
    eps = 1e-7
    boxes = shapely.box(x0 + eps, y0 + eps, x0 + s - eps, y0 + s - eps)
    shapely.prepare(polygon)
    hit = shapely.intersects(polygon, boxes)
    return hit.reshape(nx, ny)


def _parts(geom) -> list[Polygon]:
    if geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    if isinstance(geom, MultiPolygon):
        return list(geom.geoms)
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and g.area > 0]


def derived_floor(scene: Scene, stature: float) -> tuple[Polygon | MultiPolygon, tuple[str, ...]]:
    """Accessible standing floor when the layout gives no access areas, and the notes made.

    The cell floor minus the footprint of every object whose bottom is below ``stature``
    (no standing room under or in objects), minus the floor closed off by fences and walls:
    the free floor is opened by half of :data:`BODY_GAP_M` (narrower passages do not let a body
    through) and only the parts connected to the cell's boundary (where people come from) are
    accessible. If no part touches the boundary (a perimeter fence), every part is kept: doors
    are not modelled, so the enclosure cannot be proven closed.
    """
    notes = []
    floor = scene.floor
    # a door or a fence a body passes through is walked through: its footprint stays floor
    blocked = [o.footprint() for o in scene.obstacles if o.bottom < stature and not o.body_passes]
    free = floor.difference(shapely.union_all(blocked)) if blocked else floor
    barriers = [o for o in scene.obstacles if o.kind in BARRIER_KINDS and not o.body_passes]
    if not barriers:
        return free, tuple(notes)
    r = BODY_GAP_M / 2
    opened = free.buffer(-r, join_style="mitre").buffer(r, join_style="mitre")
    parts = _parts(opened)
    edge = floor.exterior
    open_parts = [p for p in parts if p.distance(edge) <= r + 1e-6]
    if not open_parts:
        notes.append(
            "no floor region connects to the cell boundary; all enclosed floor is treated as "
            "accessible (doors are not modelled)"
        )
        return free, tuple(notes)
    closed = [p for p in parts if p.distance(edge) > r + 1e-6]
    if closed:
        area = sum(p.area for p in closed)
        notes.append(
            f"{len(closed)} floor region(s) of {area:.2f} m² enclosed by fences/walls without "
            "a door are not standing room (reach over and through the fence still counts)"
        )
    opened_open = shapely.union_all(open_parts)
    keep = opened_open.buffer(r + 1e-6, join_style="mitre")
    # only free floor connected to an open part: the buffer must not leak through a fence
    pieces = [c for c in _parts(free) if c.intersection(opened_open).area > 0]
    return shapely.union_all(pieces).intersection(keep), tuple(notes)
