"""`cara verify` end to end: verification.json, baselines on both splits, exit 2, no torch."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_scenarios_support import UR5_LAYOUT, arm_reach, write_layout, zone_from

from cara.cli import main
from cara.envs import SafeReachEnv
from cara.scenarios import load_scenarios
from cara.training.validation import validation_scenarios
from cara.verify import RolloutStats, StraightLinePolicy, rollout_episodes

ROOT = Path(__file__).resolve().parents[1]


def _verify(tmp_path, *argv, name="out"):
    out = tmp_path / name
    rc = main(["verify", *argv, "-o", str(out)])
    doc = json.loads((out / "verification.json").read_text()) if rc == 0 else None
    return rc, doc


def test_builtin_cell_straight_matches_the_library_rollout(tmp_path, capsys):
    rc, doc = _verify(tmp_path, "--robot", "ur5", "--policy", "straight", "-n", "30")
    assert rc == 0
    env = SafeReachEnv(robot="ur5", n_obstacles=3)
    scen = validation_scenarios(env, "static3", 30, 0)
    st = RolloutStats.from_episodes(
        rollout_episodes(StraightLinePolicy(env.config.step_size), env, scenarios=scen)
    )
    assert (doc["policy"], doc["split"], doc["episodes"]) == ("straight", "validation", 30)
    assert doc["safe_success"] == st.safe_success and doc["success"] == st.success
    assert doc["collision_rate"] == st.collision
    lo, hi = doc["collision_rate_ci95"]
    assert 0.0 <= lo <= doc["collision_rate"] <= hi <= 1.0 and hi - lo > 0.05
    assert doc["hazard_zones"] == {} and "verification.json" in capsys.readouterr().out


def test_more_episodes_than_the_grid_take_a_second_pass(tmp_path):
    rc, doc = _verify(tmp_path, "--robot", "fetch", "--policy", "liftover", "-n", "300")
    assert rc == 0 and doc["episodes"] == 300  # the Fetch grid has 294 goals
    assert any("2 passes" in note for note in doc["scenario_notes"])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--robot", "ur5", "--policy", "straightish"], "unknown policy"),
        (["--robot", "ur5", "--policy", "missing.zip"], "model file not found"),
        (["--policy", "straight"], "no cell"),
        (["--robot", "kuka", "--policy", "straight"], "no built-in cell"),
        (["--robot", "ur5", "--policy", "straight", "-n", "0"], "-n must be at least 1"),
        (["--robot", "ur5", "--policy", "straight", "--seed", "-1"], "--seed"),
    ],
)
def test_bad_arguments_exit_2_and_write_nothing(tmp_path, capsys, argv, message):
    rc, _ = _verify(tmp_path, *argv)
    err = capsys.readouterr().err
    assert rc == 2 and message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_verify_does_not_import_torch_for_scripted_policies(tmp_path):
    code = (
        "import sys; from cara.cli import main; "
        f"rc = main(['verify', '--robot', 'ur5', '--policy', 'liftover', '-n', '3', '-o', "
        f"{str(tmp_path / 'o')!r}]); "
        "assert rc == 0, rc; assert 'torch' not in sys.modules, 'torch imported'; "
        "assert 'stable_baselines3' not in sys.modules"
    )
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.fixture(scope="module")
def layout_cell(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cell")
    layout = write_layout(folder, UR5_LAYOUT)
    reach = arm_reach([0.0, 0.0, 0.8], 0.90, 0.12)
    zone = zone_from(reach, "ur5-impact-1", "ur5", [-0.2, -1.0, 0.8], [1.0, -0.35, 1.8])
    np.savez_compressed(
        folder / "zones.npz",
        ur5_reach=reach.occupancy,
        **{"ur5-impact-1": zone.grid.occupancy},
        origin=reach.spec.origin_array,
        voxel_size=np.float64(reach.spec.voxel_size),
    )
    return layout, folder / "zones.npz"


def test_layout_blocked_split_straight_loses_planner_wins(layout_cell, tmp_path):
    layout, zones = layout_cell
    split = tmp_path / "blocked.npz"
    args = ["--zones", str(zones), "--strategy", "static3"]
    rc = main(["scenarios", str(layout), *args, "--split", "blocked", "-n", "2", "-o", str(split)])
    assert rc == 0
    s = load_scenarios(split)
    assert (s.split, len(s)) == ("blocked", 2) and "blocked split:" in s.warnings[0]
    common = [str(layout), *args, "--split", "blocked", "--scenarios", str(split)]
    rc, straight = _verify(tmp_path, *common, "--policy", "straight", name="s")
    assert rc == 0 and straight["safe_success"] == 0.0 and straight["collision_rate"] == 1.0
    rc, planner = _verify(tmp_path, *common, "--policy", "planner", "--seed", "1", name="p")
    assert rc == 0 and planner["safe_success"] == 1.0 and planner["collision_rate"] == 0.0
    assert planner["planner"]["plans"] == 2 and planner["planner"]["solved"] == 2
    assert planner["planner"]["plan_time_s"]["max"] > 0
    assert planner["layout_sha256"] == s.layout_sha256
    # A file of another split is refused with exit 2.
    rc, _ = _verify(tmp_path, str(layout), *args, "--scenarios", str(split), "--policy", "straight")
    assert rc == 2


def test_builtin_blocked_split_is_saved_for_reuse(tmp_path):
    rc, doc = _verify(
        tmp_path, "--robot", "ur5", "--policy", "straight", "--split", "blocked", "-n", "1"
    )
    assert rc == 0 and doc["episodes"] == 1 and doc["safe_success"] == 0.0
    saved = load_scenarios(tmp_path / "out" / doc["scenarios_file"])
    assert saved.split == "blocked" and len(saved) == 1
    rc, again = _verify(
        tmp_path,
        "--robot",
        "ur5",
        "--policy",
        "liftover",
        "--split",
        "blocked",
        "--scenarios",
        str(tmp_path / "out" / "scenarios.npz"),
        name="again",
    )
    assert rc == 0 and again["episodes"] == 1 and "scenarios_file" not in again


def test_episodes_in_lockstep_give_the_one_env_figures_with_a_person(
    layout_cell, tmp_path, monkeypatch
):
    """`cara verify` runs ROLLOUT_ENVS copies of the env in lockstep; with a person (whose
    capsules the env caches per time step) and a shield on each copy the file equals the
    one-env run's, and the shield's counters add up over the copies."""
    from cara.commands import verify as verify_cmd

    layout, zones = layout_cell
    argv = [str(layout), "--zones", str(zones), "--strategy", "human_only", "-n", "20"]
    docs = {}
    for n_envs in (1, verify_cmd.ROLLOUT_ENVS):
        monkeypatch.setattr(verify_cmd, "ROLLOUT_ENVS", n_envs)
        for policy in ("straight", "liftover"):
            rc, doc = _verify(tmp_path, *argv, "--policy", policy, "--shield", name="o")
            assert rc == 0 and doc["episodes"] == 20
            doc.pop("wall_s")
            sh = doc.pop("shield")
            docs[n_envs, policy] = doc, {k: sh[k] for k in ("steps", "interventions", "stops")}
    for policy in ("straight", "liftover"):
        assert docs[1, policy] == docs[verify_cmd.ROLLOUT_ENVS, policy]
    assert docs[1, "straight"][1]["steps"] > 20  # every episode took steps through a shield
