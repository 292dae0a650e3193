"""Builds the MuJoCo model of a cell: robot, table, fixtures, obstacle and person slots.

Collision filtering (``contype`` / ``conaffinity`` bits): robot geoms have contype
``ROBOT_HITS_OBSTACLE | ROBOT_HITS_FIXTURE`` and conaffinity 0 (no self-collision); obstacle
and person geoms have conaffinity ``ROBOT_HITS_OBSTACLE``; table and fixture geoms
``ROBOT_HITS_FIXTURE``. Robot bodies that touch a fixture in the home pose (the base on its
table) are excluded from contact with it. Obstacles and the person are mocap bodies (kinematic:
moved by setting ``mocap_pos``); unused slots are parked at ``PARK_Z`` below the floor.

Simulation is kinematic: gravity, springs, dampers and actuation are disabled, and the
environment sets ``qpos`` and calls ``mj_forward``. A contact force is then the constraint
solver's response to the penetration (a positive force means the geometries overlap); it is a
collision indicator, not a physical impact force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.envs.cells import CellSpec
from cara.envs.robots import robot_spec
from cara.errors import ModelLoadError

__all__ = ["Scene", "build_scene", "ROBOT_HITS_OBSTACLE", "ROBOT_HITS_FIXTURE", "PARK_Z"]

ROBOT_HITS_OBSTACLE = 1
ROBOT_HITS_FIXTURE = 2
#: z (m) where unused obstacle and capsule slots wait, far below the floor.
PARK_Z = -10.0


@dataclass(frozen=True)
class Scene:
    """A compiled cell and the indices the environment needs.

    model : mujoco.MjModel.
    arm_qpos, arm_dof : (n,) int -- qpos / dof addresses of the arm joints (IK variables).
    lower, upper : (n,) float, rad -- arm joint limits (+-inf where unlimited).
    home : (n,) float, rad; base_qpos : (nq,) float -- full qpos with the fixed joints set.
    ee_site : int -- site id of the TCP.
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
    if src.kind == "urdf":
        ee_body = robot.body(src.ee)
        if ee_body is None:
            raise ModelLoadError(
                "end-effector link not found",
                file=str(src.path),
                key_path="robot.ee",
                found=repr(src.ee),
                expected="a link of the URDF",
            )
        ee_body.add_site(name="cara_ee", size=[0.01, 0.01, 0.01], rgba=[1, 1, 0, 1])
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
        site = world.site(src.ee)
        if site is None:
            raise ModelLoadError(
                "end-effector site not found",
                file=str(src.path),
                key_path="robot.ee",
                found=repr(src.ee),
                expected="a site of the MJCF",
            )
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
    for box in (cell.table, *cell.fixtures):
        body = wb.add_body(name=f"fixture/{box.name}", pos=box.center)
        body.add_geom(
            name=f"fixture/{box.name}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=box.half_size,
            contype=0,
            conaffinity=ROBOT_HITS_FIXTURE,
            rgba=[0.6, 0.45, 0.3, 1],
        )
    for k in range(n_obstacles):
        body = wb.add_body(name=f"obstacle{k}", mocap=True, pos=[0, 0, PARK_Z - k])
        body.add_geom(
            name=f"obstacle{k}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.05, 0.05, 0.05],
            contype=0,
            conaffinity=ROBOT_HITS_OBSTACLE,
            rgba=[0.9, 0.2, 0.2, 0.8],
        )
    for c in range(n_capsules):
        body = wb.add_body(name=f"human{c}", mocap=True, pos=[5, 0, PARK_Z - c])
        body.add_geom(
            name=f"human{c}",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[0.05, 0.1, 0],
            contype=0,
            conaffinity=ROBOT_HITS_OBSTACLE,
            rgba=[0.9, 0.75, 0.6, 0.9],
        )
    goal = wb.add_body(name="goal", mocap=True, pos=[0, 0, PARK_Z])
    goal.add_site(
        name="goal", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.02, 0, 0], rgba=[0, 0.8, 0, 0.6]
    )
    for body1, body2 in excludes:
        world.add_exclude(bodyname1=body1, bodyname2=body2)
    ee_name = prefix + "cara_ee" if src.kind == "urdf" else src.ee
    return world, prefix, ee_name


def _compile(world, src) -> object:
    try:
        return world.compile()
    except ValueError as exc:
        raise ModelLoadError(
            "MuJoCo cannot compile the cell",
            file=str(src.path),
            found=str(exc),
            expected="a valid robot model",
        ) from exc


def build_scene(cell: CellSpec, n_obstacles: int, n_capsules: int) -> Scene:
    """Compile ``cell`` with ``n_obstacles`` box slots and ``n_capsules`` person capsule slots."""
    import mujoco

    src = cell.robot
    world, prefix, ee_name = _compose(cell, n_obstacles, n_capsules)
    model = _compile(world, src)
    scene = _index(model, cell, prefix, ee_name, n_obstacles, n_capsules)
    # Exclude robot/fixture body pairs already touching at home (a base standing on its table).
    data = mujoco.MjData(model)
    data.qpos[:] = scene.base_qpos
    mujoco.mj_forward(model, data)
    pairs = set()
    for i in range(data.ncon):
        g1, g2 = int(data.contact.geom1[i]), int(data.contact.geom2[i])
        if scene.fixture_geom[g1] or scene.fixture_geom[g2]:
            b1, b2 = model.body(model.geom_bodyid[g1]).name, model.body(model.geom_bodyid[g2]).name
            pairs.add((b1, b2))
    if pairs:
        world, prefix, ee_name = _compose(cell, n_obstacles, n_capsules, excludes=sorted(pairs))
        model = _compile(world, src)
        scene = _index(model, cell, prefix, ee_name, n_obstacles, n_capsules)
    return scene


def _index(
    model, cell: CellSpec, prefix: str, ee_name: str, n_obstacles: int, n_capsules: int
) -> Scene:
    import mujoco

    src = cell.robot
    jids = []
    for name in src.arm_joints:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name)
        if jid < 0:
            raise ModelLoadError(
                "arm joint not found",
                file=str(src.path),
                key_path="robot.arm_joints",
                found=repr(name),
                expected="a joint of the model",
            )
        jids.append(jid)
    jids = np.array(jids, dtype=int)
    limited = model.jnt_limited[jids].astype(bool)
    lower = np.where(limited, model.jnt_range[jids, 0], -np.inf)
    upper = np.where(limited, model.jnt_range[jids, 1], np.inf)
    base_qpos = model.qpos0.copy()
    for name, value in src.fixed_qpos:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name)
        if jid < 0:
            raise ModelLoadError(
                "fixed joint not found",
                file=str(src.path),
                key_path="robot.fixed_qpos",
                found=repr(name),
                expected="a joint of the model",
            )
        base_qpos[model.jnt_qposadr[jid]] = value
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
    )
