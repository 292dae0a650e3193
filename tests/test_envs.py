"""cara.envs: real MuJoCo models (example-robot-data UR5/Panda, gymnasium-robotics Fetch)."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from envs_support import cell_scenario
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import cara.envs  # noqa: F401  (registers the ids)
from cara.envs import ENV_IDS, EnvConfig, RewardConfig
from cara.envs.safe_reach import SafeReachEnv
from cara.errors import ConfigError, ScenarioError
from cara.scenarios.types import Scenario
from cara.verify import StraightLinePolicy


def make_scenario(env: SafeReachEnv, goal, boxes=(), velocities=None) -> Scenario:
    """A scenario in ``env``'s cell; ``boxes``: ((center, half_size), ...)."""
    return cell_scenario(env.cell, goal, boxes, velocities)


#: Scripted controller: straight line to the goal at full speed (0.05 m per unit action).
STRAIGHT = StraightLinePolicy(0.05)


def home_tcp(env: SafeReachEnv) -> np.ndarray:
    tcp, _ = env._home_tcp()
    return tcp


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n_obstacles": 3, "dynamic": False, "reward_mode": "sparse"},
        {"n_obstacles": 3, "dynamic": True, "reward_mode": "hran"},
        {"n_obstacles": 1, "dynamic": True, "reward_mode": "hra2"},
    ],
)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(kwargs):
    env = gym.make("cara/UR5SafeReach-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Rendering is checked in test_render_rgb_array_with_egl (it needs MUJOCO_GL set
        # before mujoco is imported).
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)


def test_registered_ids_build_each_robot():
    dims = {}
    for env_id in ("cara/UR5SafeReach-v0", "cara/PandaSafeReach-v0", "cara/FetchSafeReach-v0"):
        env = gym.make(env_id, n_obstacles=2)
        obs, info = env.reset(seed=3)
        assert env.unwrapped.cell.robot.name == ENV_IDS[env_id]
        assert obs["observation"].shape == (6 + 10 * 2,)
        assert env.observation_space.contains(obs)
        dims[env_id] = env.unwrapped.sim.scene.arm_qpos.size
    assert dims == {
        "cara/UR5SafeReach-v0": 6,
        "cara/PandaSafeReach-v0": 7,
        "cara/FetchSafeReach-v0": 7,
    }


def rollout(env, seed: int, n: int = 60):
    obs, _ = env.reset(seed=seed)
    act_rng = np.random.default_rng(seed)
    out = [obs["observation"].copy()]
    rewards, forces = [], []
    for _ in range(n):
        obs, r, _, _, info = env.step(act_rng.uniform(-1, 1, 3).astype(np.float32))
        out.append(obs["observation"].copy())
        rewards.append(r)
        forces.append(info["obstacle_forces"].copy())
    return np.array(out), np.array(rewards), np.array(forces)


def test_same_seed_gives_identical_rollouts_and_other_seed_differs():
    a = rollout(SafeReachEnv("ur5", n_obstacles=3, dynamic=True), seed=11)
    b = rollout(SafeReachEnv("ur5", n_obstacles=3, dynamic=True), seed=11)
    c = rollout(SafeReachEnv("ur5", n_obstacles=3, dynamic=True), seed=12)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a[0][0], c[0][0])
    # The dynamic obstacles really move: relative positions change beyond the TCP motion.
    assert np.abs(np.diff(a[0][:, 12:15], axis=0) + np.diff(a[0][:, 0:3], axis=0)).max() > 0.0


