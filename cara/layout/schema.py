"""The pydantic models of ``layout.yaml`` (format version 1).

The field names and meanings are the contract of ``docs/layout-format.md``. Every model is
frozen and forbids unknown keys (a typo must not silently drop a fence). Sequences are tuples,
so a validated layout cannot be changed in place.

Units are those of the file: metres, kilograms, seconds, m/s, and **degrees** for angles
(``Pose.rpy``, revolute ``joint_limits``). Consumers convert with ``numpy.deg2rad``;
:meth:`Pose.matrix` already does.

File-path fields (``urdf``, ``mjcf``, ``package_dirs``, ``mesh.file``, ``assessment.rules``)
are returned exactly as written by ``Layout.model_validate(data)``. When validated with
``context={"root": folder}`` (as :func:`cara.layout.load_layout` does) they are returned as
absolute paths against that folder. Checks that need the file system (existence, the
folder-tree rule) live in :mod:`cara.layout.checks`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    model_validator,
)
from pydantic_core import PydanticCustomError

# The kinds of objects, tool edges and devices (re-exported; shared with cara.rules.facts).
from cara.kinds import DEVICE_KINDS, EDGE_KINDS, OBJECT_KINDS

# Built-in robot model ids a layout may name in ``robots[].model``: the keys of the one
# registry, ``cara.robots.BUILTIN_MODELS`` (re-exported here for the schema's users).
from cara.robots.builtin import BUILTIN_MODEL_IDS

__all__ = [
    "FORMAT_VERSION",
    "BUILTIN_MODEL_IDS",
    "OBJECT_KINDS",
    "DEVICE_KINDS",
    "EDGE_KINDS",
    "CaraModel",
    "Pose",
    "Cell",
    "Capsule",
    "Box",
    "Sphere",
    "ToolMesh",
    "Tool",
    "Stopping",
    "RobotSpec",
    "ObjectBox",
    "ObjectMesh",
    "Openings",
    "ObjectSpec",
    "Exposure",
    "Area",
    "Population",
    "HumanAccess",
    "NotAccessible",
    "Region",
    "Task",
    "SafetyDevice",
    "SafetyData",
    "SafetySubsystem",
    "SafetyFunctionSpec",
    "DocumentInfo",
    "LIFE_CYCLE_PHASES",
    "AssessmentOptions",
    "Layout",
    "rpy_matrix",
    "layout_json_schema",
]

FORMAT_VERSION = 1


BuiltinModel = Literal[BUILTIN_MODEL_IDS]  # type: ignore[valid-type]
ObjectKind = Literal[OBJECT_KINDS]  # type: ignore[valid-type]
EdgeKind = Literal[EDGE_KINDS]  # type: ignore[valid-type]
DeviceKind = Literal[DEVICE_KINDS]  # type: ignore[valid-type]


def fail(message: str, found: str, expected: str) -> PydanticCustomError:
    """A validation error that carries cara's ``found`` / ``expected`` for the loader."""
    message = message.replace("{", "(").replace("}", ")")
    return PydanticCustomError("cara", message, {"found": found, "expected": expected})


# ---------------------------------------------------------------- scalar and vector types

Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Positive = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
NonNegative = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]
Vec3 = tuple[Number, Number, Number]
PositiveVec3 = tuple[Positive, Positive, Positive]
Point2 = tuple[Number, Number]
Id = Annotated[
    str,
    Field(
        strict=True,
        pattern=r"^[A-Za-z_][A-Za-z0-9_.-]{0,63}$",
        description="identifier: a letter or _, then letters, digits, _ . - (at most 64)",
    ),
]
Text = Annotated[str, Field(strict=True)]


