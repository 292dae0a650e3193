"""cara.robots against independent engines (MuJoCo, pinocchio) and hand computations."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cara.robots import BUILTIN_MODELS, load_builtin
from cara.robots.builtin import fetch_arm_mjcf
from cara.robots.chain import MOUNT_LINK
from cara.robots.mujoco_urdf import urdf_for_mujoco

N_CONFIGS = 8


@pytest.fixture(scope="module")
def models():
    return {name: load_builtin(name) for name in BUILTIN_MODELS}


def _mujoco_model(name):
    entry = BUILTIN_MODELS[name]
    if entry.kind == "urdf":
        xml = urdf_for_mujoco(entry.description_path(), entry.package_dirs())
        return mujoco.MjModel.from_xml_string(xml)
    return mujoco.MjModel.from_xml_path(str(fetch_arm_mjcf()))


@pytest.mark.parametrize("name", sorted(BUILTIN_MODELS))
def test_fk_agrees_with_mujoco(models, name):
    robot = models[name]
    mj = _mujoco_model(name)
    data = mujoco.MjData(mj)
    locked = dict(BUILTIN_MODELS[name].locked_joints)
    rng = np.random.default_rng(7)
    compared = set()
    for _ in range(N_CONFIGS):
        q = rng.uniform(robot.lower, robot.upper)
        data.qpos[:] = mj.qpos0
        for jn, v in locked.items():
            data.qpos[mj.joint(jn).qposadr[0]] = v
        for jn, v in zip(robot.joint_names, q, strict=True):
            data.qpos[mj.joint(jn).qposadr[0]] = v
        mujoco.mj_kinematics(mj, data)
        poses = robot.link_poses(q)
        for b in range(1, mj.nbody):
            link = mj.body(b).name
            if link not in poses:
                continue
            compared.add(link)
            np.testing.assert_allclose(poses[link][:3, 3], data.xpos[b], atol=1e-6, err_msg=link)
            np.testing.assert_allclose(
                poses[link][:3, :3], data.xmat[b].reshape(3, 3), atol=1e-6, err_msg=link
            )
    # every moving link was checked
    assert {j.child for j in robot.chain if j.index >= 0} <= compared


@pytest.mark.parametrize("name", sorted(BUILTIN_MODELS))
def test_fk_batch_equals_pinocchio_with_a_base(name):
    base = np.eye(4)
    c, s = np.cos(0.7), np.sin(0.7)
    base[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    base[:3, 3] = [0.4, -0.2, 0.8]
    robot = load_builtin(name, base=base)
    Q = np.random.default_rng(3).uniform(robot.lower, robot.upper, size=(6, robot.nq))
    T = robot.fk_batch(Q)
    for k in range(len(Q)):
        ref = robot._backend.frame_poses(Q[k])
        for i, link in enumerate(robot.link_names):
            expected = base if link == MOUNT_LINK else base @ ref[link]
            np.testing.assert_allclose(T[k, i], expected, atol=1e-12, err_msg=link)
        np.testing.assert_allclose(
            robot.tcp_poses(Q[k : k + 1])[0], robot.tcp_pose(Q[k]), atol=1e-12
        )


@pytest.mark.parametrize("name", ["ur5", "panda", "fetch"])
def test_ik_round_trip(models, name):
    robot = models[name]
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(robot.lower, robot.upper)
        target = robot.tcp_pose(q)
        q0 = np.clip(q + rng.normal(0, 0.15, robot.nq), robot.lower, robot.upper)
        sol, ok = robot.ik(target[:3, 3], q0, orientation=target[:3, :3])
        assert ok
        T = robot.tcp_pose(sol)
        assert np.linalg.norm(T[:3, 3] - target[:3, 3]) < 1e-5
        np.testing.assert_allclose(T[:3, :3], target[:3, :3], atol=1e-5)
        assert robot.within_limits(sol)


def test_jacobian_matches_finite_differences_in_the_cell_frame():
    base = np.eye(4)
    base[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    robot = load_builtin("ur5", base=base)
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.8, 0.1])
    J = robot.jacobian(q)
    h = 1e-6
    for i in range(robot.nq):
        dq = np.zeros(robot.nq)
        dq[i] = h
        dp = (robot.tcp_pose(q + dq)[:3, 3] - robot.tcp_pose(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, i], dp, atol=1e-7)


def test_software_limits_shrink_the_range_and_ik_respects_them():
    hw = load_builtin("ur5")
    robot = load_builtin("ur5", joint_limits={"shoulder_pan_joint": (-0.5, 0.5)})
    assert robot.lower[0] == -0.5 and robot.upper[0] == 0.5
    np.testing.assert_array_equal(robot.hardware_lower, hw.hardware_lower)
    np.testing.assert_array_equal(robot.lower[1:], hw.lower[1:])
    # a target that needs the shoulder pan near 1.5 rad cannot be reached within the limits
    q_far = np.array([1.5, -1.2, 1.4, -0.3, 1.2, 0.0])
    target = hw.tcp_pose(q_far)[:3, 3]
    sol, ok = robot.ik(target, np.zeros(6))
    assert not ok
    assert -0.5 <= sol[0] <= 0.5 and robot.within_limits(sol)
    # while the hardware-limited robot reaches it
    sol_hw, ok_hw = hw.ik(target, q_far + 0.1)
    assert ok_hw and np.linalg.norm(hw.tcp_pose(sol_hw)[:3, 3] - target) < 1e-5


def test_collision_meshes_lie_where_pinocchio_places_the_geometry(models):
    for name in ("ur5", "panda", "fetch"):
        robot = models[name]
        q = np.random.default_rng(5).uniform(robot.lower, robot.upper)
        poses = robot.link_poses(q)
        geom_poses = robot._backend.geometry_poses(q)
        for d in robot._geometries:
            np.testing.assert_allclose(
                poses[d.link] @ d.placement, geom_poses[d.name], atol=1e-9, err_msg=d.name
            )
        placed = robot.collision_meshes_at(q)
        local = robot.collision_meshes()
        assert set(placed) == set(local) and len(placed) >= robot.nq
        for link, mesh in placed.items():
            assert len(mesh.faces) > 0
            v = local[link].vertices @ poses[link][:3, :3].T + poses[link][:3, 3]
            np.testing.assert_allclose(mesh.vertices, v, atol=1e-9)


def test_effective_mass_is_positive_finite_and_grows_with_payload():
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.8, 0.1])
    bare = load_builtin("ur5")
    loaded = load_builtin(
        "ur5", payload=3.0, tool={"capsule": {"length": 0.2, "radius": 0.03}, "mass": 1.0}
    )
    for u in np.eye(3):
        m0 = bare.effective_mass(q, u)
        m1 = loaded.effective_mass(q, u)
        assert 0 < m0 < np.inf and m1 > m0
    assert loaded.moving_mass == pytest.approx(bare.moving_mass + 4.0)


def test_tcp_speed_bound_holds_at_the_joint_speed_limits(models):
    robot = models["ur5"]
    bound = robot.tcp_speed_bound()
    vmax = robot._backend.velocity_limits()
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(200):
        q = rng.uniform(robot.lower, robot.upper)
        qd = vmax * rng.choice([-1.0, 1.0], robot.nq)
        worst = max(worst, float(np.linalg.norm(robot.jacobian(q)[:3] @ qd)))
    assert 0 < worst <= bound
    assert models["fetch"].tcp_speed_bound() is None or models["fetch"].tcp_speed_bound() > 0
