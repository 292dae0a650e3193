"""The cell an environment simulates: robot placement, table, fixtures and task boxes.

All boxes are axis-aligned, metres, cell frame (x, y on the floor, z up, floor at z = 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cara.errors import ConfigError, ScenarioError
from cara.robots.sim import SimRobot

__all__ = ["TABLE_TOLERANCE_M", "TOOL_KINDS", "BoxSpec", "CellSpec", "ToolSpec", "builtin_cell"]

#: Tool shapes of the layout (``cara.layout`` ``Tool``).
TOOL_KINDS: tuple[str, ...] = ("capsule", "box", "sphere", "mesh")
#: Tolerance (m) when comparing a scenario's table box with a layout cell's.
TABLE_TOLERANCE_M = 1e-6


def _vec(name: str, value, shape=(3,)) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ConfigError(
            f"cell.{name} is invalid",
            key_path=f"cell.{name}",
            found=repr(value),
            expected=f"finite array {shape}",
        )
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class BoxSpec:
    """An axis-aligned fixed box: ``center`` (3,) and ``half_size`` (3,), metres, cell frame."""

    name: str
    center: np.ndarray
    half_size: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec(f"{self.name}.center", self.center))
        object.__setattr__(self, "half_size", _vec(f"{self.name}.half_size", self.half_size))


@dataclass(frozen=True)
class ToolSpec:
    """An end-effector tool fixed to one robot body, simulated as the convex hull of its mesh.

    body : name of the robot body (link) in the robot file that carries the tool (the flange
        link of ``cara.robots``).
    frame : (4, 4) the tool frame (the layout's flange frame: z out of the flange) in ``body``'s
        frame.
    vertices : (N, 3) metres, tool frame -- the tool's collision mesh (``cara.robots``
        ``ToolGeometry.mesh``: a circumscribed tessellation that contains the layout shape);
        MuJoCo collides its convex hull, which contains the mesh (the safe side).
    tip : (3,) metres, tool frame -- the TCP (``ToolGeometry.tip``).
    kind : one of :data:`TOOL_KINDS` (for messages and reports).
    """

    body: str
    frame: np.ndarray
    vertices: np.ndarray = field(repr=False)
    tip: np.ndarray
    kind: str = "mesh"

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", _vec("tool.frame", self.frame, (4, 4)))
        object.__setattr__(self, "tip", _vec("tool.tip", self.tip))
        verts = np.array(self.vertices, dtype=float)
        if (
            verts.ndim != 2
            or verts.shape[1] != 3
            or len(verts) < 4
            or not np.all(np.isfinite(verts))
        ):
            raise ConfigError(
                "cell.tool.vertices is invalid",
                key_path="cell.tool.vertices",
                found=f"array of shape {verts.shape}",
                expected="finite array (N, 3) with N >= 4 (a solid mesh)",
            )
        if np.linalg.matrix_rank(verts - verts.mean(axis=0), tol=1e-9) < 3:
            raise ConfigError(
                "cell.tool.vertices are flat: the tool has no volume",
                key_path="cell.tool.vertices",
                found=f"{len(verts)} coplanar points",
                expected="a solid mesh",
            )
        verts.flags.writeable = False
        object.__setattr__(self, "vertices", verts)
        if self.kind not in TOOL_KINDS:
            raise ConfigError(
                "unknown tool kind",
                key_path="cell.tool.kind",
                found=repr(self.kind),
                expected=" | ".join(TOOL_KINDS),
            )


@dataclass(frozen=True)
class CellSpec:
    """Everything static in an environment.

    robot : :class:`cara.robots.sim.SimRobot` (``RobotModel.sim``); base : (4, 4) pose of a
        URDF robot's root in the cell frame (ignored for MJCF scenes, which are placed by their
        own file).
    table : the table box; fixtures : further fixed boxes (machines, jigs).
    goal_lower, goal_upper : (3,) -- box the internal sampler draws goals from.
    motion_lower, motion_upper : (3,) -- box the commanded TCP target is clipped to.
    workspace_lower, workspace_upper : (3,) -- obstacles live here (table top grown by the
        border band); a moving obstacle leaving it is replaced.
    joint_limits : ((joint, lower, upper), ...) -- software (safety-rated) limits of arm joints,
        rad or m. :func:`cara.envs.scene.build_scene` intersects them with the hardware limits
        and applies them (IK bounds, MuJoCo ``jnt_range``, home clipped) in every environment.
    tool : :class:`ToolSpec` or None. With a tool, the TCP (``achieved_goal``, the IK target)
        is the tool tip and the tool's contacts are robot contacts; without one, the TCP is the
        robot's end-effector (``robot.ee``).
    layout_sha256 : hex digest of the layout file the cell was built from ('' for built-in
        cells). A cell from a layout refuses scenario sets made for another layout and
        scenarios whose table differs (:meth:`check_scenario_set`, :meth:`check_scenario`;
        every environment applies them).
    approximations : where the cell's geometry approximates the layout (shown in reports).
    """

    robot: SimRobot
    base: np.ndarray
    table: BoxSpec
    goal_lower: np.ndarray
    goal_upper: np.ndarray
    motion_lower: np.ndarray
    motion_upper: np.ndarray
    workspace_lower: np.ndarray
    workspace_upper: np.ndarray
    fixtures: tuple[BoxSpec, ...] = ()
    joint_limits: tuple[tuple[str, float, float], ...] = ()
    layout_sha256: str = ""
    approximations: tuple[str, ...] = ()
    tool: ToolSpec | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "base", _vec("base", self.base, (4, 4)))
        limits = []
        for i, item in enumerate(self.joint_limits):
            try:
                name, lo, hi = item
                lo, hi = float(lo), float(hi)
            except (TypeError, ValueError):
                lo = hi = float("nan")
                name = repr(item)
            if not lo <= hi:
                raise ConfigError(
                    "cell.joint_limits entry is invalid",
                    key_path=f"cell.joint_limits[{i}]",
                    found=repr(item),
                    expected="(joint name, lower, upper) with lower <= upper",
                )
            limits.append((str(name), lo, hi))
        object.__setattr__(self, "joint_limits", tuple(limits))
        if self.tool is not None and not isinstance(self.tool, ToolSpec):
            raise ConfigError(
                "cell.tool must be a ToolSpec",
                key_path="cell.tool",
                found=type(self.tool).__name__,
                expected="ToolSpec or None",
            )
        object.__setattr__(self, "approximations", tuple(str(a) for a in self.approximations))
        for name in (
            "goal_lower",
            "goal_upper",
            "motion_lower",
            "motion_upper",
            "workspace_lower",
            "workspace_upper",
        ):
            object.__setattr__(self, name, _vec(name, getattr(self, name)))
        for lo, hi in (
            ("goal_lower", "goal_upper"),
            ("motion_lower", "motion_upper"),
            ("workspace_lower", "workspace_upper"),
        ):
            if np.any(getattr(self, lo) >= getattr(self, hi)):
                raise ConfigError(
                    f"cell.{lo} must be below cell.{hi} on every axis",
                    key_path=f"cell.{lo}",
                    found=f"{getattr(self, lo).tolist()} vs {getattr(self, hi).tolist()}",
                    expected="lower < upper",
                )

    def check_scenario_set(self, scenarios) -> None:
        """Raise ScenarioError if ``scenarios`` (a scenario set or batch, a list, or None)
        carries a ``layout_sha256`` other than this cell's (both non-empty)."""
        sha = str(getattr(scenarios, "layout_sha256", "") or "")
        if sha and self.layout_sha256 and sha != self.layout_sha256:
            raise ScenarioError(
                "the scenario set was made for another layout",
                key_path="scenarios.layout_sha256",
                found=sha,
                expected=f"{self.layout_sha256} (the layout of this environment)",
            )

    def check_scenario(self, scenario) -> None:
        """For a cell from a layout (``layout_sha256`` set): raise ScenarioError if the table
        box of ``scenario`` (a :class:`cara.scenarios.Scenario`) differs from this cell's by
        more than :data:`TABLE_TOLERANCE_M`. Built-in cells accept any table (the scenario's
        table is not used to build the model)."""
        if not self.layout_sha256:
            return
        table = self.table
        for name, mine in (("table_center", table.center), ("table_half_size", table.half_size)):
            theirs = np.asarray(getattr(scenario, name), dtype=float)
            if theirs.shape != (3,) or np.max(np.abs(theirs - mine)) > TABLE_TOLERANCE_M:
                raise ScenarioError(
                    "the scenario was made for another cell (its table differs)",
                    key_path=f"scenario.{name}",
                    found=str(np.round(theirs, 6).tolist()),
                    expected=f"{np.round(mine, 6).tolist()} (the table of this environment)",
                )


