"""No episode starts with an obstacle on the robot: the home-pose keep-out capsules.

Every property is checked against MuJoCo's own contact detection on the real robot models.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from envs_support import cell_scenario

from cara.envs.safe_reach import SafeReachEnv
from cara.scenarios.placement import capsules_enclosing_boxes, segment_point_distance
from cara.training.validation import validation_scenarios


def test_capsules_enclose_random_oriented_boxes():
    rng = np.random.default_rng(3)
    n = 40
    centers = rng.uniform(-1, 1, (n, 3))
    halves = rng.uniform(0.01, 0.4, (n, 3))
    rots = np.stack([np.linalg.qr(rng.standard_normal((3, 3)))[0] for _ in range(n)])
    seg, rad = capsules_enclosing_boxes(centers, rots, halves, margin=0.0)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    worst = 0.0
    for j in range(n):
        local = rng.uniform(-1, 1, (2000, 3))
        pts = np.concatenate([local, corners]) * halves[j]
        world = centers[j] + pts @ rots[j].T
        d = segment_point_distance(seg[j, 0], seg[j, 1], world)
        assert d.max() <= rad[j] + 1e-12
        # Tight: a box corner lies on the capsule's surface.
        worst = max(worst, rad[j] - d.max())
    assert worst < 1e-9
    seg2, rad2 = capsules_enclosing_boxes(centers, rots, halves, margin=0.05)
    np.testing.assert_allclose(rad2, rad + 0.05)
    np.testing.assert_allclose(seg2, seg)


@pytest.mark.parametrize("robot", ["fetch", "ur5", "panda"])
def test_home_keepout_encloses_every_robot_geom_vertex(robot):
    env = SafeReachEnv(robot=robot, n_obstacles=1)
    seg, rad = env.home_keepout(margin=0.0)
    m, d = env.sim.model, env.sim.data
    g = np.flatnonzero(env.sim.scene.robot_geom)
    assert len(seg) == len(g)
    # The home pose is where home_keepout put the kinematics; check mesh vertices in world.
    checked = 0
    for j, gid in enumerate(g):
        if m.geom_type[gid] != mujoco.mjtGeom.mjGEOM_MESH:
            continue
        mid = int(m.geom_dataid[gid])
        a, b = int(m.mesh_vertadr[mid]), int(m.mesh_vertnum[mid])
        verts = m.mesh_vert[a : a + b]
        world = d.geom_xpos[gid] + verts @ d.geom_xmat[gid].reshape(3, 3).T
        dist = segment_point_distance(seg[j, 0], seg[j, 1], world)
        assert dist.max() <= rad[j] + 1e-9
        checked += 1
    assert checked >= 5


def _touching_box(env):
    """A 3 cm box centred on a point of the robot's elbow-region collision mesh at home."""
    m, d = env.sim.model, env.sim.data
    g = [
        i
        for i in np.flatnonzero(env.sim.scene.robot_geom)
        if m.geom_type[i] == mujoco.mjtGeom.mjGEOM_MESH
    ]
    gid = g[len(g) // 2]
    return d.geom_xpos[gid].copy(), np.full(3, 0.03)


@pytest.mark.parametrize("robot", ["fetch", "ur5"])
def test_internal_sampler_never_starts_in_contact(robot):
    env = SafeReachEnv(robot=robot, n_obstacles=3)
    # The check itself can fail: a box on the arm is a contact at reset.
    env.reset(seed=0)
    center, half = _touching_box(env)
    sc = cell_scenario(env.cell, env.scenario.goal, [(center, half)])
    _, info = env.reset(options={"scenario": sc})
    assert info["contact"].any()
    n_obstacles = []
    for seed in range(300):
        _, info = env.reset(seed=seed)
        assert not info["contact"].any(), f"{robot} seed {seed} starts in contact"
        n_obstacles.append(len(env.scenario.obstacles))
    # The keep-out rejects tries but (almost) never leaves a slot empty.
    assert np.mean(n_obstacles) > 2.95


def test_fetch_validation_grid_never_starts_in_contact():
    env = SafeReachEnv(robot="fetch", n_obstacles=3)
    scenarios = validation_scenarios(env, "static3", None, seed=10000)
    assert len(scenarios) > 200
    for s in scenarios:
        assert len(s.obstacles) == 3
        _, info = env.reset(options={"scenario": s})
        assert not info["contact"].any(), f"validation scenario {s.index} starts in contact"
