"""The ensemble critic (one batched network) computes what the separate SB3 networks compute."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.vec_env import DummyVecEnv
from torch import nn

from cara.training.buffers import ComponentHerReplayBuffer
from cara.training.config import parse_config
from cara.training.ensemble import EnsembleMLP
from cara.training.hra import HRA, HRAMultiInputPolicy
from cara.training.run import make_env, quiet_logger


def _nets(n: int, dims_in: int, arch: list[int], out: int) -> list[nn.Sequential]:
    th.manual_seed(3)
    return [nn.Sequential(*create_mlp(dims_in, out, arch, nn.ReLU)) for _ in range(n)]


@pytest.mark.parametrize("n, out", [(1, 1), (2, 1), (2, 4)])
def test_ensemble_matches_separate_networks_values_and_gradients(n, out):
    nets = _nets(n, 11, [64, 48], out)
    ens = EnsembleMLP.from_sequentials(nets)
    x = th.randn(37, 11)
    w = th.randn(n, 37, out)  # a loss that weights every output differently
    q_sep = th.stack([net(x) for net in nets])
    q_ens = ens(x)
    assert q_ens.shape == (n, 37, out)
    th.testing.assert_close(q_ens, q_sep, rtol=1e-6, atol=1e-6)
    (q_sep * w).sum().backward()
    (q_ens * w).sum().backward()
    for layer in range(3):
        for m, net in enumerate(nets):
            th.testing.assert_close(
                ens.weights[layer].grad[m].T, net[2 * layer].weight.grad, rtol=1e-6, atol=1e-6
            )
            th.testing.assert_close(
                ens.biases[layer].grad[m, 0], net[2 * layer].bias.grad, rtol=1e-6, atol=1e-6
            )
    # A member slice is that member alone; member_state round-trips into a Sequential.
    th.testing.assert_close(ens(x, slice(1, 2))[0] if n > 1 else ens(x)[0], q_sep[-1])
    again = _nets(1, 11, [64, 48], out)[0]
    again.load_state_dict(ens.member_state(n - 1))
    th.testing.assert_close(again(x), q_sep[-1], rtol=0, atol=0)


def _model(venv, ensemble: bool, n_heads: int = 1, fused: bool = False, starts: int = 100) -> HRA:
    m = HRA(
        HRAMultiInputPolicy,
        venv,
        replay_buffer_class=ComponentHerReplayBuffer,
        replay_buffer_kwargs=dict(n_sampled_goal=4),
        learning_starts=starts,
        buffer_size=1000,
        batch_size=64,
        policy_kwargs=dict(
            net_arch=[32, 32],
            n_heads=n_heads,
            n_critics=2,
            ensemble_critic=ensemble,
            optimizer_kwargs=dict(fused=fused),
        ),
        seed=0,
        device="cpu",
    )
    m.set_logger(quiet_logger())
    return m


@pytest.fixture(scope="module")
def filled():
    """A real UR5 env (2 obstacles, sparse reward) and a buffer of 300 random-action steps."""
    cfg = parse_config(
        {
            "name": "t",
            "env": {"robot": "ur5", "n_obstacles": 2},
            "agent": {"algo": "her_td3"},
            "total_steps": 300,
        }
    )
    venv = DummyVecEnv([lambda: make_env(cfg)])
    m = _model(venv, ensemble=False, starts=1000)  # collect only, no updates
    m.learn(300)
    return venv, m.replay_buffer


def test_ensemble_critic_same_init_and_q_as_separate(filled):
    venv, buf = filled
    sep, ens = _model(venv, False), _model(venv, True)
    assert not any(k.startswith("critic.qf") for k in ens.policy.state_dict())
    obs = {k: th.as_tensor(v[:50, 0]) for k, v in buf.observations.items()}
    act = th.as_tensor(buf.actions[:50, 0])
    q_sep, q_ens = sep.critic(obs, act), ens.critic(obs, act)
    assert len(q_ens) == 2
    for a, b in zip(q_sep, q_ens, strict=True):
        th.testing.assert_close(b, a, rtol=1e-6, atol=1e-6)
    th.testing.assert_close(ens.critic.q1_forward(obs, act), q_sep[0], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("fused", [False, True])
def test_hra_update_matches_sb3_td3_update(filled, fused):
    """Five TD3 updates from the same samples and noise: cara's update on the ensemble critic
    against SB3's own TD3.train on separate networks -> the same critic and actor."""
    venv, buf = filled
    ref, new = _model(venv, False, fused=fused), _model(venv, True, fused=fused)
    for m in (ref, new):
        m.replay_buffer = buf
    for fn, m in ((TD3.train, ref), (HRA.train, new)):
        np.random.seed(7)
        th.manual_seed(7)
        fn(m, 5, 64)
    obs = {k: th.as_tensor(v[:80, 0]) for k, v in buf.observations.items()}
    act = th.as_tensor(buf.actions[:80, 0])
    with th.no_grad():
        for a, b in zip(ref.critic(obs, act), new.critic(obs, act), strict=True):
            th.testing.assert_close(b, a, rtol=1e-5, atol=1e-6)
        th.testing.assert_close(new.actor(obs), ref.actor(obs), rtol=1e-5, atol=1e-6)
        for a, b in zip(ref.critic_target(obs, act), new.critic_target(obs, act), strict=True):
            th.testing.assert_close(b, a, rtol=1e-5, atol=1e-6)
    # The update moved the networks (a no-op would also "match").
    fresh = _model(venv, False, fused=fused)
    with th.no_grad():
        assert (fresh.critic(obs, act)[0] - ref.critic(obs, act)[0]).abs().max() > 1e-3


def test_ensemble_model_saves_and_loads(filled, tmp_path):
    venv, buf = filled
    m = _model(venv, True, n_heads=1)
    m.save(tmp_path / "m.zip")
    back = HRA.load(tmp_path / "m.zip", env=venv, device="cpu")
    assert back.critic.ensemble is not None
    obs = {k: th.as_tensor(v[:10, 0]) for k, v in buf.observations.items()}
    act = th.as_tensor(buf.actions[:10, 0])
    th.testing.assert_close(back.critic(obs, act)[1], m.critic(obs, act)[1], rtol=0, atol=0)
