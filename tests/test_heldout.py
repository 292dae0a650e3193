"""Held-out layouts (tests/data/heldout/) through the real `cara assess` pipeline at 5 cm.

Each layout exercises something the example layouts do not (no access areas, a URDF with
package:// STL meshes, an MJCF arm, a ceiling mount, narrowed axes, two robots on one area, a
closed tall fence, ISO 13855:2024, IEC 62061, HRN, hostile HTML text, a 20 m hall). The
assessments are shared per layout (module-scoped cache); the slow ones are marked ``slow``.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pytest

from cara.body import BODY_REGIONS
from cara.cli import main

HERE = Path(__file__).resolve().parent / "data" / "heldout"
RES = 0.05
SCHEME_KEYS = {
    "iso13849": {"severity", "frequency", "avoidance", "plr"},
    "iec62061": {"sil"},
    "hrn": {"band"},
}

FAST = [
    "custom_urdf",
    "mjcf_arm",
    "ceiling_gantry",
    "far_area",
    "hostile_html",
    "hrn",
    "iec62061",
    "scanner_iso13855_2024",
    "two_robots_shared",
    "fenced_cell",
    "no_areas",
]
SLOW = ["huge_cell", "yaw90", "fetch_bench", "narrowed_base", "panda_two_tables", "fence_openings"]
ALL = [pytest.param(n, id=n) for n in FAST] + [
    pytest.param(n, id=n, marks=pytest.mark.slow) for n in SLOW
]


class _Runs:
    """One `cara assess` per layout per test session (module scope)."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.cache: dict[str, tuple[int, Path, dict, dict]] = {}

    def __call__(self, name: str):
        if name not in self.cache:
            out = self.root / name
            layout = HERE / f"{name}.yaml"
            rc = main(["assess", str(layout), "-o", str(out), "--resolution", str(RES), "-q"])
            doc = json.loads((out / "assessment.json").read_text(encoding="utf-8"))
            with np.load(out / "zones.npz", allow_pickle=False) as z:
                grids = {k: z[k] for k in z.files}
            self.cache[name] = (rc, out, doc, grids)
        return self.cache[name]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return _Runs(tmp_path_factory.mktemp("heldout"))


def _centres(grid: np.ndarray, origin: np.ndarray, size: float) -> np.ndarray:
    return origin + size * (np.argwhere(grid) + 0.5)


def _layout(name: str):
    from cara.layout import load_layout

    return load_layout(HERE / f"{name}.yaml")


# ------------------------------------------------------------------ the format contract


@pytest.mark.parametrize("name", ALL)
def test_outputs_follow_the_format(run, name):
    rc, out, doc, grids = run(name)
    assert rc == 0
    loaded = _layout(name)
    lay = loaded.layout
    assert doc["schema"] == "cara.assessment/1"
    assert doc["layout"]["name"] == lay.name
    assert (
        doc["layout"]["sha256"] == hashlib.sha256((HERE / f"{name}.yaml").read_bytes()).hexdigest()
    )
    assert [r["id"] for r in doc["robots"]] == [r.id for r in lay.robots]
    area_ids = {a.id for a in lay.human_access.areas} if lay.human_access else set()
    area_ids.add(doc["cell"]["undeclared_area"] or "floor")  # the rest of the accessible floor
    for r in doc["robots"]:
        reach = r["reach"]
        assert reach["voxel_size_m"] == pytest.approx(RES)
        lo, hi = np.asarray(reach["bounds"], dtype=float)
        assert np.all(hi > lo) and reach["volume_m3"] > 0.05
    zone_ids = [z["id"] for z in doc["hazard_zones"]]
    assert len(zone_ids) == len(set(zone_ids))
    robot_ids = {r.id for r in lay.robots}
    for z in doc["hazard_zones"]:
        assert {"id", "robot", "type", "body_regions", "volume_m3", "bounds", "areas"} <= set(z)
        assert z["robot"] in robot_ids
        assert z["type"] in ("impact", "crushing")
        assert z["body_regions"] and set(z["body_regions"]) <= set(BODY_REGIONS)
        assert z["areas"] and set(z["areas"]) <= area_ids
    measures = {m["id"]: m for m in doc["measures"]}
    for m in doc["measures"]:
        assert {"id", "kind", "parameters", "standard"} <= set(m)
        assert any(ch.isdigit() for ch in m["standard"]), "the standard names its edition"
    assert sorted(r["hazard_zone"] for r in doc["risks"]) == sorted(zone_ids)
    keys = SCHEME_KEYS[lay.assessment.method]
    for r in doc["risks"]:
        assert keys <= set(r["before"]) and keys <= set(r["after"])
        assert set(r["measures"]) <= set(measures)
    assert isinstance(doc["warnings"], list)
    html = (out / "report.html").read_text(encoding="utf-8")
    assert html.startswith("<!DOCTYPE html>") and "</html>" in html[-200:]
    remote = re.findall(
        r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//|url\(\s*["']?(?:https?:)?//|@import""", html
    )
    assert not remote, f"the report must open offline: {remote[:3]}"


