"""Safety functions verified in the assessment, and the document block (cara.signoff).

The bundled layouts carry a real chain (Type 3 laser scanner → Pilz PNOZ s4.1 → UR5 safeguard
stop): `ur5_safety_chain.yaml` passes its PLr d, `ur5_safety_chain_pl_e.yaml` (frequent access,
PLr e) fails because the scanner and the UR safety functions are PL d.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from cara.cli import main
from cara.errors import CaraError
from cara.layout import parse_layout
from cara.signoff import verify_safety_functions

LAYOUTS = Path(__file__).resolve().parent.parent / "layouts"
RES = "0.05"


def _assess(layout: Path, out: Path) -> dict:
    assert main(["assess", str(layout), "-o", str(out), "--resolution", RES, "-q"]) == 0
    return json.loads((out / "assessment.json").read_text())


@pytest.fixture(scope="module")
def passing(tmp_path_factory):
    return _assess(LAYOUTS / "ur5_safety_chain.yaml", tmp_path_factory.mktemp("pass"))


@pytest.fixture(scope="module")
def failing(tmp_path_factory, passing):
    """The PL e variant as revision C, with revision B's assessment as the previous one."""
    d = tmp_path_factory.mktemp("fail")
    shutil.copytree(LAYOUTS / "meshes", d / "meshes")
    (d / "previous").mkdir()
    (d / "previous" / "assessment.json").write_text(json.dumps(passing))
    text = (LAYOUTS / "ur5_safety_chain_pl_e.yaml").read_text()
    text = text.replace(
        "  revision: C\n", "  revision: C\n  previous_assessment: previous/assessment.json\n"
    )
    (d / "layout.yaml").write_text(text)
    return _assess(d / "layout.yaml", d / "out")


def _sf(doc, sid):
    """The safety function of layout chain ``sid``: its own entry, or the assessed safety
    function (``SF-<robot>-<measure>``) the chain verifies (``verification.layout_id``)."""
    return next(
        s
        for s in doc["safety_functions"]
        if s["id"] == sid or (s.get("verification") or {}).get("layout_id") == sid
    )


def test_bundled_chain_passes_its_plr(passing):
    sf = _sf(passing, "sf_scanner_stop")
    v = sf["verification"]
    assert (v["plr"], v["pl"], v["status"], v["method"]) == ("d", "d", "pass", "Table 11")
    roles = [s["role"] for s in v["subsystems"]]
    assert roles == ["sensor", "logic", "robot"]
    logic, robot = v["subsystems"][1], v["subsystems"][2]
    assert (logic["pl"], logic["pfh"], logic["category"]) == ("e", 2.31e-9, "4")
    assert (robot["pl"], robot["pfh"], robot["pfh_bound"]) == ("d", 1.8e-7, True)
    assert "universal-robots.com" in robot["source"]
    # every safety function of the document is verified and none falls short
    for s in passing["safety_functions"]:
        assert s["verification"]["status"] in ("pass", "no requirement"), s


def test_variant_fails_with_the_reason_and_what_closes_it(failing):
    v = _sf(failing, "sf_scanner_stop")["verification"]
    assert (v["plr"], v["pl"], v["status"]) == ("e", "d", "fail")
    assert "PL achieved d < PLr e (Table 11)" in v["shortfall"]
    assert any(r.startswith("scanner (laser scanner) is PL d") for r in v["remedies"])
    assert any("the robot's rating" in r for r in v["remedies"])
    zones = _sf(failing, "sf_scanner_stop")["hazard_zones"]
    assert zones and all(z in {h["id"] for h in failing["hazard_zones"]} for z in zones)


def test_document_block_and_revision_diff(passing, failing):
    doc = passing["document"]
    assert doc["cell_id"] == "CELL-03" and doc["revision"] == "B" and doc["date"] == "2026-12-18"
    assert [a["role"] for a in doc["approvals"]] == ["prepared", "checked", "approved"]
    assert doc["phases"] == ["operation", "setting", "cleaning", "maintenance"]
    prev = failing["document"]["previous"]
    assert prev["revision"] == "B" and prev["layout_sha256"] == passing["layout"]["sha256"]
    assert any("changed risk" in line for line in prev["summary"]), prev["summary"]


_BASE = """cara: 1
name: t
cell: {floor: [[0, 0], [3, 0], [3, 3], [0, 3]]}
robots:
  - {id: arm, model: panda, base: {xyz: [1, 1, 0]}}
safety_devices:
  - {id: curtain, kind: light_curtain, safety: {builtin: sick_detem4}}
"""


def _doc(plr="d"):
    return {
        "assessment": {"method": "iso13849"},
        "measures": [{"id": "z1.ssm", "kind": "ssm", "hazard_zone": "z1"}],
        "risks": [{"hazard_zone": "z1", "before": {"plr": plr}}],
    }


def _curtain_relay_robot(robot: str):
    """A layout whose one safety function is curtain → PNOZ s4.1 → the robot ``robot`` entry."""
    text = (
        _BASE
        + "safety_functions:\n  - id: sf\n    implements: [ssm]\n    subsystems:\n"
        + "      - {role: sensor, device: curtain}\n"
        + "      - {role: logic, builtin: pilz_pnoz_s4_1}\n"
        + f"      - {{role: robot, robot: arm, {robot}}}\n"
    )
    return parse_layout(text, "t.yaml").layout