def _check_polygon(points: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
    from shapely.geometry import Polygon
    from shapely.validation import explain_validity

    poly = Polygon(points)
    if not poly.is_valid:
        raise fail(
            f"invalid polygon ({explain_validity(poly)})",
            found=str([list(p) for p in points]),
            expected="a simple polygon: [x, y] corners in order, edges not crossing",
        )
    if not poly.area > 0:
        raise fail(
            "polygon has zero area",
            found=str([list(p) for p in points]),
            expected="at least 3 corners that are not on one line",
        )
    return points


Polygon2 = Annotated[
    tuple[Point2, ...],
    Field(min_length=3, description="floor polygon: [[x, y], ...] corners in metres, cell frame"),
    AfterValidator(_check_polygon),
]


def _resolve_path(value: Path, info: ValidationInfo) -> Path:
    root = (info.context or {}).get("root") if isinstance(info.context, dict) else None
    if root is None or value.is_absolute():
        return value
    import os

    return Path(os.path.abspath(Path(root) / value))


FilePath = Annotated[
    Path,
    AfterValidator(_resolve_path),
    Field(description="file path, relative to the folder of the layout file"),
]


def _check_range(value: tuple[float, float]) -> tuple[float, float]:
    lo, hi = value
    if not lo < hi:
        raise fail(
            "range has lo >= hi", found=f"[{lo:g}, {hi:g}]", expected="[lo, hi] with lo < hi"
        )
    return value


Range = Annotated[tuple[Number, Number], AfterValidator(_check_range)]


def rpy_matrix(rpy_deg) -> np.ndarray:
    """Rotation matrix of fixed-axis XYZ roll, pitch, yaw.

    rpy_deg : (3,) float, degrees. Returns (3, 3) float: R = Rz(yaw) @ Ry(pitch) @ Rx(roll)
    (the URDF convention).
    """
    r, p, y = np.deg2rad(np.asarray(rpy_deg, dtype=float))
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


# ---------------------------------------------------------------- models


class CaraModel(BaseModel):
    """Base of every layout model: frozen, unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _exactly_one(obj: BaseModel, names: tuple[str, ...], what: str) -> None:
    given = [n for n in names if getattr(obj, n) is not None]
    if len(given) != 1:
        raise fail(
            f"{what} needs exactly one of {', '.join(names)}",
            found=("none of them" if not given else ", ".join(given)),
            expected="exactly one of " + " | ".join(names),
        )


class Pose(CaraModel):
    """A rigid placement in the cell frame: translation (m) and fixed-axis XYZ rpy (degrees)."""

    xyz: Vec3 = Field(description="position [x, y, z], metres, cell frame")
    rpy: Vec3 = Field(
        default=(0.0, 0.0, 0.0), description="[roll, pitch, yaw], degrees, fixed-axis XYZ"
    )

    def rotation(self) -> np.ndarray:
        """(3, 3) float rotation matrix (cell frame from local frame)."""
        return rpy_matrix(self.rpy)

    def matrix(self) -> np.ndarray:
        """(4, 4) float homogeneous transform, metres: cell frame from local frame."""
        m = np.eye(4)
        m[:3, :3] = self.rotation()
        m[:3, 3] = self.xyz
        return m


class Cell(CaraModel):
    """The cell: its floor polygon (z = 0) and, optionally, the ceiling height."""

    floor: Polygon2 = Field(description="floor polygon [[x, y], ...], metres, cell frame")
    height: Positive | None = Field(
        default=None,
        description="extension: free height above the floor in metres (default: unbounded)",
    )


class Capsule(CaraModel):
    """Tool capsule: axis along the flange +z from the flange origin, ``length`` long."""

    length: Positive = Field(description="axis length, metres (tip at z = length)")
    radius: Positive = Field(description="radius, metres")


class Box(CaraModel):
    """Tool box standing on the flange: centred at (0, 0, size_z / 2) in the flange frame."""

    size: PositiveVec3 = Field(description="[sx, sy, sz] edge lengths, metres")


class Sphere(CaraModel):
    """Tool sphere resting on the flange: centred at (0, 0, radius) in the flange frame."""

    radius: Positive = Field(description="radius, metres")


class ToolMesh(CaraModel):
    """Tool mesh given in the flange frame (metres after ``scale``)."""

    file: FilePath = Field(description="mesh file (STL, OBJ, PLY, ...), relative to the layout")
    scale: Positive = Field(default=1.0, description="factor from file units to metres")


class Tool(CaraModel):
    """End-effector geometry attached at the flange: exactly one of capsule/box/sphere/mesh."""

    capsule: Capsule | None = None
    box: Box | None = None
    sphere: Sphere | None = None
    mesh: ToolMesh | None = None
    offset: Pose | None = Field(
        default=None,
        description="extension: placement of the tool geometry in the flange frame (default: none)",
    )
    edges: EdgeKind = Field(
        default="pointed",
        description="contact shape for ISO/TS 15066 pressure: blunt | edged | pointed "
        "(default pointed, the most conservative; the loader warns)",
    )
    mass: Positive | None = Field(default=None, description="tool mass, kg")

    @model_validator(mode="after")
    def _one_shape(self) -> Tool:
        _exactly_one(self, ("capsule", "box", "sphere", "mesh"), "tool")
        return self


class Stopping(CaraModel):
    """Worst-case stop (category 1) from the datasheet."""

    time: Positive = Field(description="stopping time, seconds")
    distance: Positive = Field(description="stopping distance of the TCP, metres")


class RobotSpec(CaraModel):
    """One robot of the cell: exactly one of ``model`` / ``urdf`` / ``mjcf``."""

    id: Id
    model: BuiltinModel | None = Field(
        default=None, description="built-in model id: " + " | ".join(BUILTIN_MODEL_IDS)
    )
    urdf: FilePath | None = Field(default=None, description="URDF file")
    mjcf: FilePath | None = Field(default=None, description="MJCF file")
    package_dirs: tuple[FilePath, ...] = Field(
        default=(), description="roots for package:// mesh URIs"
    )
    base: Pose = Field(description="base frame in the cell frame")
    joint_limits: dict[str, Range] = Field(
        default_factory=dict,
        description="software (safety-rated) axis limits {joint: [lo, hi]}, degrees "
        "(revolute) or metres (prismatic)",
    )
    tool: Tool | None = None
    payload: NonNegative | None = Field(default=None, description="workpiece mass, kg")
    tcp_speed: Positive | None = Field(
        default=None, description="highest programmed TCP speed, m/s"
    )
    stopping: Stopping | None = None
    max_force: Positive | None = Field(
        default=None,
        description="highest quasi-static force the robot can exert at the TCP (its "
        "safety-rated force limit), N; checked against ISO/TS 15066 Table A.2 for clamping",
    )

    @model_validator(mode="after")
    def _one_source(self) -> RobotSpec:
        _exactly_one(self, ("model", "urdf", "mjcf"), f"robot {self.id!r}")
        return self


class ObjectBox(CaraModel):
    """A box object: ``xyz`` is the box centre (cell frame), ``rpy`` about that centre."""

    size: PositiveVec3 = Field(description="[sx, sy, sz] edge lengths, metres")
    xyz: Vec3 = Field(description="box centre, metres, cell frame")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="degrees, fixed-axis XYZ")

    @property
    def pose(self) -> Pose:
        return Pose(xyz=self.xyz, rpy=self.rpy)


class ObjectMesh(CaraModel):
    """A mesh object: the mesh's own origin is placed at ``xyz`` / ``rpy``."""

    file: FilePath = Field(description="mesh file (STL, OBJ, PLY, ...), relative to the layout")
    xyz: Vec3 = Field(description="placement of the mesh origin, metres, cell frame")
    rpy: Vec3 = Field(default=(0.0, 0.0, 0.0), description="degrees, fixed-axis XYZ")
    scale: Positive = Field(default=1.0, description="factor from file units to metres")

    @property
    def pose(self) -> Pose:
        return Pose(xyz=self.xyz, rpy=self.rpy)


class Openings(CaraModel):
    """Extension: regular openings of a fence or guard (mesh, slots), for ISO 13857 Table 4."""

    size: Positive = Field(description="slot width, square side or hole diameter e, metres")
    shape: Literal["slot", "square", "round"] = Field(default="slot")


class ObjectSpec(CaraModel):
    """A fixed rigid object: exactly one of ``box`` / ``mesh``."""

    id: Id
    kind: ObjectKind = Field(description=" | ".join(OBJECT_KINDS))
    box: ObjectBox | None = None
    mesh: ObjectMesh | None = None
    openings: Openings | None = Field(
        default=None, description="extension: openings one can reach through (fences)"
    )

    @model_validator(mode="after")
    def _one_shape(self) -> ObjectSpec:
        _exactly_one(self, ("box", "mesh"), f"object {self.id!r}")
        return self


class Exposure(CaraModel):
    """How often people enter an area, and for how long each time."""

    per_hour: NonNegative = Field(description="entries per hour")
    duration_s: Positive = Field(description="duration of each entry, seconds")


class Area(CaraModel):
    """A floor polygon where people stand or walk."""

    id: Id
    polygon: Polygon2
    activity: Text = Field(default="", description="what people do there")
    exposure: Exposure
    persons: int = Field(default=1, strict=True, ge=1, description="persons exposed at once")


class Population(CaraModel):
    """Extension: statures of the people considered (standing), metres.

    Default: British adults 19-65, P5 female 1.505 m to P95 male 1.855 m (Pheasant), plus
    0.025 m for shoes.
    """

    stature: Range = Field(
        default=(1.505, 1.855), description="[smallest, tallest] barefoot stature, metres"
    )
    shoes: NonNegative = Field(default=0.025, description="added for shoes, metres")
    helmet: NonNegative = Field(default=0.0, description="added for a helmet, metres")
    source: Text = Field(
        default="British adults 19-65, P5 female to P95 male (Pheasant, CityU anthropometry)",
        description="where the statures come from (shown in the report)",
    )


class NotAccessible(CaraModel):
    """Extension: floor that people cannot walk onto, with the measure that ensures it.

    Without such a declaration every floor people can walk onto is accessible (also outside the
    declared areas); the declaration removes the polygon from the standing floor (reaching into
    it from outside still counts) and becomes an assumption of the assessment.
    """

    id: Id
    polygon: Polygon2
    ensured_by: Literal["guard", "locked_door", "organisational"] = Field(
        description="the measure that keeps people off this floor: guard | locked_door | "
        "organisational"
    )
    measure: Annotated[str, Field(strict=True, min_length=1)] = Field(
        description="what the measure is (e.g. 'fixed guard, removable only with a tool'; "
        "'door locked, key held by the shift lead'); shown in the report"
    )
    object: Id | None = Field(
        default=None, description="id of the guard or door object that ensures it, if any"
    )


class HumanAccess(CaraModel):
    """Where people are: standing areas, and who they are."""

    areas: tuple[Area, ...] = Field(min_length=1)
    population: Population = Field(default_factory=Population)
    not_accessible: tuple[NotAccessible, ...] = Field(
        default=(),
        description="extension: floor declared not accessible, each with the measure that "
        "ensures it (everything else people can walk onto is accessible)",
    )


class Region(CaraModel):
    """A goal region of a task."""

    box: ObjectBox = Field(description="box {size, xyz (centre), rpy?}")


class Task(CaraModel):
    """A point-to-point robot task; goals are drawn from ``region``."""

    id: Id
    robot: Id = Field(description="id of a robot of this layout")
    region: Region


def _category(value: Any) -> Any:
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return value


def _date_text(value: Any) -> Any:
    import datetime as _dt

    if isinstance(value, (_dt.date, _dt.datetime)):
        return value.isoformat()
    return value


DateText = Annotated[str, BeforeValidator(_date_text), Field(strict=True)]

#: ISO 12100:2010 5.4 / Table B.3 life-cycle phases (wording [M], see the standards reference).
LIFE_CYCLE_PHASES: tuple[str, ...] = (
    "transport",
    "assembly_installation",
    "commissioning",
    "setting",
    "operation",
    "cleaning",
    "maintenance",
    "fault_finding",
    "decommissioning",
)


class SafetyData(CaraModel):
    """Extension: safety data for PL verification (ISO 13849-1; ``cara.risk.plverify``).

    Either the manufacturer's figures (``pl`` and/or ``pfh``, with ``category`` and ``source``)
    or the simplified method's design data (``category``, ``mttfd`` or ``b10d`` with
    ``operations_per_year``, ``dcavg``, ``ccf``), or ``builtin`` (an id of
    ``cara/data/safety/builtin.yaml``; given fields override it). Nothing is assumed: missing
    data is reported as "enter the datasheet value".
    """

    builtin: Text | None = Field(
        default=None, description="id of cara's published component data (cara/data/safety)"
    )
    pl: Literal["a", "b", "c", "d", "e"] | None = Field(default=None, description="PL a..e")
    pfh: Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0, lt=1e-3)] | None = Field(
        default=None, description="PFH (PFHd), dangerous failures per hour, 1/h"
    )
    pfh_bound: bool = Field(
        default=False, description="true when the datasheet gives an upper bound 'PFH < value'"
    )
    sil: Literal["SIL 1", "SIL 2", "SIL 3"] | None = Field(
        default=None, description="SIL (claim limit) by IEC 62061 / IEC 61508"
    )
    category: Annotated[Literal["B", "1", "2", "3", "4"], BeforeValidator(_category)] | None = (
        Field(default=None, description="ISO 13849-1 category B, 1, 2, 3, 4")
    )
    mttfd: Positive | None = Field(default=None, description="MTTFd per channel, years")
    b10d: Positive | None = Field(default=None, description="B10d, cycles (wear-out parts)")
    operations_per_year: Positive | None = Field(
        default=None, description="n_op, operations per year (with b10d)"
    )
    dcavg: Annotated[float, Field(strict=True, ge=0, le=1, allow_inf_nan=False)] | None = Field(
        default=None, description="DCavg as a fraction 0..1 (0.99 = 99 %)"
    )
    ccf: Annotated[int, Field(strict=True, ge=0, le=100)] | None = Field(
        default=None, description="CCF score, points of ISO 13849-1 Annex F (0..100)"
    )
    ccf_measures: tuple[
        Literal[
            "separation",
            "diversity",
            "overvoltage_protection",
            "well_tried_components",
            "fmea",
            "competence",
            "emc_contamination",
            "other_environment",
        ],
        ...,
    ] = Field(
        default=(),
        description="ISO 13849-1 Annex F measures taken (cara sums their points when ccf is not given)",
    )
    source: Text = Field(default="", description="datasheet, certificate or calculation")


