"""The sign-off parts of report.html (cover, revisions, risk table, safety functions, validation
plan, residual risks), the polish (labels, dashes, each measure once) and the scanner field
export, on a real assessment of the bundled PL e variant."""

from __future__ import annotations

import csv
import io
import json
import math
from html import escape
from pathlib import Path

import pytest
from test_report import parse, sample_document

from cara.cli import main
from cara.report import render_report
from cara.report.fieldexport import field_files, scanner_fields

LAYOUTS = Path(__file__).resolve().parent.parent / "layouts"


@pytest.fixture(scope="module")
def assessed(tmp_path_factory):
    out = tmp_path_factory.mktemp("pl_e")
    layout = LAYOUTS / "ur5_safety_chain_pl_e.yaml"
    assert main(["assess", str(layout), "-o", str(out), "--resolution", "0.05", "-q"]) == 0
    doc = json.loads((out / "assessment.json").read_text())
    html = (out / "report.html").read_text()
    return out, doc, html, parse(html)


def _text(page) -> str:
    return " ".join(" ".join(page.text).split())


def test_cover_has_identification_revision_and_signature_lines(assessed):
    _, doc, html, page = assessed
    text = _text(page)
    for s in ("CELL-03", "EA-2026-0042", "Example Automation Ltd", "Hall 2, line 4", "A. Engineer"):
        assert s in text
    assert "Risk assessment and safety-function verification, screw-driving cell 3" in text
    sig = html[
        html.index("<table class=signatures>") : html.index(
            "</table>", html.index("<table class=signatures>")
        )
    ]
    assert sig.count("<td class=sigline>") == 3
    assert "revision" in text and " C " in f" {text} "


def test_missing_cover_values_show_a_dash_and_why():
    page = parse(render_report(sample_document()))
    text = _text(page)
    assert "— (not given: document.cell_id)" in text
    assert "— (not given: document.machine.serial_number)" in text
    assert "No previous assessment given" in text


def test_risk_table_row_per_hazard_with_phases_task_and_sf(assessed):
    _, doc, html, page = assessed
    table = html[
        html.index("<section id=risktable") : html.index(
            "</section>", html.index("<section id=risktable")
        )
    ]
    rows = parse(table).tags
    assert sum(1 for tag, a in rows if tag == "tr" and a.get("id", "").startswith("risk-")) == len(
        doc["hazard_zones"]
    )
    t = _text(parse(table))
    assert "1 mechanical: impact" in t and "1 mechanical: crushing" in t
    for phase in (
        "operation",
        "setting, teaching/programming, process changeover",
        "cleaning",
        "maintenance",
    ):
        assert phase in t
    assert "task screw_driving (robot ur5)" in t and "loading parts, 30/h × 20 s" in t
    assert "S2 serious, normally irreversible or death" in t
    assert "(sf_scanner_stop) : PL d vs PLr e fail" in t


def test_labels_not_internal_ids_and_no_internal_rows(assessed):
    _, doc, html, page = assessed
    text = _text(page)
    assert "irreversible_major" in json.dumps(doc)  # the document keeps its ids ...
    assert "irreversible_major" not in text  # ... the page shows words
    assert "graph_plr" not in text and ">rank<" not in html
    assert "very_high" not in text


def test_each_measure_printed_once_and_hazard_cards_link_to_it(assessed):
    _, doc, html, page = assessed
    from collections import Counter

    formulas = Counter(q["formula"] for m in doc["measures"] for q in m.get("quantities") or [])
    formulas.update(r["clamping_ok"]["formula"] for r in doc["risks"] if r.get("clamping_ok"))
    for m in doc["measures"]:
        assert html.count(f'id="measure-{m["id"]}"') == 1
        assert html.count(f'href="#measure-{m["id"]}"') >= 1
    for formula, n in formulas.items():  # every computed quantity is printed once
        assert html.count(f'class="formula">{escape(formula)}<') == n, formula


def test_safety_function_table_and_validation_plan(assessed):
    _, doc, html, page = assessed
    sec = html[html.index("<section id=safetyfunctions") : html.index("<section id=plan")]
    t = _text(parse(sec))
    for sf in doc["safety_functions"]:
        assert f'id="sf-{sf["id"]}"' in sec
    assert "PL achieved d < PLr e (Table 11)" in t
    assert "Pilz PNOZ s4.1 safety relay" in t and "2.31e-09 /h" in t
    assert "< 1.8e-07 /h" in t
    val = html[html.index("<section id=validation") : html.index("<section id=residual")]
    vt = _text(parse(val))
    assert vt.count("Done by:") == len(doc["safety_functions"])
    assert "test piece" in vt and "Fault analysis" in vt


def test_residual_risks_and_information_for_use(assessed):
    _, doc, html, page = assessed
    sec = html[html.index("<section id=residual") :]
    t = _text(parse(sec))
    assert "Check the scanner's protective field after every change to the cell" in t
    assert "safety function SF-ur5-ssm fail" in t
    assert "scanner_fields.json" in t


