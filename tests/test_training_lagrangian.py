"""Issue #18 item 1: the Lagrangian agent (cost critic, learned multiplier), the potential-based
distance shaping, the blocked-scenario training mix, HRA heads with them, and no /tmp/SB3-*."""

from __future__ import annotations

import tempfile

import numpy as np
import pytest
import torch as th
from envs_support import cell_scenario
from stable_baselines3.common.vec_env import DummyVecEnv
from training_support import straight_through_box

from cara.errors import ConfigError
from cara.planning.blocked import straight_line_blocked
from cara.training.config import parse_config
from cara.training.curriculum import ScenarioMix, training_mix
from cara.training.run import make_env, make_model, train
from cara.training.shaping import head_weights, potential, shaping_term
from cara.verify import StraightLinePolicy

STRAIGHT = StraightLinePolicy(0.05)


@pytest.fixture(autouse=True)
def one_torch_thread():
    """As train() does: torch's default pool thrashes the shared cores (20 ms per small matmul)."""
    before = th.get_num_threads()
    th.set_num_threads(1)
    yield
    th.set_num_threads(before)


def _cfg(algo="her_td3", mode="sparse", lagrangian=None, shaping=None, **top) -> dict:
    agent = {
        "algo": algo,
        "net_arch": [32, 32],
        "hyperparameters": {"learning_starts": 200, "batch_size": 64},
    }
    if algo == "hra":
        agent["base"] = "td3"
    if lagrangian is not None:
        agent["lagrangian"] = lagrangian
    if shaping is not None:
        agent["shaping"] = shaping
    cfg = {
        "name": "t",
        "env": {"robot": "ur5", "n_obstacles": 2, "reward": {"mode": mode}},
        "agent": agent,
        "total_steps": 600,
        "epoch_steps": 600,
        "validation": {"episodes": 2, "batch": 2},
    }
    cfg.update(top)
    return cfg


def _fixed_scenario_model(cfg_dict, boxes_at_home):
    """A model on UR5 envs whose only training scenario has either a big box around the home
    TCP (every step in contact: episode cost ~100) or no box at all (cost 0)."""
    cfg = parse_config(cfg_dict)
    probe = make_env(cfg)
    probe.reset(seed=0)
    tcp = probe._home_tcp()[0]
    boxes = [(tcp, [0.2, 0.2, 0.2])] if boxes_at_home else []
    scen = cell_scenario(probe.cell, tcp + [0.0, 0.25, -0.05], boxes)
    venv = DummyVecEnv([lambda: make_env(cfg, scenarios=[scen]) for _ in range(2)])
    return make_model(cfg, venv), venv


@pytest.mark.parametrize("case", ["above", "below"])
def test_multiplier_follows_measured_episode_cost_in_real_training(case):
    above = case == "above"
    lag = {"cost_limit": 5.0, "lr": 0.01, "init": 0.0 if above else 3.0}
    model, venv = _fixed_scenario_model(_cfg(lagrangian=lag), boxes_at_home=above)
    calls = []
    objective = model.actor_objective

    def spy(q):
        calls.append((q.detach().clone(), model.lagrangian.value))
        return objective(q)

    model.actor_objective = spy
    model.learn(600)
    hist = model.lagrangian.history
    assert len(hist) >= 2  # episodes ended after learning_starts, multiplier updated
    lam = lag["init"]
    for _, jc, after in hist:  # exactly projected dual ascent on the measured episode cost
        assert (jc > lag["cost_limit"]) == above
        lam = min(max(lam + lag["lr"] * (jc - lag["cost_limit"]), 0.0), 100.0)
        assert after == pytest.approx(lam, abs=1e-12)
    values = [lag["init"]] + [h[2] for h in hist]
    steps = np.diff(values)
    assert (np.all(steps > 0) and values[-1] > lag["init"]) if above else np.all(steps < 0)
    # The actor loss is -mean(Q_reward - lambda Q_cost): the cost head (last) enters weighted.
    assert calls, "the actor update did not go through actor_objective"
    q, lam_used = calls[-1]
    want = q[:, 0] - lam_used * q[:, 1]
    th.testing.assert_close(objective(q), want)
    assert model.critic.n_heads == 2 and model.replay_buffer.cost
    # The cost critic learned the cost: positive where every step collides, ~0 where none does.
    buf = model.replay_buffer
    obs = {k: th.as_tensor(v[:200, 0]) for k, v in buf.observations.items()}
    with th.no_grad():
        q_cost = model.critic.q1_forward(obs, th.as_tensor(buf.actions[:200, 0]))[:, -1]
    assert (float(q_cost.mean()) > 1.0) if above else (abs(float(q_cost.mean())) < 0.5)
    venv.close()