@pytest.mark.parametrize("name", ALL)
def test_zones_npz_grids_match_the_document(run, name):
    _, _, doc, grids = run(name)
    origin, size = grids["origin"], float(grids["voxel_size"])
    assert origin.shape == (3,) and origin.dtype.kind == "f" and size == pytest.approx(RES)
    expected = {f"{r['id']}_reach" for r in doc["robots"]} | {z["id"] for z in doc["hazard_zones"]}
    assert set(grids) == expected | {"origin", "voxel_size"}
    shape = grids[f"{doc['robots'][0]['id']}_reach"].shape
    for r in doc["robots"]:
        g = grids[f"{r['id']}_reach"]
        assert g.dtype == bool and g.shape == shape
        assert g.sum() * size**3 == pytest.approx(r["reach"]["volume_m3"], rel=1e-6)
    for z in doc["hazard_zones"]:
        g = grids[z["id"]]
        assert g.dtype == bool and g.shape == shape and g.any()
        assert not (g & ~grids[f"{z['robot']}_reach"]).any(), "zone outside its robot's reach"
        assert g.sum() * size**3 == pytest.approx(z["volume_m3"], rel=1e-6)
        idx = np.argwhere(g)
        lo = origin + size * idx.min(axis=0)
        hi = origin + size * (idx.max(axis=0) + 1)
        np.testing.assert_allclose(z["bounds"], [lo, hi], atol=1e-9)


@pytest.mark.parametrize("name", ALL)
def test_no_hazard_zone_below_the_floor(run, name):
    """People stand on the floor: no hazard-zone voxel lies wholly below z = 0."""
    _, _, doc, grids = run(name)
    origin, size = grids["origin"], float(grids["voxel_size"])
    for z in doc["hazard_zones"]:
        top = origin[2] + size * (np.argwhere(grids[z["id"]])[:, 2] + 1)
        assert top.min() > 1e-9, f"{z['id']}: voxels below the floor (top at {top.min():.3f} m)"


# ------------------------------------------------------------------ conservative reach


