"""Standing floor: rasterising floor polygons onto voxel columns, and the floor people can walk
onto (the cell floor minus what objects, fences and declared not-accessible floor close off).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from cara.access.scene import Scene
from cara.geometry.grid import GridSpec

__all__ = ["polygon_columns", "accessible_floor", "FloorAccess", "BODY_GAP_M"]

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


@dataclass(frozen=True, eq=False)
class FloorAccess:
    """The floor people can walk onto (shapely geometries, metres, cell frame).

    standing : where people can stand: the floor reachable on foot (from the cell boundary,
        where people come from, or from a declared area) and the declared areas (on the floor),
        less the footprints of objects they cannot stand in or under.
    enclosed : free floor closed off by fences, walls and objects (no passage of more than
        :data:`BODY_GAP_M`): nobody stands there, reaching into it still counts.
    closed : floor declared not accessible (``human_access.not_accessible``), on the floor.
    entry : the part of the cell boundary along the standing floor (lines): where people walk
        in from outside the cell; empty when nothing connects to the boundary.
    unknown_entry : standing floor that does not connect to the cell boundary (reached only
        because a declared area lies in it, or everything when nothing connects): people enter
        it by doors that are not modelled, so where they come in is not known.
    notes : the modelling notes made (for the assumptions).
    """

    standing: BaseGeometry
    enclosed: BaseGeometry
    closed: BaseGeometry
    entry: BaseGeometry
    notes: tuple[str, ...]
    unknown_entry: BaseGeometry = Polygon()


def _union(geoms) -> BaseGeometry:
    geoms = [g for g in geoms if not g.is_empty]
    return shapely.union_all(geoms) if geoms else Polygon()


def accessible_floor(scene: Scene, stature: float) -> FloorAccess:
    """The floor people can walk onto (a flood fill over the cell floor).

    Passage: the cell floor minus the footprints of objects that stand on the floor (bottom at
    most :data:`BODY_GAP_M` above it: a body crawls under anything higher) and that a body
    cannot pass (doors, i.e. fences or walls named by an ``interlocked_guard``, and openings
    over :data:`BODY_GAP_M` are passed), minus the floor declared not accessible. The passage
    is opened by half of :data:`BODY_GAP_M` (narrower gaps do not let a body through); its
    parts that touch the cell boundary (where people come from) or a declared area (people are
    declared to be there) are walked onto. If no part does, every part is kept (doors are not
    modelled, so an enclosure cannot be proven closed) and a note says so. Standing room is
    that floor and the declared areas, minus the footprint of every object whose bottom is
    below ``stature`` (the access volume still takes a declared area's polygon as given).
    """
    notes: list[str] = []
    floor = scene.floor
    closed = _union(c.polygon for c in scene.closed).intersection(floor)
    walls = _union(
        o.footprint() for o in scene.obstacles if not o.body_passes and o.bottom <= BODY_GAP_M
    )
    no_stand = _union(
        o.footprint() for o in scene.obstacles if not o.body_passes and o.bottom < stature
    )
    declared = _union(a.polygon for a in scene.areas or ()).intersection(floor)
    passage = floor.difference(walls).difference(closed)
    r = BODY_GAP_M / 2
    opened = passage.buffer(-r, join_style="mitre").buffer(r, join_style="mitre")
    parts = _parts(opened)
    edge = floor.boundary

    def walked_onto(p) -> bool:
        return p.distance(edge) <= r + 1e-6 or p.intersection(declared).area > 1e-9

    open_parts = [p for p in parts if walked_onto(p)]
    inner_parts = [p for p in open_parts if p.distance(edge) > r + 1e-6]
    if not open_parts:
        notes.append(
            "no floor region connects to the cell boundary or to a declared area; all enclosed "
            "floor is treated as accessible (doors are not modelled)"
        )
        reached = passage
        unknown = passage
    else:
        opened_open = shapely.union_all(open_parts)
        keep = opened_open.buffer(r + 1e-6, join_style="mitre")
        # only passage connected to an open part: the buffer must not leak through a fence
        pieces = [c for c in _parts(passage) if c.intersection(opened_open).area > 0]
        reached = shapely.union_all(pieces).intersection(keep)
        # the reached floor connected to those parts (not a buffer: it would leak through a fence)
        inner = shapely.union_all(inner_parts) if inner_parts else Polygon()
        unknown = _union(c for c in _parts(reached) if c.intersection(inner).area > 0)
    if inner_parts:
        notes.append(
            f"{len(inner_parts)} enclosed floor region(s) hold a declared area and are "
            "accessible; their entrances (doors) are not modelled"
        )
    enclosed = passage.difference(reached)
    enclosed = _union(p for p in _parts(enclosed) if p.area > 1e-6)
    if not enclosed.is_empty:
        notes.append(
            f"{len(_parts(enclosed))} floor region(s) of {enclosed.area:.2f} m² closed off by "
            "fences, walls or objects without a passage wider than "
            f"{BODY_GAP_M * 1000:.0f} mm (ISO 13857) are not standing room (reaching over and "
            "through the fence still counts)"
        )
    # declared areas are standing room, but nobody stands inside a fence or a table (a field
    # clipped to this floor never crosses a fence, even where an area is drawn across one)
    standing = reached.union(declared).difference(no_stand)
    entry = edge.intersection(standing.buffer(1e-6)) if open_parts else LineString()
    return FloorAccess(standing, enclosed, closed, entry, tuple(notes), unknown)