class SafetySubsystem(SafetyData):
    """Extension: one subsystem of a safety function: a ``device`` of ``safety_devices``
    (its ``safety`` data), a ``robot`` safety ``function`` (built-in data where published), or
    a component described here (``name`` + data)."""

    role: Literal["sensor", "logic", "actuator", "robot"] = Field(
        description="sensor | logic | actuator | robot (the robot's safety controller)"
    )
    name: Text = Field(default="", description="what it is (shown in the report)")
    device: Id | None = Field(default=None, description="id of a safety device of this layout")
    robot: Id | None = Field(default=None, description="id of a robot of this layout")
    function: Text = Field(default="", description="the robot safety function used")


class SafetyFunctionSpec(CaraModel):
    """Extension: a safety function as a chain of subsystems in series, verified against the
    PLr (or SIL) of the hazards whose measures it ``implements``."""

    id: Id
    title: Text = Field(
        default="", description="what it does, e.g. 'protective stop on field entry'"
    )
    implements: tuple[Text, ...] = Field(
        default=(),
        description="measure kinds (ssm, pfl, reduced_speed, axis_limits, guard, espe_distance) "
        "or ids of assessment measures / safety functions it carries out",
    )
    plr: Literal["a", "b", "c", "d", "e"] | None = Field(
        default=None,
        description="required PL, when stated; default: the highest PLr of the hazards it protects",
    )
    subsystems: tuple[SafetySubsystem, ...] = Field(min_length=1)


