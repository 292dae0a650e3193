"""Shared helper of the training tests: a real collision stored in cara's HER buffer."""

from __future__ import annotations

import numpy as np
from envs_support import cell_scenario
from stable_baselines3.common.vec_env import DummyVecEnv

from cara.envs import EnvConfig, RewardConfig
from cara.envs.safe_reach import SafeReachEnv
from cara.training.buffers import ComponentHerReplayBuffer
from cara.verify import StraightLinePolicy

STRAIGHT = StraightLinePolicy(0.05)


def straight_through_box(mode: str, alpha: float, **buf_kwargs):
    """``(env, buf, infos, goal)``: 100 straight-line steps of UR5 (2 box slots, reward
    ``mode`` with punish weight ``alpha``) to a goal 0.3 m from the home TCP through a 8 cm box
    on the path (box slot 0; slot 1 empty), stored in a :class:`ComponentHerReplayBuffer`
    (``buf_kwargs``: its options); ``infos``: the reset info, then one per step."""
    cfg = EnvConfig(n_obstacles=2, reward=RewardConfig(mode=mode, alpha_collision=alpha))
    env = SafeReachEnv(robot="ur5", config=cfg)
    env.reset(seed=0)
    tcp = env._home_tcp()[0]
    goal = tcp + np.array([0.0, 0.3, 0.0])
    scen = cell_scenario(env.cell, goal, [(tcp + [0.0, 0.15, 0.0], [0.04, 0.04, 0.04])])
    venv = DummyVecEnv([lambda: env])
    buf = ComponentHerReplayBuffer(
        1000, env.observation_space, env.action_space, env=venv, n_sampled_goal=4, **buf_kwargs
    )
    obs, info0 = env.reset(options={"scenario": scen})
    infos = [info0]
    for _ in range(100):
        act = STRAIGHT.predict(obs)[0]
        nxt, r, term, trunc, info = env.step(act)
        infos.append(info)
        buf.add(
            {k: v[None] for k, v in obs.items()},
            {k: v[None] for k, v in nxt.items()},
            act[None],
            np.array([r]),
            np.array([trunc]),
            [{**info, "TimeLimit.truncated": trunc}],
        )
        obs = nxt
    return env, buf, infos, goal
