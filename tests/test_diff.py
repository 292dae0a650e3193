"""cara diff: matching hazards across runs and naming the measures that must change.

OLD is a real assessment document (the golden one of layouts/ur5_workbench.yaml); NEW is OLD
after a reconfiguration made by hand here (:func:`reconfigured`), so every expected value below
follows from that edit. Diffs of fresh assessments: tests/test_diff_reconfig.py.
"""

from __future__ import annotations

import copy
import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from cara.cli import main
from cara.report.diff import bounds_iou, diff_assessments
from cara.report.diff_render import format_diff_text, render_diff_html
from cara.report.document import AssessmentError

OLD = Path(__file__).parent / "data" / "golden" / "assessment" / "ur5_workbench.json"
VOXEL = 0.02  # the document's resolution


def load(p: Path) -> dict:
    return json.loads(p.read_text(encoding="utf-8"))


def reconfigured(old: dict) -> dict:
    """``old`` after a reconfiguration: the jig is replaced by a feeder beside the bench (a new
    crushing zone ``ur5-crushing-2``), the bench's crushing zone grows by 375 voxels, the
    operator's impact zone keeps PLr d after the measures (was e), and the SSM field of the
    impact zone is 200 mm deeper (S and S_p) and 400 mm larger each way."""
    new = copy.deepcopy(old)
    crush = next(z for z in new["hazard_zones"] if z["id"] == "ur5-crushing-1")
    crush["volume_m3"] += 375 * VOXEL**3
    next(r for r in new["risks"] if r["hazard_zone"] == "ur5-impact-1")["after"]["plr"] = "d"
    ssm = next(m for m in new["measures"] if m["id"] == "ur5-impact-1.ssm")
    s, s_p = ssm["quantities"]
    s["value"] += 200.0  # mm
    s_p["value"] += 0.2  # m
    field = ssm["parameters"]["protective_field"]
    cx, cy = (min(p[i] for p in field) + max(p[i] for p in field) for i in (0, 1))
    ssm["parameters"]["protective_field"] = [
        [x + 0.2 * (1 if 2 * x > cx else -1), y + 0.2 * (1 if 2 * y > cy else -1)] for x, y in field
    ]
    feeder = copy.deepcopy(crush)
    feeder.update(id="ur5-crushing-2", bounds=[[0.6, -0.9, 0.7], [1.1, -0.5, 1.2]], volume_m3=0.05)
    new["hazard_zones"].append(feeder)
    risk = copy.deepcopy(next(r for r in new["risks"] if r["hazard_zone"] == "ur5-crushing-1"))
    risk.update(hazard_zone="ur5-crushing-2", measures=[])
    new["risks"].append(risk)
    objects = new["cell"]["objects"]
    objects.remove(next(o for o in objects if o["id"] == "jig"))
    objects.append(
        {"id": "feeder", "kind": "fixture", "bounds": [[0.6, -0.9, 0.7], [1.1, -0.5, 0.8]]}
    )
    return new


def new_document() -> dict:
    return reconfigured(load(OLD))


def _mm(values) -> str:
    return " × ".join(f"{1000 * v:.0f}" for v in values)


def test_reconfiguration_diff():
    old = load(OLD)
    d = diff_assessments(old, new_document())
    by_status = {
        s: [(z.old_id, z.new_id) for z in d.by_status(s)]
        for s in ("appeared", "disappeared", "changed", "same")
    }
    assert by_status == {
        "appeared": [(None, "ur5-crushing-2")],
        "disappeared": [],
        "changed": [
            ("ur5-crushing-1", "ur5-crushing-1"),  # 375 voxels larger
            ("ur5-impact-1", "ur5-impact-1"),  # risk
        ],
        "same": [],
    }
    grown, impact = d.changed
    assert impact.risk_changed and not impact.reshaped
    assert grown.reshaped and not grown.risk_changed
    assert (impact.old_before, impact.old_after, impact.new_before, impact.new_after) == (
        "e",
        "e",
        "e",
        "d",
    )
    assert 'after: plr "e" → "d"' in impact.details
    assert grown.match == "overlap 1.00"
    v = next(z for z in old["hazard_zones"] if z["id"] == "ur5-crushing-1")["volume_m3"]
    assert f"volume {v:.6g} → {v + 375 * VOXEL**3:.6g} m³ (375 voxels)" in grown.details
    measures = {m.id: m for m in d.measures}
    assert set(measures) == {"ur5-impact-1.ssm"}  # the crushing zone's SSM field is unchanged
    ssm = measures["ur5-impact-1.ssm"]
    s, s_p = next(m for m in old["measures"] if m["id"] == "ur5-impact-1.ssm")["quantities"]
    assert [q.describe() for q in ssm.quantities] == [
        f"S ({s['title']}) grew from {s['value']:.4g} to {s['value'] + 200:.4g} mm",
        f"S_p ({s_p['title']}) grew from {s_p['value']:.4g} to {s_p['value'] + 0.2:.4g} m",
    ]
    field = np.array(
        next(m for m in old["measures"] if m["id"] == "ur5-impact-1.ssm")["parameters"][
            "protective_field"
        ]
    )
    size = field.max(axis=0) - field.min(axis=0)
    assert ssm.parameters == (f"protective field grew from {_mm(size)} mm to {_mm(size + 0.4)} mm",)
    assert d.inputs == ("cell.objects[jig]: removed", "cell.objects[feeder]: added")
    assert not d.identical


