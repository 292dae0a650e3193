"""`cara verify --shield` and `shield: true` in a training config (real envs, a real model)."""

from __future__ import annotations

import json

from test_training import small_config

from cara.cli import main
from cara.shield import Shield
from cara.training.config import parse_config
from cara.training.run import make_env, train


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
    rc = main(["verify", "--policy", str(model), "-n", "4", "--shield", "-o", str(tmp_path / "v")])
    assert rc == 0
    doc = json.loads((tmp_path / "v" / "verification.json").read_text())
    assert doc["collision_rate"] == 0.0 and doc["shield"]["steps"] > 0
