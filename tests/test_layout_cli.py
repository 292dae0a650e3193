"""``cara check`` and ``cara schema``."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from cara.cli import main
from cara.layout import layout_json_schema

LAYOUTS = Path(__file__).resolve().parents[1] / "layouts"
EXAMPLES = sorted(LAYOUTS.glob("*.yaml"))


def test_check_prints_summary(capsys):
    assert main(["check", str(LAYOUTS / "three_robot_cell.yaml")]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert "layout   Three-robot line (UR5, Panda, UR10) - benchmark cell" in out
    assert "  ur10: ur10, base xyz [4, 0.5, 0.6] rpy [0, 0, 180] deg" in out
    assert "  fixture: jig, press_fixture" in out
    assert "  pallet_exchange: exchanging full pallets; 2/h x 120 s, 1 person(s)" in out
    assert "  palletise: robot ur10" in out
    assert "  pallet_scanner: laser_scanner" in out
    assert "warnings 0" in out


def test_check_lists_warnings(tmp_path, capsys):
    path = tmp_path / "w.yaml"
    path.write_text(
        "cara: 1\nname: w\ncell: {floor: [[0, 0], [3, 0], [3, 3]]}\n"
        "robots: [{id: r, model: panda, base: {xyz: [1, 0.5, 0]}}]\n"
    )
    assert main(["check", str(path)]) == 0
    out, _ = capsys.readouterr()
    assert "warnings 3" in out
    assert "areas    none given" in out
    assert "robots[0].tool (line 4): robot 'r' has no tool" in out
    assert "robots[0] (line 4): robot 'r': stopping, tcp_speed, payload not given" in out


def test_schema_is_json_and_validates_examples(capsys):
    assert main(["schema"]) == 0
    out, _ = capsys.readouterr()
    schema = json.loads(out)
    assert schema == json.loads(json.dumps(layout_json_schema()))
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    assert len(EXAMPLES) == 6
    for path in EXAMPLES:
        data = yaml.safe_load(path.read_text())
        errors = list(validator.iter_errors(data))
        assert errors == [], (path.name, [e.message for e in errors])
    # Editors get descriptions, and typos are flagged by the schema too.
    assert schema["additionalProperties"] is False
    robot = schema["$defs"]["RobotSpec"]
    assert "built-in model id" in robot["properties"]["model"]["description"]
    bad = yaml.safe_load((LAYOUTS / "ur5_workbench.yaml").read_text())
    bad["robots"][0]["base"]["xyzz"] = [0, 0, 0]
    assert any("xyzz" in e.message for e in validator.iter_errors(bad))
    bad2 = yaml.safe_load((LAYOUTS / "ur5_workbench.yaml").read_text())
    bad2["robots"][0]["model"] = "ur7"
    assert list(validator.iter_errors(bad2))


def test_schema_output_file_atomic(tmp_path, capsys):
    target = tmp_path / "sub" / "layout.schema.json"
    assert main(["schema", "-o", str(target)]) == 0
    _, err = capsys.readouterr()
    assert str(target) in err
    assert json.loads(target.read_text()) == json.loads(json.dumps(layout_json_schema()))
    assert sorted(p.name for p in target.parent.iterdir()) == ["layout.schema.json"]


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_check_examples_exit_0(path, capsys):
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    # the only warning an example may have: a robot declared without a tool (fetch_cell)
    n = out.count("has no tool: the bare flange is assessed")
    assert f"warnings {n}\n" in out and n == ("fetch_cell" in path.name)