def test_identical_documents():
    doc = load(OLD)
    d = diff_assessments(doc, copy.deepcopy(doc))
    assert d.identical and not d.measures
    assert all(z.status == "same" and z.match == "overlap 1.00" for z in d.zones)
    assert len(d.zones) == len(doc["hazard_zones"])


def test_zones_are_matched_by_place_not_by_id():
    old = new_document()
    new = copy.deepcopy(old)
    # swap the ids of the two crushing zones (their places stay) and their risks with them
    a, b = new["hazard_zones"][1], new["hazard_zones"][2]
    a["id"], b["id"] = b["id"], a["id"]
    ra, rb = new["risks"][1], new["risks"][2]
    ra["hazard_zone"], rb["hazard_zone"] = rb["hazard_zone"], ra["hazard_zone"]
    d = diff_assessments(old, new)
    pairs = {(z.old_id, z.new_id) for z in d.zones}
    assert ("ur5-crushing-1", "ur5-crushing-2") in pairs
    assert ("ur5-crushing-2", "ur5-crushing-1") in pairs
    assert all(z.status == "same" for z in d.zones)


def test_a_different_type_is_a_different_hazard():
    old = load(OLD)
    new = copy.deepcopy(old)
    new["hazard_zones"][1]["type"] = "shearing"
    d = diff_assessments(old, new)
    assert [(z.old_id, z.new_id) for z in d.appeared] == [(None, "ur5-crushing-1")]
    assert [(z.old_id, z.new_id) for z in d.disappeared] == [("ur5-crushing-1", None)]


def test_bounds_iou():
    assert bounds_iou([[0, 0, 0], [1, 1, 1]], [[0, 0, 0], [1, 1, 1]]) == 1.0
    assert bounds_iou([[0, 0, 0], [2, 1, 1]], [[1, 0, 0], [3, 1, 1]]) == pytest.approx(1 / 3)
    assert bounds_iou([[0, 0, 0], [1, 1, 1]], [[2, 2, 2], [3, 3, 3]]) == 0.0
    assert bounds_iou(None, [[0, 0, 0], [1, 1, 1]]) == 0.0


def test_text_table_lists_every_zone():
    d = diff_assessments(load(OLD), new_document())
    text = format_diff_text(d)
    assert (
        "hazards: 1 appeared, 0 disappeared, 2 changed (1 in risk, 1 in place or extent), "
        "0 unchanged; 1 measures to revise; 2 layout inputs changed" in text
    )
    for z in d.zones:
        assert z.id in text


def test_cli_diff_prints_and_writes_html(tmp_path, capsys):
    folder = tmp_path / "report_new"
    folder.mkdir()
    (folder / "assessment.json").write_text(json.dumps(new_document()), encoding="utf-8")
    out = tmp_path / "diff.html"
    assert main(["diff", str(OLD), str(folder), "--html", str(out)]) == 1  # they differ
    stdout = capsys.readouterr().out
    assert "S (protective field depth, parallel approach) grew from" in stdout
    html = out.read_text(encoding="utf-8")
    assert "ur5-crushing-2" in html and "<script" not in html and " src=" not in html


