"""cara.report: report.html from a real assessment document (the golden one of the UR5 workbench,
as `cara assess layouts/ur5_workbench.yaml` writes it) and grids made of simple shapes."""

from __future__ import annotations

import base64
import copy
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from cara.report import AssessmentError, load_assessment, render_report, write_report
from cara.report.escape import script_json
from cara.report.labels import humanise
from cara.report.voxmesh import boundary_quads, coarsen, footprint

#: The assessment document of layouts/ur5_workbench.yaml (tests/golden_support.py writes it:
#: the pipeline's document without its time stamp; the test puts one back).
SAMPLE = Path(__file__).parent / "data" / "golden" / "assessment" / "ur5_workbench.json"
GENERATED = "2026-12-18T12:00:00+00:00"
XSS = ["<script>alert(1)</script>", '"><img src=x onerror=alert(1)>']


def sample_document() -> dict:
    doc = json.loads(SAMPLE.read_text(encoding="utf-8"))
    doc["generated"] = GENERATED
    return doc


def centres(origin, voxel_size, shape) -> np.ndarray:
    """(nx, ny, nz, 3) voxel centres, metres."""
    return np.asarray(origin) + voxel_size * (np.indices(shape).transpose(1, 2, 3, 0) + 0.5)


def sample_grids(voxel_size: float = 0.04):
    """Reach = ball of 1.06 m about the UR5 base; each zone = reach ∩ its bounds box in the
    document, the crushing zone below z = 1 m (over the bench), the impact zone above it."""
    origin = np.array([-1.5, -1.5, 0.0])
    shape = tuple(int(round(v / voxel_size)) for v in (4.0, 3.0, 2.0))
    c = centres(origin, voxel_size, shape)
    reach = np.linalg.norm(c - [0.0, 0.0, 0.8], axis=-1) < 1.06
    grids = {"ur5_reach": reach}
    for z in sample_document()["hazard_zones"]:
        lo, hi = np.asarray(z["bounds"])
        grids[z["id"]] = reach & np.all((c > lo) & (c < hi), axis=-1)
    grids["ur5-crushing-1"] &= c[..., 2] < 1.0
    grids["ur5-impact-1"] &= c[..., 2] >= 1.0
    return grids, origin, voxel_size


