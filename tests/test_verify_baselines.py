"""The scripted straight-line reference policy on real MuJoCo envs."""

from __future__ import annotations

import numpy as np
import pytest
from envs_support import cell_scenario

from cara.envs import EnvConfig, SafeReachEnv
from cara.verify import StraightLinePolicy, evaluate, rollout_episodes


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