def test_cli_bad_file_exits_2_naming_file_and_key(tmp_path, capsys):
    bad = new_document()
    del bad["measures"][0]["kind"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad), encoding="utf-8")
    assert main(["diff", str(OLD), str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "measures[0].kind" in err and "Traceback" not in err
    assert main(["diff", str(OLD), str(tmp_path / "missing")]) == 2
    assert "no such assessment" in capsys.readouterr().err


def test_diff_html_escapes_document_strings():
    old, new = load(OLD), new_document()
    evil = '"><img src=x onerror=alert(1)><script>alert(1)</script>'
    new["hazard_zones"][-1]["id"] = evil
    new["risks"][-1]["hazard_zone"] = evil
    new["layout"]["name"] = evil
    html = render_diff_html(diff_assessments(old, new))

    class Tags(HTMLParser):
        tags: list = []
        text = ""

        def handle_starttag(self, tag, attrs):
            self.tags.append(tag)

        def handle_data(self, data):
            self.text += data

    p = Tags()
    p.tags = []
    p.feed(html)
    assert "img" not in p.tags and "script" not in p.tags
    assert evil in p.text


def test_diff_rejects_an_invalid_document():
    bad = load(OLD)
    bad["risks"][0]["hazard_zone"] = "nowhere"
    with pytest.raises(AssessmentError, match=r"risks\[0\]\.hazard_zone"):
        diff_assessments(load(OLD), bad)


# ----------------------------------------------------------------------------- issue #14


def _zone_pair(dv_voxels: float = 0.0, shift_voxels: float = 0.0):
    """OLD against a copy whose crushing zone grew by ``dv_voxels`` voxels (0.02 m) and
    moved its bounds by ``shift_voxels`` voxel edges."""
    old, new = load(OLD), load(OLD)
    s = VOXEL
    z = next(z for z in new["hazard_zones"] if z["id"] == "ur5-crushing-1")
    z["volume_m3"] = z["volume_m3"] + dv_voxels * s**3
    z["bounds"] = [[v + shift_voxels * s for v in z["bounds"][0]], z["bounds"][1]]
    return old, new


@pytest.mark.parametrize(
    "dv, shift, status",
    [(0.5, 0.0, "same"), (1.5, 0.0, "changed"), (0.0, 0.9, "same"), (0.0, 1.1, "changed")],
)
def test_a_zone_changes_when_it_moves_by_more_than_one_voxel(dv, shift, status):
    d = diff_assessments(*_zone_pair(dv, shift))
    (z,) = [z for z in d.zones if z.id == "ur5-crushing-1"]
    assert z.status == status and z.reshaped == (status == "changed")
    assert d.identical == (status == "same")
    assert all(o.status == "same" for o in d.zones if o is not z)


def test_a_crushing_zone_five_percent_larger_is_changed():
    old, new = load(OLD), load(OLD)
    z = next(z for z in new["hazard_zones"] if z["type"] == "crushing")
    z["volume_m3"] *= 1.05
    d = diff_assessments(old, new)
    (c,) = d.changed
    assert c.id == z["id"] and any(x.startswith("volume") for x in c.details)


def test_a_changed_joint_limit_is_listed_and_exits_1(tmp_path, capsys):
    old, new = load(OLD), load(OLD)
    new["robots"][0]["joint_limits"] = {"shoulder_pan_joint": [-90.0, 90.0]}
    old["robots"][0]["joint_limits"] = {"shoulder_pan_joint": [-120.0, 120.0]}
    d = diff_assessments(old, new)
    assert d.inputs == (
        "robots[ur5].joint_limits.shoulder_pan_joint: [-120.0, 120.0] → [-90.0, 90.0]",
    )
    assert not d.identical and not d.changed
    po, pn = tmp_path / "old.json", tmp_path / "new.json"
    po.write_text(json.dumps(old))
    pn.write_text(json.dumps(new))
    assert main(["diff", str(po), str(pn)]) == 1
    out = capsys.readouterr().out
    assert "Layout inputs that changed" in out and "shoulder_pan_joint" in out
    assert main(["diff", str(po), str(po)]) == 0
    assert "verdict: identical (exit 0)" in capsys.readouterr().out


def test_four_zones_appearing_exit_1(tmp_path, capsys):
    old, new = load(OLD), load(OLD)
    old["hazard_zones"], old["risks"] = [], []
    po, pn = tmp_path / "old.json", tmp_path / "new.json"
    po.write_text(json.dumps(old))
    pn.write_text(json.dumps(new))
    assert main(["diff", str(po), str(pn)]) == 1
    assert f"{len(new['hazard_zones'])} appeared" in capsys.readouterr().out
