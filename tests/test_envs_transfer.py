"""cara.envs observation frames (``EnvConfig.observation_frame``): real UR5 and Fetch models."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from envs_support import cell_scenario
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from cara.envs import EnvConfig, RewardConfig
from cara.envs.safe_reach import SafeReachEnv
from cara.errors import ConfigError
from cara.scenarios.human import CAPSULE_NAMES
from cara.scenarios.types import HumanMotion, Scenario
from cara.training.config import parse_config
from cara.training.run import make_env


def scenario(env: SafeReachEnv, goal, boxes=(), human=None) -> Scenario:
    """A scenario in ``env``'s cell; ``boxes``: ((center, half_size), ...), cell frame."""
    return cell_scenario(env.cell, goal, boxes, human=human, process_seed=3)


def env_for(robot: str, frame: str, **kw) -> SafeReachEnv:
    reward = RewardConfig(mode=kw.pop("mode", "sparse"))
    return SafeReachEnv(robot, config=EnvConfig(observation_frame=frame, reward=reward, **kw))


def test_unknown_frame_is_a_config_error_naming_the_choices():
    with pytest.raises(ConfigError) as exc:
        EnvConfig(observation_frame="world")
    msg = str(exc.value)
    assert "env.observation_frame" in msg and "'world'" in msg and "cell | base | tcp" in msg


def test_default_frame_is_the_cell_frame():
    env = SafeReachEnv("fetch", n_obstacles=0)
    assert env.config.observation_frame == "cell"
    origin, rot = env.frame_pose()
    np.testing.assert_array_equal(origin, 0.0)
    np.testing.assert_array_equal(rot, np.eye(3))
    obs, _ = env.reset(seed=0)
    tcp, _ = env._home_tcp()
    np.testing.assert_allclose(obs["achieved_goal"], tcp)
    np.testing.assert_allclose(obs["observation"][:3], tcp)