class Approval(CaraModel):
    """A signature line of the cover."""

    role: Text = Field(description="e.g. 'prepared', 'checked', 'approved'")
    name: Text = Field(default="", description="who signs (blank line when empty)")
    date: DateText = Field(default="", description="date signed (blank line when empty)")


class Revision(CaraModel):
    """One entry of the revision history."""

    revision: Text
    date: DateText = ""
    author: Text = ""
    text: Text = Field(default="", description="what changed")


class Machine(CaraModel):
    """Identification of the machine / cell (ISO 12100 5.3 limits)."""

    manufacturer: Text = ""
    type: Text = Field(default="", description="type / model designation")
    serial_number: Text = ""
    year: Text = Field(default="", description="year of construction")
    location: Text = Field(default="", description="plant, hall, line")
    intended_use: Text = Field(default="", description="intended use and foreseeable misuse")


class PhaseSpec(CaraModel):
    """A life-cycle phase limited to some access areas (where people are during it)."""

    phase: Literal[LIFE_CYCLE_PHASES] = Field(  # type: ignore[valid-type]
        description=" | ".join(LIFE_CYCLE_PHASES)
    )
    areas: tuple[Id, ...] = Field(
        default=(), description="access areas people use in this phase (default: all)"
    )
    note: Text = Field(default="", description="how the phase is done (mode, speed, who)")


