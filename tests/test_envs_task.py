"""cara.envs.task.SafeReachTask: the reward, success and episode end of safe reaching (no engine)."""

from __future__ import annotations

import numpy as np
import pytest

from cara.envs import EnvConfig, RewardConfig
from cara.envs.config import FORCE_INDICATOR_CAP_N
from cara.envs.task import SafeReachTask
from cara.errors import ConfigError


def test_evaluate_caps_forces_and_scores_hand_computed_step():
    task = SafeReachTask(RewardConfig(mode="hran", alpha_goal=2.0, alpha_collision=3.0), 3)
    out = task.evaluate(np.zeros(3), np.array([0.0, 0.06, 0.0]), np.array([0.0, 1e17, 0.5]))
    np.testing.assert_array_equal(out.forces, [0.0, FORCE_INDICATOR_CAP_N, 0.5])
    assert out.max_force == FORCE_INDICATOR_CAP_N
    assert out.distance == pytest.approx(0.06) and not out.success and out.collided
    np.testing.assert_array_equal(out.components, [-2.0, 0.0, -3.0, -3.0])
    assert out.reward == -8.0
    near = task.evaluate(np.zeros(3), np.array([0.0, 0.05, 0.0]), np.zeros(3))
    assert near.success and not near.collided and near.reward == 0.0 and near.max_force == 0.0


def test_force_threshold_decides_collision():
    task = SafeReachTask(RewardConfig(force_threshold=1.0), 1)
    assert not task.evaluate(np.zeros(3), np.zeros(3), np.array([1.0])).collided
    assert task.evaluate(np.zeros(3), np.zeros(3), np.array([1.0 + 1e-9])).collided


@pytest.mark.parametrize(
    "rule,static,moving",
    [("dynamic", False, True), ("always", True, True), ("never", False, False)],
)
def test_terminates_only_at_safe_success_per_rule(rule, static, moving):
    task = SafeReachTask(RewardConfig(), 3, rule)
    assert task.terminates(True, False) is static
    assert task.terminates(True, True) is moving
    assert not task.terminates(False, True) and not task.terminates(False, False)


def test_from_config_counts_the_person_as_one_object():
    cfg = EnvConfig(n_obstacles=2, human=True, reward=RewardConfig(mode="hran"))
    task = SafeReachTask.from_config(cfg)
    assert (task.n_objects, task.n_components) == (3, 4)
    with pytest.raises(ConfigError, match="end_at_success"):
        SafeReachTask(RewardConfig(), 1, "sometimes")


def test_episode_state_starts_from_the_scenario_and_advances_its_boxes():
    from cara.envs import builtin_cell
    from cara.envs.state import EpisodeState
    from tests.envs_support import cell_scenario

    cell = builtin_cell("ur5")
    boxes = [((0.5, 0.2, 0.9), (0.03, 0.02, 0.04)), ((0.4, -0.2, 0.9), (0.02, 0.02, 0.02))]
    tcp, rot = np.array([0.5, 0.0, 1.0]), np.eye(3)
    static = EpisodeState.start(cell_scenario(cell, (0.5, 0, 1), boxes), 3, np.zeros(6), tcp, rot)
    np.testing.assert_array_equal(static.active, [True, True, False])
    np.testing.assert_array_equal(static.half, [[0.03, 0.02, 0.04], [0.02, 0.02, 0.02], [0.01] * 3])
    assert static.process is None and not static.moving and static.capsules() is None
    static.advance(0.04, track_capsules=True)
    assert (static.steps, static.time, static.caps_prev) == (1, 0.04, None)
    np.testing.assert_array_equal(static.center[0], [0.5, 0.2, 0.9])

    moving = cell_scenario(cell, (0.5, 0, 1), boxes, velocities=[(0.0, -0.1, 0.0), (0, 0, 0)])
    st = EpisodeState.start(moving, 3, np.zeros(6), tcp, rot)
    assert st.moving and st.tcp_prev is not st.tcp
    ref = moving.dynamic_process()
    for _ in range(5):
        st.advance(0.04, track_capsules=False)
        ref.step(0.04)
    np.testing.assert_array_equal(st.center[:2], ref.center)
    np.testing.assert_array_equal(st.velocity[:2], ref.velocity)
    assert st.steps == 5 and st.time == pytest.approx(0.2)