@pytest.mark.parametrize("robot", ["ur5", "panda", "fetch"])
def test_scripted_controller_reaches_goals_in_empty_scene(robot):
    env = SafeReachEnv(robot, n_obstacles=0)
    rng = np.random.default_rng(0)
    cell = env.cell
    rot0 = env._home_tcp()[1]
    for _ in range(4):
        goal = rng.uniform(cell.goal_lower, cell.goal_upper)
        obs, info = env.reset(seed=1, options={"scenario": make_scenario(env, goal)})
        np.testing.assert_array_equal(obs["desired_goal"], goal)
        steps = 0
        while steps < 100 and not (steps and info["distance"] < 0.005):
            obs, r, term, trunc, info = env.step(STRAIGHT.predict(obs)[0])
            steps += 1
        assert info["is_success"], (robot, goal, info["distance"])
        assert info["distance"] < 0.005
        assert r == 0.0 and info["cost"] == 0.0 and not term
        assert steps <= 30
        # The fixed orientation is held: the TCP frame stays within 10 degrees of home.
        rot = env.sim.data.site_xmat[env.sim.scene.ee_site].reshape(3, 3)
        angle = np.arccos(np.clip((np.trace(rot0.T @ rot) - 1) / 2, -1, 1))
        assert angle < np.deg2rad(10), (robot, np.rad2deg(angle))
        # Joint limits respected.
        q = env.sim.data.qpos[env.sim.scene.arm_qpos]
        assert np.all(q >= env.sim.scene.lower - 1e-12) and np.all(q <= env.sim.scene.upper + 1e-12)


def blocked_scenario(env, offset=(0.0, 0.0, 0.0)):
    start = home_tcp(env)
    goal = start + np.array([0.22, 0.0, -0.18])
    box = 0.5 * (start + goal) + np.asarray(offset)
    return make_scenario(env, goal, boxes=[(box, (0.04, 0.04, 0.04))])


@pytest.mark.parametrize("robot", ["ur5", "panda", "fetch"])
def test_scripted_run_into_obstacle_registers_contact(robot):
    env = SafeReachEnv(robot, n_obstacles=2, reward_mode="hran")
    sc = blocked_scenario(env, offset=(0, 0, 0))
    obs, info = env.reset(seed=0, options={"scenario": sc})
    hit = None
    for _ in range(30):
        obs, r, _, _, info = env.step(STRAIGHT.predict(obs)[0])
        if info["collided"]:
            hit = info
            break
    assert hit is not None, robot
    assert hit["max_contact_force"] > 0.0 and hit["cost"] == 1.0
    assert hit["obstacle_forces"][0] > 0.0 and hit["obstacle_forces"][1] == 0.0
    # HRA-n: goal, obstacle 0, obstacle 1 (the empty slot never collides).
    np.testing.assert_array_equal(hit["reward_components"], [-1.0, -1.0, 0.0])
    assert r == -2.0


def test_same_path_without_obstacle_has_no_contact():
    env = SafeReachEnv("ur5", n_obstacles=1)
    sc = blocked_scenario(env, offset=(0, 0.4, 0))  # box moved 0.4 m aside
    obs, info = env.reset(seed=0, options={"scenario": sc})
    for _ in range(30):
        obs, r, _, _, info = env.step(STRAIGHT.predict(obs)[0])
        assert not info["collided"] and info["max_contact_force"] == 0.0
    assert info["is_success"]


def collision_transitions(mode: str):
    env = SafeReachEnv("ur5", n_obstacles=2, reward_mode=mode)
    sc = blocked_scenario(env, offset=(0, 0, 0))
    obs, _ = env.reset(seed=0, options={"scenario": sc})
    ach, des, infos, rewards = [], [], [], []
    for _ in range(40):
        obs, r, _, _, info = env.step(STRAIGHT.predict(obs)[0])
        ach.append(obs["achieved_goal"])
        des.append(obs["desired_goal"])
        infos.append(info)
        rewards.append(r)
    return env, np.array(ach), np.array(des), np.array(infos, dtype=object), np.array(rewards)


