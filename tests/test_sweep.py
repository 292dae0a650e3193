"""cara.training.sweep: trial expansion, errors, and a real two-trial local Ray Tune sweep."""

from __future__ import annotations

import csv

import pytest
import yaml

from cara.errors import ConfigError
from cara.training.sweep import expand_trials, load_sweep, run_sweep

BASE = {
    "name": "b",
    "env": {"robot": "ur5", "n_obstacles": 1, "reward": {"mode": "sparse"}},
    "agent": {
        "algo": "her_td3",
        "net_arch": [16, 16],
        "hyperparameters": {"learning_starts": 100, "batch_size": 16},
    },
    "total_steps": 200,
    "epoch_steps": 200,
    "validation": {"episodes": 1, "batch": 1},
}


def write(tmp_path, sweep: dict) -> str:
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(BASE))
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump({"cara_sweep": 1, "name": "s", "base": "base.yaml", **sweep}))
    return str(p)


def test_expand_trials_is_the_product_of_variants_and_grid(tmp_path):
    p = write(
        tmp_path,
        {
            "variants": {
                "her": {"agent": {"algo": "her_ddpg"}},
                "hra2": {"agent": {"algo": "hra"}, "env": {"reward": {"mode": "hra2"}}},
            },
            "grid": {"env.reward.alpha_collision": [0.5, 2, 20]},
        },
    )
    sweep, base = load_sweep(p)
    trials = expand_trials(sweep, base, p)
    assert [t.name for t in trials] == [
        f"{v}-alpha_collision={a}" for v in ("her", "hra2") for a in (0.5, 2, 20)
    ]
    assert [t.config.env.reward.alpha_collision for t in trials] == [0.5, 2, 20] * 2
    assert {t.config.agent.algo for t in trials[3:]} == {"hra"}
    assert (
        trials[3].config.env.reward.mode == "hra2" and trials[0].config.env.reward.mode == "sparse"
    )
    assert len({t.config.name for t in trials}) == 6


def test_bad_trial_and_bad_sweep_keys_are_config_errors(tmp_path):
    p = write(tmp_path, {"grid": {"env.reward.alpha_collision": [1, -3]}})
    sweep, base = load_sweep(p)
    with pytest.raises(ConfigError) as exc:
        expand_trials(sweep, base, p)
    assert "alpha_collision=-3" in str(exc.value) and "sweep.yaml" in str(exc.value)
    p = write(tmp_path, {"grdi": {}})
    with pytest.raises(ConfigError, match="grdi"):
        load_sweep(p)


def test_bundled_punish_weight_sweep_expands():
    from pathlib import Path

    p = Path(__file__).parent.parent / "training" / "sweep_punish_weight.yaml"
    sweep, base = load_sweep(p)
    trials = expand_trials(sweep, base, p)
    assert len(trials) == 18
    assert sorted({t.config.env.reward.alpha_collision for t in trials}) == [0.5, 1, 2, 5, 10, 20]
    # Each agent's trials use its own reward mode, on the benchmark's update schedule.
    for t in trials:
        mode = t.config.env.reward.mode
        assert (t.config.agent.algo == "hra") == (mode in ("hra2", "hran"))
        assert (t.config.n_envs, t.config.total_steps) == (4, 300_000)


def test_local_two_trial_ray_sweep(tmp_path):
    p = write(tmp_path, {"grid": {"env.reward.alpha_collision": [1, 5]}, "num_cpus": 2})
    rows = run_sweep(p, output=tmp_path / "out")
    assert [r["trial"] for r in rows] == ["default-alpha_collision=1", "default-alpha_collision=5"]
    for r in rows:
        assert r["steps"] >= 200 and r["steps_per_s"] > 0
        assert 0.0 <= r["best_val_safe_success"] <= 1.0
    with open(tmp_path / "out" / "results.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [t["trial"] for t in table] == [r["trial"] for r in rows]
    assert (tmp_path / "out" / "results.png").stat().st_size > 0
    for r in rows:
        assert (tmp_path / "out" / "trials" / r["trial"] / "summary.json").is_file()
