"""The blocked split and the OMPL planner on the real UR5 cell (MuJoCo, OMPL)."""

from __future__ import annotations

import numpy as np
import pytest

from cara.envs import SafeReachEnv
from cara.envs.winnable import winnable
from cara.errors import ScenarioError
from cara.planning.blocked import BLOCKED, SPLIT_PLANNER_SEED_OFFSET, blocked_split
from cara.planning.policy import PlannerPolicy
from cara.planning.rrt import RRTConnectPlanner
from cara.training.validation import cell_context
from cara.verify import RolloutStats, rollout_episodes
from cara.verify.baselines import StraightLinePolicy


@pytest.fixture(scope="module")
def ur5():
    return SafeReachEnv(robot="ur5", n_obstacles=3)


@pytest.fixture(scope="module")
def blocked(ur5):
    return blocked_split(ur5, cell_context(ur5, "ur5"), "static3", 3, 0, round_size=150)


class _Hold:
    """Zero actions: the arm stays at home (the trivial policy)."""

    def predict(self, obs, deterministic=True):
        return np.zeros((len(obs["achieved_goal"]), 3), np.float32), None


def test_blocked_scenarios_block_the_straight_line_of_the_whole_arm(ur5, blocked):
    split, stats = blocked
    assert len(split) == 3 and split.split == BLOCKED
    assert stats.kept == 3 and stats.solved >= 3 and stats.blocked >= stats.solved
    assert stats.candidates >= stats.winnable >= stats.blocked
    assert "blocked split:" in split.warnings[0]
    assert winnable(ur5, list(split)).ok.all()
    straight = StraightLinePolicy(ur5.config.step_size)
    for scenario in split:
        # Simulate the straight motion step by step: some part of the arm meets a box.
        obs, _ = ur5.reset(options={"scenario": scenario})
        contact = False
        for _ in range(ur5.config.max_steps):
            obs, _, _, _, info = ur5.step(straight.predict(obs)[0])
            contact |= bool(info["collided"])
        assert contact and info["is_success"]  # it gets there, through a box


def test_trivial_policies_lose_the_blocked_split(ur5, blocked):
    split, _ = blocked
    straight = RolloutStats.from_episodes(
        rollout_episodes(StraightLinePolicy(ur5.config.step_size), ur5, scenarios=list(split))
    )
    assert straight.safe_success == 0.0 and straight.collision == 1.0
    hold = RolloutStats.from_episodes(rollout_episodes(_Hold(), ur5, scenarios=list(split)))
    assert hold.success == 0.0 and hold.safe_success == 0.0


def test_planner_wins_the_blocked_split_with_another_seed(ur5, blocked):
    split, _ = blocked
    policy = PlannerPolicy(seed=1)  # the split was selected with seed 0 + offset
    assert SPLIT_PLANNER_SEED_OFFSET != 1
    st = RolloutStats.from_episodes(rollout_episodes(policy, ur5, scenarios=list(split)))
    assert st.safe_success == 1.0 and st.collision == 0.0
    assert [p.status for p in policy.plans] == ["solved"] * 3
    assert all(p.plan_time_s > 0 for p in policy.plans)


def test_plans_are_deterministic_given_the_seed(ur5, blocked):
    split, _ = blocked
    a = RRTConnectPlanner(ur5, seed=3).plan(split[0])
    b = RRTConnectPlanner(ur5, seed=3).plan(split[0])
    assert a.solved and np.array_equal(a.waypoints, b.waypoints)
    # Waypoints start at the home TCP, end at the goal, at most one env step apart per axis.
    home = RRTConnectPlanner(ur5)._arm.home_tcp
    assert np.allclose(a.waypoints[0], home)
    assert np.linalg.norm(a.waypoints[-1] - split[0].goal) <= ur5.config.reward.distance_threshold
    assert np.max(np.abs(np.diff(a.waypoints, axis=0))) <= ur5.config.step_size


def test_planner_reports_an_unwinnable_goal(ur5, blocked):
    from dataclasses import replace

    split, _ = blocked
    s = split[0]
    box = replace(s.obstacles[0], center=np.asarray(s.goal, float), half_size=np.full(3, 0.04))
    plan = RRTConnectPlanner(ur5).plan(replace(s, obstacles=(box,)))
    assert not plan.solved and plan.status == "goal in contact" and len(plan.waypoints) == 0


def test_blocked_split_refuses_moving_boxes(ur5):
    with pytest.raises(ScenarioError, match="static strategy"):
        blocked_split(ur5, cell_context(ur5, "ur5"), "dynamic3", 2, 0)
