"""Software axis limits found and confirmed by re-running the reach geometry."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from cara.axis_limits import azimuth_interval
from cara.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_azimuth_interval_covers_every_arc_and_wraps():
    deg = np.deg2rad
    lo, hi = azimuth_interval(deg(np.array([10.0, 20, 40])), deg(np.array([1.0, 1, 1])))
    assert math.degrees(lo) % 360 == pytest.approx(9) and math.degrees(hi) % 360 == pytest.approx(
        41
    )
    # across ±180°: the interval is the short arc through 180°, not the long one through 0°
    lo, hi = azimuth_interval(deg(np.array([170.0, -170])), deg(np.array([2.0, 2])))
    assert math.degrees(hi - lo) == pytest.approx(24)
    for a in (175.0, 180.0, -175.0):
        x = math.radians(a)
        assert any(lo <= x + k * 2 * math.pi <= hi for k in (-1, 0, 1))
    # arcs all round the circle: no interval
    phi = deg(np.arange(0.0, 360.0, 10.0))
    assert azimuth_interval(phi, np.full(len(phi), deg(6.0))) is None


@pytest.fixture(scope="module")
def side_cell(tmp_path_factory):
    """The UR5 workbench in a longer cell, the operator standing 0.5 m beyond the far end of the
    table (+x) and the task behind the robot (-x): a base-joint limit can exclude the operator's zone."""
    d = tmp_path_factory.mktemp("side")
    shutil.copytree(ROOT / "layouts" / "meshes", d / "meshes")
    text = (ROOT / "layouts" / "ur5_workbench.yaml").read_text()
    text = (
        text.replace(
            "polygon: [[0.0, -1.4], [1.2, -1.4], [1.2, -0.4], [0.0, -0.4]]",
            "polygon: [[1.7, -1.0], [2.4, -1.0], [2.4, 1.0], [1.7, 1.0]]",
        )
        .replace(
            "floor: [[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]]",
            "floor: [[-1.5, -1.5], [3.5, -1.5], [3.5, 1.5], [-1.5, 1.5]]",
        )
        .replace("xyz: [2.0, 0.0, 0.7]", "xyz: [3.0, 0.0, 0.7]")
        .replace(
            "region: {box: {size: [0.6, 0.5, 0.3], xyz: [0.6, 0.0, 0.95]}}",
            "region: {box: {size: [0.3, 0.3, 0.2], xyz: [-0.5, 0.0, 1.0]}}",
        )
        # every floor people can walk onto is accessible: keep them off the other sides
        .replace(
            "      persons: 1\n",
            "      persons: 1\n  not_accessible:\n"
            "    - id: other_sides\n"
            "      polygon: [[-1.5, -1.5], [1.6, -1.5], [1.6, 1.5], [-1.5, 1.5]]\n"
            "      ensured_by: guard\n"
            "      measure: test cell, fixed guards around the robot's other sides\n",
        )
    )
    assert "1.7, -1.0" in text and "3.0, 0.0, 0.7" in text and "-0.5, 0.0, 1.0" in text
    assert "other_sides" in text
    (d / "side.yaml").write_text(text)
    out = d / "out"
    assert main(["assess", str(d / "side.yaml"), "-o", str(out), "--resolution", "0.05", "-q"]) == 0
    doc = json.loads((out / "assessment.json").read_text())
    with np.load(out / "zones.npz", allow_pickle=False) as z:
        grids = {k: z[k] for k in z.files}
    return d / "side.yaml", doc, grids


