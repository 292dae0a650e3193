"""One sampler with winnable scenarios: band shares, redraws, the env's own sampler."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_scenarios_support import ur5_context

from cara.envs.safe_reach import SafeReachEnv
from cara.envs.scenario_source import training_strategy
from cara.envs.winnable import WinnabilityCheck, winnable
from cara.scenarios import generate, load_scenarios, save_scenarios

SHARES = np.array([0.4, 0.4, 0.2])  # near, mid, far (the paper: 40 % near, 40 % mid, 20 % far)


def _static_band_shares(batch) -> tuple[np.ndarray, int]:
    band = batch.obstacle_band[batch.obstacle_active & ~batch.obstacle_dynamic]
    return np.bincount(band, minlength=3)[:3] / len(band), len(band)


class _NoBoxNearGoal:
    """A test check (the ``check`` protocol, no kinematics): a scenario passes when no static
    box centre lies within ``radius`` m of the goal. It rejects most near-band boxes."""

    description = "test: no static box centre within 0.08 m of the goal"

    def __init__(self, radius: float = 0.08) -> None:
        self.radius = radius

    def __call__(self, goals, centers, halves, mask):
        d = np.linalg.norm(centers - goals[:, None], axis=-1)
        return ~np.any(mask & (d < self.radius), axis=1)


def test_redraws_keep_the_band_drawn_once_per_obstacle(tmp_path):
    ctx, _, _ = ur5_context(tmp_path)
    check = _NoBoxNearGoal()
    plain = generate(ctx, "static3", "train", 2000, 5)
    checked = generate(dataclasses.replace(ctx, winnability=check), "static3", "train", 2000, 5)
    b = checked.batch
    static = b.obstacle_active & ~b.obstacle_dynamic
    assert check(b.goal, b.obstacle_center, b.obstacle_half_size, static).all()
    w = checked.winnability
    assert w.checked and w.obstacle_redraws > 500 and w.unresolved == 0
    # Near boxes are rejected far more often than others, yet the realised shares are the
    # drawn ones (n = 6000 boxes: one binomial standard deviation is about 0.6 points).
    shares, n_boxes = _static_band_shares(b)
    assert n_boxes == 3 * 2000
    np.testing.assert_allclose(shares, SHARES, atol=0.02)
    np.testing.assert_allclose(shares, _static_band_shares(plain.batch)[0], atol=0.02)
    # The header records the redraws; a file without the check says it was not checked.
    back = load_scenarios(save_scenarios(checked, tmp_path / "c.npz"))
    assert back.winnability == w and back.winnability.redraws == w.redraws
    assert load_scenarios(save_scenarios(plain, tmp_path / "p.npz")).winnability.checked is False


@pytest.mark.parametrize("robot", ["ur5", "fetch"])
def test_env_sampler_is_cara_scenarios_with_winnable_shares(robot):
    env = SafeReachEnv(robot=robot)
    ctx = env.scenario_context()
    n = 1000
    s = generate(ctx, training_strategy(env.config), "train", n, 0)
    shares, n_boxes = _static_band_shares(s.batch)
    # 3 boxes per scenario, all placed; 40/40/20 within 2.5 points (3000 boxes: one binomial
    # standard deviation is about 0.9 points; benchmarks/bench_sampler.py measures 10,000).
    assert n_boxes == 3 * n
    np.testing.assert_allclose(shares, SHARES, atol=0.025)
    assert s.winnability.checked and s.winnability.unresolved == 0
    # An independent check (a fresh model) finds every scenario winnable.
    again = WinnabilityCheck(env.cell)
    b = s.batch
    static = b.obstacle_active & ~b.obstacle_dynamic
    assert again(b.goal, b.obstacle_center, b.obstacle_half_size, static).all()
    half = b.obstacle_half_size[static]
    assert half.min() >= 0.02 - 1e-12 and half.max() <= 0.05 + 1e-12  # cara.scenarios sizes


def test_env_resets_draw_winnable_seeded_cara_scenarios():
    env = SafeReachEnv(robot="ur5", n_obstacles=3, dynamic=False)
    env.reset(seed=11)
    first = env.scenario
    scen = [first]
    for _ in range(20):
        env.reset()
        scen.append(env.scenario)
    assert all(len(s.obstacles) == 3 for s in scen)
    assert {o.band for s in scen for o in s.obstacles} <= {"near", "mid", "far"}
    assert winnable(env, scen).ok.all()
    env.reset(seed=11)
    assert np.array_equal(env.scenario.goal, first.goal)
    dyn = SafeReachEnv(robot="ur5", n_obstacles=2, dynamic=True)
    dyn.reset(seed=0)
    assert len(dyn.scenario.obstacles) == 2
    assert all(o.dynamic and o.band == "border" for o in dyn.scenario.obstacles)


def test_validation_grid_drops_unreachable_goals_and_is_winnable():
    from cara.training.validation import validation_scenarios

    env = SafeReachEnv(robot="fetch")
    full = generate(env.scenario_context(), "static3", "validation", None, 0)
    assert full.winnability.dropped_goals > 0  # Fetch's goal box has goals its IK cannot reach
    assert winnable(env, list(full)).ok.all()
    assert len(validation_scenarios(env, "static3", None, seed=0)) == len(full)
