"""Environment cells from a layout file: robot, base pose, software limits, objects, task region.

:func:`cell_from_layout` turns one robot of a ``cara.layout`` layout into a :class:`CellSpec`
(which carries the layout's hash, so an environment on it refuses scenarios made for another
layout or table: :meth:`CellSpec.check_scenario`); :meth:`cara.envs.SafeReachEnv.from_layout`
builds the environment on it. Everything is in the cell frame (metres, radians; the layout's
degrees are converted).

Where the cell approximates the layout (each listed in ``CellSpec.approximations``):

- every object (table, fixture, machine, wall, fence, box) is a static MuJoCo box: a rotated box
  becomes its axis-aligned bounding box and a mesh object the axis-aligned bounding box of its
  placed vertices (which contains its convex hull). Both contain the real object, so a contact
  is reported no later than with the exact shape (the safe side); fence openings are closed.
- the task region becomes its axis-aligned bounding box (goals of the internal sampler may lie
  slightly outside a rotated region).
- the layout's tool is a collision geom on the flange link of ``cara.robots`` (the same flange
  frame, mesh and tip as :func:`cara.robots.load_robot`): the convex hull of its
  circumscribed tessellation, which contains the layout shape (the safe side). The TCP
  (``achieved_goal``, scenario goals) is then the tool tip, as in ``cara.robots``. Without a
  tool the TCP is the robot's end effector (``RobotModel.sim``: a built-in's from the registry,
  a layout URDF's or MJCF's the flange link of ``cara.robots``).

The robot entry is read once, by :func:`cara.robots.load_robot_entry` (the reader of ``cara
assess``): its errors, joint-limit conversion and tool are those of the assessment.
- an MJCF robot other than the built-in Fetch keeps its file's own placement: its layout base
  must be the identity.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from cara.envs.cells import BoxSpec, CellSpec, ToolSpec
from cara.envs.scene import robot_reach_bound
from cara.errors import LayoutError
from cara.layout.schema import rpy_matrix
from cara.layout.select import select_task
from cara.robots.loading import load_robot_entry
from cara.robots.sim import SimRobot

__all__ = [
    "APPROXIMATIONS",
    "BORDER_M",
    "NO_TOOL_NOTE",
    "TOOL_NOTE",
    "apply_joint_limits",
    "cell_from_layout",
]

#: Width (m) of the band around the table top where obstacles may start (as cara.scenarios'
#: default strategy ``workspace.border``).
BORDER_M = 0.20
#: Height (m) of the obstacle workspace above the table top (``workspace.height``).
_WORKSPACE_HEIGHT_M = 0.50
#: The commanded TCP stays this far (m) above the work table top (as the built-in cells).
_TOP_CLEARANCE_M = 0.03
# Position of robot0:base_link in its parent (gymnasium-robotics fetch/robot.xml).
_FETCH_BASE_OFFSET = np.array([0.2869, 0.2641, 0.0])
#: Upper limit (m) of robot0:torso_lift_joint (gymnasium-robotics fetch/robot.xml).
_FETCH_TORSO_UP = 0.3861

APPROXIMATIONS: tuple[str, ...] = (
    "objects are axis-aligned boxes: rotated boxes become their bounding boxes, mesh objects the "
    "bounding box of their placed vertices (contains the convex hull; conservative for contact)",
    "fence openings are closed (conservative for contact)",
    "the task region is its axis-aligned bounding box",
)
#: Added to ``CellSpec.approximations`` when the layout robot has a tool.
TOOL_NOTE = (
    "the tool is the convex hull of cara.robots' circumscribed tool mesh, fixed to the flange "
    "(contains the layout shape; conservative for contact); the TCP is the tool tip"
)
#: Added when it has none.
NO_TOOL_NOTE = "the layout robot has no tool: the TCP is the robot's end-effector (flange)"


# ------------------------------------------------------------------------------- loading
def _loaded(layout):
    if isinstance(layout, (str, Path)):
        from cara.layout import load_layout

        return load_layout(layout)
    if not hasattr(layout, "layout"):
        raise LayoutError(
            "not a loaded layout",
            key_path="layout",
            found=type(layout).__name__,
            expected="a path or cara.layout.LoadedLayout",
        )
    return layout


# ------------------------------------------------------------------------------- geometry


def _box_aabb(box) -> tuple[np.ndarray, np.ndarray]:
    """Centre (3,) and half size (3,) of the axis-aligned bounding box of a layout box."""
    half = np.asarray(box.size, dtype=float) / 2
    return np.asarray(box.xyz, dtype=float), np.abs(rpy_matrix(box.rpy)) @ half


def _mesh_aabb(mesh, file, key_path: str) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box of a layout mesh object's vertices, placed (scale, rpy, xyz), cell frame."""
    from cara.robots.mesh_files import mesh_vertices

    vertices = mesh_vertices(mesh.file, error=LayoutError, file=str(file), key_path=key_path)
    placed = (vertices * float(mesh.scale)) @ rpy_matrix(mesh.rpy).T + np.asarray(mesh.xyz)
    lo, hi = placed.min(axis=0), placed.max(axis=0)
    return (lo + hi) / 2, np.maximum((hi - lo) / 2, 1e-4)


