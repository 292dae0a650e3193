"""`cara diff` after a reconfiguration, on real assessments (pipeline at 5 cm).

The UR5 workbench (tests/data/heldout/ur5_workbench.yaml) against the same cell with one object
added (a 1.8 m parts rack beside the operator: a new place to be clamped), and the far-away
operator area against the same area moved next to the bench (hazards appear).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cara.cli import main

HERE = Path(__file__).resolve().parent / "data" / "heldout"
RES = "0.05"

NEAR_STATION = "[[0.0, -1.4], [1.2, -1.4], [1.2, -0.4], [0.0, -0.4]]"
FAR_STATION = "[[4.0, -1.0], [5.5, -1.0], [5.5, 1.0], [4.0, 1.0]]"


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    root = tmp_path_factory.mktemp("reconfig")
    near = root / "far_area_moved_near.yaml"
    text = (HERE / "far_area.yaml").read_text(encoding="utf-8")
    assert FAR_STATION in text
    near.write_text(text.replace(FAR_STATION, NEAR_STATION), encoding="utf-8")
    out = {}
    for name, layout in (
        ("bench", HERE / "ur5_workbench.yaml"),
        ("rack", HERE / "ur5_workbench_rack.yaml"),
        ("far", HERE / "far_area.yaml"),
        ("near", near),
    ):
        folder = root / name
        assert main(["assess", str(layout), "-o", str(folder), "--resolution", RES, "-q"]) == 0
        out[name] = folder
    return out


def _doc(folder: Path) -> dict:
    return json.loads((folder / "assessment.json").read_text(encoding="utf-8"))


def _diff(capsys, old: Path, new: Path, *extra: str, code: int = 1) -> str:
    capsys.readouterr()
    assert main(["diff", str(old), str(new), *extra]) == code
    return capsys.readouterr().out


def test_added_rack_reshapes_the_crushing_zone(reports, capsys):
    old, new = _doc(reports["bench"]), _doc(reports["rack"])
    zo = {z["id"]: z for z in old["hazard_zones"]}
    zn = {z["id"]: z for z in new["hazard_zones"]}
    assert set(zo) == set(zn) == {"ur5-impact-1", "ur5-crushing-1"}
    # the rack adds clamping room beside the operator: the crushing zone grows towards it
    assert zn["ur5-crushing-1"]["volume_m3"] > 1.2 * zo["ur5-crushing-1"]["volume_m3"]
    assert zn["ur5-crushing-1"]["bounds"][0][0] < zo["ur5-crushing-1"]["bounds"][0][0] - 0.3
    text = _diff(
        capsys, reports["bench"], reports["rack"], "--html", str(reports["rack"] / "d.html")
    )
    assert "0 appeared, 0 disappeared, " in text and "in place or extent" in text
    # the zone's row (its SSM measure, ur5-crushing-1.ssm, is listed apart: its field follows
    # the zone's footprint)
    (row,) = [ln for ln in text.splitlines() if "ur5-crushing-1 " in ln]
    assert row.split()[0] == "changed" and "extent overlap" in row
    assert "cell.objects[parts_rack]: added" in text
    html = (reports["rack"] / "d.html").read_text(encoding="utf-8")
    assert "in place or extent" in html and "ur5-crushing-1" in html


def test_measures_to_revise_agree_with_the_documents(reports, capsys):
    """'N measures to revise' is exactly the measures whose parameters or quantities differ."""
    old, new = _doc(reports["bench"]), _doc(reports["rack"])
    mo = {m["id"]: m for m in old["measures"]}
    mn = {m["id"]: m for m in new["measures"]}
    differ = {
        i
        for i in set(mo) | set(mn)
        if i not in mo
        or i not in mn
        or mo[i]["parameters"] != mn[i]["parameters"]
        or [(q["name"], q["value"], q["unit"]) for q in mo[i].get("quantities", [])]
        != [(q["name"], q["value"], q["unit"]) for q in mn[i].get("quantities", [])]
    }
    text = _diff(capsys, reports["bench"], reports["rack"])
    assert f"{len(differ)} measures to revise" in text
    for i in differ:
        assert i in text.split("Measures that must change")[1]


def test_operator_moved_next_to_the_bench_makes_hazards_appear(reports, capsys):
    far, near = _doc(reports["far"]), _doc(reports["near"])
    assert far["hazard_zones"] == [] and far["measures"] == []
    types = {z["type"] for z in near["hazard_zones"]}
    assert types == {"impact", "crushing"}
    text = _diff(capsys, reports["far"], reports["near"])
    n = len(near["hazard_zones"])
    assert (
        f"{n} appeared, 0 disappeared, 0 changed (0 in risk, 0 in place or extent), 0 unchanged"
        in text
    )
    assert f"{len(near['measures'])} measures to revise" in text
    body = text.split("Measures that must change")[1]
    for m in near["measures"]:
        assert m["id"] in body
    # and back: every hazard disappears, every measure goes
    back = _diff(capsys, reports["near"], reports["far"])
    assert f"0 appeared, {n} disappeared" in back
    assert back.count("disappeared") >= n + len(near["measures"])


def test_an_assessment_against_itself_is_identical(reports, capsys):
    text = _diff(capsys, reports["bench"], reports["bench"], code=0)
    assert (
        "0 appeared, 0 disappeared, 0 changed (0 in risk, 0 in place or extent), 2 unchanged; "
        "0 measures to revise; 0 layout inputs changed" in text
    )
