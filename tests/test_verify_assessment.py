"""`cara verify LAYOUT --assessment DIR`: the verification section in assessment.json and the
report, refused for an assessment of another layout."""

from __future__ import annotations

import json
import shutil

import pytest
from test_scenarios_support import UR5_LAYOUT, write_layout

from cara.cli import main
from cara.report import render_report
from cara.report.diff_verification import verification_changes
from cara.verify.measured_risk import wilson_interval
from cara.verify.report_section import EVIDENCE

#: The test layout: the UR5 workbench at a 5 cm grid (a fast real assessment).
LAYOUT = UR5_LAYOUT + "assessment: {resolution: 0.05}\n"


@pytest.fixture(scope="module")
def assessed(tmp_path_factory):
    """(layout path, pristine assessment folder) from a real `cara assess`."""
    folder = tmp_path_factory.mktemp("assessed")
    layout = write_layout(folder, LAYOUT)
    assert main(["assess", str(layout), "-o", str(folder / "out")]) == 0
    return layout, folder / "out"


@pytest.fixture(scope="module")
def verified(assessed, tmp_path_factory):
    """A copy of the assessment after `cara verify --assessment` (straight line, 12
    validation episodes with a person, 2 blocked ones)."""
    layout, pristine = assessed
    folder = tmp_path_factory.mktemp("verified") / "out"
    shutil.copytree(pristine, folder)
    argv = ["verify", str(layout), "--policy", "straight", "--assessment", str(folder)]
    assert main([*argv, "-n", "12", "--blocked-n", "2"]) == 0
    return layout, pristine, folder, argv


def test_section_is_written_and_the_rest_of_the_document_is_kept(verified):
    _, pristine, folder, _ = verified
    old = json.loads((pristine / "assessment.json").read_text())
    new = json.loads((folder / "assessment.json").read_text())
    v = new.pop("verification")
    assert new == old  # only the section was added
    assert (v["policy"], v["split"], v["episodes"], v["strategy"]) == (
        "straight",
        "validation",
        12,
        "human",
    )
    assert v["evidence"] == EVIDENCE and "not a performance level" in v["evidence"]
    assert v["layout_sha256"] == old["layout"]["sha256"]
    # Every hazard zone of the assessment is listed; counts are consistent per zone.
    assert set(v["hazard_zones"]) == {z["id"] for z in old["hazard_zones"]}
    tested = 0
    for z in v["hazard_zones"].values():
        n = z["episodes"]
        assert 0 <= z["person_contacts"] <= z["contacts"] <= n
        assert z["collision_rate_ci95"] == list(wilson_interval(z["contacts"], n))
        if n:
            tested += n
            assert z["collision_rate"] == z["contacts"] / n
            assert 0 <= z["safe_successes"] <= n - z["contacts"]
        else:
            assert z["collision_rate"] is None and z["safe_success"] is None
    assert 0 < tested <= v["episodes"]  # half of the persons are placed at a hazard zone
    assert v["collision_rate_ci95"] == list(wilson_interval(v["collisions"], 12))
    b = v["blocked"]
    # The blocked split is the scenarios the straight line loses: all of them collide.
    assert (b["episodes"], b["collisions"], b["safe_success"]) == (2, 2, 0.0)
    assert "hazard_zones" not in b and (folder / "verification_blocked.npz").is_file()


def test_report_shows_the_section_with_its_plots(verified, assessed):
    _, pristine, folder, _ = verified
    html = (folder / "report.html").read_text()
    sec = html[html.index("<section id=verification>") :]
    sec = sec[: sec.index("</section>")]
    assert "Verification in simulation (measured, not a PL)" in sec
    assert "not a performance level" in sec and sec.count("<svg") == 2
    doc = json.loads((folder / "assessment.json").read_text())
    for zid in doc["hazard_zones"]:
        assert f"<code>{zid['id']}</code>" in sec
    before = (pristine / "report.html").read_text()
    assert "No verification recorded" in before and "No verification recorded" not in html