def test_shaping_is_potential_based_on_the_env_distance_and_survives_relabelling():
    w, d0, gamma = 0.5, 0.1, 0.95
    heads = head_weights("hran", 3).tolist()
    assert heads == [0.0, 0.5, 0.5]
    sh = dict(weight=w, distance_m=d0, gamma=gamma, heads=heads)
    env, buf, infos, _ = straight_through_box("hran", 2.0, shaping=sh, cost=True)
    d = np.array([i["min_obstacle_distance_m"] for i in infos])  # d(s_0) .. d(s_100)
    prev = np.array([i["prev_min_obstacle_distance_m"] for i in infos[1:]])
    np.testing.assert_array_equal(prev, d[:-1])  # the env reports the previous state's distance
    assert d.min() < 0 < d.max() and (d < d0).sum() >= 3  # approach, contact and departure
    # Hand-computed potential: Phi = -w max(0, 1 - d/d0).
    assert potential(0.05, w, d0) == pytest.approx(-0.25)
    assert potential(0.2, w, d0) == 0.0 and potential(-0.05, w, d0) == pytest.approx(-0.75)
    f = gamma * potential(d[1:], w, d0) - potential(d[:-1], w, d0)
    # Telescoping: sum gamma^t F_t = gamma^T Phi(s_T) - Phi(s_0) (no termination here).
    disc = gamma ** np.arange(100)
    assert float(disc @ f) == pytest.approx(
        gamma**100 * potential(d[-1], w, d0) - potential(d[0], w, d0), abs=1e-9
    )
    np.testing.assert_allclose(
        shaping_term(d[:-1], d[1:], np.zeros(100), gamma, w, d0), f, rtol=0, atol=1e-12
    )
    # At termination Phi(s') = 0.
    assert shaping_term(0.05, 0.01, 1.0, gamma, w, d0) == pytest.approx(0.25)
    idx = np.arange(100)
    hit = np.array([i["obstacle_forces"][0] > 0 for i in infos[1:]])
    for samples in (
        buf._get_virtual_samples(idx, np.zeros(100, dtype=int)),
        buf._get_real_samples(idx, np.zeros(100, dtype=int)),
    ):
        r = samples.rewards.numpy()
        assert r.shape == (100, 4)  # goal, box 0, box 1, cost
        achieved = samples.next_observations["achieved_goal"].numpy()
        goal = samples.observations["desired_goal"].numpy()
        miss = np.linalg.norm(achieved - goal, axis=1) > 0.05
        np.testing.assert_allclose(r[:, 0], np.where(miss, -1.0, 0.0), atol=1e-6)
        np.testing.assert_allclose(r[:, 1], np.where(hit, -2.0, 0.0) + 0.5 * f, atol=1e-6)
        np.testing.assert_allclose(r[:, 2], 0.5 * f, atol=1e-6)
        np.testing.assert_array_equal(r[:, 3], hit.astype(np.float32))  # cost: unshaped


def test_hra_heads_with_lagrangian_and_shaping_train(tmp_path):
    cfg = parse_config(
        _cfg(
            algo="hra",
            mode="hran",
            lagrangian={"cost_limit": 1.0},
            shaping={"weight": 0.5},
            train_scenarios={"blocked_share": 0.5, "candidates": 40, "seed": 3},
        )
    )
    s = train(cfg, output=tmp_path, resume=False)
    assert s.status == "completed" and s.epochs == 1
    from cara.training.hra import HRA

    venv = DummyVecEnv([lambda: make_env(cfg)])
    model = HRA.load(tmp_path / "model.zip", env=venv, device="cpu")
    assert model.critic.n_heads == 1 + 2 + 1  # goal, two box heads, cost critic
    assert model.lagrangian is not None and model.lagrangian.history  # saved with the model
    obs = {k: np.zeros((4, *sp.shape)) for k, sp in model.observation_space.items()}
    obs_t, _ = model.policy.obs_to_tensor(obs)
    q = model.critic(obs_t, model.actor(obs_t))
    assert len(q) == 2 and tuple(q[0].shape) == (4, 4)
    header = (tmp_path / "logs" / "run000" / "progress.csv").read_text().splitlines()[0]
    assert "train/lagrange_multiplier" in header and "train/episode_cost" in header


