"""The protective field of an SSM measure (the floor a person must not enter), computed once.

With the cell's accessible floor (``CellFacts.accessible_floor``) and the zone's column
footprint (``ZoneFacts.floor_footprint``) it is the geometric field of
:func:`cara.hazards.field.protective_field`: ``(F ⊕ D) ∩ A`` with its feasibility. Without
them (plain facts, no geometry) it is :func:`protective_field_polygon`: the zone's footprint
(or the robot's reach disc) grown by the field depth and clipped to the cell floor polygon.
Shapely, metres, cell frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

__all__ = ["SsmField", "ssm_field", "protective_field_polygon"]


def protective_field_polygon(
    footprint, depth_m: float, floor=None
) -> tuple[tuple[float, float], ...]:
    """The footprint (a shapely geometry or (n, 2) floor points, m) grown by ``depth_m`` (the
    ISO 13855 field depth S, m) and clipped to the cell ``floor`` polygon ((n, 2), m) if given.
    Returns the exterior ring as ((x, y), ...) in metres, cell frame (largest part if the clip
    splits it; rounded joins, so the field always contains the exact offset)."""
    geom = footprint if isinstance(footprint, BaseGeometry) else Polygon(footprint)
    if geom.is_empty or not geom.is_valid:
        raise ValueError("footprint polygon is empty or invalid")
    if not depth_m >= 0:
        raise ValueError(f"field depth must be >= 0 m; found {depth_m}")
    # quad_segs=32: the polygonal arc lies inside the true circle by < 0.5 % of S; add that margin.
    grown = geom.buffer(depth_m * 1.005, quad_segs=32)
    if floor is not None and len(floor) >= 3:
        grown = grown.intersection(Polygon(floor))
    if grown.is_empty:
        return ()
    if grown.geom_type != "Polygon":
        grown = max(grown.geoms, key=lambda g: g.area)
    return tuple((float(x), float(y)) for x, y in grown.exterior.coords)


@dataclass(frozen=True, eq=False)
class SsmField:
    """The protective field of one SSM measure.

    outline : [[x, y], ...] the drawn outline (``parameters.protective_field``; the largest
    part). required : shapely geometry an installed scanner's field must cover. footprint :
    what the field was grown from (``parameters.footprint``). parameters : the geometric
    field's record (:meth:`cara.hazards.field.ProtectiveField.as_dict`; {} without the
    accessible floor). warning : an assessment warning ("" if none).
    """

    outline: list
    required: BaseGeometry
    footprint: str
    parameters: dict = field(default_factory=dict)
    warning: str = ""


def _separation_distance(fd) -> float | None:
    """D (m) the field is grown by: the larger of ``fd.depth_m`` and S_p (finite ones only)."""
    vals = [fd.S_p.value, fd.depth_m]
    vals = [float(v) for v in vals if v is not None and math.isfinite(float(v))]
    return max(vals) if vals else None


def _frame_scanner(devices, robot_id: str):
    """(device id, pose (4, 4), scan-plane height m) of the first laser scanner with a pose
    that stops ``robot_id``, or None."""
    for d in devices:
        if d.kind == "laser_scanner" and d.pose is not None:
            if not d.robots or robot_id in d.robots:
                return d.id, np.asarray(d.pose, dtype=float), float(d.height or 0.0)
    return None


def ssm_field(cell, zone, robot, fd) -> SsmField:
    """The protective field of zone ``zone`` (ZoneFacts) of ``robot`` (RobotFacts) in ``cell``
    (CellFacts) for the field depth ``fd`` (``cara.measures.separation.FieldDepth``)."""
    depth = _separation_distance(fd)
    floor = cell.accessible_floor
    if floor is not None and zone.floor_footprint is not None and depth is not None:
        from cara.hazards.field import protective_field

        pf = protective_field(
            zone.id,
            zone.floor_footprint,
            depth,
            floor,
            scanner=_frame_scanner(cell.devices, zone.robot),
        )
        params = pf.as_dict()
        parts = params["protective_field_cell"]
        polys = [Polygon(p["exterior"], p["holes"]) for p in parts]
        return SsmField(
            parts[0]["exterior"] if parts else [],
            shapely.union_all(polys) if polys else Polygon(),
            "hazard zone floor footprint, clipped to the accessible floor",
            params,
            pf.warning,
        )
    if zone.footprint:
        footprint, what = zone.footprint, "hazard zone"
    else:
        footprint = Point(robot.base_xy).buffer(robot.reach_radius, quad_segs=32)
        what = "robot reach disc"
    poly = protective_field_polygon(footprint, fd.depth_m, cell.floor or None)
    return SsmField([list(p) for p in poly], Polygon(poly).buffer(0), what)
