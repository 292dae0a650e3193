"""Loading the example layouts and the layout API (poses, paths, warnings, frozen models)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
import trimesh
from pydantic import ValidationError
from scipy.spatial.transform import Rotation

from cara.layout import (
    BUILTIN_MODEL_IDS,
    Layout,
    LoadedLayout,
    Pose,
    load_layout,
    parse_layout,
)

REPO = Path(__file__).resolve().parents[1]
LAYOUTS = REPO / "layouts"
EXAMPLES = ["ur5_workbench.yaml", "fetch_cell.yaml", "panda_cell.yaml", "three_robot_cell.yaml"]
NOMINAL_REACH = {"ur5": 0.85, "ur10": 1.3, "panda": 0.855}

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


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_layouts_load_without_warnings(name):
    loaded = load_layout(LAYOUTS / name)
    assert isinstance(loaded, LoadedLayout)
    # only the true one: a robot declared without a tool (its flange is taken as 'pointed')
    assert loaded.warnings == tuple(
        w
        for i, r in enumerate(loaded.layout.robots)
        if r.tool is None
        for w in loaded.warnings
        if w.startswith(f"robots[{i}].tool ") and "has no tool" in w
    )
    assert loaded.path == LAYOUTS / name and loaded.root == LAYOUTS
    assert loaded.sha256 == hashlib.sha256((LAYOUTS / name).read_bytes()).hexdigest()
    lay = loaded.layout
    assert lay.human_access is not None and lay.tasks
    assert {o.kind for o in lay.objects} >= {"table", "fixture"}
    for robot in lay.robots:
        assert robot.model in BUILTIN_MODEL_IDS
        assert robot.stopping is not None and robot.tcp_speed is not None
    for task in lay.tasks:
        robot = lay.robot(task.robot)
        if robot.model in NOMINAL_REACH:  # the region centre is within nominal reach
            d = np.linalg.norm(np.subtract(task.region.box.xyz, robot.base.xyz))
            assert d < NOMINAL_REACH[robot.model]


def test_ur5_workbench_is_the_format_example():
    doc = (REPO / "docs" / "layout-format.md").read_text()
    example = doc.split("```yaml\n")[1].split("```")[0]
    assert (LAYOUTS / "ur5_workbench.yaml").read_text() == example


def test_paths_resolved_absolute_and_mesh_real():
    lay = load_layout(LAYOUTS / "ur5_workbench.yaml").layout
    jig = lay.objects[1]
    assert jig.mesh.file == LAYOUTS / "meshes" / "jig.stl"
    assert jig.mesh.file.is_absolute()
    mesh = trimesh.load(jig.mesh.file, force="mesh")
    np.testing.assert_allclose(mesh.extents, [0.2, 0.15, 0.1], atol=1e-6)
    assert mesh.bounds[0, 2] == pytest.approx(0.0)  # origin at the bottom: rests at xyz


def test_fetch_base_on_floor_and_panda_on_table():
    fetch = load_layout(LAYOUTS / "fetch_cell.yaml").layout.robot("fetch")
    assert fetch.model == "fetch" and fetch.base.xyz[2] == 0.0
    panda = load_layout(LAYOUTS / "panda_cell.yaml").layout.robot("panda")
    assert 0.75 <= panda.base.xyz[2] <= 0.9
    three = load_layout(LAYOUTS / "three_robot_cell.yaml").layout
    assert [r.model for r in three.robots] == ["ur5", "panda", "ur10"]
    with pytest.raises(KeyError, match="robots: \\['ur5', 'panda', 'ur10'\\]"):
        three.robot("kuka")


def test_pose_matrix_fixed_axis_xyz_degrees():
    rng = np.random.default_rng(7)
    for _ in range(20):
        rpy = rng.uniform(-180, 180, 3)
        xyz = rng.uniform(-2, 2, 3)
        m = Pose(xyz=tuple(xyz), rpy=tuple(rpy)).matrix()
        assert m.shape == (4, 4)
        expected = Rotation.from_euler("xyz", rpy, degrees=True).as_matrix()  # extrinsic
        np.testing.assert_allclose(m[:3, :3], expected, atol=1e-12)
        np.testing.assert_allclose(m[:3, 3], xyz)
        np.testing.assert_allclose(m[3], [0, 0, 0, 1])
    yaw90 = Pose(xyz=(0, 0, 0), rpy=(0, 0, 90)).matrix()
    np.testing.assert_allclose(yaw90[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    assert Pose(xyz=(1, 2, 3)).rpy == (0.0, 0.0, 0.0)


def test_models_are_frozen_and_strict():
    lay = load_layout(LAYOUTS / "ur5_workbench.yaml").layout
    with pytest.raises(ValidationError):
        lay.name = "other"
    with pytest.raises(ValidationError):
        lay.robots[0].base.xyz = (1.0, 2.0, 3.0)
    assert isinstance(lay.robots, tuple) and isinstance(lay.cell.floor, tuple)


def test_without_context_paths_stay_as_written():
    data = {
        "cara": 1,
        "name": "x",
        "cell": {"floor": [[0, 0], [1, 0], [1, 1]]},
        "robots": [{"id": "r", "urdf": "models/a.urdf", "base": {"xyz": [0, 0, 0]}}],
    }
    assert Layout.model_validate(data).robots[0].urdf == Path("models/a.urdf")
    resolved = Layout.model_validate(data, context={"root": "/x/y"}).robots[0].urdf
    assert resolved == Path("/x/y/models/a.urdf")


def test_defaults_and_warnings_of_minimal_layout(tmp_path):
    loaded = parse_layout(MINIMAL, tmp_path / "m.yaml")
    lay = loaded.layout
    assert lay.assessment.resolution == 0.02
    assert lay.assessment.method == "iso13849"
    assert lay.assessment.iso13855_edition == "2010"
    assert lay.objects == () and lay.human_access is None
    w = "\n".join(loaded.warnings)
    assert len(loaded.warnings) == 3
    assert "human_access" in w and "floor not closed off" in w
    assert "robots[0].tool (line 6): robot 'r1' has no tool" in w
    assert "robots[0] (line 6): robot 'r1': stopping, tcp_speed, payload not given" in w
    assert "worst-case defaults of built-in model 'ur5'" in w


def test_population_defaults_per_standards():
    text = MINIMAL + (
        "human_access:\n  areas:\n    - id: a\n      polygon: [[0, 0], [1, 0], [1, 1]]\n"
        "      exposure: {per_hour: 1, duration_s: 1}\n"
    )
    pop = parse_layout(text, "/tmp/p.yaml").layout.human_access.population
    assert pop.stature == (1.505, 1.855) and pop.shoes == 0.025 and pop.helmet == 0.0


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (
            "assessment: {resolution: 0.2}\n",
            "assessment.resolution (line 9): resolution 0.2 m is very coarse",
        ),
        ("assessment: {resolution: 0.001}\n", "resolution 0.001 m is very fine"),
        (
            "objects:\n  - id: shelf\n    kind: box\n    box: {size: [0.5, 0.5, 0.1], xyz: [3, 2, 1.0]}\n",
            "objects[0] (line 10): object 'shelf' floats",
        ),
        (
            "objects:\n  - id: pit\n    kind: box\n    box: {size: [0.5, 0.5, 0.4], xyz: [3, 2, 0.0]}\n",
            "object 'pit' reaches below the floor",
        ),
        (
            "human_access:\n  areas:\n    - id: a\n      polygon: [[3, 2], [5, 2], [5, 2.5], [3, 2.5]]\n"
            "      exposure: {per_hour: 1, duration_s: 1}\n",
            "area 'a' lies partly outside the cell floor",
        ),
    ],
)
def test_warnings(tmp_path, extra, fragment):
    loaded = parse_layout(MINIMAL + extra, tmp_path / "w.yaml")
    assert any(fragment in w for w in loaded.warnings), loaded.warnings


def test_warning_huge_cell_and_unsupported_base(tmp_path):
    text = MINIMAL.replace("[[0, 0], [4, 0], [4, 3], [0, 3]]", "[[0, 0], [4000, 0], [4000, 3000]]")
    text = text.replace("xyz: [1, 1, 0]", "xyz: [3000, 1, 0.8]")
    w = "\n".join(parse_layout(text, tmp_path / "h.yaml").warnings)
    assert "huge cell: 4000 m x 3000 m" in w
    assert "base at z = 0.8 m stands on no object" in w


def test_supported_objects_do_not_warn(tmp_path):
    text = MINIMAL.replace("xyz: [1, 1, 0]", "xyz: [1, 1, 0.8]") + (
        "objects:\n"
        "  - {id: t, kind: table, box: {size: [2, 1, 0.8], xyz: [1.5, 1, 0.4]}}\n"
        "  - {id: f, kind: fixture, box: {size: [0.2, 0.2, 0.1], xyz: [2, 1, 0.85]}}\n"
    )
    loaded = parse_layout(text, tmp_path / "s.yaml")
    assert not any("floats" in w or "stands on no object" in w for w in loaded.warnings)


def test_yaml12_exponent_floats_and_int_edition(tmp_path):
    text = MINIMAL + "    tcp_speed: 5e-1\nassessment: {iso13855_edition: 2024, resolution: 2E-2}\n"
    lay = parse_layout(text, tmp_path / "e.yaml").layout
    assert lay.robots[0].tcp_speed == 0.5
    assert lay.assessment.iso13855_edition == "2024"
    assert lay.assessment.resolution == 0.02


def test_select_task_chooses_one_task_and_its_robot():
    """One choice of a task for the envs, ``cara scenarios``, ``cara verify`` and ``cara train``
    (cara.layout.select.select_task), on the bundled three-robot cell."""
    from cara.errors import LayoutError
    from cara.layout.select import select_task

    loaded = load_layout(LAYOUTS / "three_robot_cell.yaml")
    ids = [t.id for t in loaded.layout.tasks]
    robots = [r.id for r in loaded.layout.robots]
    for ti, task in enumerate(loaded.layout.tasks):
        by_id = select_task(loaded, task_id=task.id)
        assert (by_id.task_index, by_id.task.id, by_id.robot.id) == (ti, task.id, task.robot)
        assert robots[by_id.robot_index] == task.robot
        # A robot with one task: that task without an id.
        if sum(t.robot == task.robot for t in loaded.layout.tasks) == 1:
            assert select_task(loaded, robot_id=task.robot) == by_id
    with pytest.raises(LayoutError, match="several tasks: choose one") as e:
        select_task(loaded)
    assert str(ids) in str(e.value) and str(loaded.path) in str(e.value)
    with pytest.raises(LayoutError, match=r"tasks\[2\]\.robot: the task belongs to another robot"):
        select_task(loaded, "ur5", "palletise")
    with pytest.raises(LayoutError, match=r"robots: no robot with this id; found 'kuka'"):
        select_task(loaded, "kuka")
    with pytest.raises(LayoutError, match=r"tasks: no task with this id; found 'weld'"):
        select_task(loaded, task_id="weld")
