"""Plain fact records built from the layout and the geometry; the rule engine, the risk
estimation and the measures read only these.

:func:`cell_facts` and :func:`zone_facts` build them (the assessment pipeline calls them). They
read the layout, robot models, reach volumes and hazard zones duck-typed: this module imports
no geometry, robot or engine module.

Units: metres, kilograms, seconds, m/s, newtons. Frame: the cell frame (x, y on the floor, z up).
Polygons are tuples of (x, y) floor points in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cara.body import BODY_REGIONS
from cara.errors import ConfigError
from cara.kinds import DEVICE_KINDS
from cara.kinds import EDGE_KINDS as TOOL_EDGES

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
    "RobotNotes",
    "cell_facts",
    "zone_facts",
    "undeclared_area",
    "tcp_speed",
]

ZONE_TYPES: tuple[str, ...] = ("impact", "crushing")
METHODS: tuple[str, ...] = ("iso13849", "iec62061", "hrn")
ISO13855_EDITIONS: tuple[str, ...] = ("2010", "2024")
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
    (empty = all). field : floor polygon of its protective field (m, cell frame). pose :
    (4, 4) nested tuple, device frame → cell frame, None if the layout gives none.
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
    pose: tuple[tuple[float, ...], ...] | None = None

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
    (``iso13849`` | ``iec62061`` | ``hrn``) and the ``iso13855_edition`` (``2010`` | ``2024``).

    accessible_floor : the floor people can walk onto (``cara.access.floor.FloorAccess``, read
    duck-typed: shapely ``standing``, ``entry``, ``unknown_entry``), or None when not known:
    with it (and a zone's ``floor_footprint``) the SSM measure's protective field is the
    geometric one of :func:`cara.hazards.field.protective_field`; without it the footprint
    grown by the field depth and clipped to ``floor``."""

    robots: tuple[RobotFacts, ...]
    areas: tuple[AreaFacts, ...] = ()
    devices: tuple[DeviceFacts, ...] = ()
    floor: Polygon = ()
    method: str = "iso13849"
    iso13855_edition: str = "2010"
    accessible_floor: object | None = None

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
    floor_footprint : the union of the floor squares of the zone's voxel columns (a shapely
    geometry, m, cell frame; :func:`cara.hazards.field.zone_footprint`), None if not known.
    joints : joints whose motion sweeps the zone.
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
    floor_footprint: object | None = None

    def __post_init__(self) -> None:
        _check(
            self.type in ZONE_TYPES, f"ZoneFacts({self.id}).type", self.type, f"one of {ZONE_TYPES}"
        )
        bad = [r for r in self.body_regions if r not in BODY_REGIONS]
        _check(not bad, f"ZoneFacts({self.id}).body_regions", bad, f"ids from {BODY_REGIONS}")
        if self.min_gap_m is not None:
            _check(self.min_gap_m >= 0, f"ZoneFacts({self.id}).min_gap_m", self.min_gap_m, ">= 0")


# --------------------------------------------------------------------------- building the facts


@dataclass(frozen=True)
class RobotNotes:
    """What the assessment document shows of a robot besides its facts: ``defaults_used``
    (names of the figures taken from the model), ``effective_mass`` (the datasheet record of
    the worst effective mass), ``tcp_speed`` (m/s) and, when the layout gives none, the
    ``tcp_speed_note`` warning; ``stopping`` (time s, distance m)."""

    defaults_used: tuple[str, ...]
    effective_mass: dict
    tcp_speed: float
    tcp_speed_note: str
    stopping: tuple[float, float]


def _fig(robot, name: str):
    ds = getattr(robot, "datasheet", None)
    return getattr(ds, name, None) if ds is not None else None