@pytest.mark.parametrize("name", ["custom_urdf", "mjcf_arm", "ceiling_gantry", "two_robots_shared"])
def test_link_surfaces_lie_in_the_written_reach(run, name):
    """Seeded configurations within the limits in which no moving link penetrates a solid of
    the cell (the collision-aware reach excludes the others): every sampled collision-surface
    point of every link (base pose applied: ceiling mount, yaw 180°, URDF/MJCF) is in the
    zones.npz reach."""
    from cara.access import scene_from_layout
    from cara.geometry import GridSpec
    from cara.geometry.cell import cell_solids
    from cara.geometry.configspace import moving_links
    from cara.robots import load_robot

    _, _, doc, grids = run(name)
    loaded = _layout(name)
    origin, size = grids["origin"], float(grids["voxel_size"])
    shape = grids[f"{loaded.layout.robots[0].id}_reach"].shape
    solids = cell_solids(
        loaded.layout, scene_from_layout(loaded), GridSpec(tuple(origin), size, shape)
    )
    rng = np.random.default_rng(11)
    for spec in loaded.layout.robots:
        robot = load_robot(spec, loaded.root)
        reach = grids[f"{spec.id}_reach"]
        samples = {
            k: (m.sample(40, seed=3) if hasattr(m, "sample") else np.asarray(m.vertices))
            for k, m in robot.collision_meshes().items()
        }
        lo, hi = np.asarray(robot.lower), np.asarray(robot.upper)
        moving = moving_links(robot) & set(samples)
        free = 0
        for _ in range(120):
            poses = robot.link_poses(lo + (hi - lo) * rng.random(robot.nq))
            placed = [samples[k] @ poses[k][:3, :3].T + poses[k][:3, 3] for k in moving]
            if np.any(solids.distance_to_eroded(np.concatenate(placed)) <= 0):
                continue
            free += 1
            for link, pts in samples.items():
                T = poses[link]
                p = pts @ T[:3, :3].T + T[:3, 3]
                p = p[p[:, 2] >= 0.0]  # the assessment grid starts at the (solid) floor
                idx = np.floor((p - origin) / size).astype(int)
                assert np.all(idx >= 0) and np.all(idx < reach.shape), f"{link} off the grid"
                assert reach[idx[:, 0], idx[:, 1], idx[:, 2]].all(), f"{spec.id}.{link} outside"
        assert free >= 30, f"{spec.id}: only {free} collision-free configurations drawn"


def test_ceiling_robot_reaches_down_from_its_mount(run):
    _, _, doc, _ = run("ceiling_gantry")
    (r,) = doc["robots"]
    lo, hi = np.asarray(r["reach"]["bounds"])
    # UR5 hanging at z = 2.0 m: reach ~0.85 m + tool, mostly downwards; a sign error in the
    # mount would put the envelope around z = 2.0 + 0.09 upwards only
    assert lo[2] < 1.2 and hi[2] > 2.5
    assert np.allclose([lo[0] + hi[0], lo[1] + hi[1]], 0.0, atol=2 * RES)


def test_custom_urdf_reach_matches_the_arm(run):
    """qa_arm on a 0.75 m stand: yaw axis at the base, shoulder at 1.10 m, links 0.45 + 0.40,
    wrist 0.08 and a 0.08 m sphere tool (tip 0.16 m past the wrist joint), 40-60 mm radii.
    Stretched horizontally: 1.01 m + radius from the yaw axis. Lowest point: shoulder pitch
    limited to 100° (upper arm 10° below horizontal), forearm and wrist straight down:
    1.10 − 0.45·sin(10°) − 0.40 − 0.16 = 0.46 m, less a radius. Highest: 1.10 + 1.01 m."""
    _, _, doc, _ = run("custom_urdf")
    lo, hi = np.asarray(doc["robots"][0]["reach"]["bounds"])
    radius = max(-lo[0], hi[0], -lo[1], hi[1])
    assert 1.01 <= radius <= 1.01 + 0.06 + 0.15
    assert 0.46 - 0.06 - 0.15 <= lo[2] <= 0.46
    assert 2.11 <= hi[2] <= 2.11 + 0.06 + 0.15


# ------------------------------------------------------------------ safety properties


def test_far_operator_area_gets_no_hazard_zone(run):
    rc, _, doc, _ = run("far_area")
    assert rc == 0
    assert doc["hazard_zones"] == [] and doc["risks"] == []


