"""Layout sanity checks (issue #14): each case refused or warned about at its key path."""

from __future__ import annotations

import pytest

from cara.cli import main
from cara.errors import LayoutError
from cara.layout import parse_layout
from cara.preflight import prepare

BASE = """\
cara: 1
name: sanity
cell:
  floor: [[0, 0], [4, 0], [4, 3], [0, 3]]
robots:
  - id: r1
    model: ur5
    base: {xyz: [1, 1, BASE_Z]}
    tool: {sphere: {radius: 0.03}, edges: blunt}
    payload: 1.0
    tcp_speed: 1.0
    stopping: {time: 0.3, distance: 0.2}
objects:
  - id: bench
    kind: table
    box: {size: [1.0, 0.8, 0.8], xyz: [1.2, 1.0, 0.4]}
human_access:
  areas:
    - id: op
      polygon: AREA
      exposure: {per_hour: 10, duration_s: 10}
"""
AREA_CLEAR = "[[0.5, 1.5], [2.0, 1.5], [2.0, 2.5], [0.5, 2.5]]"


def _layout(base_z="0.8", area=AREA_CLEAR, extra=""):
    return BASE.replace("BASE_Z", base_z).replace("AREA", area) + extra


def test_the_base_layout_is_clean(tmp_path):
    loaded = parse_layout(_layout(), tmp_path / "ok.yaml")
    assert loaded.warnings == ()


def test_robot_base_inside_its_table_is_an_error(tmp_path):
    with pytest.raises(LayoutError) as exc:
        parse_layout(_layout(base_z="0.5"), tmp_path / "in.yaml")
    msg = str(exc.value)
    assert (
        "robots[0].base.xyz: robot 'r1' base is inside object 'bench' (table, top at z = 0.8 m)"
        in msg
    )
    assert (
        "found [1, 1, 0.5]; expected the base on the object's top (z = 0.8) or clear of it" in msg
    )
    assert "stands on no object" not in msg


def test_robot_base_outside_the_floor_is_an_error(tmp_path, capsys):
    text = _layout(base_z="0").replace("xyz: [1, 1, 0]", "xyz: [6, 1, 0]")
    path = tmp_path / "out.yaml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "robots[0].base.xyz: robot 'r1' base is outside the cell floor" in err
    assert "found x 6, y 1; expected a point inside cell.floor (x 0..4, y 0..3)" in err


def test_area_overlapping_a_solid_object_is_warned(tmp_path):
    area = "[[0.5, 0.5], [2.0, 0.5], [2.0, 2.5], [0.5, 2.5]]"  # covers the bench footprint
    loaded = parse_layout(_layout(area=area), tmp_path / "a.yaml")
    (w,) = [w for w in loaded.warnings if "overlaps object" in w]
    # the bench footprint x 0.7..1.7, y 0.6..1.4 lies wholly inside the area: 0.8 m²
    assert w.startswith(
        "human_access.areas[0].polygon (line 20): area 'op' overlaps object 'bench' (table) by 0.8 m² of its 3 m²"
    )


def test_area_touching_an_object_or_under_a_raised_one_is_fine(tmp_path):
    touching = "[[0.5, 1.4], [2.0, 1.4], [2.0, 2.5], [0.5, 2.5]]"  # shares the bench's edge
    assert parse_layout(_layout(area=touching), tmp_path / "t.yaml").warnings == ()
    shelf = "  - id: shelf\n    kind: box\n    box: {size: [1, 0.5, 0.1], xyz: [1.2, 2.0, 2.0]}\n"
    text = _layout(extra="").replace("human_access:", "human_access:", 1)
    text = text.replace("objects:\n", "objects:\n" + shelf, 1)
    warnings = parse_layout(text, tmp_path / "s.yaml").warnings
    assert not any("overlaps object" in w for w in warnings)  # (the shelf floats: its own warning)


def test_task_region_out_of_reach_is_warned(tmp_path):
    far = "tasks:\n  - id: far_task\n    robot: r1\n    region: {box: {size: [0.2, 0.2, 0.2], xyz: [3.8, 2.8, 1.0]}}\n"
    near = far.replace("[3.8, 2.8, 1.0]", "[1.3, 1.0, 1.0]").replace("far_task", "near_task")
    path = tmp_path / "t.yaml"
    path.write_text(_layout(extra=far + near[6:]))
    p = prepare(path, resolution=0.1)
    (w,) = [w for w in p.loaded.warnings if w.startswith("tasks[")]
    assert w.startswith(
        "tasks[0].region: task 'far_task' lies outside everything robot 'r1' can reach"
    )


def test_robot_without_a_tool_is_warned(tmp_path, capsys):
    path = tmp_path / "nt.yaml"
    path.write_text(_layout().replace("    tool: {sphere: {radius: 0.03}, edges: blunt}\n", ""))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert (
        "robots[0].tool (line 6): robot 'r1' has no tool: the bare flange is assessed and its contact edges are taken as 'pointed'"
        in out
    )
