"""SB3's HER replay buffer relabels goals with SafeReachEnv.compute_reward, unchanged."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import DDPG, HerReplayBuffer

from cara.envs.safe_reach import SafeReachEnv
from cara.errors import ConfigError
from cara.training.run import quiet_logger


def make_ddpg(env, copy_info_dict: bool) -> DDPG:
    model = DDPG(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={
            "n_sampled_goal": 4,
            "goal_selection_strategy": "future",
            "copy_info_dict": copy_info_dict,
        },
        learning_starts=250,
        batch_size=64,
        policy_kwargs={"net_arch": [32, 32]},
        seed=0,
        device="cpu",
    )
    model.set_logger(quiet_logger())  # no empty /tmp/SB3-<date> folder per learn()
    return model


def test_her_without_infos_is_refused_not_silently_collision_free():
    # SB3's default (copy_info_dict=False) hands compute_reward empty dicts: the collision
    # term would be lost, so the env raises and says how to fix it.
    env = SafeReachEnv("ur5", n_obstacles=1)
    with pytest.raises(ConfigError, match="copy_info_dict"):
        make_ddpg(env, copy_info_dict=False).learn(total_timesteps=260)


def test_her_relabelled_rewards_keep_collision_terms():
    env = SafeReachEnv("ur5", n_obstacles=3, reward_mode="sparse")
    model = make_ddpg(env, copy_info_dict=True)
    model.learn(total_timesteps=300)
    buf = model.replay_buffer
    n = buf.pos if not buf.full else buf.buffer_size
    infos = buf.infos[:n, 0]
    collided = np.array([i["collided"] for i in infos])
    sample = buf.sample(256)
    rewards = sample.rewards.reshape(-1).numpy()
    # Every relabelled reward is a legal sparse reward (-a1 [miss] - a2 [hit]).
    assert set(np.unique(rewards)).issubset({0.0, -1.0, -2.0})
    # Recompute on the stored transitions with swapped goals: the collision term survives.
    ach = buf.next_observations["achieved_goal"][:n, 0]
    r = env.compute_reward(ach, ach, infos)
    np.testing.assert_array_equal(r, np.where(collided, -1.0, 0.0))