def test_closed_tall_fence_keeps_the_outside_out(run):
    """2.8 m fences on all four sides of the UR10: the south side is solid, so no zone of the
    south area may lie inside the enclosure; the east fence's 30 mm square mesh admits hands
    by the ISO 13857 Table 4 distance only (120 mm; with voxel margins at most 0.25 m)."""
    _, _, doc, grids = run("fenced_cell")
    origin, size = grids["origin"], float(grids["voxel_size"])
    inner = 1.6
    for z in doc["hazard_zones"]:
        p = _centres(grids[z["id"]], origin, size)
        inside = (np.abs(p[:, 0]) < inner) & (np.abs(p[:, 1]) < inner)
        if "outside_east" in z["areas"]:
            inside &= p[:, 0] < inner - 0.25
        assert not inside.any(), (
            f"{z['id']} ({z['areas']}): {int(inside.sum())} voxels inside the closed fence, "
            f"e.g. {p[inside][0].round(3).tolist()}"
        )


def test_two_robots_each_get_zones_on_the_shared_area(run):
    _, _, doc, grids = run("two_robots_shared")
    by_robot = {}
    for z in doc["hazard_zones"]:
        by_robot.setdefault(z["robot"], set()).add(z["type"])
        # the shared station, and the rest of the floor people can walk onto
        assert z["areas"] == ["shared_station", doc["cell"]["undeclared_area"]]
    assert by_robot == {"left": {"impact", "crushing"}, "right": {"impact", "crushing"}}
    # mirrored robots (the right one turned 180° about z at x = 1.5): mirrored reach grids
    left, right = grids["left_reach"], grids["right_reach"]
    assert left.sum() == right.sum()


def test_defaults_and_derived_floor_are_warned_about(run):
    _, out, doc, _ = run("no_areas")
    text = " ".join(str(w) for w in doc["warnings"])
    assert "human_access" in text
    for key in ("tcp_speed", "stopping", "payload"):
        assert key in text
    (robot,) = doc["robots"]
    assert set(robot["model"]["defaults_used"]) == {
        "tcp_speed",
        "stopping.time",
        "stopping.distance",
        "payload",
    }
    # the worst-case default payload of a built-in model is its rated payload, not 0 kg
    rated = robot["model"]["datasheet"]["payload"]["value"]
    assert robot["payload_kg"] == pytest.approx(rated)
    assert {a for z in doc["hazard_zones"] for a in z["areas"]} == {"floor"}
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "not in the layout" in html, "the report marks the values that are defaults"


def test_hostile_text_is_escaped_in_the_report(run):
    _, out, doc, _ = run("hostile_html")
    lay = _layout("hostile_html").layout
    assert doc["layout"]["name"] == lay.name  # the JSON keeps the text as written
    html = (out / "report.html").read_text(encoding="utf-8")
    for raw in ("<script>alert(", "<img src=x", "</style><script>", "<!-- ]]>"):
        assert raw not in html
    assert html.count("&lt;script&gt;alert(1)&lt;/script&gt;") >= 2  # title and heading
    # the population source is shown in the report (layout-format: "shown in the report")
    assert "&lt;img src=x onerror=alert(2)&gt;" in html
    # every script element is the report's own (opened and closed in pairs, no inline text
    # from the layout): no unescaped layout text may open one
    assert html.lower().count("<script") == html.lower().count("</script>")


@pytest.mark.parametrize(
    ("name", "key", "levels", "standard"),
    [
        ("iec62061", "sil", {"SIL 1", "SIL 2", "SIL 3", "OM", "-"}, "IEC 62061"),
        ("hrn", "band", {"negligible", "low", "high", "unacceptable"}, "HRN"),
    ],
)
def test_schemes_use_their_own_levels(run, name, key, levels, standard):
    _, out, doc, _ = run(name)
    assert doc["assessment"]["method"] == name
    assert doc["risks"]
    for r in doc["risks"]:
        for side in ("before", "after"):
            assert r[side][key] in levels, r[side][key]
            assert "plr" not in r[side]
            assert r[side]["standard"].startswith(standard)
        assert r["after"]["rank"] <= r["before"]["rank"]
    assert standard in (out / "report.html").read_text(encoding="utf-8")


