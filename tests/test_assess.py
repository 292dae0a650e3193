"""End-to-end `cara assess`: outputs against the layout-format contract, exit codes, atomicity."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cara.body import BODY_REGIONS
from cara.cli import main

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "layouts" / "ur5_workbench.yaml"
RES = "0.05"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("ur5") / "report"
    assert main(["assess", str(UR5), "-o", str(out), "--resolution", RES, "-q"]) == 0
    doc = json.loads((out / "assessment.json").read_text())
    with np.load(out / "zones.npz", allow_pickle=False) as z:
        grids = {k: z[k] for k in z.files}
    return out, doc, grids


def test_assessment_json_follows_the_format(report):
    out, doc, _ = report
    assert doc["schema"] == "cara.assessment/1"
    assert doc["layout"]["name"] == "UR5 screw-driving workbench"
    assert doc["layout"]["sha256"] == hashlib.sha256(UR5.read_bytes()).hexdigest()
    (robot,) = doc["robots"]
    assert robot["id"] == "ur5"
    reach = robot["reach"]
    assert reach["voxel_size_m"] == pytest.approx(0.05)
    lo, hi = np.array(reach["bounds"])
    assert np.all(hi > lo) and reach["volume_m3"] > 1.0
    zone_ids = {z["id"] for z in doc["hazard_zones"]}
    assert zone_ids
    for z in doc["hazard_zones"]:
        assert {"id", "robot", "type", "body_regions", "volume_m3", "bounds", "areas"} <= set(z)
        assert z["type"] in ("impact", "crushing")
        assert set(z["body_regions"]) <= set(BODY_REGIONS)
        # the declared station and the rest of the floor people can walk onto
        assert (
            z["areas"]
            == ["operator_station", doc["cell"]["undeclared_area"]]
            == [
                "operator_station",
                "floor",
            ]
        )
    measure_ids = {m["id"] for m in doc["measures"]}
    for m in doc["measures"]:
        assert {"id", "kind", "parameters", "standard"} <= set(m)
    assert {r["hazard_zone"] for r in doc["risks"]} == zone_ids
    for r in doc["risks"]:
        assert {"severity", "frequency", "avoidance", "plr"} <= set(r["before"])
        assert {"severity", "frequency", "avoidance", "plr"} <= set(r["after"])
        assert set(r["measures"]) <= measure_ids
    assert isinstance(doc["warnings"], list)
    assert (out / "report.html").stat().st_size > 10_000


def test_zones_npz_grids_are_consistent(report):
    _, doc, grids = report
    origin, size = grids["origin"], float(grids["voxel_size"])
    assert origin.shape == (3,) and size == pytest.approx(0.05)
    reach = grids["ur5_reach"]
    assert reach.dtype == bool and reach.ndim == 3
    vol = doc["robots"][0]["reach"]["volume_m3"]
    assert reach.sum() * size**3 == pytest.approx(vol, rel=1e-6)
    for z in doc["hazard_zones"]:
        g = grids[z["id"]]
        assert g.shape == reach.shape and g.dtype == bool
        assert not (g & ~reach).any(), "a hazard zone must lie inside the robot's reach"
        assert g.sum() * size**3 == pytest.approx(z["volume_m3"], rel=1e-6)
        idx = np.argwhere(g)
        lo = origin + size * idx.min(axis=0)
        hi = origin + size * (idx.max(axis=0) + 1)
        np.testing.assert_allclose(z["bounds"], [lo, hi], atol=1e-9)


def test_fk_points_lie_in_the_written_reach_grid(report):
    """The conservative property, end to end through zones.npz (above the floor), for the
    configurations in which no moving link penetrates the workbench, fence or floor (the
    collision-aware reach excludes the others)."""
    from cara.access import scene_from_layout
    from cara.geometry import GridSpec
    from cara.geometry.cell import cell_solids
    from cara.geometry.configspace import moving_links
    from cara.layout import load_layout
    from cara.robots import load_robot

    _, _, grids = report
    loaded = load_layout(UR5)
    robot = load_robot(loaded.layout.robots[0], loaded.root)
    spec = GridSpec(tuple(grids["origin"]), float(grids["voxel_size"]), grids["ur5_reach"].shape)
    solids = cell_solids(loaded.layout, scene_from_layout(loaded), spec)
    rng = np.random.default_rng(7)
    meshes = robot.collision_meshes()
    samples = {
        k: m.sample(60, seed=1) if hasattr(m, "sample") else m.vertices for k, m in meshes.items()
    }
    origin, size = grids["origin"], float(grids["voxel_size"])
    reach = grids["ur5_reach"]
    lo, hi = robot.lower, robot.upper
    free = 0
    for _ in range(250):
        q = lo + (hi - lo) * rng.random(robot.nq)
        poses = robot.link_poses(q)
        moving = [
            samples[k] @ poses[k][:3, :3].T + poses[k][:3, 3]
            for k in moving_links(robot) & set(samples)
        ]
        if np.any(solids.distance_to_eroded(np.concatenate(moving)) <= 0):
            continue  # a link in the bench, fence or floor: not a configuration of the robot
        free += 1
        for link, pts in samples.items():
            T = poses[link]
            p = pts @ T[:3, :3].T + T[:3, 3]
            p = p[p[:, 2] >= 0.0]  # the grid starts at the (solid) floor
            idx = np.floor((p - origin) / size).astype(int)
            assert np.all(idx >= 0) and np.all(idx < reach.shape)
            assert reach[idx[:, 0], idx[:, 1], idx[:, 2]].all(), f"{link} point outside reach"
    assert free > 100


def test_operator_zone_gets_plr_scanner_field_pfl_speeds_and_lower_residual(report):
    _, doc, _ = report
    measures = {m["id"]: m for m in doc["measures"]}
    impact = next(r for r in doc["risks"] if r["hazard_zone"].startswith("ur5-impact"))
    assert impact["before"]["plr"] in "abcde"
    kinds = {measures[m]["kind"] for m in impact["measures"]}
    assert "ssm" in kinds
    ssm = next(measures[m] for m in impact["measures"] if measures[m]["kind"] == "ssm")
    field = np.array(ssm["parameters"]["protective_field"])
    assert field.ndim == 2 and field.shape[1] == 2 and len(field) >= 3
    speeds = [
        q
        for m in doc["measures"]
        for q in m.get("quantities", [])
        if q.get("unit") == "m/s" and "15066" in str(q.get("standard", ""))
    ]
    assert len({q["name"] for q in speeds}) >= 2, "PFL speeds per body region expected"
    ranks = [(r["before"]["rank"], r["after"]["rank"]) for r in doc["risks"]]
    assert all(a <= b for b, a in ranks)
    # the SSM stop, speed monitoring and axis limiting are safety functions: rated with the
    # hazard's PLr, never credited with a lower one (issue #12); the residual risk is stated
    sfs = doc["safety_functions"]
    for r in doc["risks"]:
        mine = [sf for sf in sfs if r["hazard_zone"] in sf["hazard_zones"]]
        assert mine and all(sf["plr"] >= r["before"]["plr"] for sf in mine)
        assert r["residual"]["text"] and set(r["residual"]["conditions"]) == {
            sf["id"] for sf in mine
        }


def test_fail_on_levels(tmp_path):
    out = tmp_path / "r"
    args = ["assess", str(UR5), "-o", str(out), "--resolution", RES, "-q"]
    assert main([*args, "--fail-on", "a"]) == 1
    # the bench's residual stays PLr e (head/face reachable; safety functions are rated, never
    # credited with a lower PLr): --fail-on e fails; a cell without hazards passes
    assert main([*args, "--fail-on", "e"]) == 1
    far = ROOT / "tests" / "data" / "heldout" / "far_area.yaml"
    far_args = ["assess", str(far), "-o", str(tmp_path / "far"), "--resolution", RES, "-q"]
    assert main([*far_args, "--fail-on", "a"]) == 0
    assert main([*args, "--fail-on", "z"]) == 2


def test_bad_layout_exits_2_and_leaves_the_earlier_report_untouched(report, tmp_path, capsys):
    out, _, _ = report
    target = tmp_path / "kept"
    shutil.copytree(out, target)
    before = {p.name: p.read_bytes() for p in target.iterdir()}
    bad = tmp_path / "bad.yaml"
    bad.write_text(UR5.read_text().replace("xyz: [0.0, 0.0, 0.80]", "xyz: [0.0, 0.80]"))
    assert main(["assess", str(bad), "-o", str(target), "-q"]) == 2
    err = capsys.readouterr().err
    assert "robots[0].base.xyz" in err and "Traceback" not in err
    assert {p.name: p.read_bytes() for p in target.iterdir()} == before


def test_assess_never_imports_torch(tmp_path):
    code = (
        "import sys\nfrom cara.cli import main\n"
        f"rc = main(['assess', {str(UR5)!r}, '-o', {str(tmp_path / 'o')!r}, '--resolution', '0.1', '-q'])\n"
        "assert rc == 0, rc\n"
        "bad = [m for m in ('torch', 'stable_baselines3') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_grid_starts_at_the_floor(report):
    _, doc, grids = report
    assert grids["origin"][2] == pytest.approx(0.0)
    assert doc["assessment"]["grid"]["origin"][2] == pytest.approx(0.0)
    assert any("starts at the floor" in a["text"] for a in doc["assumptions"])


def test_footprint_is_the_convex_hull_of_the_occupied_columns():
    from shapely.geometry import MultiPoint, Polygon

    from cara.geometry.cell import footprint_hull as footprint_polygon
    from cara.geometry.grid import GridSpec, VoxelGrid

    spec = GridSpec((-1.0, 0.5, 0.0), 0.1, (12, 9, 4))
    occ = np.zeros(spec.shape, dtype=bool)
    occ[2, 3, 1] = occ[9, 1, 0] = occ[5, 7, 3] = occ[4:7, 2:5, 2] = True
    cols = np.argwhere(occ.any(axis=2))
    corners = [
        (-1.0 + 0.1 * (i + a), 0.5 + 0.1 * (j + b)) for i, j in cols for a in (0, 1) for b in (0, 1)
    ]
    expected = MultiPoint(corners).convex_hull
    got = Polygon(footprint_polygon(VoxelGrid(spec, occ)))
    assert got.symmetric_difference(expected).area < 1e-12
    assert footprint_polygon(VoxelGrid(spec, np.zeros(spec.shape, dtype=bool))) == []