@pytest.mark.parametrize(
    ("robot", "frame", "kw"),
    [
        ("ur5", "tcp", {"n_obstacles": 1}),
        ("fetch", "base", {"n_obstacles": 3, "dynamic": True, "mode": "hran"}),
    ],
)
def test_frame_envs_pass_gymnasium_and_sb3_checks(robot, frame, kw):
    env = env_for(robot, frame, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gym_check_env(env, skip_render_check=True)
        sb3_check_env(env, warn=False)


def test_frame_axes_are_yaw_only_with_x_towards_the_goal_box():
    for robot in ("ur5", "fetch"):
        env = env_for(robot, "base", n_obstacles=0)
        origin, rot = env.frame_pose()
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(rot[:, 2], (0.0, 0.0, 1.0))
        mid = 0.5 * (np.asarray(env.cell.goal_lower) + np.asarray(env.cell.goal_upper))
        local = rot.T @ (mid - origin)
        assert local[0] > 0.3 and abs(local[1]) < 1e-9  # goal box straight ahead on +x
        tcp_env = env_for(robot, "tcp", n_obstacles=0)
        t_origin, t_rot = tcp_env.frame_pose()
        np.testing.assert_allclose(t_rot, rot)
        np.testing.assert_allclose(t_origin, tcp_env._home_tcp()[0])


def cell_to_frame(env: SafeReachEnv, cell_obs: dict) -> dict:
    """Expected frame observation from a cell-frame one (independent re-implementation)."""
    origin, rot = env.frame_pose()
    k = env.config.n_obstacles
    o = cell_obs["observation"]
    boxes = o[6 : 6 + 10 * k].reshape(k, 10)
    out_boxes = np.hstack(
        [
            (rot.T @ boxes[:, 0:3].T).T,
            (rot.T @ boxes[:, 3:6].T).T,
            (np.abs(rot.T) @ boxes[:, 6:9].T).T,
            boxes[:, 9:10],
        ]
    )
    rest = [rot.T @ (o[:3] - origin), rot.T @ o[3:6], out_boxes.reshape(-1)]
    if env.config.human:
        caps = o[6 + 10 * k :].reshape(-1, 11).copy()
        for lo in (0, 3, 7):
            caps[:, lo : lo + 3] = (rot.T @ caps[:, lo : lo + 3].T).T
        rest.append(caps.reshape(-1))
    return {
        "observation": np.concatenate(rest),
        "achieved_goal": rot.T @ (cell_obs["achieved_goal"] - origin),
        "desired_goal": rot.T @ (cell_obs["desired_goal"] - origin),
    }


@pytest.mark.parametrize("frame", ["tcp", "base"])
def test_frame_episode_is_the_cell_episode_moved_rigidly(frame):
    """Fetch (yaw ~0.55 deg): actions rotated into the cell give the same motion and rewards."""
    kw = {"n_obstacles": 2, "mode": "hra2"}
    env_f, env_c = env_for("fetch", frame, **kw), env_for("fetch", "cell", **kw)
    mid = 0.5 * (np.asarray(env_c.cell.goal_lower) + np.asarray(env_c.cell.goal_upper))
    sc = scenario(
        env_c, mid + (0.1, -0.1, 0.05), boxes=[(mid + (0.05, 0.0, 0.0), (0.04, 0.03, 0.05))]
    )
    of, _ = env_f.reset(seed=0, options={"scenario": sc})
    oc, _ = env_c.reset(seed=0, options={"scenario": sc})
    _, rot = env_f.frame_pose()
    assert abs(rot[1, 0]) > 1e-3  # a real rotation is exercised
    rng = np.random.default_rng(5)
    rewards_f, rewards_c, collided = [], [], False
    for step in range(30):
        exp = cell_to_frame(env_f, oc)
        for key in ("observation", "achieved_goal", "desired_goal"):
            np.testing.assert_allclose(of[key], exp[key], atol=1e-9, err_msg=f"{key} @ {step}")
        a = rng.uniform(-0.9, 0.9, 3)
        if step < 6:
            a = np.array([0.9, 0.0, -0.5])  # towards the box: a collision term is exercised
        of, rf, _, _, info_f = env_f.step(a)
        oc, rc, _, _, info_c = env_c.step(rot @ a)
        rewards_f.append(rf)
        rewards_c.append(rc)
        collided |= info_f["collided"]
        np.testing.assert_allclose(info_f["reward_components"], info_c["reward_components"])
        assert info_f["distance"] == pytest.approx(info_c["distance"], abs=1e-12)
    assert rewards_f == pytest.approx(rewards_c)
    assert collided


@pytest.mark.parametrize(("robot", "frame"), [("ur5", "tcp"), ("fetch", "tcp"), ("fetch", "base")])
def test_compute_reward_equals_step_reward_and_relabels(robot, frame):
    env = env_for(robot, frame, n_obstacles=1, mode="hra2")
    obs, _ = env.reset(seed=11)
    rng = np.random.default_rng(0)
    ach, des, infos, rewards, comps = [], [], [], [], []
    for _ in range(40):
        obs, r, _, _, info = env.step(rng.uniform(-1, 1, 3))
        ach.append(obs["achieved_goal"])
        des.append(obs["desired_goal"])
        infos.append(info)
        rewards.append(r)
        comps.append(info["reward_components"])
        r_one = env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
        assert r_one == pytest.approx(r)
    ach, des = np.array(ach), np.array(des)
    batch = env.compute_reward(ach, des, np.array(infos))
    np.testing.assert_allclose(batch, rewards)
    np.testing.assert_allclose(env.compute_reward_components(ach, des, np.array(infos)), comps)
    # HER relabelling: a future achieved goal as desired goal is a success (goal term 0).
    relabel = env.compute_reward_components(ach[:-1], ach[1:], np.array(infos[:-1]))
    moved = np.linalg.norm(ach[1:] - ach[:-1], axis=1)
    np.testing.assert_array_equal(relabel[:, 0] == 0.0, moved <= 0.05)
    np.testing.assert_array_equal(relabel[:, 1], np.array(comps)[:-1, 1])


def test_same_relative_configuration_same_observation_on_ur5_and_fetch():
    """Goal and obstacle offsets from the home TCP, in the frame: equal observations."""
    goal_offset = np.array([0.08, -0.1, -0.06])
    box_offset, half = np.array([0.0, 0.12, -0.02]), np.array([0.03, 0.03, 0.03])
    out = {}
    for robot in ("ur5", "fetch"):
        env = env_for(robot, "tcp", n_obstacles=1)
        origin, rot = env.frame_pose()
        sc = scenario(env, origin + rot @ goal_offset, boxes=[(origin + rot @ box_offset, half)])
        obs, _ = env.reset(seed=0, options={"scenario": sc})
        steps = [obs]
        for a in ([1.0, 0.0, 0.0], [0.0, -1.0, -0.5], [0.5, 0.5, 0.5]):
            steps.append(env.step(np.array(a))[0])
        out[robot] = steps
    reset_u, reset_f = out["ur5"][0], out["fetch"][0]
    for key in ("achieved_goal", "desired_goal"):
        np.testing.assert_allclose(reset_u[key], reset_f[key], atol=1e-9)
    np.testing.assert_allclose(reset_u["desired_goal"], goal_offset, atol=1e-9)
    np.testing.assert_allclose(reset_u["achieved_goal"], 0.0, atol=1e-9)
    # Positions exact; Fetch's half sizes are those of the box's bound in its slightly yawed
    # frame (sin 0.55 deg x 3 cm = 0.3 mm larger).
    pos = np.r_[0:9, 15]
    np.testing.assert_allclose(reset_u["observation"][pos], reset_f["observation"][pos], atol=1e-9)
    h_u, h_f = reset_u["observation"][12:15], reset_f["observation"][12:15]
    np.testing.assert_allclose(h_u, half, atol=1e-12)
    assert np.all(h_f >= half) and np.all(h_f - half < 5e-4)
    # The same actions move both TCPs the same way in the frame (IK to within 2 mm).
    for su, sf in zip(out["ur5"][1:], out["fetch"][1:], strict=True):
        np.testing.assert_allclose(su["achieved_goal"], sf["achieved_goal"], atol=2e-3)
        np.testing.assert_allclose(su["observation"][:9], sf["observation"][:9], atol=0.05)
    np.testing.assert_allclose(out["ur5"][1]["achieved_goal"], (0.05, 0.0, 0.0), atol=2e-3)


def test_person_capsules_are_rotated_into_the_frame():
    env_f = env_for("fetch", "base", n_obstacles=0, human=True)
    env_c = env_for("fetch", "cell", n_obstacles=0, human=True)
    cell = env_c.cell
    hand = 0.5 * (np.asarray(cell.goal_lower) + np.asarray(cell.goal_upper))
    root = np.asarray(cell.table.center) + (0.0, cell.table.half_size[1] + 0.35, 0.0)
    root[2] = 0.0
    motion = HumanMotion(
        kind="reach_into_zone",
        stature=1.75,
        times=np.array([0.0, 4.0]),
        root=np.array([root, root]),
        yaw=np.array([-np.pi / 2, -np.pi / 2]),
        lean=np.array([0.2, 0.2]),
        hand_target=np.array([hand, hand]),
    )
    sc = scenario(env_c, hand + (0.0, 0.0, 0.1), human=motion)
    of, _ = env_f.reset(seed=0, options={"scenario": sc})
    oc, _ = env_c.reset(seed=0, options={"scenario": sc})
    _, rot = env_f.frame_pose()
    for _ in range(5):
        feats = oc["observation"][6:].reshape(len(CAPSULE_NAMES), 11)
        assert feats[:, 10].all()  # every capsule present
        exp = cell_to_frame(env_f, oc)
        np.testing.assert_allclose(of["observation"], exp["observation"], atol=1e-9)
        of = env_f.step(np.array([0.2, 0.3, 0.0]))[0]
        oc = env_c.step(rot @ np.array([0.2, 0.3, 0.0]))[0]


def test_training_config_passes_the_frame_to_the_env():
    cfg = parse_config(
        {
            "name": "t",
            "env": {"robot": "fetch", "n_obstacles": 0, "observation_frame": "tcp"},
            "agent": {"algo": "her_td3"},
            "total_steps": 10,
        }
    )
    env = make_env(cfg, seed=0)
    assert env.config.observation_frame == "tcp"
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(obs["achieved_goal"], 0.0, atol=1e-9)
    assert parse_config({"name": "t", "agent": {"algo": "her_td3"}, "total_steps": 1}).env == (
        parse_config(
            {"name": "t", "env": {"observation_frame": "cell"}, "agent": {"algo": "her_td3"}}
            | {"total_steps": 1}
        ).env
    )
    with pytest.raises(ConfigError) as exc:
        parse_config(
            {"name": "t", "env": {"observation_frame": "world"}, "agent": {"algo": "her_td3"}}
            | {"total_steps": 1}
        )
    assert "env.observation_frame" in str(exc.value)
