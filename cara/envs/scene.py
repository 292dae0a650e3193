"""Builds the MuJoCo model of a cell: robot, tool, table, fixtures, obstacle and person slots
(the build half of the MuJoCo seam; :mod:`cara.envs.sim` runs the compiled model).
:func:`robot_reach_bound` measures the robot alone for the layout cell's motion box.

The robot alone (:func:`robot_spec`, an untagged MuJoCo spec) comes from a ``cara.robots``
``SimRobot`` (``RobotModel.sim``): built-in models from the registry (example-robot-data URDFs,
gymnasium-robotics' FetchReach scene), layout URDF and MJCF files as loaded there. URDF visual
meshes are dropped (MuJoCo reads STL/OBJ, not the .dae visuals); collision meshes are used as
MuJoCo convex hulls, which over-approximate the links (a contact is reported no later than with
the exact meshes).

Collision filtering (``contype`` / ``conaffinity`` bits): robot geoms (the tool included) have
contype ``ROBOT_HITS_OBSTACLE | ROBOT_HITS_FIXTURE`` and conaffinity 0 (no self-collision);
obstacle and person geoms have conaffinity ``ROBOT_HITS_OBSTACLE``; table and fixture geoms
``ROBOT_HITS_FIXTURE``.

Contacts in the home pose: MuJoCo never collides two bodies that are both welded to the world
(a fixed robot base and its table). A robot body that no arm joint moves but that is not
welded to the world (e.g. Fetch's base on its slide joints, held at ``held``) and touches
a fixture at home is excluded from contact with that fixture only (it stands on it, and cannot
move off it). A body that an arm joint moves and that touches a fixture at home makes the home
pose invalid: :func:`build_scene` raises :class:`cara.errors.ConfigError` naming the link and
the fixture (it does not move the home: the home fixes the TCP orientation the IK keeps).

Joint limits: ``CellSpec.joint_limits`` are intersected with the model's hardware limits and
applied to the IK bounds (``Scene.lower`` / ``upper``) and to MuJoCo's ``jnt_range``; the home
is clipped into them.

Obstacles and the person are mocap bodies (kinematic: moved by setting ``mocap_pos``); unused
slots are parked at ``PARK_Z`` below the floor.

Simulation is kinematic: gravity, springs, dampers and actuation are disabled, and the
environment sets ``qpos`` and calls ``mj_forward``. A contact force is then the constraint
solver's response to the penetration (a positive force means the geometries overlap); it is a
collision indicator, not a physical impact force.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, replace

import numpy as np

from cara.envs.cells import CellSpec, ToolSpec
from cara.errors import ConfigError, ModelLoadError

__all__ = [
    "PARK_Z",
    "ROBOT_HITS_FIXTURE",
    "ROBOT_HITS_OBSTACLE",
    "TCP_SITE",
    "TOOL_GEOM",
    "Scene",
    "build_scene",
    "robot_reach_bound",
    "robot_spec",
]

ROBOT_HITS_OBSTACLE = 1
ROBOT_HITS_FIXTURE = 2
#: z (m) where unused obstacle and capsule slots wait, far below the floor.
PARK_Z = -10.0
#: Names of the tool's collision geom and of the TCP site at its tip (robot prefix added).
TOOL_GEOM = "cara_tool"
TCP_SITE = "cara_tcp"
#: Colours of the fixtures, the obstacle boxes and the person's capsules (RGBA).
_FIXTURE_RGBA = [0.6, 0.45, 0.3, 1]
_BOX_RGBA = [0.9, 0.2, 0.2, 0.8]
_SKIN = [0.9, 0.75, 0.6, 0.9]


@dataclass(frozen=True)
class Scene:
    """A compiled cell and the indices the environment needs.

    model : mujoco.MjModel.
    arm_qpos, arm_dof : (n,) int -- qpos / dof addresses of the arm joints (IK variables).
    lower, upper : (n,) float, rad or m -- arm joint limits: hardware and
        ``CellSpec.joint_limits`` intersected (+-inf where unlimited).
    home : (n,) float, rad; base_qpos : (nq,) float -- full qpos with the fixed joints set.
    ee_site : int -- site id of the TCP (the tool tip when the cell has a tool).
    tool_geom : int -- geom id of the tool (-1 without a tool).
    excluded : ((robot body, fixture), ...) -- pairs excluded from contact (bodies no arm joint
        moves, touching a fixture at home), names without the robot prefix.
    obstacle_mocap, obstacle_geom : (K,) int -- mocap index and geom id per box slot.
    human_mocap, human_geom : (C,) int -- per person capsule slot.
    geom_object : (ngeom,) int -- collision object index of each geom: 0..K-1 boxes, K the
        person (if any), -1 robot or fixture or visual.
    robot_geom : (ngeom,) bool; fixture_geom : (ngeom,) bool.
    goal_site : int.
    """

    model: object
    arm_qpos: np.ndarray
    arm_dof: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    home: np.ndarray
    base_qpos: np.ndarray
    ee_site: int
    obstacle_mocap: np.ndarray
    obstacle_geom: np.ndarray
    human_mocap: np.ndarray
    human_geom: np.ndarray
    geom_object: np.ndarray
    robot_geom: np.ndarray
    fixture_geom: np.ndarray
    goal_site: int
    tool_geom: int = -1
    excluded: tuple[tuple[str, str], ...] = ()


def _mat_to_quat(rot: np.ndarray) -> np.ndarray:
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rot, dtype=float).reshape(9))
    return q


def _compose(cell: CellSpec, n_obstacles: int, n_capsules: int, excludes=()):
    import mujoco

    src = cell.robot
    robot = robot_spec(src)
    for geom in robot.geoms:
        if geom.parent is not robot.worldbody and geom.parent.name != "world":
            geom.contype = ROBOT_HITS_OBSTACLE | ROBOT_HITS_FIXTURE
            geom.conaffinity = 0
        else:
            geom.contype = 0
            geom.conaffinity = 0
    if cell.tool is not None:
        _add_tool(robot, cell.tool, src)
    if not src.ee_site:
        ee_body = _found(robot.body(src.ee), src, "end-effector link", "robot.ee", src.ee, "a link")
        ee_body.add_site(name="cara_ee", size=[0.01, 0.01, 0.01], rgba=[1, 1, 0, 1])
    if src.kind == "urdf":
        world = mujoco.MjSpec()
        world.compiler.degree = False
        frame = world.worldbody.add_frame(
            pos=cell.base[:3, 3], quat=_mat_to_quat(cell.base[:3, :3])
        )
        world.attach(robot, frame=frame, prefix="robot/")
        prefix = "robot/"
    else:
        world = robot
        prefix = ""
        if src.ee_site:
            _found(world.site(src.ee), src, "end-effector site", "robot.ee", src.ee, "a site")
    world.option.disableflags |= int(
        mujoco.mjtDisableBit.mjDSBL_GRAVITY
        | mujoco.mjtDisableBit.mjDSBL_SPRING
        | mujoco.mjtDisableBit.mjDSBL_DAMPER
        | mujoco.mjtDisableBit.mjDSBL_ACTUATION
    )
    wb = world.worldbody
    wb.add_light(pos=[0, 0, 4], dir=[0, 0, -1])
    wb.add_geom(
        name="cara_floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[5, 5, 0.1],
        contype=0,
        conaffinity=0,
        rgba=[0.8, 0.8, 0.8, 1],
    )
    box, capsule = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CAPSULE
    # (name, pos, type, size, conaffinity, rgba, mocap): fixed fixtures, then the bodies the
    # env moves (obstacle boxes, person capsules, parked below the floor); each holds one geom
    # of its own name that the robot's geoms hit and that touches nothing else (contype 0).
    solids = [
        (f"fixture/{b.name}", b.center, box, b.half_size, ROBOT_HITS_FIXTURE, _FIXTURE_RGBA, False)
        for b in (cell.table, *cell.fixtures)
    ]
    solids += [
        (f"obstacle{k}", [0, 0, PARK_Z - k], box, [0.05] * 3, ROBOT_HITS_OBSTACLE, _BOX_RGBA, True)
        for k in range(n_obstacles)
    ]
    solids += [
        (f"human{c}", [5, 0, PARK_Z - c], capsule, [0.05, 0.1, 0], ROBOT_HITS_OBSTACLE, _SKIN, True)
        for c in range(n_capsules)
    ]
    for name, pos, kind, size, conaffinity, rgba, mocap in solids:
        body = wb.add_body(name=name, mocap=mocap, pos=pos)
        body.add_geom(
            name=name, type=kind, size=size, contype=0, conaffinity=conaffinity, rgba=rgba
        )
    goal = wb.add_body(name="goal", mocap=True, pos=[0, 0, PARK_Z])
    goal.add_site(
        name="goal", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.02, 0, 0], rgba=[0, 0.8, 0, 0.6]
    )
    for body1, body2 in excludes:
        world.add_exclude(bodyname1=body1, bodyname2=body2)
    if cell.tool is not None:
        ee_name = prefix + TCP_SITE
    else:
        ee_name = src.ee if src.ee_site else prefix + "cara_ee"
    return world, prefix, ee_name


def _add_tool(robot, tool: ToolSpec, src) -> None:
    """Add the tool's convex collision mesh and the TCP site to ``tool.body`` of ``robot``."""
    import mujoco

    body = _found(
        robot.body(tool.body),
        src,
        "tool's mounting body",
        "cell.tool.body",
        tool.body,
        "a body (link)",
    )
    rot, pos = tool.frame[:3, :3], tool.frame[:3, 3]
    verts = tool.vertices @ rot.T + pos
    robot.add_mesh(name=TOOL_GEOM, uservert=verts.reshape(-1).tolist())
    body.add_geom(
        name=TOOL_GEOM,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=TOOL_GEOM,
        contype=ROBOT_HITS_OBSTACLE | ROBOT_HITS_FIXTURE,
        conaffinity=0,
        rgba=[0.3, 0.3, 0.9, 1],
    )
    body.add_site(
        name=TCP_SITE,
        pos=rot @ tool.tip + pos,
        quat=_mat_to_quat(rot),
        size=[0.01, 0.01, 0.01],
        rgba=[1, 1, 0, 1],
    )


