"""The scripted straight-line reference policy on real MuJoCo envs."""

from __future__ import annotations

import numpy as np
import pytest
from envs_support import cell_scenario

from cara.envs import EnvConfig, SafeReachEnv
from cara.verify import StraightLinePolicy, evaluate, rollout_episodes
from cara.verify.baselines import AxisClippedPolicy, LiftOverPolicy, RandomPolicy


@pytest.mark.parametrize("frame", ["cell", "tcp"])
def test_straight_line_reaches_every_goal_without_obstacles(frame):
    env = SafeReachEnv(robot="ur5", config=EnvConfig(n_obstacles=0, observation_frame=frame))
    st = evaluate(StraightLinePolicy(env.config.step_size), env, seeds=range(12))
    assert (st.success, st.safe_success, st.collision) == (1.0, 1.0, 0.0)


def test_straight_line_ignores_an_obstacle_on_its_path():
    env = SafeReachEnv(robot="ur5", n_obstacles=1)
    env.reset(seed=0)
    tcp = env._home_tcp()[0]
    goal = np.asarray(env.scenario.goal, float)
    free = cell_scenario(env.cell, goal)
    blocked = cell_scenario(env.cell, goal, [(0.5 * (tcp + goal), np.full(3, 0.03))])
    policy = StraightLinePolicy(env.config.step_size)
    a, b = rollout_episodes(policy, env, scenarios=[free, blocked])
    assert a.safe_success and a.first_contact_step == -1
    # It drives through the box: contact on the way, before it first reaches the goal.
    assert b.collided and 0 <= b.first_contact_step < b.first_success_step
    assert not b.reached_before_contact


def test_step_size_must_be_positive():
    with pytest.raises(ValueError, match="step_size"):
        StraightLinePolicy(0.0)


def test_straight_keeps_the_direction_axis_clip_does_not():
    obs = {"achieved_goal": np.zeros(3), "desired_goal": np.array([0.2, 0.05, -0.1])}
    a, _ = StraightLinePolicy(0.05).predict(obs)
    b, _ = AxisClippedPolicy(0.05).predict(obs)
    assert np.allclose(a, [1.0, 0.25, -0.5])  # (4, 1, -2) scaled by its largest entry
    assert np.allclose(b, [1.0, 1.0, -1.0])  # each axis clipped: the direction is lost
    near = {"achieved_goal": np.zeros(3), "desired_goal": np.array([0.01, -0.02, 0.0])}
    assert np.allclose(StraightLinePolicy(0.05).predict(near)[0], [0.2, -0.4, 0.0])


def _tcp_path(env, policy, scenario):
    obs, _ = env.reset(options={"scenario": scenario})
    path = [np.array(obs["achieved_goal"])]
    for _ in range(30):
        obs, *_ = env.step(policy.predict(obs)[0])
        path.append(np.array(obs["achieved_goal"]))
    return np.array(path)


def _off_line(path, a, b):
    u = (b - a) / np.linalg.norm(b - a)
    rel = path - a
    return float(np.max(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)))


def test_straight_tcp_path_is_a_straight_line():
    env = SafeReachEnv(robot="ur5", config=EnvConfig(n_obstacles=0))
    tcp = env._home_tcp()[0]
    goal = tcp + np.array([0.05, -0.30, -0.15])
    scenario = cell_scenario(env.cell, goal)
    straight = _tcp_path(env, StraightLinePolicy(env.config.step_size), scenario)
    bent = _tcp_path(env, AxisClippedPolicy(env.config.step_size), scenario)
    assert np.linalg.norm(straight[-1] - goal) < 1e-3 and np.linalg.norm(bent[-1] - goal) < 1e-3
    assert _off_line(straight, tcp, goal) < 2e-3  # IK tracking error only
    assert _off_line(bent, tcp, goal) > 0.03  # diagonal first, then along y alone


def test_liftover_wins_where_the_straight_line_hits_a_low_box():
    env = SafeReachEnv(robot="ur5", n_obstacles=1)
    tcp = env._home_tcp()[0]
    goal = tcp + np.array([0.0, -0.35, -0.25])
    mid = 0.5 * (tcp + goal)
    scenario = cell_scenario(env.cell, goal, [(mid, np.array([0.06, 0.03, 0.06]))])
    straight, lift = (
        rollout_episodes(StraightLinePolicy(env.config.step_size), env, scenarios=[scenario])[0],
        rollout_episodes(LiftOverPolicy.for_env(env), env, scenarios=[scenario])[0],
    )
    assert straight.collided
    assert lift.safe_success


def test_rollout_early_end_gives_the_full_rollouts_records():
    from cara.training.validation import validation_scenarios

    env = SafeReachEnv(robot="ur5", n_obstacles=3)
    scenarios = validation_scenarios(env, "static3", 12, 0)
    policy = StraightLinePolicy(env.config.step_size)

    class Unmarked:  # the same actions, without the stationary mark: no early end
        def predict(self, obs, deterministic=True):
            return policy.predict(obs)

    fast = rollout_episodes(policy, env, scenarios=scenarios)
    full = rollout_episodes(Unmarked(), env, scenarios=scenarios)
    assert fast == full and all(r.steps == env.config.max_steps for r in fast)


def test_random_policy_is_seeded():
    obs = {"achieved_goal": np.zeros((4, 3)), "desired_goal": np.ones((4, 3))}
    a = RandomPolicy(5).predict(obs)[0]
    assert a.shape == (4, 3) and np.all(np.abs(a) <= 1)
    assert np.array_equal(a, RandomPolicy(5).predict(obs)[0])
    assert not np.array_equal(a, RandomPolicy(6).predict(obs)[0])
