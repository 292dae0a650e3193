"""Bad layouts: each gives exit code 2, one clear message naming key path, found, expected
(and the line where YAML gives one), and no traceback."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cara.cli import main
from cara.errors import LayoutError
from cara.layout import load_layout

# Line numbers: 1 cara, 2 name, 3 cell, 4 floor, 5 robots, 6 - id, 7 model, 8 base.
MINIMAL = """\
cara: 1
name: test cell
cell:
  floor: [[0, 0], [4, 0], [4, 3], [0, 3]]
robots:
  - id: r1
    model: ur5
    base: {xyz: [1, 1, 0]}
"""

AREA = """\
human_access:
  areas:
    - id: a1
      polygon: [[2, 0.2], [3, 0.2], [3, 1], [2, 1]]
      exposure: {per_hour: 10, duration_s: 5}
"""


def sub(old: str, new: str, text: str = MINIMAL) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


# (id, yaml text, fragments that must all appear in stderr)
CASES = [
    ("yaml_syntax", "cara: 1\nname: t\n  bad: indent\n", ["YAML syntax error", "layout.yaml:3"]),
    ("yaml_tab", "cara: 1\nname:\t[1, 2\n", ["YAML syntax error", "expected valid YAML"]),
    ("not_mapping", "- cara\n- 1\n", ["the document is not a mapping", "found ['cara', 1]"]),
    ("empty_file", "# nothing here\n", ["empty file", "expected a layout mapping"]),
    (
        "version",
        sub("cara: 1", "cara: 2"),
        ["layout.yaml:1: cara: unsupported layout format version", "found 2", "expected 1"],
    ),
    ("version_bool", sub("cara: 1", "cara: true"), ["cara: unsupported", "found True"]),
    (
        "unknown_top_key",
        MINIMAL + "robts: []\n",
        [
            "layout.yaml:9: robts: unknown key 'robts'",
            "did you mean 'robots'",
            "one of: cara, name",
        ],
    ),
    (
        "unknown_nested_key",
        sub("base: {xyz: [1, 1, 0]}", "base: {xyz: [1, 1, 0], rp: [0, 0, 0]}"),
        ["layout.yaml:8: robots[0].base.rp: unknown key 'rp'", "one of: xyz, rpy"],
    ),
    (
        "duplicate_yaml_key",
        MINIMAL + "name: other\n",
        ["layout.yaml:9: name: key 'name' given twice (first on line 2)"],
    ),
    (
        "missing_key",
        "cara: 1\nname: t\nrobots:\n  - {id: r1, model: ur5, base: {xyz: [0, 0, 0]}}\n",
        ["cell: missing required key 'cell'"],
    ),
    (
        "wrong_type_name",
        sub("name: test cell", "name: 5"),
        ["layout.yaml:2: name: wrong type", "found 5", "expected a text string"],
    ),
    (
        "string_number",
        sub("xyz: [1, 1, 0]", "xyz: [1, '1.0', 0]"),
        ["robots[0].base.xyz[1]: not a number", "found '1.0'", "expected a number"],
    ),
    (
        "xyz_too_short",
        sub("xyz: [1, 1, 0]", "xyz: [1, 1]"),
        [
            "layout.yaml:8: robots[0].base.xyz: wrong number of values",
            "(2 values)",
            "expected 3 numbers",
        ],
    ),
    (
        "rpy_too_long",
        sub("{xyz: [1, 1, 0]}", "{xyz: [1, 1, 0], rpy: [0, 0, 0, 90]}"),
        ["robots[0].base.rpy: wrong number of values", "(4 values)", "expected 3 numbers"],
    ),
    (
        "nan",
        sub("xyz: [1, 1, 0]", "xyz: [.nan, 1, 0]"),
        ["robots[0].base.xyz[0]: not a finite number", "found nan"],
    ),
    (
        "self_intersecting_floor",
        sub("[[0, 0], [4, 0], [4, 3], [0, 3]]", "[[0, 0], [4, 3], [4, 0], [0, 3]]"),
        [
            "layout.yaml:4: cell.floor: invalid polygon (Self-intersection",
            "expected a simple polygon",
        ],
    ),
    (
        "floor_two_points",
        sub("[[0, 0], [4, 0], [4, 3], [0, 3]]", "[[0, 0], [4, 0]]"),
        ["cell.floor: too few points", "found 2 points", "expected at least 3 points"],
    ),
    (
        "floor_collinear",
        sub("[[0, 0], [4, 0], [4, 3], [0, 3]]", "[[0, 0], [1, 0], [2, 0]]"),
        ["cell.floor: invalid polygon"],
    ),
    (
        "negative_box_size",
        MINIMAL
        + "objects:\n  - id: t\n    kind: table\n    box: {size: [1, -1, 0.8], xyz: [2, 2, 0.4]}\n",
        [
            "layout.yaml:12: objects[0].box.size[1]: out of range",
            "found -1",
            "expected a number > 0",
        ],
    ),
    (
        "zero_resolution",
        MINIMAL + "assessment: {resolution: 0}\n",
        ["assessment.resolution: out of range", "found 0", "expected a number > 0"],
    ),
    (
        "negative_tool_mass",
        sub("    base:", "    tool: {sphere: {radius: 0.05}, mass: -1}\n    base:"),
        ["robots[0].tool.mass: out of range", "found -1"],
    ),
    (
        "zero_tcp_speed",
        MINIMAL + "    tcp_speed: 0\n",
        ["robots[0].tcp_speed: out of range", "> 0"],
    ),
    (
        "negative_stopping_time",
        MINIMAL + "    stopping: {time: -0.1, distance: 0.2}\n",
        ["layout.yaml:9: robots[0].stopping.time: out of range", "found -0.1"],
    ),
    (
        "joint_limit_lo_ge_hi",
        MINIMAL + "    joint_limits:\n      shoulder_pan_joint: [90, -90]\n",
        [
            "layout.yaml:10: robots[0].joint_limits.shoulder_pan_joint: range has lo >= hi",
            "found [90, -90]",
            "expected [lo, hi] with lo < hi",
        ],
    ),
    (
        "unknown_model",
        sub("model: ur5", "model: ur7"),
        [
            "layout.yaml:7: robots[0].model: not an allowed value",
            "found 'ur7'",
            "'ur3', 'ur5', 'ur10', 'panda' or 'fetch'",
        ],
    ),
    (
        "model_and_urdf",
        sub("model: ur5", "model: ur5\n    urdf: arm.urdf"),
        ["robots[0]: robot 'r1' needs exactly one of model, urdf, mjcf", "found model, urdf"],
    ),
    (
        "no_model",
        sub("    model: ur5\n", ""),
        ["robots[0]: robot 'r1' needs exactly one of model, urdf, mjcf", "found none of them"],
    ),
    (
        "missing_urdf_file",
        sub("model: ur5", "urdf: models/arm.urdf"),
        ["layout.yaml:7: robots[0].urdf: file not found", "models/arm.urdf"],
    ),
    (
        "missing_mesh_file",
        MINIMAL
        + "objects:\n  - id: jig\n    kind: fixture\n    mesh: {file: meshes/none.stl, xyz: [2, 2, 0]}\n",
        ["objects[0].mesh.file: file not found", "none.stl", "expected an existing file"],
    ),
    (
        "missing_rules_file",
        MINIMAL + "assessment:\n  rules: [rules/extra.yaml]\n",
        ["assessment.rules[0]: file not found", "extra.yaml"],
    ),
    (
        "duplicate_id_across_kinds",
        MINIMAL
        + "objects:\n  - id: r1\n    kind: box\n    box: {size: [1, 1, 1], xyz: [3, 2, 0.5]}\n",
        ["layout.yaml:10: objects[0].id: duplicate id", "'r1' (already used by robots[0])"],
    ),
    (
        "duplicate_robot_id",
        MINIMAL + "  - id: r1\n    model: panda\n    base: {xyz: [3, 2, 0]}\n",
        ["robots[1].id: duplicate id", "already used by robots[0]"],
    ),
    (
        "task_unknown_robot",
        MINIMAL
        + "tasks:\n  - id: t1\n    robot: r9\n    region: {box: {size: [0.2, 0.2, 0.2], xyz: [1.5, 1, 0.5]}}\n",
        ["layout.yaml:11: tasks[0].robot: unknown robot", "found 'r9'", "expected one of ['r1']"],
    ),
    (
        "task_outside_floor",
        MINIMAL
        + "tasks:\n  - id: t1\n    robot: r1\n    region: {box: {size: [0.4, 0.4, 0.2], xyz: [3.9, 1, 0.5]}}\n",
        [
            "tasks[0].region.box: task region lies outside the cell floor",
            "x 3.7..4.1",
            "inside cell.floor",
        ],
    ),
    (
        "negative_exposure",
        MINIMAL + sub("per_hour: 10", "per_hour: -1", AREA),
        [
            "layout.yaml:13: human_access.areas[0].exposure.per_hour: out of range",
            "found -1",
            "expected a number >= 0",
        ],
    ),
    (
        "area_outside_floor",
        MINIMAL
        + sub("[[2, 0.2], [3, 0.2], [3, 1], [2, 1]]", "[[5, 5], [6, 5], [6, 6], [5, 6]]", AREA),
        ["human_access.areas[0].polygon: area lies outside the cell floor"],
    ),
    (
        "bad_edges",
        sub("    base:", "    tool: {sphere: {radius: 0.05}, edges: sharp}\n    base:"),
        [
            "robots[0].tool.edges: not an allowed value",
            "found 'sharp'",
            "'blunt', 'edged' or 'pointed'",
        ],
    ),
    (
        "tool_two_shapes",
        sub(
            "    base:",
            "    tool: {sphere: {radius: 0.05}, box: {size: [0.1, 0.1, 0.1]}}\n    base:",
        ),
        [
            "robots[0].tool: tool needs exactly one of capsule, box, sphere, mesh",
            "found box, sphere",
        ],
    ),
    (
        "bad_id",
        sub("id: r1", "id: my robot"),
        ["robots[0].id: not a valid id", "found 'my robot'"],
    ),
    (
        "zero_persons",
        MINIMAL + AREA + "      persons: 0\n",
        ["human_access.areas[0].persons: out of range", "found 0", "expected a number >= 1"],
    ),
    (
        "device_unknown_robot",
        MINIMAL + "safety_devices:\n  - {id: s1, kind: laser_scanner, robots: [r2]}\n",
        ["safety_devices[0].robots[0]: unknown robot", "found 'r2'"],
    ),
    (
        "unknown_device_kind",
        MINIMAL + "safety_devices:\n  - {id: s1, kind: force_field}\n",
        ["safety_devices[0].kind: not an allowed value", "'laser_scanner'"],
    ),
    (
        "bad_edition",
        MINIMAL + "assessment: {iso13855_edition: 2019}\n",
        ["assessment.iso13855_edition: not an allowed value", "found '2019'", "'2010' or '2024'"],
    ),
    (
        "robots_not_list",
        sub(
            "robots:\n  - id: r1\n    model: ur5\n    base: {xyz: [1, 1, 0]}\n",
            "robots: {id: r1}\n",
        ),
        ["layout.yaml:5: robots: wrong type", "expected a list"],
    ),
]


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "layout.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(("text", "fragments"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_layout_exit_2_with_precise_message(tmp_path, capsys, text, fragments):
    path = _write(tmp_path, text)
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "Traceback" not in out
    assert out == ""
    assert err.startswith("error: ")
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in:\n{err}"
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


def test_cases_are_distinct():
    texts = [c[1] for c in CASES]
    assert len(CASES) >= 30
    assert len(set(texts)) == len(texts)
    assert len({c[0] for c in CASES}) == len(CASES)


def test_all_issues_reported_together(tmp_path):
    text = sub("xyz: [1, 1, 0]", "xyz: [1, 1]")
    text = sub("name: test cell", "name: 5", text) + "assessment: {resolution: -1, metod: x}\n"
    with pytest.raises(LayoutError) as info:
        load_layout(_write(tmp_path, text))
    err = info.value
    paths = sorted(i.key_path for i in err.issues)
    assert paths == [
        "assessment.metod",
        "assessment.resolution",
        "name",
        "robots[0].base.xyz",
    ]
    assert {i.line for i in err.issues} == {2, 8, 9}
    assert str(err).startswith("4 problems:")


def test_yaml_line_numbers_deep(tmp_path):
    text = (
        MINIMAL
        + AREA
        + "    - id: a2\n      polygon: [[0, 0], [1, 1], [1, 0], [0, 1]]\n      exposure: {per_hour: 1, duration_s: 1}\n"
    )
    with pytest.raises(LayoutError) as info:
        load_layout(_write(tmp_path, text))
    (issue,) = info.value.issues
    assert issue.key_path == "human_access.areas[1].polygon"
    assert issue.line == 15
    assert text.splitlines()[issue.line - 1].strip().startswith("polygon:")


def test_file_outside_tree_refused(tmp_path):
    (tmp_path / "secret.stl").write_bytes(b"solid x\nendsolid x\n")
    cell = tmp_path / "cell"
    cell.mkdir()
    text = (
        MINIMAL
        + "objects:\n  - id: jig\n    kind: fixture\n    mesh: {file: ../secret.stl, xyz: [2, 2, 0]}\n"
    )
    with pytest.raises(LayoutError) as info:
        load_layout(_write(cell, text))
    (issue,) = info.value.issues
    assert issue.key_path == "objects[0].mesh.file"
    assert issue.line == 12
    assert "outside the layout's folder tree" in issue.message
    assert issue.found == str((tmp_path / "secret.stl").resolve())
    # An absolute path outside is refused the same way.
    text2 = text.replace("../secret.stl", str(tmp_path / "secret.stl"))
    with pytest.raises(LayoutError, match="outside the layout's folder tree"):
        load_layout(_write(cell, text2))


def test_symlink_pointing_outside_refused(tmp_path):
    (tmp_path / "secret.urdf").write_text("<robot name='x'/>")
    cell = tmp_path / "cell"
    (cell / "models").mkdir(parents=True)
    os.symlink(tmp_path / "secret.urdf", cell / "models" / "arm.urdf")
    text = sub("model: ur5", "urdf: models/arm.urdf")
    with pytest.raises(LayoutError) as info:
        load_layout(_write(cell, text))
    (issue,) = info.value.issues
    assert issue.key_path == "robots[0].urdf"
    assert "outside the layout's folder tree" in issue.message


def test_package_dirs_allow_files_outside_tree_with_warning(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "arm.urdf").write_text("<robot name='x'/>")
    cell = tmp_path / "cell"
    cell.mkdir()
    text = sub("model: ur5", f"urdf: {pkg / 'arm.urdf'}\n    package_dirs: [{pkg}]")
    loaded = load_layout(_write(cell, text))
    assert loaded.layout.robots[0].urdf == pkg / "arm.urdf"
    assert any("package folder outside the layout's folder" in w for w in loaded.warnings)


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(LayoutError, match="file not found"):
        load_layout(tmp_path / "nope.yaml")
    with pytest.raises(LayoutError, match="is a folder"):
        load_layout(tmp_path)
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("cara: 1\nname: caf\xe9\n".encode("latin-1"))
    with pytest.raises(LayoutError, match="not UTF-8"):
        load_layout(bad)


@pytest.mark.parametrize("case", ["version", "unknown_nested_key"])
def test_subprocess_exit_2_no_traceback(tmp_path, case):
    text, fragments = next(c[1:] for c in CASES if c[0] == case)
    path = _write(tmp_path, text)
    proc = subprocess.run(
        [sys.executable, "-m", "cara", "check", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(__file__).resolve().parents[1],
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stdout == ""
    for fragment in fragments:
        assert fragment in proc.stderr


def test_unreadable_mesh_is_layout_error(tmp_path, capsys):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "bad.stl").write_text("not a mesh at all\n")
    text = MINIMAL + (
        "objects:\n  - id: jig\n    kind: fixture\n    mesh: {file: meshes/bad.stl, xyz: [2, 2, 0]}\n"
    )
    assert main(["check", str(_write(tmp_path, text))]) == 2
    err = capsys.readouterr().err
    assert "layout.yaml:12: objects[0].mesh.file: cannot read mesh" in err
    assert "Traceback" not in err
