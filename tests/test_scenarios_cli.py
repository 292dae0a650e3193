"""`cara scenarios` and the cara.scenarios/1 file: round trip, determinism, errors (exit 2)."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from test_scenarios_support import UR5_LAYOUT, arm_reach, write_layout, zone_from

from cara.cli import main
from cara.errors import ScenarioError
from cara.scenarios import FORMAT, load_scenarios


@pytest.fixture(scope="module")
def cell(tmp_path_factory):
    """A layout file and the zones.npz `cara assess` would write beside it."""
    folder = tmp_path_factory.mktemp("cell")
    layout = write_layout(folder, UR5_LAYOUT)
    reach = arm_reach([0.0, 0.0, 0.8], 0.90, 0.12)
    zone = zone_from(reach, "ur5-impact-1", "ur5", [-0.2, -1.0, 0.8], [1.0, -0.35, 1.8])
    out = folder / "report"
    out.mkdir()
    np.savez_compressed(
        out / "zones.npz",
        ur5_reach=reach.occupancy,
        **{"ur5-impact-1": zone.grid.occupancy},
        origin=reach.spec.origin_array,
        voxel_size=np.float64(reach.spec.voxel_size),
    )
    doc = {  # the fields check_document requires, and the zone's type and body regions
        "schema": "cara.assessment/1",
        "layout": {"name": "ur5 cell", "sha256": "0" * 64},
        "robots": [{"id": "ur5"}],
        "hazard_zones": [
            {
                "id": "ur5-impact-1",
                "robot": "ur5",
                "type": "impact",
                "body_regions": ["hands_fingers"],
            }
        ],
        "risks": [],
        "measures": [],
    }
    (out / "assessment.json").write_text(json.dumps(doc), encoding="utf-8")
    return layout, out / "zones.npz", reach, zone


def _run(cell, tmp_path, *extra, name="s.npz"):
    layout, zones, _, _ = cell
    target = tmp_path / name
    argv = ["scenarios", str(layout), "--zones", str(zones), "-o", str(target), *extra]
    return main(argv), target


def test_cli_writes_versioned_file_that_loads_back(cell, tmp_path, capsys):
    rc, path = _run(cell, tmp_path, "--strategy", "human", "-n", "400", "--seed", "9")
    assert rc == 0
    out, err = capsys.readouterr()
    assert "400 train scenarios (human, seed 9, robot ur5, task screw_driving)" in out
    with zipfile.ZipFile(path) as zf:
        meta = json.loads(np.load(zf.open("meta.npy"), allow_pickle=False).tobytes())
    assert meta["format"] == FORMAT == "cara.scenarios/1"
    assert meta["seed"] == 9 and meta["split"] == "train" and meta["strategy"]["name"] == "human"
    assert meta["layout_sha256"] == __import__("hashlib").sha256(cell[0].read_bytes()).hexdigest()
    assert meta["zone_ids"] == ["ur5-impact-1"]
    ss = load_scenarios(path)
    assert len(ss) == 400 and ss.seed == 9 and ss.strategy.name == "human"
    # Typed objects come back: zone-placed people reach into the zone read from zones.npz.
    kinds = {sc.human.kind for sc in ss}
    assert kinds == {"normal", "reach_into_zone", "lean_over_table", "sudden_approach"}
    sc = next(s for s in ss if s.human.kind == "reach_into_zone")
    assert sc.human.zone == "ur5-impact-1"
    assert cell[2].contains_points(ss.batch.goal).all()


def test_cli_files_are_winnable_in_the_layout_env_and_say_so(cell, tmp_path, capsys):
    from cara.envs import SafeReachEnv
    from cara.envs.winnable import winnable

    rc, path = _run(cell, tmp_path, "--strategy", "static3", "-n", "300", "--seed", "2")
    assert rc == 0
    assert "winnability: " in capsys.readouterr().out
    with zipfile.ZipFile(path) as zf:
        meta = json.loads(np.load(zf.open("meta.npy"), allow_pickle=False).tobytes())
    w = meta["winnability"]
    assert w["checked"] and meta["redraws"] == w["redraws"] > 0
    assert w["redraws"] == w["goal_redraws"] + w["obstacle_redraws"]
    ss = load_scenarios(path)
    env = SafeReachEnv.from_layout(cell[0], scenarios=ss)
    assert winnable(env, list(ss)).ok.all()


def test_cli_same_seed_same_bytes(cell, tmp_path, capsys):
    args = ("--strategy", "dynamic3", "-n", "300", "--seed", "5")
    assert _run(cell, tmp_path, *args, name="a.npz")[0] == 0
    assert _run(cell, tmp_path, *args, name="b.npz")[0] == 0
    assert (
        _run(cell, tmp_path, "--strategy", "dynamic3", "-n", "300", "--seed", "6", name="c.npz")[0]
        == 0
    )
    a, b, c = ((tmp_path / f"{x}.npz").read_bytes() for x in "abc")
    assert a == b and a != c


def test_cli_validation_split(cell, tmp_path, capsys):
    rc, path = _run(
        cell, tmp_path, "--split", "validation", "--strategy", "dynamic3", "--seed", "1"
    )
    assert rc == 0
    ss = load_scenarios(path)
    _, counts = np.unique(ss.batch.goal, axis=0, return_counts=True)
    assert ss.split == "validation" and np.all(counts == 10)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            ("--strategy", "nope", "-n", "5"),
            "strategy: unknown strategy; found 'nope'; expected one of",
        ),
        (
            ("--split", "validation", "-n", "5"),
            "n: a validation set's size is fixed by its goal grid",
        ),
        (("-n", "5", "--task", "missing"), "tasks: no task with this id; found 'missing'"),
        (("--seed", "1"), "a training set needs a size"),
    ],
)
def test_cli_bad_input_exits_2(cell, tmp_path, capsys, extra, message):
    rc, path = _run(cell, tmp_path, *extra)
    assert rc == 2
    _, err = capsys.readouterr()
    assert message in err and "Traceback" not in err
    assert not path.exists()


def test_cli_bad_strategy_file_names_key(cell, tmp_path, capsys):
    bad = tmp_path / "mine.yaml"
    bad.write_text("version: 1\nhuman:\n  share: 1.5\n", encoding="utf-8")
    rc, _ = _run(cell, tmp_path, "--strategy", str(bad), "-n", "5")
    assert rc == 2
    _, err = capsys.readouterr()
    assert "mine.yaml:3: human.share: out of range; found 1.5; expected a number <= 1" in err


def test_load_rejects_foreign_files(tmp_path):
    np.savez(tmp_path / "x.npz", a=np.zeros(3))
    with pytest.raises(ScenarioError, match="no meta entry"):
        load_scenarios(tmp_path / "x.npz")
    (tmp_path / "y.npz").write_bytes(b"not a zip")
    with pytest.raises(ScenarioError, match="y.npz: cannot read the scenario file"):
        load_scenarios(tmp_path / "y.npz")


def test_zones_and_the_assessment_beside_them_are_read_by_the_one_reader(cell, tmp_path, capsys):
    """``--zones`` goes through cara.report.outputs.read_outputs: the zone's body regions come
    from the assessment.json beside it, and a broken one is an error naming it (exit 2), not
    silently ignored."""
    import shutil

    from cara.report.outputs import read_outputs

    layout, zones, _, _ = cell
    out = read_outputs(zones=zones)
    assert out.document_path == zones.parent / "assessment.json"
    assert out.hazard_zone("ur5-impact-1")["body_regions"] == ["hands_fingers"]
    assert set(out.grids) == {"ur5_reach", "ur5-impact-1"} and out.voxel_size > 0
    assert read_outputs(zones.parent).zones_path == zones
    folder = tmp_path / "broken"
    folder.mkdir()
    shutil.copy(zones, folder / "zones.npz")
    (folder / "assessment.json").write_text('{"hazard_zones": []}', encoding="utf-8")
    target = tmp_path / "s.npz"
    argv = ["scenarios", str(layout), "--zones", str(folder / "zones.npz"), "-n", "5"]
    argv += ["-o", str(target)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert str(folder / "assessment.json") in err and "schema" in err and not target.exists()
