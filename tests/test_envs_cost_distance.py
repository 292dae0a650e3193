"""Cost signal, robot-obstacle distance, episodes that end at a safe success, replacements."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from envs_support import cell_scenario

from cara.envs import EnvConfig
from cara.envs.safe_reach import DISTANCE_CAP_M, SafeReachEnv
from cara.errors import ConfigError
from cara.scenarios import DynamicObstacleProcess
from cara.scenarios.types import DynamicsParams
from cara.training.validation import validation_scenarios
from cara.verify import StraightLinePolicy

STRAIGHT = StraightLinePolicy(0.05)


def _home_tcp(env):
    return env._home_tcp()[0]


def test_distance_is_signed_and_grows_with_the_gap():
    env = SafeReachEnv("ur5", n_obstacles=2)
    tcp = _home_tcp(env)
    goal = tcp + np.array([0.0, 0.2, -0.1])
    dists = []
    for gap in (0.15, 0.20, 0.25):
        sc = cell_scenario(env.cell, goal, [(tcp + [gap, 0.0, 0.0], [0.03, 0.03, 0.03])])
        _, info = env.reset(options={"scenario": sc})
        assert info["nearest_obstacle"] == 0 and info["cost"] == 0.0
        dists.append(info["min_obstacle_distance_m"])
    # A box moved along its face normal away from the arm: the gap grows by the move.
    np.testing.assert_allclose(np.diff(dists), 0.05, atol=1e-4)
    # Overlapping: negative, minus the penetration depth MuJoCo's contact reports.
    sc = cell_scenario(env.cell, goal, [(tcp, [0.03, 0.03, 0.03])])
    _, info = env.reset(options={"scenario": sc})
    assert info["collided"] and info["cost"] == 1.0
    assert info["min_obstacle_distance_m"] < 0
    assert abs(info["min_obstacle_distance_m"] + info["penetration_m"][0]) < 2e-3
    # Nothing in the scene: the cap, and no nearest object.
    _, info = env.reset(options={"scenario": cell_scenario(env.cell, goal)})
    assert info["min_obstacle_distance_m"] == DISTANCE_CAP_M and info["nearest_obstacle"] == -1


@pytest.mark.parametrize("robot", ["ur5", "fetch"])
def test_pruned_distance_equals_all_pairs_minimum(robot):
    env = SafeReachEnv(robot, n_obstacles=3)
    m, d, sc = env.sim.model, env.sim.data, env.sim.scene
    rng = np.random.default_rng(0)
    for s in validation_scenarios(env, "static3", 12, seed=0):
        env.reset(options={"scenario": s})
        for _ in range(5):
            _, _, _, _, info = env.step(rng.uniform(-1, 1, 3))
            per_box = [
                min(
                    mujoco.mj_geomDistance(m, d, int(g), int(sc.obstacle_geom[k]), 10.0, None)
                    for g in np.flatnonzero(sc.robot_geom)
                )
                for k in range(len(s.obstacles))
            ]
            want = min(min(per_box), DISTANCE_CAP_M)
            assert info["min_obstacle_distance_m"] == pytest.approx(want, abs=1e-9)
            near = int(np.argmin(per_box)) if min(per_box) < DISTANCE_CAP_M else -1
            assert info["nearest_obstacle"] == near


def _dynamic_scenario(env, goal, boxes, velocities):
    return cell_scenario(env.cell, goal, boxes, velocities)


def test_dynamic_episode_ends_at_first_safe_success_static_does_not():
    env = SafeReachEnv("ur5", n_obstacles=2, dynamic=True)
    tcp = _home_tcp(env)
    goal = tcp + np.array([0.12, 0.0, -0.10])
    far = [(env.cell.workspace_lower + 0.05, [0.02, 0.02, 0.02])]
    moving = _dynamic_scenario(env, goal, far, [[0.0, -0.1, 0.0]])
    obs, _ = env.reset(options={"scenario": moving})
    steps, term, trunc = 0, False, False
    while not (term or trunc):
        obs, _, term, trunc, info = env.step(STRAIGHT.predict(obs)[0])
        steps += 1
    assert info["is_success"] and info["safe_success"] and term and not trunc and steps < 20
    # The same goal among static boxes: the episode goes on to truncation.
    still = _dynamic_scenario(env, goal, far, None)
    obs, _ = env.reset(options={"scenario": still})
    terms = []
    for _ in range(100):
        obs, _, term, trunc, info = env.step(STRAIGHT.predict(obs)[0])
        terms.append(term)
    assert info["safe_success"] and trunc and not any(terms)
    # end_at_success="never": a dynamic episode runs to max_steps too.
    never = SafeReachEnv("ur5", config=EnvConfig(n_obstacles=2, end_at_success="never"))
    obs, _ = never.reset(options={"scenario": moving})
    n = 0
    while True:
        obs, _, term, trunc, info = never.step(STRAIGHT.predict(obs)[0])
        n += 1
        if term or trunc:
            break
    assert n == 100 and not term
    with pytest.raises(ConfigError, match="end_at_success"):
        EnvConfig(end_at_success="sometimes")


def test_goal_reached_after_a_collision_does_not_end_the_episode():
    env = SafeReachEnv("ur5", n_obstacles=2, dynamic=True)
    tcp = _home_tcp(env)
    goal = tcp + np.array([0.22, 0.0, -0.18])
    boxes = [
        (0.5 * (tcp + goal), [0.03, 0.03, 0.03]),  # static, on the straight path
        (env.cell.workspace_lower + 0.05, [0.02, 0.02, 0.02]),  # moving, far away
    ]
    sc = _dynamic_scenario(env, goal, boxes, [[0, 0, 0], [0.0, -0.1, 0.0]])
    obs, _ = env.reset(options={"scenario": sc})
    hit = reached = False
    for _ in range(100):
        obs, _, term, trunc, info = env.step(STRAIGHT.predict(obs)[0])
        hit |= info["collided"]
        reached |= info["is_success"] and hit
        assert not term
        if trunc:
            break
    assert hit and reached and not info["safe_success"]


def test_replacements_are_aimed_towards_the_goal_within_the_jitter_cone():
    params = DynamicsParams()
    goal = np.array([0.5, 0.0, 1.0])
    cos = []
    for seed in range(300):
        proc = DynamicObstacleProcess(
            center=[[0.5, 0.84, 1.0]],
            half_size=[[0.02, 0.02, 0.02]],
            velocity=[[0.0, 0.6, 0.0]],  # leaves the workspace within a few steps
            dynamic=[True],
            active=[True],
            goal=goal,
            workspace_lower=[-0.2, -0.85, 0.8],
            workspace_upper=[1.2, 0.85, 1.4],
            table_lower_xy=[0.0, -0.65],
            table_upper_xy=[1.0, 0.65],
            params=DynamicsParams(change_rate=0.0),
            seed=seed,
        )
        for _ in range(20):
            if proc.step(0.04)[0]:
                v, c = proc.velocity[0], proc.center[0]
                u = (goal - c) / np.linalg.norm(goal - c)
                cos.append(float(v @ u / np.linalg.norm(v)))
                break
    cos = np.array(cos)
    assert len(cos) == 300
    # Uniform on the 20 deg cap: cos uniform in [cos 20 deg, 1] (mean 0.970, sd 0.017).
    c20 = np.cos(params.direction_jitter)
    assert np.all(cos >= c20 - 1e-9)
    assert abs(cos.mean() - (1 + c20) / 2) < 0.005
    assert cos.min() < c20 + 0.01  # the whole cone is used, not the goal direction alone


def test_distance_counts_the_person_capsules():
    from test_envs_layout_scenarios import ur5_context

    from cara.scenarios import generate

    loaded, ctx = ur5_context()
    val = generate(ctx, "human", "validation", None, seed=3)
    env = SafeReachEnv.from_layout(loaded, scenarios=val, n_obstacles=3, human=True)
    m, d, sc = env.sim.model, env.sim.data, env.sim.scene
    person_nearest = 0
    for i in range(0, len(val), max(1, len(val) // 25)):
        _, info = env.reset(options={"scenario": val[i]})
        objects = [int(g) for g in sc.obstacle_geom[: len(val[i].obstacles)]]
        owner = list(range(len(objects)))
        objects += [int(g) for g in sc.human_geom]
        owner += [3] * len(sc.human_geom)
        pairs = [
            (mujoco.mj_geomDistance(m, d, int(r), o, 10.0, None), k)
            for r in np.flatnonzero(sc.robot_geom)
            for o, k in zip(objects, owner, strict=True)
        ]
        dist, k = min(pairs)
        assert info["min_obstacle_distance_m"] == pytest.approx(min(dist, DISTANCE_CAP_M), abs=1e-9)
        if dist < DISTANCE_CAP_M:
            assert info["nearest_obstacle"] == k
            person_nearest += k == 3
    assert person_nearest > 0