class DocumentInfo(CaraModel):
    """Extension: the document around the assessment (cover, revisions, information for use)."""

    title: Text = Field(
        default="", description="document title (default: 'Risk assessment: <name>')"
    )
    cell_id: Text = Field(default="", description="cell / machine identification number")
    machine: Machine = Field(default_factory=Machine)
    revision: Text = Field(default="", description="revision of this document")
    author: Text = ""
    date: DateText = Field(default="", description="date of this revision (default: the run date)")
    approvals: tuple[Approval, ...] = Field(
        default=(
            Approval(role="prepared"),
            Approval(role="checked"),
            Approval(role="approved"),
        ),
        description="signature lines of the cover",
    )
    revisions: tuple[Revision, ...] = Field(default=(), description="earlier revisions")
    previous_assessment: FilePath | None = Field(
        default=None,
        description="assessment.json of the previous revision (cara diff summary in the history)",
    )
    phases: tuple[Literal[LIFE_CYCLE_PHASES] | PhaseSpec, ...] = Field(  # type: ignore[valid-type]
        default=("operation", "setting", "cleaning", "maintenance"),
        description="life-cycle phases this assessment covers (ISO 12100 5.4): a phase id, or "
        "{phase, areas, note} for a phase that uses some access areas only",
    )
    information_for_use: tuple[Text, ...] = Field(
        default=(), description="instructions for the user beyond those cara derives"
    )