class Elements(HTMLParser):
    """Collects start tags with attributes, the text outside scripts, and script bodies."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []
        self.text: list[str] = []
        self.scripts: list[str] = []
        self._in_script = False

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        self._in_script = tag == "script"
        if self._in_script:
            self.scripts.append("")

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = False

    def handle_data(self, data):
        if self._in_script:
            self.scripts[-1] += data
        else:
            self.text.append(data)


def parse(html: str) -> Elements:
    p = Elements()
    p.feed(html)
    p.close()
    return p


# --- voxel geometry for display --------------------------------------------------------


def boundary_faces(occ: np.ndarray, axis: int, positive: bool) -> np.ndarray:
    """Reference: (planes along axis, other two axes) bool mask of boundary faces."""
    pad = np.pad(occ, 1)
    lo = np.take(pad, np.arange(0, occ.shape[axis] + 1), axis=axis)
    hi = np.take(pad, np.arange(1, occ.shape[axis] + 2), axis=axis)
    sl = [slice(1, -1)] * 3
    sl[axis] = slice(None)
    lo, hi = lo[tuple(sl)], hi[tuple(sl)]
    m = (lo & ~hi) if positive else (hi & ~lo)
    others = [a for a in range(3) if a != axis]
    return np.transpose(m, (axis, *others))


def test_boundary_quads_tile_exactly_the_boundary_faces():
    rng = np.random.default_rng(7)
    occ = rng.random((11, 9, 7)) < 0.45
    occ[2:8, 1:7, 1:6] = True  # a solid block so that merging has work to do
    mesh = boundary_quads(occ, 0.05)
    assert mesh.count < sum(boundary_faces(occ, a, s).sum() for a in range(3) for s in (0, 1))
    for a in range(3):
        for s in (False, True):
            ref = boundary_faces(occ, a, s)
            got = np.zeros(ref.shape, dtype=np.int32)
            for code, p, u0, v0, du, dv in mesh.quads.astype(int):
                if code == 2 * a + int(s):
                    got[p, u0 : u0 + du, v0 : v0 + dv] += 1
            assert np.array_equal(got, ref.astype(np.int32)), (a, s)  # covered once, no overlap


def test_solid_box_is_six_quads():
    occ = np.zeros((6, 7, 8), dtype=bool)
    occ[1:4, 2:6, 3:8] = True
    q = boundary_quads(occ, 0.02).quads.astype(int)
    assert len(q) == 6
    areas = sorted(int(du * dv) for *_, du, dv in q)
    assert areas == sorted([4 * 5, 4 * 5, 3 * 5, 3 * 5, 3 * 4, 3 * 4])


def test_footprint_rects_and_outline():
    rng = np.random.default_rng(3)
    occ = rng.random((13, 10, 4)) < 0.2
    mask = occ.any(axis=2)
    fp = footprint(occ)
    got = np.zeros(mask.shape, dtype=np.int32)
    for i0, j0, di, dj in fp.rects:
        got[i0 : i0 + di, j0 : j0 + dj] += 1
    assert np.array_equal(got, mask.astype(np.int32))
    pad = np.pad(mask, 1)
    perimeter = np.count_nonzero(pad[1:] != pad[:-1]) + np.count_nonzero(pad[:, 1:] != pad[:, :-1])
    length = np.abs(fp.edges[:, 2] - fp.edges[:, 0]) + np.abs(fp.edges[:, 3] - fp.edges[:, 1])
    assert int(length.sum()) == perimeter


def test_coarsen_is_a_superset():
    rng = np.random.default_rng(11)
    occ = rng.random((17, 10, 9)) < 0.05
    for f in (2, 3, 4):
        c = coarsen(occ, f)
        up = (
            c.repeat(f, 0).repeat(f, 1).repeat(f, 2)[: occ.shape[0], : occ.shape[1], : occ.shape[2]]
        )
        assert np.all(up[occ])
        assert c.sum() <= occ.sum()  # each coarse voxel holds at least one fine voxel
        assert np.all(
            up[
                c.repeat(f, 0)
                .repeat(f, 1)
                .repeat(f, 2)[: occ.shape[0], : occ.shape[1], : occ.shape[2]]
            ]
        )


# --- the page ---------------------------------------------------------------------------


def test_sample_report_shows_every_part_of_the_document():
    doc = sample_document()
    grids, origin, vs = sample_grids()
    html = render_report(doc, grids, origin, vs)
    page = parse(html)
    text = " ".join(page.text)
    assert doc["layout"]["sha256"] in text and doc["cara_version"] in text
    assert doc["generated"] in text and doc["layout"]["name"] in text
    for z in doc["hazard_zones"]:
        assert z["id"] in text
    for m in doc["measures"]:
        for q in m["quantities"]:
            assert q["formula"] in text
            for inp in q["inputs"].values():
                assert inp["source"] in text
    for s in doc["standards"]:
        assert s["id"] in text and s["edition"] in text
        for v in s["unverified_values"]:
            assert v in text
    for item in doc["warnings"]:
        assert item in text
    # the datasheet figures that are cara's worst-case defaults are tagged (stop time, distance)
    sheet = doc["robots"][0]["model"]["datasheet"]
    assert sorted(k for k, f in sheet.items() if f.get("default")) == ["stop_distance", "stop_time"]
    assert text.count("cara default") >= 2
    for item in doc["assumptions"]:
        assert item["text"] in text and item["source"] in text
    # every justification entry shows: "S2: why" as "why" beside S2, the others whole, with
    # element ids as their labels
    assert "severity irreversible (death, lost eye or arm)" in text
    for rk in doc["risks"]:
        for when in ("before", "after"):
            params = rk[when]
            for j in params["justification"]:
                code, _, why = j.partition(": ")
                shown = (
                    why
                    if code in {params.get(k) for k in ("severity", "frequency", "avoidance")}
                    else j
                )
                assert humanise(shown) in text, (when, j)
    # plan: one outlined footprint per zone, coloured by the residual level
    zones = [a for tag, a in page.tags if tag == "g" and a.get("class") == "zone"]
    assert len(zones) == len(doc["hazard_zones"])
    assert {a["id"] for a in zones} == {f"plan-hz-{i}" for i in range(len(doc["hazard_zones"]))}
    fields = [m for m in doc["measures"] if m["parameters"].get("protective_field")]
    assert sum(1 for tag, a in page.tags if a.get("class") == "protective-field") == len(fields)
    # highlight links name the zone ids
    hl = [a["data-cara-highlight"] for tag, a in page.tags if "data-cara-highlight" in a]
    assert hl == [z["id"] for z in doc["hazard_zones"]]


def test_page_is_self_contained():
    grids, origin, vs = sample_grids()
    html = render_report(sample_document(), grids, origin, vs)
    page = parse(html)
    for tag, attrs in page.tags:
        assert "src" not in attrs, (tag, attrs)
        if tag == "link":
            assert attrs.get("href", "").startswith("data:"), attrs
    urls = re.findall(r"(?:https?:)?//[\w.-]+\.[a-z]{2,}", html)
    assert set(urls) <= {"http://www.w3.org"}, set(urls)  # the SVG namespace only
    assert "@import" not in html and "url(http" not in html


def test_scene_quads_round_trip_from_the_page():
    doc = sample_document()
    grids, origin, vs = sample_grids()
    page = parse(render_report(doc, grids, origin, vs))
    scene = json.loads(page.scripts[0])
    layers = {layer["id"]: layer for layer in scene["layers"]}
    for name, grid in grids.items():
        layer = layers[name]
        q = np.frombuffer(base64.b64decode(layer["quads"]), dtype="<u2").reshape(-1, 6)
        assert np.array_equal(q, boundary_quads(grid, vs).quads)
        assert layer["step"] == pytest.approx(vs) and layer["origin"] == list(origin)


def test_large_layers_are_coarsened_to_the_budget_and_say_so():
    grids, origin, vs = sample_grids()
    full = sum(boundary_quads(g, vs).count for g in grids.values())
    html = render_report(sample_document(), grids, origin, vs, max_quads=full // 3)
    page = parse(html)
    scene = json.loads(page.scripts[0])
    total = sum(
        len(base64.b64decode(layer["quads"])) // 12 for layer in scene["layers"] if "quads" in layer
    )
    assert total <= full // 3
    assert "(each shown voxel contains an occupied 40 mm voxel; a superset)" in " ".join(page.text)


def test_without_grids_zones_are_drawn_from_bounds_and_say_so():
    page = parse(render_report(sample_document()))
    text = " ".join(page.text)
    assert "Hazard zone ur5-crushing-1 drawn as its bounds rectangle (no grid given)." in text
    assert "Reach of ur5 shown as its bounds box (no grid given)." in text


def test_minimal_document_renders():
    doc = {
        "schema": "cara.assessment/1",
        "layout": {"name": "bare", "sha256": "00"},
        "robots": [{"id": "r"}],
        "hazard_zones": [{"id": "z", "robot": "r", "type": "impact"}],
        "risks": [{"hazard_zone": "z", "before": {"plr": "d"}}],
        "measures": [],
    }
    text = " ".join(parse(render_report(doc)).text)
    assert "bare" in text and "No findings." in text


@pytest.mark.parametrize(
    ("edit", "key_path", "expected"),
    [
        (lambda d: d.pop("schema"), "schema", "cara.assessment/1"),
        (lambda d: d.update(schema="cara.assessment/9"), "schema", "cara.assessment/1"),
        (lambda d: d["layout"].pop("sha256"), "layout.sha256", "SHA-256"),
        (lambda d: d["hazard_zones"][1].pop("type"), "hazard_zones[1].type", "hazard type"),
        (lambda d: d["robots"][0].update(id=3), "robots[0].id", "robot id"),
        (
            lambda d: d["risks"][1].update(hazard_zone="nope"),
            "risks[1].hazard_zone",
            "ur5-crushing-1",
        ),
        (lambda d: d["risks"][0].pop("before"), "risks[0].before", "before measures"),
        (
            lambda d: d["measures"][1].update(quantities={}),
            "measures[1].quantities",
            "computed-quantity",
        ),
    ],
)
def test_missing_or_wrong_required_fields_are_named(tmp_path, edit, key_path, expected):
    doc = sample_document()
    edit(doc)
    path = tmp_path / "assessment.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(AssessmentError) as info:
        load_assessment(tmp_path)  # a report folder
    msg = str(info.value)
    assert str(path) in msg and key_path in msg and expected in msg
    with pytest.raises(AssessmentError, match=re.escape(key_path)):
        render_report(doc)


def test_invalid_json_names_file_and_line(tmp_path):
    path = tmp_path / "a.json"
    path.write_text('{\n  "schema": "cara.assessment/1",\n  oops\n}', encoding="utf-8")
    with pytest.raises(AssessmentError, match=re.escape(f"{path}:3")):
        load_assessment(path)


def test_bad_grids_are_rejected():
    grids, origin, vs = sample_grids()
    grids["ur5-crushing-1"] = grids["ur5-crushing-1"][:-1]
    with pytest.raises(AssessmentError, match="ur5-crushing-1"):
        render_report(sample_document(), grids, origin, vs)
    with pytest.raises(AssessmentError, match="voxel_size"):
        render_report(sample_document(), sample_grids()[0], origin, 0.0)


def hostile_document() -> dict:
    doc = sample_document()
    a, b = XSS
    doc["layout"]["name"] = a
    doc["layout"]["path"] = b
    doc["cara_version"] = b
    doc["cell"]["objects"][0]["id"] = a
    doc["cell"]["objects"][1]["id"] = b
    doc["cell"]["objects"][2]["kind"] = b
    doc["cell"]["areas"][0]["id"] = b
    doc["cell"]["areas"][0]["activity"] = a
    doc["robots"][0]["model"]["name"] = a
    doc["robots"][0]["model"]["datasheet"][b] = {"value": a, "unit": b, "source": a}
    doc["hazard_zones"][0]["id"] = a
    doc["risks"][0]["hazard_zone"] = a
    doc["hazard_zones"][1]["id"] = b
    doc["risks"][1]["hazard_zone"] = b
    doc["risks"][1]["before"]["plr"] = a
    doc["risks"][0]["after"]["justification"][0] = f"{doc['risks'][0]['after']['severity']}: {b}"
    doc["measures"][0]["quantities"][0]["formula"] = a + " </script><script>alert(2)</script>"
    doc["measures"][0]["parameters"][a] = b
    doc["warnings"].append(a)
    doc["assumptions"].append({"text": b, "source": a, "unverified": True})
    doc["standards"][0]["edition"] = a
    doc["document"] = {
        "title": a,
        "cell_id": b,
        "machine": {"manufacturer": a, "intended_use": b},
        "revision": a,
        "approvals": [{"role": a, "name": b, "date": a}],
        "revisions": [{"revision": b, "text": a}],
        "phases": ["operation", b],
        "information_for_use": [a],
        "previous": {"path": b, "summary": [a], "revision": b},
    }
    doc["safety_functions"] = [
        {
            "id": a,
            "function": b,
            "hazard_zones": [a],
            "measure_ids": [b],
            "verification": {
                "status": a,
                "title": b,
                "pl": a,
                "plr": b,
                "method": a,
                "steps": [b],
                "remedies": [a],
                "subsystems": [{"role": a, "label": b, "source": a, "steps": [b], "pl": b}],
            },
        }
    ]
    return doc


def test_hostile_strings_stay_text():
    doc = hostile_document()
    grids, origin, vs = sample_grids()
    grids[XSS[0]] = grids.pop("ur5-impact-1")
    grids[XSS[1]] = grids.pop("ur5-crushing-1")
    html = render_report(doc, grids, origin, vs)
    page = parse(html)
    scripts = [a for tag, a in page.tags if tag == "script"]
    assert scripts == [{"type": "application/json", "id": "cara-scene"}, {}]
    assert not any(tag == "img" for tag, _ in page.tags)
    assert not any(k.startswith("on") for _, a in page.tags for k in a)
    text = "".join(page.text)
    assert XSS[0] in text and XSS[1] in text and "alert(2)" in text
    # the scene JSON is intact and carries the hostile ids verbatim
    scene = json.loads(page.scripts[0])
    assert {XSS[0], XSS[1]} <= {layer["id"] for layer in scene["layers"]}
    assert "</" not in page.scripts[0] and "<" not in page.scripts[0]


def test_script_json_escapes_breakouts():
    s = script_json({"a": "</script><!-- & \u2028\u2029 >"})
    assert not set(s) & {"<", ">", "&", "\u2028", "\u2029"}
    assert json.loads(s) == {"a": "</script><!-- & \u2028\u2029 >"}


def test_write_report_is_atomic_and_keeps_the_old_file_on_error(tmp_path):
    path = tmp_path / "out" / "report.html"
    doc = sample_document()
    write_report(path, doc)
    assert path.read_text(encoding="utf-8") == render_report(doc)
    bad = copy.deepcopy(doc)
    del bad["hazard_zones"][0]["robot"]
    with pytest.raises(AssessmentError):
        write_report(path, bad)
    assert path.read_text(encoding="utf-8") == render_report(doc)
    assert [p.name for p in path.parent.iterdir()] == ["report.html"]


def test_viewer_is_small():
    from importlib import resources

    js = resources.files("cara.report").joinpath("assets", "viewer.js").read_bytes()
    assert len(js) < 30_000


def test_three_robot_cell_at_2cm_stays_under_10mb():
    """A 6 m × 4 m × 2.5 m cell at 2 cm (300 × 200 × 125 voxels), three reach balls, six zones."""
    vs, origin, shape = 0.02, np.array([-1.0, -2.0, 0.0]), (300, 200, 125)
    x, y, z = (origin[a] + vs * (np.arange(shape[a]) + 0.5) for a in range(3))
    x, y, z = x[:, None, None], y[None, :, None], z[None, None, :]
    doc = sample_document()
    grids = {}
    robots, zones, risks = [], [], []
    for i, bx in enumerate((0.0, 2.0, 4.0)):
        rid = f"r{i}"
        reach = (x - bx) ** 2 + y**2 + (z - 0.8) ** 2 < 1.06**2
        grids[f"{rid}_reach"] = reach
        robots.append({"id": rid, "base": {"xyz": [bx, 0.0, 0.8]}})
        for kind, sel in (("impact", y < -0.4), ("crushing", np.abs(z - 0.85) < 0.05)):
            zid = f"{rid}_{kind}"
            grids[zid] = reach & sel
            zones.append({"id": zid, "robot": rid, "type": kind, "bounds": None})
            risks.append({"hazard_zone": zid, "before": {"plr": "d"}, "after": {"plr": "b"}})
    doc.update(robots=robots, hazard_zones=zones, risks=risks)
    doc["cell"]["floor"] = [[-1, -2], [5, -2], [5, 2], [-1, 2]]
    html = render_report(doc, grids, origin, vs)
    assert len(html.encode("utf-8")) < 10_000_000
    scene = json.loads(parse(html).scripts[0])
    factors = {layer["id"]: layer["factor"] for layer in scene["layers"] if "quads" in layer}
    assert set(factors) == set(grids)


def test_report_from_the_files_cara_assess_writes(tmp_path):
    from cara.io import atomic_write_json, atomic_write_npz
    from cara.report import write_report_from_files

    doc = sample_document()
    grids, origin, vs = sample_grids()
    atomic_write_json(tmp_path / "assessment.json", doc)
    atomic_write_npz(
        tmp_path / "zones.npz", {**grids, "origin": origin, "voxel_size": np.float64(vs)}
    )
    out = write_report_from_files(tmp_path)
    assert out == tmp_path / "report.html"
    assert out.read_text(encoding="utf-8") == render_report(doc, grids, origin, vs)