def test_training_mix_oversamples_straight_line_blocked_scenarios():
    cfg = parse_config(_cfg(env={"robot": "ur5", "n_obstacles": 3}))
    env = make_env(cfg)
    mix = training_mix(env, 0.5, 120, seed=5)
    assert 1 <= len(mix.blocked) < len(mix.other)  # blocked ones are rare in the distribution
    # The classification is the straight line's: rerun it.
    assert straight_line_blocked(env, list(mix.blocked)).all()
    assert not straight_line_blocked(env, list(mix.other[:20])).any()
    # An env drawing from the mix gets blocked scenarios at the configured share.
    train_env = make_env(cfg, scenarios=mix)
    ids_b = {id(s) for s in mix.blocked}
    got = []
    train_env.reset(seed=11)
    for _ in range(2000):
        got.append(id(train_env._draw_scenario()) in ids_b)
    share = float(np.mean(got))
    assert abs(share - 0.5) < 0.04  # binomial sd 0.011
    # Same seed, same mix (a resumed run rebuilds it).
    again = training_mix(env, 0.5, 120, seed=5)
    np.testing.assert_array_equal(again.blocked[0].goal, mix.blocked[0].goal)
    with pytest.raises(ValueError, match="both groups"):
        ScenarioMix((), mix.other, 0.5)


def test_no_sb3_tmp_folder(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    assert tempfile.gettempdir() == str(tmp_path)
    cfg = parse_config(_cfg(lagrangian={"cost_limit": 1.0}, total_steps=300))
    venv = DummyVecEnv([lambda: make_env(cfg)])
    model = make_model(cfg, venv)
    model.learn(300)
    train(cfg, output=tmp_path / "run", resume=False)
    assert not list(tmp_path.glob("SB3-*"))
    # The control: SB3 without cara's logger makes one there.
    from stable_baselines3.common.utils import configure_logger

    configure_logger(0)
    assert len(list(tmp_path.glob("SB3-*"))) == 1


@pytest.mark.parametrize(
    "agent, key",
    [
        ({"algo": "ppo", "lagrangian": {"cost_limit": 1.0}}, "agent.lagrangian"),
        ({"algo": "her_sac", "lagrangian": {"cost_limit": 1.0}}, "agent.lagrangian"),
        ({"algo": "ppo", "shaping": {"weight": 1.0}}, "agent.shaping"),
    ],
)
def test_config_refuses_constraint_on_agents_without_it(agent, key):
    with pytest.raises(ConfigError) as exc:
        parse_config({"name": "t", "agent": agent, "total_steps": 10})
    assert key in str(exc.value)


def test_buffer_saved_before_the_cost_columns_resumes(tmp_path):
    """A replay buffer pickled by an earlier version (no shaping/cost columns) loads with zero
    columns and samples (a 300k-step run's checkpoint failed to resume with AttributeError)."""
    cfg = parse_config(_cfg(algo="her_ddpg", total_steps=300, epoch_steps=300))
    venv = DummyVecEnv([lambda: make_env(cfg)])
    model = make_model(cfg, venv)
    model.learn(250)
    del model.replay_buffer.extra  # as an earlier version pickled it
    model.save_replay_buffer(tmp_path / "buf.pkl")
    again = make_model(cfg, DummyVecEnv([lambda: make_env(cfg)]))
    again.load_replay_buffer(tmp_path / "buf.pkl")
    buf = again.replay_buffer
    assert buf.extra.shape == (buf.buffer_size, buf.n_envs, 2) and not buf.extra.any()
    batch = buf.sample(16, env=again._vec_normalize_env)
    assert tuple(batch.rewards.shape)[0] == 16