def test_confirmed_limits_really_exclude_the_zone(side_cell):
    from cara.geometry.grid import GridSpec
    from cara.geometry.reach import reach_volume
    from cara.layout import load_layout
    from cara.robots import load_robot

    path, doc, grids = side_cell
    checks = [
        m["parameters"]["geometry_check"]
        for m in doc["measures"]
        if m["kind"] == "axis_limits" and "geometry_check" in m["parameters"]
    ]
    confirmed = [c for c in checks if c["confirmed"]]
    assert confirmed, f"expected a confirmed base-joint limit, got {checks}"
    c = confirmed[0]
    assert c["tasks_reachable"] == {"screw_driving": True}
    assert c["reach_volume_after_m3"] < c["reach_volume_before_m3"]
    # independent re-check: reload with the limits, recompute the reach, intersect the zone
    loaded = load_layout(path)
    spec_r = loaded.layout.robots[0]
    limits = dict(spec_r.joint_limits or {})
    limits[c["joint"]] = (c["lower_deg"], c["upper_deg"])
    robot = load_robot(spec_r.model_copy(update={"joint_limits": limits}), loaded.root)
    zone = grids[c["zone"]]
    spec = GridSpec(tuple(grids["origin"]), float(grids["voxel_size"]), zone.shape)
    reach = reach_volume(robot, spec).grid.occupancy
    assert not (reach & zone).any()
    risk = next(r for r in doc["risks"] if r["hazard_zone"] == c["zone"])
    assert any("confirmed by re-running the reach" in a for a in risk["attention"])


def test_zone_above_the_base_cannot_be_excluded_by_the_base_joint(tmp_path):
    out = tmp_path / "o"
    ur5 = ROOT / "layouts" / "ur5_workbench.yaml"
    assert main(["assess", str(ur5), "-o", str(out), "--resolution", "0.05", "-q"]) == 0
    doc = json.loads((out / "assessment.json").read_text())
    checks = [
        m["parameters"]["geometry_check"]
        for m in doc["measures"]
        if m["kind"] == "axis_limits" and "geometry_check" in m["parameters"]
    ]
    assert checks and not any(c["confirmed"] for c in checks)
    assert all("base axis" in c["note"] or "every" in c["note"] for c in checks)


def test_fetch_base_axis_is_the_pan_joint_above_the_torso_lift():
    from cara.axis_limits import base_axis
    from cara.robots import load_builtin

    robot = load_builtin("fetch")
    assert robot.joint_names[0] == "torso_lift_joint"
    qi, name, _, direction = base_axis(robot)
    assert name == "shoulder_pan_joint" and qi == 1
    np.testing.assert_allclose(np.abs(direction), [0, 0, 1], atol=1e-9)


def test_with_limits_equals_loading_with_the_limits_and_keeps_the_others():
    """``RobotModel.with_limits`` (the axis-limit step's narrowed robot) gives the limits a
    reload with those software limits gives, keeps every other joint's own (software) limits
    and leaves the original untouched."""
    from cara.errors import ModelLoadError
    from cara.robots import load_builtin

    base = load_builtin("ur5", joint_limits={"elbow_joint": (-1.5, 1.5)})
    narrowed = base.with_limits({"shoulder_pan_joint": (-1.0, 0.5)})
    reloaded = load_builtin(
        "ur5", joint_limits={"elbow_joint": (-1.5, 1.5), "shoulder_pan_joint": (-1.0, 0.5)}
    )
    np.testing.assert_array_equal(narrowed.lower, reloaded.lower)
    np.testing.assert_array_equal(narrowed.upper, reloaded.upper)
    assert narrowed.lower[0] == -1.0 and narrowed.upper[0] == 0.5
    assert narrowed.lower[2] == -1.5  # elbow keeps the layout's software limit
    assert base.lower[0] == base.hardware_lower[0]  # the original is unchanged
    q = 0.5 * (narrowed.lower + narrowed.upper)
    np.testing.assert_allclose(narrowed.tcp_pose(q), reloaded.tcp_pose(q), atol=1e-12)
    # wider than the hardware: the intersection, as when loading
    wide = base.with_limits({"shoulder_pan_joint": (-10.0, 10.0)})
    assert wide.lower[0] == base.hardware_lower[0] and wide.upper[0] == base.hardware_upper[0]
    with pytest.raises(ModelLoadError, match="shoulder_pam"):
        base.with_limits({"shoulder_pam": (0.0, 1.0)})
    with pytest.raises(ModelLoadError, match="lower bound above upper"):
        base.with_limits({"shoulder_pan_joint": (1.0, 0.0)})