def _translation(xyz) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = xyz
    return t


def _table_cell(robot: SimRobot, reach: float) -> CellSpec:
    # Robot on a 0.8 m high bench at the cell origin; the work area lies in front (+x).
    top = 0.80
    table = BoxSpec("table", center=(0.35, 0.0, top / 2), half_size=(0.55, 0.65, top / 2))
    r = reach
    return CellSpec(
        robot=robot,
        base=_translation((0.0, 0.0, top)),
        table=table,
        goal_lower=(0.30 * r / 0.85, -0.35 * r / 0.85, top + 0.08),
        goal_upper=(0.65 * r / 0.85, 0.35 * r / 0.85, top + 0.40 * r / 0.85),
        motion_lower=(-0.2 * r, -0.95 * r, top + 0.03),
        motion_upper=(0.95 * r, 0.95 * r, top + 0.9 * r),
        workspace_lower=(table.center[0] - 0.55 - 0.2, -0.65 - 0.2, top),
        workspace_upper=(table.center[0] + 0.55 + 0.2, 0.65 + 0.2, top + 0.6),
    )


def _fetch_cell(robot: SimRobot) -> CellSpec:
    # FetchReach's own frame and table (gymnasium-robotics fetch/reach.xml).
    table = BoxSpec("table", center=(1.3, 0.75, 0.2), half_size=(0.25, 0.35, 0.2))
    return CellSpec(
        robot=robot,
        base=np.eye(4),
        table=table,
        goal_lower=(1.19, 0.60, 0.45),
        goal_upper=(1.49, 0.90, 0.75),
        motion_lower=(1.0, 0.3, 0.42),
        motion_upper=(1.6, 1.2, 1.0),
        workspace_lower=(1.05 - 0.2, 0.40 - 0.2, 0.4),
        workspace_upper=(1.55 + 0.2, 1.10 + 0.2, 0.9),
    )


def builtin_cell(robot: str) -> CellSpec:
    """The built-in cell of a built-in robot (an id of ``cara.robots.BUILTIN_MODELS``): the
    FetchReach frame and table for ``fetch``, else the robot on a 0.8 m bench with the work
    area scaled by its datasheet reach. The robot is the registry's
    :func:`cara.robots.sim.builtin_sim_robot` (the same as ``load_builtin(robot).sim``, without
    loading the model). Raises ModelLoadError for an unknown id."""
    from cara.robots.builtin import BUILTIN_MODELS
    from cara.robots.sim import builtin_sim_robot

    sim = builtin_sim_robot(str(robot).lower())
    if sim.name == "fetch":
        return _fetch_cell(sim)
    return _table_cell(sim, float(BUILTIN_MODELS[sim.name].datasheet.reach.value))
