"""cara diff: matching hazards across runs and naming the measures that must change."""

from __future__ import annotations

import copy
import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from cara.cli import main
from cara.report.diff import bounds_iou, diff_assessments
from cara.report.diff_render import format_diff_text, render_diff_html
from cara.report.document import AssessmentError

DATA = Path(__file__).parent / "data" / "assessments"
OLD = DATA / "ur5_workbench.json"
NEW = DATA / "ur5_workbench_v2.json"


def load(p: Path) -> dict:
    return json.loads(p.read_text(encoding="utf-8"))


def test_reconfiguration_diff():
    d = diff_assessments(load(OLD), load(NEW))
    by_status = {
        s: [(z.old_id, z.new_id) for z in d.by_status(s)]
        for s in ("appeared", "disappeared", "changed", "same")
    }
    assert by_status == {
        "appeared": [(None, "ur5_crushing_feeder")],
        "disappeared": [("ur5_crushing_jig", None)],
        "changed": [
            ("ur5_impact_operator_station", "ur5_impact_operator_station"),  # risk
            ("ur5_crushing_workbench", "ur5_crushing_table"),  # renamed, 375 voxels larger
        ],
        "same": [],
    }
    impact, renamed = d.changed
    assert impact.risk_changed and not impact.reshaped
    assert renamed.reshaped and not renamed.risk_changed
    assert (impact.old_before, impact.old_after, impact.new_before, impact.new_after) == (
        "e",
        "b",
        "e",
        "c",
    )
    assert 'after: plr "b" → "c"' in impact.details
    assert renamed.match == "overlap 1.00"
    assert "id ur5_crushing_workbench → ur5_crushing_table" in renamed.details
    measures = {m.id: m for m in d.measures}
    assert set(measures) == {"ssm_scanner", "axis_limits"}  # pfl_speed is unchanged
    ssm = measures["ssm_scanner"]
    assert [q.describe() for q in ssm.quantities] == [
        "S (protective field depth) grew from 1376 to 1600 mm",
        "S_p (protective separation distance) grew from 1.462 to 1.79 m",
    ]
    assert "protective field grew from 1600 × 1450 mm to 2000 × 1650 mm" in ssm.parameters
    assert measures["axis_limits"].parameters == (
        "joint_limits_deg.shoulder_pan_joint [-120, 60] → [-120, 90]",
    )
    assert "volume 0.061 → 0.064 m³ (375 voxels)" in renamed.details
    assert d.inputs == ("cell.objects[jig]: removed", "cell.objects[feeder]: added")
    assert not d.identical


def test_identical_documents():
    doc = load(OLD)
    d = diff_assessments(doc, copy.deepcopy(doc))
    assert d.identical and not d.measures
    assert all(z.status == "same" and z.match == "overlap 1.00" for z in d.zones)
    assert len(d.zones) == len(doc["hazard_zones"])


def test_zones_are_matched_by_place_not_by_id():
    old = load(OLD)
    new = copy.deepcopy(old)
    # swap the ids of the two crushing zones (their places stay) and their risks with them
    a, b = new["hazard_zones"][1], new["hazard_zones"][2]
    a["id"], b["id"] = b["id"], a["id"]
    ra, rb = new["risks"][1], new["risks"][2]
    ra["hazard_zone"], rb["hazard_zone"] = rb["hazard_zone"], ra["hazard_zone"]
    d = diff_assessments(old, new)
    pairs = {(z.old_id, z.new_id) for z in d.zones}
    assert ("ur5_crushing_workbench", "ur5_crushing_jig") in pairs
    assert ("ur5_crushing_jig", "ur5_crushing_workbench") in pairs
    assert all(z.status == "same" for z in d.zones)


def test_a_different_type_is_a_different_hazard():
    old = load(OLD)
    new = copy.deepcopy(old)
    new["hazard_zones"][1]["type"] = "shearing"
    d = diff_assessments(old, new)
    assert [(z.old_id, z.new_id) for z in d.appeared] == [(None, "ur5_crushing_workbench")]
    assert [(z.old_id, z.new_id) for z in d.disappeared] == [("ur5_crushing_workbench", None)]


def test_bounds_iou():
    assert bounds_iou([[0, 0, 0], [1, 1, 1]], [[0, 0, 0], [1, 1, 1]]) == 1.0
    assert bounds_iou([[0, 0, 0], [2, 1, 1]], [[1, 0, 0], [3, 1, 1]]) == pytest.approx(1 / 3)
    assert bounds_iou([[0, 0, 0], [1, 1, 1]], [[2, 2, 2], [3, 3, 3]]) == 0.0
    assert bounds_iou(None, [[0, 0, 0], [1, 1, 1]]) == 0.0


def test_text_table_lists_every_zone():
    d = diff_assessments(load(OLD), load(NEW))
    text = format_diff_text(d)
    assert (
        "hazards: 1 appeared, 1 disappeared, 2 changed (1 in risk, 1 in place or extent), "
        "0 unchanged; 2 measures to revise; 2 layout inputs changed" in text
    )
    for z in d.zones:
        assert z.id in text


def test_cli_diff_prints_and_writes_html(tmp_path, capsys):
    folder = tmp_path / "report_new"
    folder.mkdir()
    (folder / "assessment.json").write_text(NEW.read_text(encoding="utf-8"), encoding="utf-8")
    out = tmp_path / "diff.html"
    assert main(["diff", str(OLD), str(folder), "--html", str(out)]) == 1  # they differ
    stdout = capsys.readouterr().out
    assert "S (protective field depth) grew from 1376 to 1600 mm" in stdout
    html = out.read_text(encoding="utf-8")
    assert "ur5_crushing_feeder" in html and "<script" not in html and " src=" not in html


def test_cli_bad_file_exits_2_naming_file_and_key(tmp_path, capsys):
    bad = load(NEW)
    del bad["measures"][0]["kind"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad), encoding="utf-8")
    assert main(["diff", str(OLD), str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "measures[0].kind" in err and "Traceback" not in err
    assert main(["diff", str(OLD), str(tmp_path / "missing")]) == 2
    assert "no such assessment" in capsys.readouterr().err


def test_diff_html_escapes_document_strings():
    old, new = load(OLD), load(NEW)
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
    s = 0.02
    z = next(z for z in new["hazard_zones"] if z["id"] == "ur5_crushing_workbench")
    z["volume_m3"] = z["volume_m3"] + dv_voxels * s**3
    z["bounds"] = [[v + shift_voxels * s for v in z["bounds"][0]], z["bounds"][1]]
    return old, new


@pytest.mark.parametrize(
    "dv, shift, status",
    [(0.5, 0.0, "same"), (1.5, 0.0, "changed"), (0.0, 0.9, "same"), (0.0, 1.1, "changed")],
)
def test_a_zone_changes_when_it_moves_by_more_than_one_voxel(dv, shift, status):
    d = diff_assessments(*_zone_pair(dv, shift))
    (z,) = [z for z in d.zones if z.id == "ur5_crushing_workbench"]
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