@pytest.mark.parametrize("mode", ["sparse", "hra2", "hran"])
def test_compute_reward_matches_step_reward_and_keeps_collision_on_goal_swap(mode):
    env, ach, des, infos, rewards = collision_transitions(mode)
    collided = np.array([i["collided"] for i in infos])
    assert collided.any() and not collided.all()
    # Vectorised, with infos as SB3's HER passes them (object array of dicts).
    np.testing.assert_array_equal(env.compute_reward(ach, des, infos), rewards)
    # One transition with a dict.
    assert env.compute_reward(ach[0], des[0], infos[0]) == rewards[0]
    comps = env.compute_reward_components(ach, des, infos)
    assert comps.shape == (len(rewards), env.n_components)
    np.testing.assert_array_equal(comps.sum(axis=1), rewards)
    # HER relabelling: desired := achieved. The goal term vanishes, the collision term stays.
    swapped = env.compute_reward(ach, ach.copy(), infos)
    np.testing.assert_array_equal(swapped, np.where(collided, -1.0, 0.0))
    # A goal far away: goal term -1 everywhere, collision term unchanged.
    far = env.compute_reward(ach, ach + 1.0, infos)
    np.testing.assert_array_equal(far, np.where(collided, -2.0, -1.0))


def test_reward_weights_and_threshold_are_used():
    cfg = EnvConfig(
        n_obstacles=2,
        reward=RewardConfig(
            mode="hra2", alpha_goal=0.5, alpha_collision=3.0, distance_threshold=0.02
        ),
    )
    env = SafeReachEnv("ur5", config=cfg)
    info = {"obstacle_forces": np.array([0.0, 2.5])}
    a = np.zeros((3, 3))
    d = np.array([[0.0, 0.0, 0.019], [0.0, 0.0, 0.021], [0.0, 0.0, 0.5]])
    np.testing.assert_array_equal(
        env.compute_reward_components(a, d, info), [[0.0, -3.0], [-0.5, -3.0], [-0.5, -3.0]]
    )


def test_pickle_round_trip_continues_identically():
    env = SafeReachEnv("ur5", n_obstacles=3, dynamic=True)
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(10):
        env.step(rng.uniform(-1, 1, 3))
    blob = pickle.dumps(env)
    # In-memory round trip, as SubprocVecEnv does (cara never pickles its files).
    clone = pickle.loads(blob)  # noqa: S301
    assert clone._sim is None  # the MuJoCo model is rebuilt lazily in the worker
    actions = rng.uniform(-1, 1, (20, 3))
    for a in actions:
        o1, r1, _, t1, i1 = env.step(a)
        o2, r2, _, t2, i2 = clone.step(a)
        np.testing.assert_array_equal(o1["observation"], o2["observation"])
        assert (r1, t1) == (r2, t2)
        np.testing.assert_array_equal(i1["obstacle_forces"], i2["obstacle_forces"])
    fresh = pickle.loads(pickle.dumps(SafeReachEnv("panda")))  # noqa: S301
    obs, _ = fresh.reset(seed=0)
    assert fresh.observation_space.contains(obs)


def test_episode_truncates_at_100_steps():
    env = SafeReachEnv("ur5", n_obstacles=1)
    env.reset(seed=0)
    flags = [env.step(np.zeros(3))[3] for _ in range(100)]
    assert flags == [False] * 99 + [True]


def test_bad_input_raises_cara_errors():
    with pytest.raises(ConfigError, match="reward.mode.*'dense'"):
        SafeReachEnv("ur5", reward_mode="dense")
    with pytest.raises(ConfigError, match="env.step_size"):
        EnvConfig(step_size=-0.1)
    env = SafeReachEnv("ur5", n_obstacles=1)
    two = make_scenario(env, env.cell.goal_lower + 0.05, boxes=[((0.5, 0.3, 1.0), (0.03,) * 3)] * 2)
    with pytest.raises(ScenarioError, match="n_obstacles = 1"):
        env.reset(options={"scenario": two})
    with pytest.raises(ConfigError, match="obstacle_forces"):
        env.compute_reward(np.zeros(3), np.zeros(3), {"is_success": True})
    from cara.errors import ModelLoadError

    with pytest.raises(ModelLoadError, match="'kuka'.*ur5"):
        SafeReachEnv("kuka")