def _object_boxes(loaded) -> list[tuple[object, BoxSpec]]:
    out = []
    for i, obj in enumerate(loaded.layout.objects):
        if obj.box is not None:
            center, half = _box_aabb(obj.box)
        elif obj.mesh is not None:
            center, half = _mesh_aabb(obj.mesh, loaded.path, f"objects[{i}].mesh")
        else:
            continue
        out.append((obj, BoxSpec(str(obj.id), center=center, half_size=half)))
    return out


# ------------------------------------------------------------------------------- robots
def _placed(sim: SimRobot, spec, ri: int, file) -> SimRobot:
    """``sim`` placed at the layout base: a URDF robot is attached at ``base`` by the scene;
    the built-in Fetch stands on its planar slides (translation only); any other MJCF robot
    keeps its file's own placement (its layout base must be the identity)."""
    base = spec.base.matrix()
    identity = np.allclose(base, np.eye(4), atol=1e-12)
    if sim.kind != "mjcf" or (identity and sim.name != "fetch"):
        return sim
    if sim.name == "fetch" and np.allclose(base[:3, :3], np.eye(3), atol=1e-12):
        # Fetch stands on its planar slides: place it by setting them.
        slides = base[:3, 3] - _FETCH_BASE_OFFSET
        held = dict(sim.held)
        held.update({f"robot0:slide{k}": float(slides[k]) for k in range(3)})
        # Torso fully up, so that the arm's home is above a work table (the built-in home was
        # made for FetchReach's 0.4 m table).
        held["robot0:torso_lift_joint"] = _FETCH_TORSO_UP
        return replace(sim, held=tuple(held.items()))
    raise LayoutError(
        "an MJCF robot is placed by its own file in cara.envs (Fetch: translation only)",
        file=str(file),
        key_path=f"robots[{ri}].base",
        found=f"xyz {list(spec.base.xyz)}, rpy {list(spec.base.rpy)}",
        expected="xyz [0, 0, 0], rpy [0, 0, 0]" + (" or rpy [0, 0, 0]" * (sim.name == "fetch")),
    )


def _joint_limits(model, sim: SimRobot, spec, ri: int, file):
    """((sim joint, lo, hi), ...): the effective limits of ``cara.robots`` (hardware ∩
    software, converted once there) of the joints the layout limits; the simulation supports
    software limits on the arm joints only."""
    limits = []
    for name in dict(spec.joint_limits):
        jname = sim.sim_name(name)
        if jname not in sim.arm_joints:
            raise LayoutError(
                "software limits are supported on arm joints only",
                file=str(file),
                key_path=f"robots[{ri}].joint_limits.{name}",
                found=repr(name),
                expected=f"one of {[j.removeprefix(sim.prefix) for j in sim.arm_joints]}",
            )
        i = model.joint_names.index(name)
        limits.append((jname, float(model.lower[i]), float(model.upper[i])))
    return tuple(limits)


def _tool_spec(model, sim: SimRobot) -> ToolSpec | None:
    """The layout tool of ``model`` on its flange link (or None)."""
    if model.tool is None:
        return None
    from cara.robots.chain import TOOL_LINK

    poses = model.link_poses(np.clip(np.zeros(model.nq), model.lower, model.upper))
    frame = np.linalg.inv(poses[model.flange_link]) @ poses[TOOL_LINK]
    return ToolSpec(
        body=sim.sim_name(model.flange_link),
        frame=frame,
        vertices=np.asarray(model.tool.mesh.vertices, dtype=float),
        tip=np.asarray(model.tool.tip, dtype=float),
        kind=str(model.tool.kind),
    )