def tcp_speed(spec_r, robot, defaults: list[str]) -> tuple[float, str]:
    """The TCP speed (m/s) for the assessment and, when the layout gives none, the warning.
    Without ``tcp_speed`` the highest of the model's proven speed bound (joint speed limits ×
    lever arms) and the datasheet maximum is used: a typical tool speed is no bound."""
    if spec_r.tcp_speed is not None:
        return float(spec_r.tcp_speed), ""
    fig = _fig(robot, "max_tcp_speed")
    bound = robot.tcp_speed_bound() if hasattr(robot, "tcp_speed_bound") else None
    cands = {}
    if bound is not None and math.isfinite(bound) and bound > 0:
        cands["the model's speed bound from its joint speed limits"] = float(bound)
    if fig is not None:
        cands[f"the datasheet figure ({fig.source})"] = float(fig.value)
    if not cands:
        raise ConfigError(
            f"robot {spec_r.id}: no tcp_speed given and the model has no speed bound or datasheet figure",
            key_path=f"robots[{spec_r.id}].tcp_speed",
            expected="tcp_speed in the layout (m/s, the safety-rated limited speed)",
        )
    src, v = max(cands.items(), key=lambda kv: kv[1])
    defaults.append("tcp_speed")
    return v, (
        f"robot {spec_r.id}: no tcp_speed in the layout: {v:.3g} m/s used, {src}; enter the "
        "safety-rated limited TCP speed (robots[].tcp_speed), the distances and speed limits "
        "depend on it"
    )


def undeclared_area(access) -> AreaFacts | None:
    """AreaFacts of the accessible floor outside the declared areas (None if there is none):
    exposure unknown, so the rules see continuous presence (``WORST_EXPOSURE``), one person."""
    aid = getattr(access, "undeclared", None)
    if aid is None:
        return None
    return AreaFacts(
        id=aid,
        per_hour=None,
        duration_s=None,
        persons=1,
        activity="undeclared accessible floor (exposure unknown: continuous presence assumed)",
    )


def _pick(value, robot, spec_r, figure_name: str, label: str, defaults: list[str]) -> float:
    """The layout's ``value``, else the model's datasheet figure (``label`` noted in
    ``defaults``); ConfigError when neither is given."""
    if value is not None:
        return float(value)
    fig = _fig(robot, figure_name)
    if fig is None:
        raise ConfigError(
            f"robot {spec_r.id}: no {label} given and the model has no default",
            key_path=f"robots[{spec_r.id}].{label}",
            expected=f"{label} in the layout",
        )
    defaults.append(label)
    return float(fig.value)


def _robot_facts(spec_r, robot, reach) -> tuple[RobotFacts, RobotNotes]:
    defaults: list[str] = []
    stopping = spec_r.stopping
    speed, speed_note = tcp_speed(spec_r, robot, defaults)
    stop_t = _pick(
        getattr(stopping, "time", None), robot, spec_r, "stop_time", "stopping.time", defaults
    )
    stop_d = _pick(
        getattr(stopping, "distance", None),
        robot,
        spec_r,
        "stop_distance",
        "stopping.distance",
        defaults,
    )
    if spec_r.payload is None:
        defaults.append("payload")
    tool = spec_r.tool
    m_eff = robot.worst_effective_mass()
    lo, hi = reach.grid.bounds() or [[0, 0, 0], [0, 0, 0]]
    base = robot.base
    base_xy = (float(base[0][3]), float(base[1][3]))
    reach_r = max(
        abs(lo[0] - base_xy[0]),
        abs(hi[0] - base_xy[0]),
        abs(lo[1] - base_xy[1]),
        abs(hi[1] - base_xy[1]),
    )
    facts = RobotFacts(
        id=spec_r.id,
        tcp_speed=speed,
        stopping_time=stop_t,
        stopping_distance=stop_d,
        payload=float(robot.payload),
        tool_edges=getattr(tool, "edges", None) or "pointed",
        tool_mass=float(getattr(tool, "mass", None) or 0.0),
        effective_mass=m_eff.value_kg,
        moving_mass=float(robot.moving_mass),
        reach_radius=float(reach_r),
        base_xy=base_xy,
        max_force=None if spec_r.max_force is None else float(spec_r.max_force),
        stopping_is_default=any(d.startswith("stopping") for d in defaults),
        defaults_used=tuple(defaults),
    )
    return facts, RobotNotes(tuple(defaults), m_eff.record(), speed, speed_note, (stop_t, stop_d))


