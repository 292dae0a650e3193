"""`cara verify --shield` and `shield: true` in a training config (real envs, a real model)."""

from __future__ import annotations

import json

import numpy as np
import torch as th
from stable_baselines3.common.vec_env import DummyVecEnv
from test_training import small_config

from cara.cli import main
from cara.shield import Shield
from cara.training.config import parse_config
from cara.training.explain import explain_episode, head_values
from cara.training.hra import HRA
from cara.training.run import make_env, train
from cara.training.validation import validation_scenarios


def test_verify_shield_reports_time_and_interventions_and_no_contact(tmp_path):
    base = ["verify", "--robot", "ur5", "--policy", "random", "-n", "6", "--seed", "1"]
    assert main([*base, "-o", str(tmp_path / "free")]) == 0
    assert main([*base, "--shield", "-o", str(tmp_path / "shielded")]) == 0
    free = json.loads((tmp_path / "free" / "verification.json").read_text())
    doc = json.loads((tmp_path / "shielded" / "verification.json").read_text())
    assert "shield" not in free and free["collision_rate"] > 0
    assert doc["collision_rate"] == 0.0 and doc["episodes"] == 6
    sh = doc["shield"]
    assert sh["steps"] == 600 and 0 < sh["intervention_rate"] < 1 and sh["ms_per_step"] > 0
    assert (
        sh["settings"]["stop_time_s"] == 1.0
        and "datasheet of ur5" in (sh["settings"]["stop_time_source"])
    )


def test_training_with_the_shield_trains_and_its_model_verifies(tmp_path):
    data = small_config({"algo": "hra", "base": "td3"}, "hran", total_steps=300, shield=True)
    data["env"]["n_obstacles"] = 3  # the static3 validation grid's boxes
    cfg = parse_config(data)
    assert isinstance(make_env(cfg).motion_filter, Shield)
    s = train(cfg, output=tmp_path / "run", resume=False)
    assert s.status == "completed" and s.records[-1].val_collision == 0.0
    model = tmp_path / "run" / "model.zip"
    out = tmp_path / "v"
    argv = ["verify", "--policy", str(model), "-n", "4", "--shield", "--explain", "2"]
    assert main([*argv, "-o", str(out)]) == 0
    doc = json.loads((out / "verification.json").read_text())
    assert doc["collision_rate"] == 0.0 and doc["shield"]["steps"] > 0
    # The explainer: per-step head values of the actions taken, as the critic computes them.
    assert doc["explain"]["heads"] == ["goal", "box 0", "box 1", "box 2"]
    assert [(out / p).read_bytes()[:8] for p in doc["explain"]["plots"]] == [
        b"\x89PNG\r\n\x1a\n"
    ] * 2
    episodes = json.loads((out / "explain.json").read_text())["episodes"]
    first = episodes[0]
    values = np.array(first["values"])
    assert values.shape == (len(first["actions"]), 4) and len(first["distance_m"]) == len(values)
    env = make_env(cfg)
    model_obj = HRA.load(str(model), env=DummyVecEnv([lambda: env]), device="cpu")
    scen = validation_scenarios(env, "static3", 4, 0)[0]
    expl = explain_episode(model_obj, env, scen)
    np.testing.assert_allclose(expl.values, values, atol=1e-4)
    obs, _ = env.reset(options={"scenario": scen})
    batch = {k: v[None] for k, v in obs.items()}
    act, _ = model_obj.predict(batch, deterministic=True)
    with th.no_grad():
        obs_t, _ = model_obj.policy.obs_to_tensor(batch)
        q = model_obj.critic(obs_t, th.as_tensor(act, dtype=th.float32))[0].numpy()
    np.testing.assert_allclose(head_values(model_obj, batch, act), q, atol=1e-6)
    np.testing.assert_allclose(values[0], q[0], atol=1e-4)


def test_explain_needs_an_hra_model(tmp_path, capsys):
    rc = main(
        ["verify", "--robot", "ur5", "--policy", "straight", "--explain", "1", "-o", str(tmp_path)]
    )
    assert rc == 2 and "--explain needs an HRA model" in capsys.readouterr().err
