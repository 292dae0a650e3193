"""Scenario sets from cara.scenarios run in the env built from the same layout (UR5 workbench).

The reach grid is a conservative ball (radius 1.0 m about the UR5 shoulder; the arm reaches
0.85 m), not cara.geometry.reach, so that these tests stay fast and independent of it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cara.envs import SafeReachEnv
from cara.envs.layout_cell import cell_from_layout
from cara.errors import ScenarioError
from cara.geometry.grid import GridSpec, VoxelGrid
from cara.hazards.zones import HazardZone
from cara.layout import load_layout
from cara.scenarios import context_from_layout, generate

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
SHOULDER = np.array([0.0, 0.0, 0.889])


def ball_reach(center, radius, voxel=0.04) -> VoxelGrid:
    spec = GridSpec.covering(center - radius - 0.1, center + radius + 0.1, voxel)
    c = spec.centers().reshape(*spec.shape, 3)
    return VoxelGrid(spec, np.linalg.norm(c - center, axis=-1) <= radius)


def zone_in(reach: VoxelGrid, zid: str, lo, hi) -> HazardZone:
    """The part of ``reach`` inside the box [lo, hi] as a hazard zone (impact, hands)."""
    pts = reach.spec.centers().reshape(*reach.spec.shape, 3)
    inside = np.all((pts >= np.asarray(lo)) & (pts <= np.asarray(hi)), axis=-1)
    grid = VoxelGrid(reach.spec, reach.occupancy & inside)
    b = grid.bounds()
    return HazardZone(
        id=zid,
        robot="ur5",
        type="impact",
        body_regions=("hands_fingers", "lower_arms_wrists"),
        areas=("operator_station",),
        grid=grid,
        volume_m3=grid.volume_m3,
        bounds=b,
        clamping_objects=(),
        min_gap_m=None,
        nearest_approach_m=0.0,
        height_range_m=(b[0][2], b[1][2]),
    )


def ur5_context():
    """(loaded layout, scenario context) of the bundled UR5 workbench with a 1 m ball reach
    about the shoulder and one hazard zone in the operator's side of it."""
    loaded = load_layout(UR5)
    reach = ball_reach(SHOULDER, 1.0)
    zone = zone_in(reach, "ur5-impact-1", [0.0, -0.8, 0.8], [1.2, -0.3, 1.4])
    return loaded, context_from_layout(loaded, reach, (zone,), robot="ur5")


@pytest.fixture(scope="module")
def ur5():
    loaded, ctx = ur5_context()
    return loaded, ctx, cell_from_layout(loaded, "ur5")


@pytest.fixture(scope="module")
def sets(ur5):
    _, ctx, _ = ur5
    return generate(ctx, "default", "train", 200, seed=4), generate(
        ctx, "dynamic3", "validation", None, seed=5
    )


def test_scenario_context_and_env_cell_agree(ur5, sets):
    loaded, ctx, cell = ur5
    train, val = sets
    np.testing.assert_array_equal(ctx.table_center, cell.table.center)
    np.testing.assert_array_equal(ctx.table_half_size, cell.table.half_size)
    np.testing.assert_array_equal(ctx.task_lower, cell.goal_lower)
    np.testing.assert_array_equal(ctx.task_upper, cell.goal_upper)
    for s in (train, val):
        assert s.layout_sha256 == cell.layout_sha256 == loaded.sha256
        # The default strategy's workspace is the cell's obstacle workspace.
        np.testing.assert_allclose(s.batch.workspace_lower, cell.workspace_lower)
        np.testing.assert_allclose(s.batch.workspace_upper, cell.workspace_upper)


def test_training_set_drives_the_env(ur5, sets):
    _, _, cell = ur5
    train, _ = sets
    env = SafeReachEnv(cell=cell, scenarios=train, n_obstacles=3)
    goals = train.batch.goal
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        sc = env.scenario
        # The goal is one of the set's, and the active obstacle slots are the scenario's boxes.
        assert np.any(np.all(goals == obs["desired_goal"], axis=1))
        feats = obs["observation"][6:].reshape(3, 10)
        assert feats[:, 9].sum() == len(sc.obstacles)
        for k, box in enumerate(sc.obstacles):
            np.testing.assert_allclose(feats[k, 0:3], box.center - obs["achieved_goal"])
            np.testing.assert_allclose(feats[k, 6:9], box.half_size)
        for _ in range(10):
            obs, _, _, _, info = env.step(env.action_space.sample())
            assert np.all(np.isfinite(obs["observation"]))


def _rollout(env, scenario, actions):
    obs, info = env.reset(options={"scenario": scenario})
    out = [(obs["observation"].copy(), info)]
    for a in actions:
        obs, r, _, _, info = env.step(a)
        out.append((obs["observation"].copy(), info | {"reward": r}))
    return out


def test_validation_rollouts_are_reproducible(ur5, sets):
    _, _, cell = ur5
    _, val = sets
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 3))
    runs = []
    for _ in range(2):
        env = SafeReachEnv(cell=cell, scenarios=val, n_obstacles=3)
        runs.append([_rollout(env, val[i], actions) for i in (0, 17, 333)])
    for ep_a, ep_b in zip(runs[0], runs[1], strict=True):
        for (oa, ia), (ob, ib) in zip(ep_a, ep_b, strict=True):
            np.testing.assert_array_equal(oa, ob)
            assert ia.keys() == ib.keys()
            for k in ia:
                np.testing.assert_array_equal(ia[k], ib[k])
    # Different scenarios do give different episodes (the comparison can fail).
    assert not np.array_equal(runs[0][0][-1][0], runs[0][1][-1][0])


def test_scenarios_of_another_cell_are_refused(ur5, sets, tmp_path):
    _, _, cell = ur5
    train, _ = sets
    # A set stamped with another layout's digest.
    other = type(train)(**{**train.__dict__, "layout_sha256": "0" * 64})
    with pytest.raises(ScenarioError, match="another layout"):
        SafeReachEnv(cell=cell, scenarios=other)
    # A scenario whose table is not this cell's table (made for the Panda cell).
    panda = load_layout(ROOT / "layouts" / "panda_cell.yaml")
    p_ctx = context_from_layout(panda, ball_reach(np.array([0.0, 0.0, 0.95]), 1.0))
    p_set = generate(p_ctx, "static3", "train", 5, seed=1)
    env = SafeReachEnv(cell=cell, n_obstacles=3)
    with pytest.raises(ScenarioError) as err:
        env.reset(options={"scenario": p_set[0]})
    msg = str(err.value)
    assert "scenario.table_center" in msg and "[0.6, 0.0, 0.4]" in msg and "another cell" in msg
    with pytest.raises(ScenarioError, match="another layout"):
        SafeReachEnv(cell=cell, scenarios=p_set)