def _found(part, src, what: str, key_path: str, name: str, kind: str):
    """``part`` (a body, site or joint id of the robot model), or ModelLoadError naming the
    robot file, the key path and the missing ``name`` when it is None."""
    if part is None:
        raise ModelLoadError(
            f"{what} not found",
            file=str(src.path),
            key_path=key_path,
            found=repr(name),
            expected=f"{kind} of the robot model",
        )
    return part


@contextmanager
def _mujoco_refusal(src, what: str, expected: str):
    """Turn MuJoCo's ValueError inside the block into a ModelLoadError naming the robot file
    (``MuJoCo cannot {what}``, found: MuJoCo's message)."""
    try:
        yield
    except ValueError as exc:
        raise ModelLoadError(
            f"MuJoCo cannot {what}", file=str(src.path), found=str(exc), expected=expected
        ) from exc


def _compile(world, src) -> object:
    with _mujoco_refusal(src, "compile the cell", "a valid robot model"):
        return world.compile()


def build_scene(cell: CellSpec, n_obstacles: int, n_capsules: int) -> Scene:
    """Compile ``cell`` with ``n_obstacles`` box slots and ``n_capsules`` person capsule slots.

    Raises ConfigError if a link that an arm joint moves (or the tool) touches the table or a
    fixture in the home pose, or if ``cell.joint_limits`` names an unknown joint or leaves an
    empty range; ModelLoadError if MuJoCo cannot compile the robot.
    """
    src = cell.robot
    world, prefix, ee_name = _compose(cell, n_obstacles, n_capsules)
    model = _compile(world, src)
    scene = _index(model, cell, prefix, ee_name, n_obstacles, n_capsules)
    pairs = _home_fixture_contacts(scene, cell, prefix)
    if pairs:
        world, prefix, ee_name = _compose(
            cell, n_obstacles, n_capsules, excludes=[(prefix + b, f) for b, f in pairs]
        )
        model = _compile(world, src)
        scene = _index(model, cell, prefix, ee_name, n_obstacles, n_capsules)
        scene = replace(scene, excluded=tuple((b, f.removeprefix("fixture/")) for b, f in pairs))
    return scene