class SafetyDevice(CaraModel):
    """A protective measure already installed (extension: fields beyond ``id``/``kind``).

    Lengths in metres (ISO 13855's millimetres are converted by the consumer).
    """

    id: Id
    kind: DeviceKind = Field(description=" | ".join(DEVICE_KINDS))
    robots: tuple[Id, ...] | None = Field(
        default=None, description="robots it stops (default: all robots of the cell)"
    )
    response_time: Positive | None = Field(
        default=None, description="device response time, seconds (ISO 13855 t2)"
    )
    detection_capability: Positive | None = Field(
        default=None, description="ESPE resolution d, metres (e.g. 0.03 for 30 mm)"
    )
    approach: Literal["perpendicular", "parallel"] | None = Field(
        default=None, description="direction of approach to the detection zone (ISO 13855)"
    )
    field: Polygon2 | None = Field(
        default=None, description="floor polygon of the protective field (scanner, mat)"
    )
    line: tuple[Point2, Point2] | None = Field(
        default=None, description="floor trace [[x, y], [x, y]] of a vertical curtain or beams"
    )
    height: NonNegative | None = Field(
        default=None, description="height H of a horizontal detection plane, metres"
    )
    heights: Range | None = Field(
        default=None, description="[lowest, highest] beam or zone edge of a curtain, metres"
    )
    object: Id | None = Field(
        default=None, description="id of the object (fence, guard) this device is"
    )
    pose: Pose | None = Field(default=None, description="mounting pose, cell frame")
    performance_level: Literal["a", "b", "c", "d", "e"] | None = Field(
        default=None, description="PL of the safety function (ISO 13849-1)"
    )
    stop_category: Annotated[Literal[0, 1, 2], BeforeValidator(_no_bool)] | None = Field(
        default=None, description="stop category it triggers (IEC 60204-1)"
    )
    safety: SafetyData | None = Field(
        default=None, description="safety data of the device for PL verification"
    )


