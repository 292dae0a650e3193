"""The flat fact record one hazard zone exposes to rule expressions.

:data:`FACT_FIELDS` lists every name a rule may use, with its type and meaning; the record is
built by :func:`zone_record` from the fact dataclasses. Lengths in the record are in the unit
its name says (``_m``, ``_mm``), speeds m/s, masses kg, forces N.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

from cara.body import NO_CONTACT_REGIONS
from cara.risk.biomech import (
    clamping_speed_limit,
    contact_area_cm2,
    region_limits,
    transient_speed_limit,
)
from cara.risk.tables import load_standard
from cara.rules.facts import WORST_EXPOSURE, CellFacts, ZoneFacts

__all__ = ["FACT_FIELDS", "zone_record", "required_gap_mm"]

S, F, B, A = "string", "float", "boolean", "array"

#: name -> (type, meaning). Types: string, float, boolean, array (of strings).
FACT_FIELDS: MappingProxyType = MappingProxyType(
    {
        "zone_id": (S, "hazard zone id"),
        "zone_type": (S, "impact | crushing"),
        "body_regions": (A, "ISO/TS 15066 regions that can be in the zone"),
        "areas": (A, "access areas involved"),
        "clamping": (B, "a fixed object can clamp a person (clamping_objects not empty)"),
        "clamping_objects": (A, "ids of the clamping objects"),
        "min_gap_mm": (F, "smallest robot-object gap (mm); null without clamping"),
        "required_gap_mm": (
            F,
            "ISO 13854 minimum gap of the largest body part in the zone (mm); null without regions",
        ),
        "gap_below_iso13854": (B, "min_gap_mm below required_gap_mm"),
        "nearest_approach_m": (F, "closest distance of an access area to the zone (m)"),
        "height_min_m": (F, "lowest point of the zone (m)"),
        "height_max_m": (F, "highest point of the zone (m)"),
        "volume_m3": (F, "zone volume (m³)"),
        "robot_id": (S, "robot id"),
        "tcp_speed": (F, "highest TCP speed (m/s)"),
        "stopping_time": (F, "worst-case stopping time (s)"),
        "stopping_distance": (F, "worst-case stopping distance (m)"),
        "stopping_is_default": (B, "stopping figures are the model's defaults"),
        "payload": (F, "payload (kg)"),
        "tool_edges": (S, "blunt | edged | pointed"),
        "tool_mass": (F, "tool mass (kg)"),
        "effective_mass": (F, "effective robot mass at the TCP, payload included (kg)"),
        "moving_mass": (F, "mass of the robot's moving parts (kg)"),
        "max_force_known": (B, "the robot's highest quasi-static force is known"),
        "max_force": (F, "highest quasi-static TCP force (N); null if unknown"),
        "per_hour": (F, "entries into the zone per hour (highest of its areas)"),
        "duration_s": (F, "duration of each entry (s, longest of its areas)"),
        "persons": (F, "persons exposed (sum over the areas, at least 1)"),
        "exposure_is_default": (
            B,
            "exposure unknown (no area, or an area without exposure): continuous presence assumed",
        ),
        "exposure_fraction": (F, "share of the operating time spent in the zone (0..1)"),
        "devices": (A, "kinds of safety-rated devices acting on this robot"),
        "head_face_exposed": (B, "skull_forehead or face can be in the zone"),
        "speed_limit": (
            F,
            "lowest ISO/TS 15066 speed limit of the zone's contact-permitted regions (m/s), by "
            "force and pressure: transient (impact) or quasi-static clamping (crushing); null if none",
        ),
        "speed_limit_kind": (S, "transient | quasi-static (which limits speed_limit uses)"),
        "speed_exceeds_limit": (B, "tcp_speed above speed_limit"),
        "contact_area_cm2": (F, "contact area of the pressure check (cm², from the tool's edges)"),
        "pfl_admissible": (
            B,
            "no skull, forehead or face in the zone: power and force limiting may be used",
        ),
        "force_limit": (
            F,
            "lowest ISO/TS 15066 quasi-static force limit of the zone's regions (N); null without regions",
        ),
        "force_within_limit": (B, "max_force known and not above force_limit"),
        "measures": (A, "measure kinds applied (empty before measures)"),
        "phase": (S, "before | after (measures applied)"),
    }
)


def required_gap_mm(regions) -> float | None:
    """ISO 13854 minimum gap (mm) of the largest body part the regions can bring in."""
    t = load_standard("iso13854")
    parts = {p for r in regions for p in t["region_parts"][r]}
    if not parts:
        return None
    return float(max(t["gaps_mm"][p]["value"] for p in parts))


def zone_record(
    cell: CellFacts,
    zone: ZoneFacts,
    *,
    measures: tuple[str, ...] = (),
    tcp_speed: float | None = None,
    contact_area: float | None = None,
) -> dict[str, Any]:
    """The fact record of ``zone`` (see :data:`FACT_FIELDS`). ``tcp_speed`` overrides the
    robot's speed in the zone (a reduced-speed measure); ``contact_area`` (cm²) the default
    contact area from the tool's edges."""
    robot = cell.robot(zone.robot)
    areas = [a for a in cell.areas if a.id in zone.areas]
    speed = robot.tcp_speed if tcp_speed is None else tcp_speed
    known = [a for a in areas if a.per_hour is not None and a.duration_s is not None]
    exposure_is_default = not areas or len(known) < len(areas)
    if exposure_is_default:
        per_hour, duration = WORST_EXPOSURE
    else:
        per_hour = max(a.per_hour for a in known)
        duration = max(a.duration_s for a in known)
    area = contact_area_cm2(robot.tool_edges) if contact_area is None else float(contact_area)
    limit_fn = clamping_speed_limit if zone.type == "crushing" else transient_speed_limit
    limits = [
        limit_fn(r, robot.effective_mass, area)
        for r in zone.body_regions
        if r not in NO_CONTACT_REGIONS
    ]
    speed_limit = min(limits) if limits else None
    forces = [region_limits(r).force_N for r in zone.body_regions]
    force_limit = min(forces) if forces else None
    gap = None if zone.min_gap_m is None else zone.min_gap_m * 1000.0
    req = required_gap_mm(zone.body_regions)
    clamping = bool(zone.clamping_objects) or zone.type == "crushing"
    devices = sorted(
        {
            d.kind
            for d in cell.devices
            if d.safety_rated and (not d.robots or zone.robot in d.robots)
        }
    )
    return {
        "zone_id": zone.id,
        "zone_type": zone.type,
        "body_regions": tuple(zone.body_regions),
        "areas": tuple(zone.areas),
        "clamping": clamping,
        "clamping_objects": tuple(zone.clamping_objects),
        "min_gap_mm": gap,
        "required_gap_mm": req,
        "gap_below_iso13854": bool(clamping and req is not None and (gap is None or gap < req)),
        "nearest_approach_m": float(zone.nearest_approach_m),
        "height_min_m": float(zone.height_range_m[0]),
        "height_max_m": float(zone.height_range_m[1]),
        "volume_m3": float(zone.volume_m3),
        "robot_id": robot.id,
        "tcp_speed": float(speed),
        "stopping_time": float(robot.stopping_time),
        "stopping_distance": float(robot.stopping_distance),
        "stopping_is_default": bool(robot.stopping_is_default),
        "payload": float(robot.payload),
        "tool_edges": robot.tool_edges,
        "tool_mass": float(robot.tool_mass),
        "effective_mass": float(robot.effective_mass),
        "moving_mass": float(robot.moving_mass),
        "max_force_known": robot.max_force is not None,
        "max_force": None if robot.max_force is None else float(robot.max_force),
        "per_hour": float(per_hour),
        "duration_s": float(duration),
        "persons": float(max(1, sum(a.persons for a in areas))),
        "exposure_is_default": exposure_is_default,
        "exposure_fraction": min(1.0, per_hour * duration / 3600.0),
        "devices": tuple(devices),
        "head_face_exposed": bool(set(zone.body_regions) & NO_CONTACT_REGIONS),
        "speed_limit": speed_limit,
        "speed_limit_kind": "quasi-static" if zone.type == "crushing" else "transient",
        "speed_exceeds_limit": bool(speed_limit is not None and speed > speed_limit),
        "contact_area_cm2": area,
        "pfl_admissible": not bool(set(zone.body_regions) & NO_CONTACT_REGIONS),
        "force_limit": force_limit,
        "force_within_limit": bool(
            robot.max_force is not None
            and force_limit is not None
            and robot.max_force <= force_limit
        ),
        "measures": tuple(measures),
        "phase": "after" if measures else "before",
    }
