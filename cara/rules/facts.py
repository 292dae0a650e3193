"""Plain fact records the assessment pipeline builds from the geometry; the rule engine, the risk
estimation and the measures read only these.

Units: metres, kilograms, seconds, m/s, newtons. Frame: the cell frame (x, y on the floor, z up).
Polygons are tuples of (x, y) floor points in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cara.body import BODY_REGIONS

__all__ = [
    "TOOL_EDGES",
    "ZONE_TYPES",
    "METHODS",
    "ISO13855_EDITIONS",
    "WORST_EXPOSURE",
    "DEVICE_KINDS",
    "RobotFacts",
    "AreaFacts",
    "DeviceFacts",
    "CellFacts",
    "ZoneFacts",
]

TOOL_EDGES: tuple[str, ...] = ("blunt", "edged", "pointed")
ZONE_TYPES: tuple[str, ...] = ("impact", "crushing")
METHODS: tuple[str, ...] = ("iso13849", "iec62061", "hrn")
ISO13855_EDITIONS: tuple[str, ...] = ("2010", "2024")
#: Safety-device kinds, as in the layout format (cara.layout.schema.DEVICE_KINDS).
DEVICE_KINDS: tuple[str, ...] = (
    "laser_scanner",
    "light_curtain",
    "light_beam",
    "pressure_mat",
    "interlocked_guard",
    "fence",
    "enabling_device",
    "emergency_stop",
    "two_hand_control",
)
#: Exposure assumed where it is unknown (no access area, or an area without exposure):
#: (per_hour, duration_s) = continuous presence.
WORST_EXPOSURE: tuple[float, float] = (60.0, 3600.0)

Polygon = tuple[tuple[float, float], ...]


def _check(cond: bool, what: str, found, expected: str) -> None:
    if not cond:
        raise ValueError(f"{what}: found {found!r}; expected {expected}")


def _nonneg(obj, names) -> None:
    for n in names:
        v = getattr(obj, n)
        _check(
            v is not None and math.isfinite(v) and v >= 0,
            f"{type(obj).__name__}.{n}",
            v,
            "a finite number >= 0",
        )


@dataclass(frozen=True)
class RobotFacts:
    """One robot as the assessment sees it.

    tcp_speed : highest programmed TCP speed (m/s).
    stopping_time, stopping_distance : worst-case stop (s, m); ``stopping_is_default`` True when
        they are the built-in model's defaults rather than the layout's figures.
    payload, tool_mass : kg. tool_edges : ``blunt`` | ``edged`` | ``pointed``.
    effective_mass : effective mass at the TCP (kg, payload and tool included, from the robot
        model's operational-space inertia; the worst (largest) over the reachable poses).
    moving_mass : total mass of the moving parts (kg).
    reach_radius : horizontal reach from the base axis (m); base_xy : base position (m, cell frame).
    max_force : highest quasi-static force the robot can exert at the TCP (N), None if unknown.
    joint_limits : ((joint, lower, upper), ...) effective limits (rad or m), for axis-limit proposals.
    defaults_used : names of the figures that are defaults (shown in the report).
    """

    id: str
    tcp_speed: float
    stopping_time: float
    stopping_distance: float
    payload: float = 0.0
    tool_edges: str = "blunt"
    tool_mass: float = 0.0
    effective_mass: float = 1.0
    moving_mass: float = 1.0
    reach_radius: float = 1.0
    base_xy: tuple[float, float] = (0.0, 0.0)
    max_force: float | None = None
    joint_limits: tuple[tuple[str, float, float], ...] = ()
    stopping_is_default: bool = False
    defaults_used: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        _nonneg(
            self,
            (
                "tcp_speed",
                "stopping_time",
                "stopping_distance",
                "payload",
                "tool_mass",
                "reach_radius",
            ),
        )
        _check(self.effective_mass > 0, "RobotFacts.effective_mass", self.effective_mass, "> 0 kg")
        _check(self.moving_mass > 0, "RobotFacts.moving_mass", self.moving_mass, "> 0 kg")
        _check(
            self.tool_edges in TOOL_EDGES,
            "RobotFacts.tool_edges",
            self.tool_edges,
            f"one of {TOOL_EDGES}",
        )
        if self.max_force is not None:
            _check(self.max_force > 0, "RobotFacts.max_force", self.max_force, "> 0 N or None")


@dataclass(frozen=True)
class AreaFacts:
    """An access area: exposure ``per_hour`` (entries per hour of operation), ``duration_s`` (s
    each), ``persons``, floor ``polygon`` (m, cell frame). ``per_hour`` or ``duration_s`` None
    means unknown: the rules then see continuous exposure (:data:`WORST_EXPOSURE`)."""

    id: str
    per_hour: float | None
    duration_s: float | None
    persons: int = 1
    polygon: Polygon = ()
    activity: str = ""

    def __post_init__(self) -> None:
        _nonneg(self, [n for n in ("per_hour", "duration_s") if getattr(self, n) is not None])
        _nonneg(self, ("persons",))


@dataclass(frozen=True)
class DeviceFacts:
    """An installed safety device (the layout's ``safety_devices`` entry, SI units).

    kind : one of :data:`DEVICE_KINDS` (the layout's device kinds). safety_rated : counts as a
    safety function. response_time : s. detection_capability : ESPE resolution d (m).
    approach : ``perpendicular`` | ``parallel`` | None. height : H of a horizontal detection
    plane (m). heights : (lowest, highest) beam or zone edge (m). robots : robots it stops
    (empty = all). field : floor polygon of its protective field (m, cell frame).
    """

    id: str
    kind: str
    safety_rated: bool = True
    response_time: float | None = None
    detection_capability: float | None = None
    approach: str | None = None
    height: float | None = None
    heights: tuple[float, float] | None = None
    robots: tuple[str, ...] = ()
    field: Polygon = ()

    def __post_init__(self) -> None:
        _check(
            self.kind in DEVICE_KINDS,
            f"DeviceFacts({self.id}).kind",
            self.kind,
            f"one of {DEVICE_KINDS}",
        )
        _check(
            self.approach in (None, "perpendicular", "parallel"),
            f"DeviceFacts({self.id}).approach",
            self.approach,
            "perpendicular, parallel or None",
        )
        _nonneg(
            self,
            [
                n
                for n in ("response_time", "detection_capability", "height")
                if getattr(self, n) is not None
            ],
        )


@dataclass(frozen=True)
class CellFacts:
    """The cell: ``robots``, ``areas``, ``devices``, ``floor`` polygon (m), the risk ``method``
    (``iso13849`` | ``iec62061`` | ``hrn``) and the ``iso13855_edition`` (``2010`` | ``2024``)."""

    robots: tuple[RobotFacts, ...]
    areas: tuple[AreaFacts, ...] = ()
    devices: tuple[DeviceFacts, ...] = ()
    floor: Polygon = ()
    method: str = "iso13849"
    iso13855_edition: str = "2010"

    def __post_init__(self) -> None:
        _check(self.method in METHODS, "CellFacts.method", self.method, f"one of {METHODS}")
        _check(
            self.iso13855_edition in ISO13855_EDITIONS,
            "CellFacts.iso13855_edition",
            self.iso13855_edition,
            f"one of {ISO13855_EDITIONS}",
        )
        ids = [r.id for r in self.robots]
        _check(len(set(ids)) == len(ids), "CellFacts.robots ids", ids, "unique ids")

    def robot(self, robot_id: str) -> RobotFacts:
        for r in self.robots:
            if r.id == robot_id:
                return r
        raise ValueError(
            f"robot {robot_id!r} not in the cell; known: {[r.id for r in self.robots]}"
        )


@dataclass(frozen=True)
class ZoneFacts:
    """A hazard zone (reach ∩ access) of one robot.

    type : ``impact`` (transient contact) | ``crushing`` (quasi-static clamping).
    body_regions : ISO/TS 15066 region ids that can be in the zone. areas : access-area ids.
    volume_m3 ; bounds : ((xmin, ymin, zmin), (xmax, ymax, zmax)) m, cell frame.
    clamping_objects : ids of fixed objects a person can be clamped against.
    min_gap_m : smallest gap between robot and a clamping object (m), None if no clamping.
    nearest_approach_m : closest horizontal distance of an access area to the zone (m).
    height_range_m : (zmin, zmax) of the zone (m). footprint : floor polygon of the zone (m).
    joints : joints whose motion sweeps the zone (for proposing axis limits).
    joint_intervals : ((joint, lo, hi), ...): for each joint, an interval (rad or m) outside of
        which the robot cannot enter the zone (a conservative superset, from the geometry).
    """

    id: str
    robot: str
    type: str
    body_regions: tuple[str, ...]
    areas: tuple[str, ...] = ()
    volume_m3: float = 0.0
    bounds: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    clamping_objects: tuple[str, ...] = ()
    min_gap_m: float | None = None
    nearest_approach_m: float = 0.0
    height_range_m: tuple[float, float] = (0.0, 0.0)
    footprint: Polygon = ()
    joints: tuple[str, ...] = field(default_factory=tuple)
    joint_intervals: tuple[tuple[str, float, float], ...] = ()

    def __post_init__(self) -> None:
        _check(
            self.type in ZONE_TYPES, f"ZoneFacts({self.id}).type", self.type, f"one of {ZONE_TYPES}"
        )
        bad = [r for r in self.body_regions if r not in BODY_REGIONS]
        _check(not bad, f"ZoneFacts({self.id}).body_regions", bad, f"ids from {BODY_REGIONS}")
        if self.min_gap_m is not None:
            _check(self.min_gap_m >= 0, f"ZoneFacts({self.id}).min_gap_m", self.min_gap_m, ">= 0")