def test_every_string_of_the_section_is_escaped(verified):
    _, _, folder, _ = verified
    doc = json.loads((folder / "assessment.json").read_text())
    bad = "<script>alert(1)</script>"
    v = doc["verification"]
    v["policy"] = v["strategy"] = v["evidence"] = v["note"] = bad
    v["scenario_notes"] = [bad]
    v["hazard_zones"] = {bad: v["hazard_zones"][next(iter(v["hazard_zones"]))]}
    html = render_report(doc)
    assert bad not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html


def test_rerun_reuses_the_blocked_set(verified):
    layout, _, folder, argv = verified
    kept = folder / "verification_blocked.npz"
    inode = kept.stat().st_ino
    first = json.loads((folder / "assessment.json").read_text())["verification"]
    assert main([*argv, "-n", "12", "--blocked-n", "2"]) == 0
    again = json.loads((folder / "assessment.json").read_text())["verification"]
    assert kept.stat().st_ino == inode  # carried over, not generated again
    assert again == first  # deterministic: same scenarios, same policy, same counts


def test_assessment_of_another_layout_is_refused(assessed, tmp_path, capsys):
    layout, pristine = assessed
    folder = tmp_path / "out"
    shutil.copytree(pristine, folder)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    edited = write_layout(tmp_path, LAYOUT.replace("per_hour: 30", "per_hour: 40"))
    rc = main(["verify", str(edited), "--policy", "straight", "--assessment", str(folder)])
    err = capsys.readouterr().err
    assert rc == 2 and "another layout" in err and "layout.sha256" in err
    assert "Traceback" not in err and "cara assess" in err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before  # nothing written


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["-o", "x"], "exclude each other"),
        (["--blocked-n", "-1"], "--blocked-n"),
    ],
)
def test_bad_arguments_with_assessment_exit_2(assessed, tmp_path, capsys, extra, message):
    layout, pristine = assessed
    rc = main(
        ["verify", str(layout), "--policy", "straight", "--assessment", str(pristine), *extra]
    )
    err = capsys.readouterr().err
    assert rc == 2 and message in err and "Traceback" not in err


def _section(rate, ci, zones):
    return {
        "policy": "p",
        "episodes": 100,
        "collision_rate": rate,
        "collision_rate_ci95": ci,
        "safe_success": 1 - rate,
        "hazard_zones": zones,
        "blocked": None,
    }


def test_diff_of_verification_sections_pairs_renamed_zones_and_reads_the_intervals():
    zone = {"episodes": 10, "contacts": 1, "collision_rate": 0.1}
    old = {"verification": _section(0.10, [0.055, 0.174], {"z-old": zone})}
    new = {"verification": _section(0.40, [0.309, 0.498], {"z-new": dict(zone, contacts=2)})}
    changes = verification_changes(old, new, [("z-old", "z-new")])
    by = {(c.scope, c.item): c for c in changes}
    # Disjoint intervals: a real change; the renamed zone keeps its counts (1 -> 2 contacts).
    assert by[("validation", "collision_rate")].significant is True
    assert by[("validation", "collision_rate")].old == "0.100 [0.055, 0.174]"
    assert (by[("zone z-new", "contacts")].old, by[("zone z-new", "contacts")].new) == ("1", "2")
    assert ("zone z-new", "episodes") not in by  # same episodes: no change listed
    near = {"verification": _section(0.12, [0.070, 0.198], {"z-old": zone})}
    c = {(c.scope, c.item): c for c in verification_changes(old, near)}
    assert c[("validation", "collision_rate")].significant is False
    assert "overlap" in c[("validation", "collision_rate")].describe()
    assert verification_changes(old, old) == () and verification_changes({}, {}) == ()
    (gone,) = verification_changes(old, {})
    assert gone.scope == "section" and gone.item.startswith("removed")


def test_cara_diff_shows_the_added_section(verified, tmp_path, capsys):
    _, pristine, folder, _ = verified
    html = tmp_path / "diff.html"
    rc = main(["diff", str(pristine), str(folder), "--html", str(html)])
    out = capsys.readouterr().out
    assert rc == 1 and "1 verification figure changed" in out
    assert "Verification in simulation" in out and "section: added" in out
    assert "section" in html.read_text() and main(["diff", str(folder), str(folder)]) == 0