def _moved_by_arm(model, body: int, arm_joints: set[int]) -> bool:
    """Whether one of ``arm_joints`` lies on the chain from the world to ``body``."""
    while body > 0:
        start, n = int(model.body_jntadr[body]), int(model.body_jntnum[body])
        if any(j in arm_joints for j in range(start, start + n)):
            return True
        body = int(model.body_parentid[body])
    return False


def _home_fixture_contacts(scene: Scene, cell: CellSpec, prefix: str) -> list[tuple[str, str]]:
    """(robot body without prefix, fixture body) pairs touching at home whose body no arm joint
    moves; raises ConfigError for a moving link (or the tool) touching a fixture at home."""
    import mujoco

    model = scene.model
    data = mujoco.MjData(model)
    data.qpos[:] = scene.base_qpos
    mujoco.mj_forward(model, data)
    arm = {
        int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name))
        for name in cell.robot.arm_joints
    }
    pairs: set[tuple[str, str]] = set()
    for i in range(data.ncon):
        g1, g2 = int(data.contact.geom1[i]), int(data.contact.geom2[i])
        if scene.fixture_geom[g1] == scene.fixture_geom[g2]:
            continue
        g_robot, g_fix = (g2, g1) if scene.fixture_geom[g1] else (g1, g2)
        if not scene.robot_geom[g_robot]:
            continue
        body = int(model.geom_bodyid[g_robot])
        link = model.body(body).name.removeprefix(prefix)
        fixture = model.body(int(model.geom_bodyid[g_fix])).name
        if _moved_by_arm(model, body, arm):
            what = "the tool" if g_robot == scene.tool_geom else f"link {link!r}"
            raise ConfigError(
                "the home pose is invalid: a moving part of the robot touches a fixture",
                file=str(cell.robot.path),
                key_path="robot.home",
                found=(
                    f"{what} touches {fixture.removeprefix('fixture/')!r} (penetration "
                    f"{max(0.0, -float(data.contact.dist[i])):.4f} m) at home q = "
                    f"{np.round(scene.home, 4).tolist()} rad"
                ),
                expected="a home pose clear of the table and fixtures (move the object, or "
                "choose another home or base)",
            )
        pairs.add((link, fixture))
    return sorted(pairs)


