"""cara.training: every agent trains on the real MuJoCo safe-reach env; HRA buffer; resume."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from stable_baselines3.common.vec_env import DummyVecEnv
from training_support import straight_through_box

from cara.envs import EnvConfig
from cara.envs.safe_reach import SafeReachEnv
from cara.errors import ConfigError
from cara.training.config import TrainConfig, load_config, parse_config
from cara.training.run import _model_class, make_env, train
from cara.verify import StraightLinePolicy, evaluate

AGENTS = {
    "her_ddpg": ({"algo": "her_ddpg"}, "sparse"),
    "her_td3": ({"algo": "her_td3"}, "sparse"),
    "her_sac": ({"algo": "her_sac"}, "sparse"),
    "hra2": ({"algo": "hra", "base": "ddpg"}, "hra2"),
    "hran": ({"algo": "hra", "base": "td3"}, "hran"),
    "ppo": ({"algo": "ppo", "hyperparameters": {"n_steps": 100, "batch_size": 50}}, "sparse"),
}


def small_config(agent: dict, mode: str, **top) -> dict:
    hp = {"learning_starts": 100, "batch_size": 32} if agent["algo"] != "ppo" else {}
    hp.update(agent.get("hyperparameters", {}))
    cfg = {
        "name": "t",
        "env": {"robot": "ur5", "n_obstacles": 2, "reward": {"mode": mode}},
        "agent": {**agent, "net_arch": [32, 32], "hyperparameters": hp},
        "total_steps": 200,
        "epoch_steps": 200,
        "validation": {"episodes": 2, "batch": 2},
    }
    cfg.update(top)
    return cfg


#: A real controller (straight line to the goal) with the SB3 predict() signature.
STRAIGHT = StraightLinePolicy(0.05)


@pytest.mark.parametrize("name", list(AGENTS))
def test_every_agent_trains_and_validates(tmp_path, name):
    agent, mode = AGENTS[name]
    cfg = parse_config(small_config(agent, mode))
    s = train(cfg, output=tmp_path, resume=False)
    assert s.status == "completed" and s.steps >= 200 and s.epochs == 1
    rec = s.records[0]
    assert rec.steps >= 200 and rec.train_episodes == 2
    assert 0.0 <= rec.val_safe_success <= rec.val_success <= 1.0
    for f in ("model.zip", "summary.json", "epochs.csv", "learning_curve.png"):
        assert (tmp_path / f).stat().st_size > 0
    assert any(p.name.startswith("events.out.tfevents") for p in tmp_path.rglob("*"))
    assert (tmp_path / "logs" / "run000" / "progress.csv").stat().st_size > 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["steps"] == s.steps and summary["records"][0]["steps"] == rec.steps
    venv = DummyVecEnv([lambda: make_env(cfg)])
    model = _model_class(cfg).load(tmp_path / "model.zip", env=venv, device="cpu")
    if name in ("hra2", "hran"):
        k = 2 if name == "hra2" else 3
        obs = {key: np.zeros((4, *sp.shape)) for key, sp in model.observation_space.items()}
        obs_t, _ = model.policy.obs_to_tensor(obs)
        q = model.critic(obs_t, model.actor(obs_t))
        assert len(q) == (1 if name == "hra2" else 2) and tuple(q[0].shape) == (4, k)
    if name == "her_ddpg":
        assert model.policy_delay == 1 and model.target_policy_noise == 0.0
        assert model.critic.n_critics == 1 and model.critic.n_heads == 1


def test_hra_buffer_keeps_collision_component_under_relabelling():
    alpha = 2.5
    # Box 0 sits on the straight path to the goal: the greedy controller drives through it.
    env, buf, infos, goal = straight_through_box("hran", alpha)
    forces = np.array([info["obstacle_forces"] for info in infos[1:]])
    hit = forces[:, 0] > 0
    assert hit.sum() >= 2 and not hit.all()  # a real collision on part of the path
    assert np.all(forces[:, 1] == 0)  # the empty slot never collides
    idx = np.arange(100)
    virt = buf._get_virtual_samples(idx, np.zeros(100, dtype=int))
    r = virt.rewards.numpy()
    assert r.shape == (100, 3)
    np.testing.assert_array_equal(r[:, 1], np.where(hit, -alpha, 0.0))
    np.testing.assert_array_equal(r[:, 2], 0.0)
    new_goal = virt.observations["desired_goal"].numpy()
    achieved = virt.next_observations["achieved_goal"].numpy()
    assert not np.allclose(new_goal, goal)  # goals were relabelled
    d = np.linalg.norm(achieved - new_goal, axis=1)
    np.testing.assert_array_equal(r[:, 0], np.where(d > 0.05, -1.0, 0.0))
    assert (r[:, 0] == 0).sum() >= 10  # future goals are often reached: the term follows them
    # Real samples: the original goal and the same collision term.
    real = buf._get_real_samples(idx, np.zeros(100, dtype=int)).rewards.numpy()
    np.testing.assert_array_equal(real[:, 1], np.where(hit, -alpha, 0.0))
    # sample() only draws from complete episodes in the filled rows.
    batch = buf.sample(64)
    assert batch.rewards.shape == (64, 3)


def test_resume_continues_steps_and_records(tmp_path):
    agent, mode = AGENTS["her_td3"]
    cfg = parse_config(small_config(agent, mode, total_steps=400))
    first = train(cfg, output=tmp_path)
    assert first.steps == 400 and [r.steps for r in first.records] == [200, 400]
    state = json.loads((tmp_path / "checkpoint" / "state.json").read_text())
    assert state["steps"] == 400
    second = train(cfg, output=tmp_path, total_steps=800)
    assert second.steps == 800
    assert [r.epoch for r in second.records] == [1, 2, 3, 4]
    assert [r.steps for r in second.records] == [200, 400, 600, 800]
    assert second.records[:2] == first.records
    venv = DummyVecEnv([lambda: make_env(cfg)])
    model = _model_class(cfg).load(tmp_path / "checkpoint" / "model.zip", env=venv, device="cpu")
    assert model.num_timesteps == 800
    lines = (tmp_path / "epochs.csv").read_text().strip().splitlines()
    assert len(lines) == 5
    # Each start logs on its own: the first run's progress.csv survives the resume.
    first_log = (tmp_path / "logs" / "run000" / "progress.csv").read_text()
    assert "epoch/val_safe_success" in first_log and "400" in first_log
    assert (tmp_path / "logs" / "run001" / "progress.csv").stat().st_size > 0


def test_resume_refuses_another_agent(tmp_path):
    agent, mode = AGENTS["her_td3"]
    train(parse_config(small_config(agent, mode)), output=tmp_path)
    other = parse_config(small_config({"algo": "her_ddpg"}, "sparse", total_steps=400))
    with pytest.raises(ConfigError, match="config.agent"):
        train(other, output=tmp_path)
    moved = parse_config(
        small_config(agent, mode, total_steps=400, env={"robot": "ur5", "n_obstacles": 1})
    )
    with pytest.raises(ConfigError, match="config.env"):
        train(moved, output=tmp_path)


def test_batched_evaluate_matches_sequential():
    cfg = EnvConfig(n_obstacles=3)
    seeds = list(range(50, 56))
    one = evaluate(STRAIGHT, SafeReachEnv(robot="ur5", config=cfg), seeds=seeds)
    envs = [SafeReachEnv(robot="ur5", config=cfg) for _ in range(4)]
    many = evaluate(STRAIGHT, envs, seeds=seeds)
    assert one == many
    assert one.episodes == 6 and one.success >= 5 / 6  # the straight line reaches the goals
    assert one.safe_success == pytest.approx(one.success - _collided_successes(seeds, cfg))


def _collided_successes(seeds, cfg) -> float:
    env = SafeReachEnv(robot="ur5", config=cfg)
    n = 0
    for s in seeds:
        obs, _ = env.reset(seed=s)
        coll = False
        for _ in range(100):
            obs, _, _, _, info = env.step(STRAIGHT.predict(obs)[0])
            coll |= info["collided"]
        n += bool(info["is_success"]) and coll
    return n / len(seeds)


def test_config_errors_name_key_and_found(tmp_path):
    bad = small_config({"algo": "her_td3"}, "sparse")
    bad["agent"]["algo"] = "dqn"
    bad["epoch_steps"] = 0
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError) as exc:
        load_config(p)
    text = str(exc.value)
    assert "bad.yaml" in text and "agent.algo" in text and "'dqn'" in text
    assert "epoch_steps" in text
    with pytest.raises(ConfigError, match="env.reward.mode"):
        parse_config(small_config({"algo": "hra"}, "sparse"))


def test_cli_bad_config_exits_2_and_module_import_is_light(tmp_path):
    from cara.cli import main

    p = tmp_path / "c.yaml"
    p.write_text("name: x\nagent: {algo: her_td3}\ntotal_steps: -5\n")
    assert main(["train", str(p), "--no-progress"]) == 2
    code = (
        "import sys, cara.commands.train, cara.commands.sweep; "
        "bad = [m for m in ('torch', 'stable_baselines3', 'ray') if m in sys.modules]; "
        "sys.exit(1 if bad else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_bundled_configs_are_valid():
    from pathlib import Path

    files = sorted(Path(__file__).parent.parent.joinpath("training").glob("*.yaml"))
    configs = [f for f in files if not f.name.startswith("sweep_")]
    assert len(configs) >= 10
    for f in configs:
        cfg = load_config(f)
        assert cfg.name == f.stem


def test_validation_grid_from_cara_scenarios_on_the_builtin_cell():
    from cara.training.validation import validation_scenarios

    env = SafeReachEnv(robot="ur5", config=EnvConfig(n_obstacles=3))
    full = validation_scenarios(env, "static3", None, seed=0)
    goals = np.array([s.goal for s in full])
    lo, hi = np.asarray(env.cell.goal_lower), np.asarray(env.cell.goal_upper)
    assert np.all(goals >= lo - 0.025 - 1e-9) and np.all(goals <= hi + 0.025 + 1e-9)
    steps = np.diff(np.unique(goals[:, 1]))
    np.testing.assert_allclose(steps, 0.05, atol=1e-9)  # the 5 cm grid
    assert len({tuple(g) for g in goals.round(6)}) == len(full)  # each grid goal once
    assert all(len(s.obstacles) == 3 and not any(o.dynamic for o in s.obstacles) for s in full)
    sub = validation_scenarios(env, "static3", 20, seed=0)
    again = validation_scenarios(env, "static3", 20, seed=0)
    assert len(sub) == 20 and [s.goal.tolist() for s in sub] == [s.goal.tolist() for s in again]
    assert np.ptp(np.array([s.goal for s in sub]), axis=0).min() > 0.1  # spread over the box
    stats = evaluate(STRAIGHT, [env], scenarios=sub[:4])
    assert stats.episodes == 4 and stats.success >= 0.75
    cfg = parse_config(
        small_config(
            {"algo": "her_td3"},
            "sparse",
            env={"robot": "ur5", "n_obstacles": 3},
            validation={"episodes": 2, "batch": 2, "strategy": "static3"},
        )
    )
    from cara.training.run import _validation

    envs, kw = _validation(cfg)
    assert len(envs) == 2 and [s.goal.tolist() for s in kw["scenarios"]] == [
        s.goal.tolist() for s in validation_scenarios(env, "static3", 2, seed=cfg.validation.seed)
    ]


def test_sigterm_checkpoints_and_resume_continues(tmp_path):
    """A ``kill`` (SIGTERM) of ``cara train`` started in the background stops it like Ctrl-C."""
    import signal
    import time

    agent, mode = AGENTS["her_td3"]
    cfg = small_config(agent, mode, total_steps=100_000, cara_training=1)
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "cara.cli", "train", str(path), "-o", str(out), "--no-progress"]
    # As a non-interactive shell starts a background job: SIGINT ignored.
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    state = out / "checkpoint" / "state.json"
    deadline = time.monotonic() + 120
    while not state.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.2)
    assert state.exists(), proc.stderr.read() if proc.poll() is not None else "no checkpoint"
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    steps = json.loads(state.read_text())["steps"]
    assert 200 <= steps == summary["steps"] < 100_000
    resumed = train(parse_config({**cfg, "total_steps": steps + 200}), output=out)
    assert resumed.status == "completed" and resumed.steps == steps + 200


def test_env_section_is_the_env_config_and_its_checks_name_the_key_and_line(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("name: x\nagent: {algo: her_td3}\ntotal_steps: 100\nenv:\n  robot: panda\n")
    cfg = load_config(p)
    assert cfg.env == EnvConfig(robot="panda")  # every other key at the env's own default
    assert make_env(cfg).cell.robot.name == "panda"
    # a checkpoint's config dump validates back to the same config
    assert TrainConfig.model_validate(cfg.model_dump()) == cfg
    for env, line, words in (
        ("  robot: ur7\n", 5, "env.robot: unknown built-in robot; found 'ur7'"),
        ("  reward: {mode: hrax}\n", 5, "env.reward.mode: unknown reward mode; found 'hrax'"),
        ("  n_obstacles: 9\n", 5, "env.n_obstacles: too many obstacle slots; found 9"),
        ("  robot: ur5\n  nobstacles: 2\n", 6, "env.nobstacles: unknown key 'nobstacles' (did"),
    ):
        p.write_text("name: x\nagent: {algo: her_td3}\ntotal_steps: 100\nenv:\n" + env)
        with pytest.raises(ConfigError) as exc:
            load_config(p)
        assert f"c.yaml:{line}: {words}" in str(exc.value)