def test_static_view_replaces_the_3d_view_in_print(assessed):
    _, _, html, page = assessed
    assert '<section id=view-static class="print-only static-view">' in html
    css = html[html.index("<style>") : html.index("</style>")]
    assert ".print-only { display: none; }" in css
    pr = css[css.index("@media print") :]
    assert ".viewer { display: none !important; }" in pr.replace("nav.toc, .noprint, ", "")
    assert ".print-only { display: block; }" in pr and "size: A4" in pr


def _doc_with_field(field, xyz, rpy):
    return {
        "layout": {"name": "t"},
        "hazard_zones": [{"id": "z", "robot": "r"}],
        "measures": [
            {"id": "z.ssm", "hazard_zone": "z", "parameters": {"protective_field": field}}
        ],
        "cell": {"devices": [{"id": "sc", "kind": "laser_scanner", "xyz": xyz, "rpy": rpy}]},
    }


def test_field_export_in_the_scanner_frame_never_smaller():
    # a 1 m square; scanner at (1, 2), turned 90° (its x axis along the cell's +y)
    field = [[1, 2], [2, 2], [2, 3], [1, 3]]
    (rec,) = scanner_fields(_doc_with_field(field, [1.0, 2.0, 0.3], [0, 0, 90]))
    pts = rec["points_mm"]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    # cell (x, y) -> scanner (y - 2, -(x - 1)) in mm, grown by 1 mm
    assert (min(xs), max(xs), min(ys), max(ys)) == (-1, 1001, -1001, 1)
    assert rec["scanner"] == "sc" and rec["scanner_pose"] == {
        "xyz": [1.0, 2.0, 0.3],
        "yaw_deg": 90.0,
    }
    files = field_files(_doc_with_field(field, [1.0, 2.0, 0.3], [0, 0, 90]))
    rows = list(csv.DictReader(io.StringIO(files["scanner_field_z.ssm_sc.csv"].decode())))
    assert [[int(r["x_mm"]), int(r["y_mm"])] for r in rows if r["ring"] == "exterior"] == pts
    assert json.loads(files["scanner_fields.json"])["fields"][0]["points_mm"] == pts


def test_field_export_rotation_is_exact_for_any_yaw():
    yaw = 30.0
    field = [[3, 0], [4, 0], [4, 1], [3, 1]]
    (rec,) = scanner_fields(_doc_with_field(field, [0.0, 0.0, 0.2], [0, 0, yaw]))
    # the field's corner nearest the scanner (3, 0) lies at distance 3000 mm, bearing -30°
    near = min(rec["points_mm"], key=lambda p: math.hypot(*p))
    assert math.hypot(*near) == pytest.approx(3000, abs=2)
    assert math.degrees(math.atan2(near[1], near[0])) == pytest.approx(-yaw, abs=0.1)


def test_field_export_without_scanner_says_cell_frame(assessed):
    doc = _doc_with_field([[0, 0], [1, 0], [1, 1]], [0, 0, 0], [0, 0, 0])
    doc["cell"]["devices"] = []
    (rec,) = scanner_fields(doc)
    assert rec["frame"] == "cell" and "cell frame" in rec["notes"][0]


def test_assess_writes_the_field_files(assessed):
    """The assessment's own scanner-frame field is exported, grown by 1 mm, holes shrunk."""
    import shapely

    out, doc, _, _ = assessed
    data = json.loads((out / "scanner_fields.json").read_text())
    assert data["fields"] and all(f["scanner"] == "scanner" for f in data["fields"])
    by_id = {m["id"]: m for m in doc["measures"]}
    for f in data["fields"]:
        assert (out / f"scanner_field_{f['measure']}_scanner.csv").is_file()
        given = by_id[f["measure"]]["parameters"]["protective_field_scanner"]["polygons"]
        field = shapely.MultiPolygon(
            [shapely.Polygon(p["exterior"], p["holes"]) for p in given]
        ).buffer(0)
        exported = shapely.MultiPolygon(
            [shapely.Polygon(p["exterior"], p["holes"]) for p in f["polygons_mm"]]
        ).buffer(0)
        scaled = shapely.affinity.scale(field, 1000, 1000, origin=(0, 0))
        assert exported.contains(scaled)  # never smaller
        assert exported.area - scaled.area < 2.5 * scaled.length  # and only ~1 mm larger


def test_a_phase_limited_to_other_areas_is_not_listed_for_a_hazard():
    doc = sample_document()
    doc["document"] = {
        "phases": ["operation", "maintenance", "cleaning"],
        "phase_areas": {"maintenance": ["somewhere_else"], "cleaning": ["operator_station"]},
        "phase_notes": {"cleaning": "robot stopped"},
    }
    html = render_report(doc)
    row = html[html.index('<tr id="risk-0">') : html.index("</tr>", html.index('<tr id="risk-0">'))]
    areas = doc["hazard_zones"][0]["areas"]
    assert "operator_station" in areas and "somewhere_else" not in areas
    text = _text(parse(row))
    assert "operation" in text and "cleaning (operator_station) robot stopped" in text
    assert "maintenance" not in text