def _index(
    model, cell: CellSpec, prefix: str, ee_name: str, n_obstacles: int, n_capsules: int
) -> Scene:
    import mujoco

    src = cell.robot

    def joint_id(name: str, what: str, key_path: str) -> int:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name)
        return _found(jid if jid >= 0 else None, src, what, key_path, name, "a joint")

    jids = np.array([joint_id(n, "arm joint", "robot.arm_joints") for n in src.arm_joints], int)
    limited = model.jnt_limited[jids].astype(bool)
    lower = np.where(limited, model.jnt_range[jids, 0], -np.inf)
    upper = np.where(limited, model.jnt_range[jids, 1], np.inf)
    _apply_joint_limits(model, cell, jids, lower, upper)
    base_qpos = model.qpos0.copy()
    for name, value in src.held:
        base_qpos[model.jnt_qposadr[joint_id(name, "fixed joint", "robot.held")]] = value
    arm_qpos = model.jnt_qposadr[jids].astype(int)
    home = np.clip(np.asarray(src.home, dtype=float), lower, upper)
    base_qpos[arm_qpos] = home

    def ids(kind, names):
        return np.array([mujoco.mj_name2id(model, kind, n) for n in names], dtype=int)

    obstacle_bodies = ids(mujoco.mjtObj.mjOBJ_BODY, [f"obstacle{k}" for k in range(n_obstacles)])
    human_bodies = ids(mujoco.mjtObj.mjOBJ_BODY, [f"human{c}" for c in range(n_capsules)])
    obstacle_geom = ids(mujoco.mjtObj.mjOBJ_GEOM, [f"obstacle{k}" for k in range(n_obstacles)])
    human_geom = ids(mujoco.mjtObj.mjOBJ_GEOM, [f"human{c}" for c in range(n_capsules)])
    geom_object = np.full(model.ngeom, -1, dtype=int)
    geom_object[obstacle_geom] = np.arange(n_obstacles)
    geom_object[human_geom] = n_obstacles
    robot_geom = (model.geom_contype & ROBOT_HITS_OBSTACLE) > 0
    fixture_geom = (model.geom_conaffinity & ROBOT_HITS_FIXTURE) > 0
    return Scene(
        model=model,
        arm_qpos=arm_qpos,
        arm_dof=model.jnt_dofadr[jids].astype(int),
        lower=lower,
        upper=upper,
        home=home,
        base_qpos=base_qpos,
        ee_site=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, ee_name)),
        obstacle_mocap=model.body_mocapid[obstacle_bodies].astype(int)
        if n_obstacles
        else np.zeros(0, int),
        obstacle_geom=obstacle_geom,
        human_mocap=model.body_mocapid[human_bodies].astype(int)
        if n_capsules
        else np.zeros(0, int),
        human_geom=human_geom,
        geom_object=geom_object,
        robot_geom=robot_geom,
        fixture_geom=fixture_geom,
        goal_site=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "goal")),
        tool_geom=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + TOOL_GEOM))
        if cell.tool is not None
        else -1,
    )


