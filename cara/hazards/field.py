"""The protective field of separation monitoring: the floor a person must not enter.

``field = (F ⊕ D) ∩ A`` (shapely, metres, cell frame):

- F, the hazard zone's floor footprint: the union of the floor squares of its voxel columns
  (every point of the zone lies above it; :func:`zone_footprint`);
- D, the separation distance (m): S_p of ISO/TS 15066 5.5.4 as ``cara.measures`` computes it
  (the measure's field depth); F is grown by a polygon that contains the exact offset;
- A, the floor people can walk onto (:class:`cara.access.floor.FloorAccess`): never behind a
  fence or wall, never inside an object, never outside the cell.

Euclidean growth (not along walking paths) is a superset of where a person can be within D of
the zone, so the field errs on the large side; clipping to A only removes floor nobody stands on.

Feasibility: people walk onto the floor across the part of the cell boundary along A
(``FloorAccess.entry``). Where that entry comes closer than D to F, a person steps in already
inside the separation distance, undetected before: separation monitoring is not feasible
there, short by ``D − dist(F, entry)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

__all__ = [
    "ProtectiveField",
    "protective_field",
    "zone_footprint",
    "polygons_dict",
    "to_frame",
    "QUAD_SEGS",
]

#: Segments per quarter circle of the grown footprint.
QUAD_SEGS = 16


def _polygons(geom) -> list[Polygon]:
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    return [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and g.area > 0]


def polygons_dict(geom, ndigits: int = 6) -> list[dict]:
    """``[{exterior: [[x, y], ...], holes: [[[x, y], ...], ...]}, ...]`` of the polygons of
    ``geom`` (rings open: the first corner is not repeated), largest first."""

    def ring(r) -> list[list[float]]:
        return [[round(float(x), ndigits), round(float(y), ndigits)] for x, y in r.coords[:-1]]

    parts = sorted(_polygons(geom), key=lambda p: -p.area)
    return [{"exterior": ring(p.exterior), "holes": [ring(h) for h in p.interiors]} for p in parts]


def zone_footprint(occupancy: np.ndarray, origin, voxel_size: float) -> BaseGeometry:
    """Floor footprint of a voxel set: the union of the squares of its occupied columns.

    occupancy : (nx, ny, nz) bool; origin : (3,) lower corner of voxel (0, 0, 0), m;
    voxel_size : m. Returns a shapely (Multi)Polygon, metres, cell frame (empty if no voxel).
    """
    cols = np.asarray(occupancy).any(axis=2)
    if not cols.any():
        return Polygon()
    s = float(voxel_size)
    ox, oy = float(origin[0]), float(origin[1])
    boxes = []
    for i in np.flatnonzero(cols.any(axis=1)):
        row = np.concatenate([[False], cols[i], [False]])
        d = np.diff(row.astype(np.int8))
        starts, stops = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        x0 = ox + s * i
        boxes.extend(
            shapely.box(x0, oy + s * a, x0 + s, oy + s * b)
            for a, b in zip(starts, stops, strict=True)
        )
    return shapely.union_all(boxes)


def to_frame(geom, pose_matrix: np.ndarray, plane_z: float) -> BaseGeometry:
    """``geom`` (floor, cell frame) in a device frame: each point (x, y, ``plane_z``) mapped by
    the inverse of ``pose_matrix`` (4, 4; device frame → cell frame), keeping its x, y."""
    t = np.asarray(pose_matrix, dtype=float)
    r, p = t[:3, :3], t[:3, 3]

    def fn(xy: np.ndarray) -> np.ndarray:
        pts = np.column_stack([xy, np.full(len(xy), plane_z)])
        return ((pts - p) @ r)[:, :2]

    return shapely.transform(geom, fn)


@dataclass(frozen=True, eq=False)
class ProtectiveField:
    """The protective field of one hazard zone.

    zone : hazard zone id; depth_m : separation distance D it is grown by (m).
    field : shapely geometry (cell frame, m), possibly several parts with holes.
    footprint : the zone's floor footprint F.
    entry_distance_m : distance from F to where people walk onto the floor (inf if nowhere).
    shortfall_m : by how much D does not fit the known entries (0 when it fits them).
    entry_known : False when the field reaches floor whose entrances are not modelled (an
        enclosure holding a declared area, or no floor connected to the cell boundary): then
        feasibility is not demonstrated.
    scanner : (device id, field in the device frame) or None.
    notes : what the report must say about it.
    warning : the note that is also a warning of the assessment ("" if none): separation
        monitoring is not feasible (a shortfall at a known entry).
    """

    zone: str
    depth_m: float
    field: BaseGeometry
    footprint: BaseGeometry
    entry_distance_m: float
    shortfall_m: float
    scanner: tuple[str, BaseGeometry] | None
    notes: tuple[str, ...]
    entry_known: bool = True
    warning: str = ""

    @property
    def feasible(self) -> bool:
        """Demonstrated feasible: D fits every known entry and no entry is unknown."""
        return self.shortfall_m <= 0.0 and self.entry_known

    def as_dict(self) -> dict:
        """JSON-able record (``assessment.json``: the SSM measure's parameters)."""
        out = {
            "protective_field_cell": polygons_dict(self.field),
            "protective_field_area_m2": round(float(self.field.area), 4),
            "separation_distance_m": self.depth_m,
            "entry_distance_m": (
                round(self.entry_distance_m, 4) if math.isfinite(self.entry_distance_m) else None
            ),
            "feasible": self.feasible,
            "entry_known": self.entry_known,
            "shortfall_m": round(self.shortfall_m, 4),
            "field_notes": list(self.notes),
        }
        if self.scanner is not None:
            out["protective_field_scanner"] = {
                "device": self.scanner[0],
                "polygons": polygons_dict(self.scanner[1]),
            }
        return out


def protective_field(
    zone_id: str,
    footprint: BaseGeometry,
    depth_m: float,
    floor,
    *,
    scanner: tuple[str, np.ndarray, float] | None = None,
) -> ProtectiveField:
    """Protective field of a zone with floor ``footprint`` for separation distance ``depth_m``.

    floor : :class:`cara.access.floor.FloorAccess` (``standing`` and ``entry`` used).
    scanner : optional (device id, pose (4, 4) device → cell, scan-plane height m): the field
        is also given in that device's frame.
    """
    if not (math.isfinite(depth_m) and depth_m >= 0):
        raise ValueError(f"separation distance must be a finite number >= 0 m; found {depth_m}")
    notes: list[str] = []
    if footprint.is_empty:
        grown = Polygon()
    else:
        # the polygonal arc's chords lie inside the circle by at most D(1 − cos(π/(4q))):
        # growing by D / cos(π/(4q)) contains the exact offset
        grown = footprint.buffer(depth_m / math.cos(math.pi / (4 * QUAD_SEGS)), quad_segs=QUAD_SEGS)
    field = grown.intersection(floor.standing)
    field = shapely.union_all(_polygons(field)) if _polygons(field) else Polygon()
    entry = floor.entry
    d_entry = (
        float(footprint.distance(entry)) if not (entry.is_empty or footprint.is_empty) else math.inf
    )
    shortfall = max(0.0, depth_m - d_entry) if math.isfinite(d_entry) else 0.0
    unknown = getattr(floor, "unknown_entry", Polygon())
    entry_known = not (entry.is_empty or field.intersection(unknown).area > 1e-9)
    if not entry_known:
        notes.append(
            "the field reaches floor that does not connect to the cell boundary: where people "
            "enter it is not known (doors are not modelled), so separation monitoring is not "
            f"demonstrated; check that every entrance is at least {depth_m:.2f} m from the "
            "hazard zone"
        )
    warning = ""
    if shortfall > 0:
        warning = (
            f"separation monitoring is not feasible here: people walk onto the floor across the "
            f"cell boundary {d_entry:.2f} m from the hazard zone, {shortfall:.2f} m inside the "
            f"separation distance {depth_m:.2f} m; move the boundary (fence it) at least "
            f"{depth_m:.2f} m away, or reduce the separation distance (speed, stop time)"
        )
        notes.append(warning)
    if len(_polygons(field)) > 1 or any(p.interiors for p in _polygons(field)):
        notes.append(
            "the field has several parts or holes (objects, fences): use protective_field_cell, "
            "not the outline protective_field"
        )
    sc = None
    if scanner is not None:
        dev, pose, z = scanner
        sc = (dev, to_frame(field, pose, z))
        r = np.asarray(pose, dtype=float)[:3, :3]
        if abs(r[2, 2]) < math.cos(math.radians(0.5)):
            notes.append(
                f"scanner {dev} is tilted: its field is the floor field projected into its x-y "
                "plane (approximate)"
            )
    return ProtectiveField(
        zone_id,
        float(depth_m),
        field,
        footprint,
        d_entry,
        shortfall,
        sc,
        tuple(notes),
        entry_known,
        warning,
    )