def test_unknown_robot_data_is_asked_for_never_assumed():
    lay = _curtain_relay_robot("function: protective stop")
    (sf,) = verify_safety_functions(lay, _doc())
    v = sf["verification"]
    assert sf["hazard_zones"] == ["z1"] and v["status"] == "incomplete" and v["pl"] is None
    assert any(
        "robot arm (panda): protective stop: enter the datasheet value" in m for m in v["missing"]
    )
    # the SICK deTem4 figures are from one public source: flagged
    assert v["subsystems"][0]["data_unverified"] is True
    assert "component data from one public source only" in v["unverified"]


def test_inline_data_override_and_simplified_method():
    lay = parse_layout(
        _BASE
        + """safety_functions:
  - id: sf
    implements: [z1.ssm]
    subsystems:
      - {role: sensor, device: curtain}
      - {role: logic, builtin: pilz_pnoz_s4_1}
      - {role: actuator, name: contactors K1/K2, category: 3, b10d: 400000, operations_per_year: 72000, dcavg: 0.99, ccf: 70}
      - {role: robot, robot: arm, pl: d, category: 3, pfh: 5.0e-8, source: Franka safety manual}
""",
        "t.yaml",
    ).layout
    (sf,) = verify_safety_functions(lay, _doc("d"))
    v = sf["verification"]
    k = v["subsystems"][2]
    assert k["mttfd_years"] == pytest.approx(55.6, abs=0.05) and k["pl"] == "d"
    assert v["method"] == "Table 11" and v["pl"] == "d" and v["status"] == "pass"


def test_a_safety_function_without_a_chain_says_what_to_enter():
    lay = parse_layout(_BASE, "t.yaml").layout
    doc = _doc() | {
        "safety_functions": [
            {"id": "z1.sf", "measure": "z1.ssm", "hazard_zones": ["z1"], "plr": "d"}
        ]
    }
    (sf,) = verify_safety_functions(lay, doc)
    assert sf["verification"]["status"] == "incomplete"
    assert "implements: [z1.sf]" in sf["verification"]["missing"][0]


@pytest.mark.parametrize(
    "extra, key",
    [
        (
            "  - {id: sf, subsystems: [{role: sensor, device: nope}]}\n",
            "safety_functions[0].subsystems[0].device",
        ),
        (
            "  - {id: sf, subsystems: [{role: logic, builtin: nope}]}\n",
            "safety_functions[0].subsystems[0].builtin",
        ),
        (
            "  - {id: sf, subsystems: [{role: logic, category: 5}]}\n",
            "safety_functions[0].subsystems[0].category",
        ),
        (
            "  - {id: sf, subsystems: [{role: logic, dcavg: 99}]}\n",
            "safety_functions[0].subsystems[0].dcavg",
        ),
    ],
)
def test_bad_safety_function_data_names_the_key(extra, key):
    with pytest.raises(CaraError) as e:
        parse_layout(_BASE + "safety_functions:\n" + extra, "t.yaml")
    assert key in str(e.value)


def test_iec62061_scheme_gives_the_sil_against_the_required_sil():
    lay = _curtain_relay_robot("pl: d, category: 3, pfh: 5.0e-8, sil: SIL 2, source: manual")
    doc = _doc() | {"assessment": {"method": "iec62061"}}
    doc["risks"][0]["before"] = {"sil": "SIL 3"}
    (sf,) = verify_safety_functions(lay, doc)
    v = sf["verification"]
    assert v["scheme"] == "iec62061" and v["sil_required"] == "SIL 3"
    # PFH 6.6e-9 + 2.31e-9 + 5e-8 = 5.9e-8 is in the SIL 3 band, but the robot claims SIL 2
    assert v["pfh"] == pytest.approx(5.891e-8) and v["sil"] == "SIL 2" and v["status"] == "fail"


def test_previous_assessment_must_exist_inside_the_layout_folder(tmp_path):
    path = tmp_path / "l.yaml"
    path.write_text(_BASE + "document: {previous_assessment: old/assessment.json}\n")
    with pytest.raises(CaraError) as e:
        parse_layout(path.read_text(), str(path))
    assert "document.previous_assessment" in str(e.value) and "file not found" in str(e.value)


def test_unverified_values_of_the_verification_are_listed(failing):
    (std,) = [s for s in failing["standards"] if s["id"] == "ISO 13849-1 PL verification"]
    used = {u for sf in failing["safety_functions"] for u in sf["verification"]["unverified"]}
    assert used and set(std["unverified_values"]) == used
    for sf in failing["safety_functions"]:
        for u in sf["verification"]["unverified"]:
            assert f"{sf['id']}: {u} (ISO 13849-1 PL verification)" in failing["unverified"]


def test_phase_areas_must_exist():
    text = (
        _BASE
        + "human_access:\n  areas:\n    - {id: st, polygon: [[0, 0], [1, 0], [1, 1]], exposure: {per_hour: 1, duration_s: 1}}\n"
        + "document:\n  phases: [operation, {phase: maintenance, areas: [st, nope]}]\n"
    )
    with pytest.raises(CaraError) as e:
        parse_layout(text, "t.yaml")
    assert "document.phases[1].areas[1]" in str(e.value) and "unknown access area" in str(e.value)
    ok = parse_layout(text.replace(", nope", ""), "t.yaml").layout
    assert ok.document.phases[1].areas == ("st",)