def _apply_joint_limits(model, cell: CellSpec, jids, lower, upper) -> None:
    """Narrow ``lower`` / ``upper`` (in place) and the model's ``jnt_range`` to
    ``cell.joint_limits`` intersected with the hardware limits."""
    index = {name: i for i, name in enumerate(cell.robot.arm_joints)}
    for k, (name, lo, hi) in enumerate(cell.joint_limits):
        if name not in index:
            raise ConfigError(
                "cell.joint_limits names a joint that is not an arm joint",
                file=str(cell.robot.path),
                key_path=f"cell.joint_limits[{k}]",
                found=repr(name),
                expected=f"one of {list(cell.robot.arm_joints)}",
            )
        i = index[name]
        new_lo, new_hi = max(lower[i], lo), min(upper[i], hi)
        if not new_lo <= new_hi:
            raise ConfigError(
                "cell.joint_limits range does not overlap the joint's hardware range",
                file=str(cell.robot.path),
                key_path=f"cell.joint_limits[{k}]",
                found=f"[{lo:.6g}, {hi:.6g}]",
                expected=f"a range overlapping [{lower[i]:.6g}, {upper[i]:.6g}]",
            )
        lower[i], upper[i] = new_lo, new_hi
        model.jnt_limited[jids[i]] = 1
        model.jnt_range[jids[i]] = (new_lo, new_hi)


def robot_spec(source):
    """A ``mujoco.MjSpec`` holding only the robot of ``source`` (a ``cara.robots.SimRobot``;
    robot geoms on non-world bodies).

    For an MJCF scene, ``remove_bodies`` and all equality constraints (e.g. a mocap weld) and
    actuators are removed. Raises ModelLoadError naming the file if MuJoCo cannot parse it.
    """
    import mujoco

    with _mujoco_refusal(source, "load the robot", "a valid model"):
        if source.kind == "urdf":
            spec = mujoco.MjSpec.from_string(source.urdf_text())
        elif source.kind == "mjcf":
            spec = mujoco.MjSpec.from_file(str(source.path))
            for name in source.remove_bodies:
                body = spec.body(name)
                if body is not None:
                    spec.delete(body)
            for eq in list(spec.equalities):
                spec.delete(eq)
            for act in list(spec.actuators):
                spec.delete(act)
        else:
            raise ModelLoadError(
                "unknown robot file kind",
                key_path="robot.kind",
                found=repr(source.kind),
                expected="urdf | mjcf",
            )
    if len(source.home) != len(source.arm_joints):
        raise ModelLoadError(
            "home configuration does not match the arm joints",
            file=str(source.path),
            key_path="robot.home",
            found=f"{len(source.home)} values",
            expected=f"{len(source.arm_joints)} (one per arm joint)",
        )
    return spec


def robot_reach_bound(source) -> tuple[float, np.ndarray]:
    """``(bound m, origin (3,) m)``: a proven bound on the TCP's distance from the robot's root
    body origin, and that origin in the root's parent (the sum of body offsets along the chain
    plus slide travel, on the compiled MuJoCo model of the robot alone). source : a
    ``cara.robots.SimRobot``."""
    import mujoco

    model = robot_spec(source).compile()
    if source.ee_site:
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, source.ee)
        body = int(model.site_bodyid[site])
        bound = float(np.linalg.norm(model.site_pos[site]))
    else:
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, source.ee)
        bound = 0.0
    root_offset = np.zeros(3)
    while body > 0:
        parent = int(model.body_parentid[body])
        if parent == 0:
            root_offset = model.body_pos[body].copy()
            break
        bound += float(np.linalg.norm(model.body_pos[body]))
        for j in range(
            int(model.body_jntadr[body]), int(model.body_jntadr[body] + model.body_jntnum[body])
        ):
            if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_SLIDE) and j >= 0:
                r = model.jnt_range[j]
                bound += float(np.max(np.abs(r))) if model.jnt_limited[j] else 10.0
        body = parent
    return bound, root_offset