def _device_facts(d) -> DeviceFacts:
    return DeviceFacts(
        id=d.id,
        kind=d.kind,
        response_time=d.response_time,
        detection_capability=d.detection_capability,
        approach=d.approach,
        # the scan plane's height H above the floor: the device's height, else its
        # mounting z (cell frame, floor at z = 0)
        height=d.height
        if d.height is not None or d.pose is None
        else max(0.0, float(d.pose.xyz[2])),
        heights=tuple(d.heights) if d.heights is not None else None,
        robots=tuple(d.robots or ()),
        field=tuple(tuple(map(float, p)) for p in (d.field or ())),
        pose=None if d.pose is None else tuple(tuple(map(float, r)) for r in d.pose.matrix()),
    )


def cell_facts(lay, robots, reaches, access=None) -> tuple[CellFacts, dict[str, RobotNotes]]:
    """The CellFacts of a layout (``cara.layout`` model) with its robot models ``robots``
    {id: RobotModel}, reach volumes ``reaches`` {id: ReachVolume} and human access ``access``
    (an AccessVolume: its undeclared accessible floor is one more area); and {robot id:
    :class:`RobotNotes`}. ConfigError when a figure is neither in the layout nor the model."""
    rfs, notes = [], {}
    for spec_r in lay.robots:
        facts, notes[spec_r.id] = _robot_facts(spec_r, robots[spec_r.id], reaches[spec_r.id])
        rfs.append(facts)
    areas = []
    ha = lay.human_access
    for a in ha.areas if ha is not None and ha.areas else ():
        ex = a.exposure
        areas.append(
            AreaFacts(
                id=a.id,
                per_hour=getattr(ex, "per_hour", None),
                duration_s=getattr(ex, "duration_s", None),
                persons=int(a.persons or 1),
                polygon=tuple(tuple(map(float, p)) for p in a.polygon),
                activity=a.activity or "",
            )
        )
    undeclared = undeclared_area(access)
    if undeclared is not None:
        areas.append(undeclared)
    cell = CellFacts(
        robots=tuple(rfs),
        areas=tuple(areas),
        devices=tuple(_device_facts(d) for d in lay.safety_devices or ()),
        floor=tuple(tuple(map(float, p)) for p in lay.cell.floor),
        method=lay.assessment.method,
        iso13855_edition=str(lay.assessment.iso13855_edition),
        accessible_floor=getattr(access, "floor", None),
    )
    return cell, notes


def zone_facts(zone, robot, footprint, floor_footprint=None) -> ZoneFacts:
    """ZoneFacts of a hazard zone (``cara.hazards.HazardZone``) of ``robot`` (its RobotModel)
    with its floor ``footprint`` ((n, 2) convex polygon exterior, m, cell frame) and
    ``floor_footprint`` (the union of its columns' squares, a shapely geometry)."""
    b = zone.bounds
    return ZoneFacts(
        id=zone.id,
        robot=zone.robot,
        type=zone.type,
        body_regions=tuple(zone.body_regions),
        areas=tuple(zone.areas),
        volume_m3=float(zone.volume_m3),
        bounds=(tuple(b[0]), tuple(b[1])) if b else None,
        clamping_objects=tuple(zone.clamping_objects),
        min_gap_m=zone.min_gap_m,
        nearest_approach_m=float(zone.nearest_approach_m),
        height_range_m=tuple(zone.height_range_m),
        footprint=tuple(tuple(p) for p in footprint),
        joints=tuple(robot.joint_names),
        floor_footprint=floor_footprint,
    )