# ------------------------------------------------------------------------------- the cell
def cell_from_layout(layout, robot_id: str | None = None, task: str | None = None) -> CellSpec:
    """The :class:`CellSpec` of one robot of a layout.

    layout : a path or a ``cara.layout.LoadedLayout``; robot_id : id of a layout robot (default:
    the only one); task : id of one of its tasks (default: its only task) whose region box is
    the goal box. The work table is the layout table under the task region (nearest in x, y:
    the same choice as ``cara.scenarios.context_from_layout``); every other object is a fixture.
    Motion box: x, y within a proven reach bound of the base, z from 0.03 m above the table top
    to the bound above the base, grown to contain the goal box. Obstacle workspace: the table
    top grown by :data:`BORDER_M`, up to ``max(top + 0.5 m, goal top)`` (scenarios' default).
    Raises LayoutError / ModelLoadError naming the file and key path.
    """
    loaded = _loaded(layout)
    file = loaded.path
    _ti, task_obj, ri, spec = select_task(loaded, robot_id, task)
    model = load_robot_entry(loaded, ri)
    source = _placed(model.sim, spec, ri, file)
    limits = _joint_limits(model, source, spec, ri, file)
    bound, root_offset = robot_reach_bound(source)
    base = spec.base.matrix()
    if source.kind == "mjcf":
        base_point = base[:3, 3] + (_FETCH_BASE_OFFSET if source.name == "fetch" else root_offset)
    else:
        base_point = base[:3, 3]

    g_center, g_half = _box_aabb(task_obj.region.box)
    boxes = _object_boxes(loaded)
    tables = [(o, b) for o, b in boxes if o.kind == "table" and o.box is not None]
    if not tables:
        raise LayoutError(
            "no table: the environment places obstacles on a table",
            file=str(file),
            key_path="objects",
            found="no object of kind table with a box",
            expected="a table under the task region",
        )
    gaps = [
        np.linalg.norm(np.maximum(np.abs(g_center[:2] - b.center[:2]) - b.half_size[:2], 0))
        for _, b in tables
    ]
    table = tables[int(np.argmin(gaps))][1]
    fixtures = tuple(b for _, b in boxes if b is not table)
    top = float(table.center[2] + table.half_size[2])

    g_lo, g_hi = g_center - g_half, g_center + g_half
    m_lo = np.array([base_point[0] - bound, base_point[1] - bound, top + _TOP_CLEARANCE_M])
    m_hi = np.array([base_point[0] + bound, base_point[1] + bound, base_point[2] + bound])
    m_lo, m_hi = np.minimum(m_lo, g_lo), np.maximum(m_hi, g_hi)
    t_lo, t_hi = table.center - table.half_size, table.center + table.half_size
    w_lo = np.array([t_lo[0] - BORDER_M, t_lo[1] - BORDER_M, top])
    w_hi = np.array(
        [t_hi[0] + BORDER_M, t_hi[1] + BORDER_M, max(top + _WORKSPACE_HEIGHT_M, g_hi[2])]
    )
    tool = _tool_spec(model, source)
    notes = [*APPROXIMATIONS, TOOL_NOTE if tool is not None else NO_TOOL_NOTE]
    if source.kind == "mjcf" and source.name != "fetch":
        notes.append("the MJCF robot keeps its file's placement (layout base is the identity)")
    return CellSpec(
        robot=source,
        base=base,
        table=table,
        goal_lower=g_lo,
        goal_upper=g_hi,
        motion_lower=m_lo,
        motion_upper=m_hi,
        workspace_lower=w_lo,
        workspace_upper=w_hi,
        fixtures=fixtures,
        joint_limits=limits,
        layout_sha256=str(loaded.sha256),
        approximations=tuple(notes),
        tool=tool,
    )


def apply_joint_limits(scene, cell: CellSpec):
    """``scene`` (a :class:`cara.envs.scene.Scene`) with the IK bounds narrowed to
    ``cell.joint_limits`` and the home configuration clipped into them.

    :func:`cara.envs.scene.build_scene` already does this (and sets MuJoCo's ``jnt_range``) for
    every environment; applying it again changes nothing."""
    if not cell.joint_limits:
        return scene
    index = {name: i for i, name in enumerate(cell.robot.arm_joints)}
    lower, upper = scene.lower.copy(), scene.upper.copy()
    for name, lo, hi in cell.joint_limits:
        i = index[name]
        lower[i], upper[i] = max(lower[i], lo), min(upper[i], hi)
    home = np.clip(scene.home, lower, upper)
    base_qpos = scene.base_qpos.copy()
    base_qpos[scene.arm_qpos] = home
    return replace(scene, lower=lower, upper=upper, home=home, base_qpos=base_qpos)