def _no_bool(value: Any) -> Any:
    if isinstance(value, bool):
        raise fail("not a number", found=repr(value), expected="an integer")
    return value


def _edition(value: Any) -> Any:
    return str(value) if isinstance(value, int) and not isinstance(value, bool) else value


class AssessmentOptions(CaraModel):
    """How to assess."""

    resolution: Positive = Field(default=0.02, description="voxel edge, metres")
    method: Literal["iso13849", "iec62061", "hrn"] = Field(
        default="iso13849", description="risk-estimation scheme"
    )
    rules: tuple[FilePath, ...] = Field(default=(), description="extra rule files (YAML)")
    iso13855_edition: Annotated[Literal["2010", "2024"], BeforeValidator(_edition)] = Field(
        default="2010", description="edition of ISO 13855 for separation distances"
    )
    reach_collisions: Literal["solids", "joint_cells", "none"] = Field(
        default="solids",
        description="collision-aware reach: 'solids' removes the reach deeper than the "
        "contact tolerance inside fixed solids (box objects without openings, the floor); "
        "'joint_cells' also drops the joint-space cells in which every configuration "
        "penetrates a solid (slower); 'none': the free-space reach",
    )
    contact_tolerance: NonNegative = Field(
        default=0.005,
        description="depth (m) inside a solid that still counts as contact, not penetration",
    )


class Layout(CaraModel):
    """A cell layout, format version 1 (``cara: 1``)."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        title="cara layout",
        json_schema_extra={
            "description": "A human-robot collaboration cell for cara (layout.yaml)."
        },
    )

    cara: Annotated[Literal[1], BeforeValidator(_no_bool)] = Field(
        description="format version; this cara reads 1"
    )
    name: Annotated[str, Field(strict=True, min_length=1)] = Field(description="cell name")
    cell: Cell
    robots: tuple[RobotSpec, ...] = Field(min_length=1)
    objects: tuple[ObjectSpec, ...] = ()
    human_access: HumanAccess | None = Field(
        default=None,
        description="declared standing areas (activity, exposure, persons) and floor declared "
        "not accessible; every other floor people can walk onto is accessible too",
    )
    tasks: tuple[Task, ...] = ()
    safety_devices: tuple[SafetyDevice, ...] = ()
    safety_functions: tuple[SafetyFunctionSpec, ...] = Field(
        default=(), description="safety functions as chains of subsystems, for PL verification"
    )
    document: DocumentInfo = Field(
        default_factory=DocumentInfo, description="cover, revisions, approvals, life-cycle phases"
    )
    assessment: AssessmentOptions = Field(default_factory=AssessmentOptions)

    def robot(self, robot_id: str) -> RobotSpec:
        """The robot with this id (KeyError naming the choices if there is none)."""
        for r in self.robots:
            if r.id == robot_id:
                return r
        raise KeyError(f"no robot {robot_id!r}; robots: {[r.id for r in self.robots]}")


def layout_json_schema() -> dict:
    """JSON Schema (draft 2020-12) of ``layout.yaml``, with titles and descriptions, for editors
    (e.g. the YAML language server's ``# yaml-language-server: $schema=...``)."""
    schema = Layout.model_json_schema()
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://cara.invalid/schemas/layout-1.json",
        **schema,
    }
