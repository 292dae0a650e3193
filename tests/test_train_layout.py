"""`cara train` on a layout, end to end: assess, a short training on scenarios from the layout's
hazard zones (a person in the access areas), `cara verify --assessment`, the report's section."""

from __future__ import annotations

import json

import pytest
from test_scenarios_support import UR5_LAYOUT

from cara.cli import main
from cara.training.config import load_config
from cara.training.layout_source import layout_source
from cara.training.run import make_env

#: The UR5 workbench at a 5 cm grid (a fast real assessment).
LAYOUT = UR5_LAYOUT + "assessment: {resolution: 0.05}\n"
CONFIG = """\
cara_training: 1
name: small_layout
env: {layout: cell.yaml, robot: ur5, task: screw_driving, n_obstacles: 0, human: true,
      strategy: human_only,
      layout_scenarios: 40, reward: {mode: sparse}}
agent:
  algo: her_td3
  net_arch: [32, 32]
  hyperparameters: {learning_rate: 0.001, batch_size: 32, learning_starts: 40, train_freq: 1,
                    gradient_steps: 1}
total_steps: 120
epoch_steps: 60
n_envs: 1
seed: 0
validation: {episodes: 4, seed: 0, batch: 4}
"""


@pytest.fixture()
def cell(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # cara assess's default folder, reports/<stem>/, is relative
    (tmp_path / "cell.yaml").write_text(LAYOUT)
    (tmp_path / "train.yaml").write_text(CONFIG)
    return tmp_path


def test_layout_source_reuses_an_up_to_date_assessment_and_redoes_a_stale_one(cell):
    assert main(["assess", "cell.yaml"]) == 0
    doc = json.loads((cell / "reports/cell/assessment.json").read_text())
    cfg = load_config(cell / "train.yaml")
    src = layout_source(cfg.env, log=lambda *_: None)
    assert src.reused and src.sha256 == doc["layout"]["sha256"] and src.strategy == "human_only"
    env = make_env(cfg)
    zones = {z["id"] for z in doc["hazard_zones"]}
    placed = set()
    for seed in range(12):
        env.reset(seed=seed)
        sc = env.scenario
        assert sc.human is not None and not sc.obstacles  # human_only: a person, no box
        placed.add(sc.human.zone)
    assert placed - {""} and placed - {""} <= zones  # some persons at the assessment's zones
    (cell / "cell.yaml").write_text(LAYOUT.replace("per_hour: 30", "per_hour: 31"))
    again = layout_source(load_config(cell / "train.yaml").env, log=lambda *_: None)
    assert not again.reused and again.sha256 != src.sha256
    new = json.loads((cell / "reports/cell/assessment.json").read_text())
    assert new["layout"]["sha256"] == again.sha256


def test_assess_train_verify_report(cell, capsys):
    # No assessment yet: cara train computes it (and writes it where cara assess would).
    assert main(["train", "train.yaml", "-o", "run", "--no-progress"]) == 0
    assert "assessing cell.yaml" in capsys.readouterr().out.replace(str(cell) + "/", "")
    summary = json.loads((cell / "run/summary.json").read_text())
    assert (summary["status"], summary["steps"], summary["epochs"]) == ("completed", 120, 2)
    argv = ["verify", "cell.yaml", "--policy", "run/model.zip", "--assessment", "reports/cell"]
    assert main([*argv, "-n", "6", "--blocked-n", "0"]) == 0
    doc = json.loads((cell / "reports/cell/assessment.json").read_text())
    v = doc["verification"]
    assert (v["policy"], v["episodes"], v["strategy"], v["blocked"]) == (
        "model.zip",
        6,
        "human_only",  # the model's own strategy (its env has no box slots)
        None,
    )
    assert set(v["hazard_zones"]) == {z["id"] for z in doc["hazard_zones"]}
    html = (cell / "reports/cell/report.html").read_text()
    assert (
        "Verification in simulation (measured, not a PL)" in html
        and "<code>model.zip</code>" in html
    )
