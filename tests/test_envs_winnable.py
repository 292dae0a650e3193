"""Batched TCP kinematics against MuJoCo, and the winnability check against the env itself."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cara.envs.batch_kinematics import BatchKinematics, batch_ik
from cara.envs.safe_reach import SafeReachEnv
from cara.envs.winnable import POSITION_TOLERANCE_M, WinnabilityCheck, winnable
from cara.training.validation import validation_scenarios


@pytest.mark.parametrize("robot", ["ur5", "panda", "fetch"])
def test_batch_kinematics_equals_mujoco_pose_and_jacobian(robot):
    env = SafeReachEnv(robot=robot)
    sc = env.sim.scene
    m, d = sc.model, mujoco.MjData(sc.model)
    kin = BatchKinematics(sc)
    lo = np.where(np.isfinite(sc.lower), sc.lower, -np.pi)
    hi = np.where(np.isfinite(sc.upper), sc.upper, np.pi)
    q = np.random.default_rng(1).uniform(lo, hi, (20, kin.n))
    pos, rot, jac = kin.forward(q, jacobian=True)
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for i in range(len(q)):
        d.qpos[:] = sc.base_qpos
        d.qpos[sc.arm_qpos] = q[i]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_jacSite(m, d, jp, jr, sc.ee_site)
        np.testing.assert_allclose(pos[i], d.site_xpos[sc.ee_site], atol=1e-12)
        np.testing.assert_allclose(rot[i], d.site_xmat[sc.ee_site].reshape(3, 3), atol=1e-12)
        want = np.vstack([jp[:, sc.arm_dof], jr[:, sc.arm_dof]])
        np.testing.assert_allclose(jac[i], want, atol=1e-12)


def test_batch_ik_reaches_targets_of_known_configurations():
    env = SafeReachEnv(robot="ur5")
    sc = env.sim.scene
    kin = BatchKinematics(sc)
    # Targets produced by configurations near home, with the home orientation: reachable.
    rng = np.random.default_rng(2)
    q_true = sc.home + rng.normal(0, 0.15, (30, kin.n))
    q_true[:, 3:] = sc.home[3:]
    _, rot_home = kin.forward(sc.home[None])
    pos, _ = kin.forward(q_true)
    q, err_p, err_r = batch_ik(kin, np.tile(sc.home, (30, 1)), pos, rot_home[0], sc.lower, sc.upper)
    got, _ = kin.forward(q)
    assert np.max(np.linalg.norm(got - pos, axis=1)) < 1e-5
    assert np.max(err_p) < 1e-5


def _env_contacts(env, scenario, q):
    """The env's own contact report with the arm set to ``q`` in ``scenario``."""
    env.reset(options={"scenario": scenario})
    env.state.qpos[env.sim.scene.arm_qpos] = q
    env._sync()
    c = env._contacts()
    tcp = env.sim.data.site_xpos[env.sim.scene.ee_site].copy()
    return bool(c.contact.any() or c.fixture_contact), tcp


@pytest.mark.parametrize("robot", ["ur5", "fetch"])
def test_goal_configurations_are_contact_free_in_the_env_itself(robot):
    env = SafeReachEnv(robot=robot)
    scen = validation_scenarios(env, "static3", 40, seed=0)
    res = winnable(env, scen)
    assert res.ok.any()
    for i in np.flatnonzero(res.ok):
        contact, tcp = _env_contacts(env, scen[i], res.q[i])
        assert not contact
        assert np.linalg.norm(tcp - scen[i].goal) <= POSITION_TOLERANCE_M + 1e-9
    assert np.all(np.isnan(res.q[~res.ok]))


def test_box_around_the_goal_makes_it_unwinnable_but_reachable():
    env = SafeReachEnv(robot="ur5")
    check = WinnabilityCheck(env.cell)
    goal = 0.5 * (np.asarray(env.cell.goal_lower) + np.asarray(env.cell.goal_upper))
    free = check.goal_configurations(goal[None])
    assert free.ok[0] and free.reachable[0]
    # A 6 cm box containing the goal: the TCP itself is inside it in every goal configuration.
    boxed = check.goal_configurations(
        goal[None], goal[None, None], np.full((1, 1, 3), 0.03), np.ones((1, 1), bool)
    )
    assert boxed.reachable[0] and not boxed.ok[0]
    # The same box, but dynamic (mask False): not part of the check.
    moving = check.goal_configurations(
        goal[None], goal[None, None], np.full((1, 1, 3), 0.03), np.zeros((1, 1), bool)
    )
    assert moving.ok[0]
    # A goal far outside the arm's reach: not reachable, not winnable.
    far = check.goal_configurations((goal + np.array([0.0, 0.0, 3.0]))[None])
    assert not far.reachable[0] and not far.ok[0]