def test_iso13855_2024_edition_reaches_the_scanner_measure(run):
    _, out, doc, _ = run("scanner_iso13855_2024")
    assert doc["assessment"]["iso13855_edition"] == "2024"
    ssm = [m for m in doc["measures"] if m["kind"] == "ssm"]
    assert ssm
    for m in ssm:
        assert "ISO 13855:2024" in m["standard"]
        assert m["parameters"]["edition"] == "2024"
        (S,) = [q for q in m["quantities"] if q["name"] == "S"]
        assert "D_DS" in S["inputs"] and "C" not in S["inputs"]
        # S = 1600·T + 1200 + TZ + Z_R, T = 0.08 s sensor response (layout) + 0.05 s robot
        # reaction (default) + 0.35 s robot stop (layout)
        T = S["inputs"]["T"]["value"]
        assert T == pytest.approx(0.48)
        assert S["value"] == pytest.approx(
            1600 * T + 1200 + S["inputs"]["TZ"]["value"] + S["inputs"]["Z_R"]["value"]
        )
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "ISO 13855:2024" in html
    # the installed scanner's own field is drawn on the floor plan (layout polygon, y flipped)
    assert '<polygon class="device-field" points="-0.5,1.9 1.7,1.9 1.7,0.45 -0.5,0.45"' in html


def test_noncompliant_scanner_height_is_reported_not_a_crash(tmp_path):
    """A scanner mounted below ISO 13855's 15·(d − 50) for its resolution: `cara check` warns
    with the key path, `cara assess` finishes and marks the field as sized for the legal H."""
    text = (HERE / "scanner_iso13855_2024.yaml").read_text(encoding="utf-8")
    assert "    height: 0.3\n" in text
    bad = tmp_path / "low_scanner.yaml"
    bad.write_text(text.replace("    height: 0.3\n", "    height: 0.1\n"), encoding="utf-8")
    from cara.layout import load_layout

    warnings = [str(w) for w in load_layout(bad).warnings]
    assert any("safety_devices[0].height" in w and "0.3" in w for w in warnings), warnings
    out = tmp_path / "out"
    assert main(["assess", str(bad), "-o", str(out), "--resolution", str(RES), "-q"]) == 0
    doc = json.loads((out / "assessment.json").read_text(encoding="utf-8"))
    ssm = [m for m in doc["measures"] if m["kind"] == "ssm"]
    assert ssm and all("does not comply" in m["parameters"]["noncompliant"] for m in ssm)
    for m in ssm:
        (S,) = [q for q in m["quantities"] if q["name"] == "S"]
        assert S["inputs"]["H"]["value"] == pytest.approx(300.0)


@pytest.mark.slow
def test_narrowed_base_joint_shrinks_the_reach(run):
    """Pan 60..120° (arm plane within ±30° of the y axis), lift −150..−30°. The arm can still
    fold over its shoulder to the −y side, so y keeps its full extent; x does not: at most
    1.1·sin(30°) + the shoulder and wrist offsets (~0.25 m) + margins from the base, against
    ±1.1 m unrestricted; and the lift limit keeps it above z = 0.3 m."""
    _, _, doc, grids = run("narrowed_base")
    origin, size = grids["origin"], float(grids["voxel_size"])
    p = _centres(grids["ur5_reach"], origin, size)
    assert np.abs(p[:, 0]).max() < 0.95
    assert p[:, 1].max() > 1.0 and p[:, 1].min() < -1.0
    assert p[:, 2].min() > 0.3
    assert doc["robots"][0]["reach"]["volume_m3"] < 0.75 * 4 / 3 * np.pi * 1.1**3
    # the open floor around the bench is accessible too (issue #12): the area "floor"
    assert any("operator" in z["areas"] for z in doc["hazard_zones"])
    for z in doc["hazard_zones"]:
        assert set(z["areas"]) <= {"operator", "floor"}


@pytest.mark.slow
def test_huge_cell_far_corner_has_no_zone(run):
    _, _, doc, _ = run("huge_cell")
    assert doc["hazard_zones"]
    for z in doc["hazard_zones"]:
        assert "far_corner" not in z["areas"]
        lo, hi = np.asarray(z["bounds"])
        assert hi[0] < 5 and hi[1] < 5
