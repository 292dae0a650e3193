"""Issue #12 (risk reasoning): quasi-static crushing, safety functions rated not credited,
S_p terms, braking, input checks, visible defaults. Vectors computed by hand in the comments."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from facts_support import cell_facts, robot_facts

from cara.measures import evaluate, parallel_distance, perpendicular_distance, reach_over_c_ro
from cara.measures.options import DEFAULTS, Options
from cara.measures.pfl import clamping_check, clamping_speed, pfl_speed
from cara.measures.separation import protective_field_depth
from cara.measures.ssm import protective_separation_distance
from cara.risk.iso13849 import PL_LEVELS
from cara.rules import DeviceFacts, ZoneFacts


def _robot(**kw):
    return robot_facts("r", **kw)


def _cell(devices=(), method="iso13849", **kw):
    return cell_facts(_robot(**kw), rare_area="rare", devices=devices, method=method)


# ------------------------------------------------------------------ 2. quasi-static crushing
def test_quasi_static_clamping_speeds_by_hand():
    # hands: Table A.2 as is F_s = 140 N (not 2 × 140), k = 75 N/mm, μ = m_R = 8 kg (clamped:
    # the hand cannot recoil); p_s·A = 190 N/cm² · 1 cm² = 190 N > 140 N: force governs
    q = clamping_speed("hands_fingers", 8.0, 1.0)
    assert q.value == pytest.approx(140 / math.sqrt(8 * 75_000))  # 0.18074 m/s
    assert q.input("F_s").value == 140 and q.input("mu").value == 8.0
    assert q.notes[0].startswith("force governs")
    # chest: F_s = 140 N, p_s = 120 N/cm² (sternum), A = 1 cm² -> 120 N: pressure governs;
    # √(10 kg · 25 000 N/m) = 500 -> 0.24 m/s
    q = clamping_speed("chest", 10.0, 1.0)
    assert q.value == pytest.approx(0.24)
    assert q.notes[0].startswith("pressure governs")
    # lower legs, 20 kg: 130 / √(20 · 60 000) = 0.11868 m/s (p_s·A = 210 N: force governs)
    assert clamping_speed("lower_legs", 20.0, 1.0).value == pytest.approx(130 / math.sqrt(1.2e6))
    # the transient limit of the same region is higher: 2 × limits and the reduced mass
    mu = 1 / (1 / 0.6 + 1 / 8.0)
    assert pfl_speed("hands_fingers", 8.0, 1.0).value == pytest.approx(
        min(280, 2 * 190) / math.sqrt(mu * 75_000)
    )
    assert (
        pfl_speed("hands_fingers", 8.0, 1.0).value
        > 2 * clamping_speed("hands_fingers", 8.0, 1.0).value
    )


def test_clamping_ok_is_computed_by_hand():
    regions = ("hands_fingers", "chest")
    # limits: F = min(140, 140) = 140 N; p = min(190, 120) = 120 N/cm²
    assert clamping_check(regions, 130.0).value == 1.0  # force only: 130 <= 140
    over_p = clamping_check(regions, 130.0, contact_area_cm2=1.0)  # 130 N/cm² > 120
    assert over_p.value == 0.0 and any("pressure" in n for n in over_p.notes)
    assert clamping_check(regions, 130.0, contact_area_cm2=2.0).value == 1.0  # 65 N/cm²
    # with the speed: v_clamp = min(hands 140/√(8·75000) = 0.1807, chest 140/√(8·25000) =
    # 0.313 and 240/√(8·25000) = 0.537) = 0.1807 m/s
    fast = clamping_check(regions, 130.0, tcp_speed=0.3, effective_mass=8.0, contact_area_cm2=2.0)
    assert fast.value == 0.0 and fast.input("v_clamp").value == pytest.approx(0.18074, rel=1e-4)
    slow = clamping_check(regions, 130.0, tcp_speed=0.15, effective_mass=8.0, contact_area_cm2=2.0)
    assert slow.value == 1.0
    # unknown steady force: None only with its reason; a too-fast robot is 0 even then
    unk = clamping_check(regions, None, tcp_speed=0.15, effective_mass=8.0, contact_area_cm2=2.0)
    assert unk.value is None and "ISO/PAS 5672" in unk.notes[0]
    assert clamping_check(regions, None, tcp_speed=0.3, effective_mass=8.0).value == 0.0


@pytest.mark.parametrize("region", ["face", "skull_forehead"])
def test_head_or_face_crushing_refuses_pfl(region):
    assert clamping_speed(region, 8.0, 1.0).value is None
    q = clamping_check((region, "hands_fingers"), 10.0, tcp_speed=0.01, effective_mass=8.0)
    assert q.value == 0.0 and "not admissible" in q.notes[0]
    zone = ZoneFacts(
        "c",
        "r",
        "crushing",
        (region, "hands_fingers"),
        ("op",),
        clamping_objects=("jig",),
        min_gap_m=0.5,
    )
    res = evaluate(_cell(max_force=50.0, tcp_speed=0.05), (zone,)).to_dict()
    assert "c.pfl" not in res["risks"][0]["measures"]
    assert not any(m["kind"] == "pfl" for m in res["measures"])
    rules = {f["rule"] for f in res["findings"]}
    assert "HZ-PFL-NOT-ADMISSIBLE" in rules and "M-PFL-CRUSH" not in rules
    assert res["risks"][0]["clamping_ok"]["value"] == 0.0
    assert "not admissible" in res["risks"][0]["residual"]["text"]
    # without the head the same zone gets PFL with quasi-static limits
    hand = ZoneFacts(
        "c",
        "r",
        "crushing",
        ("hands_fingers",),
        ("op",),
        clamping_objects=("jig",),
        min_gap_m=0.5,
    )
    res = evaluate(_cell(max_force=50.0, tcp_speed=0.05), (hand,)).to_dict()
    pfl = next(m for m in res["measures"] if m["kind"] == "pfl")
    assert pfl["parameters"]["limit_kind"] == "quasi-static clamping"
    assert pfl["parameters"]["speed_limit_m_s"] == pytest.approx(140 / math.sqrt(8 * 75_000))
    assert res["risks"][0]["clamping_ok"]["value"] == 1.0


def test_crushing_speed_fact_uses_quasi_static_limits():
    zone = ZoneFacts("c", "r", "crushing", ("hands_fingers",), ("op",), clamping_objects=("j",))
    # 0.2 m/s is below the transient hand limit (~0.9 m/s) but above the clamping limit 0.181
    res = evaluate(_cell(tcp_speed=0.2), (zone,)).to_dict()
    f = next(f for f in res["findings"] if f["rule"] == "HZ-SPEED-LIMIT")
    assert "quasi-static" in f["text"]
    rs = next(m for m in res["measures"] if m["kind"] == "reduced_speed")
    assert rs["parameters"]["reduced_speed_m_s"] == pytest.approx(0.18074, rel=1e-4)


# ------------------------------------------------------------ 3. safety functions are rated
def _zones():
    return (
        ZoneFacts("arm", "r", "impact", ("hands_fingers", "chest"), ("op",)),
        ZoneFacts("head", "r", "impact", ("face", "chest"), ("op",)),
        ZoneFacts("crush", "r", "crushing", ("hands_fingers",), ("op",), clamping_objects=("j",)),
        ZoneFacts("rare", "r", "impact", ("chest",), ("rare",)),
    )


@pytest.mark.parametrize("method", ["iso13849", "iec62061", "hrn"])
@pytest.mark.parametrize("edges", ["blunt", "edged", "pointed"])
def test_no_safety_function_plr_below_its_hazard(method, edges):
    opts = Options(iso13849_edition="2023", low_probability_downgrade=True)
    res = evaluate(_cell(method=method, tool_edges=edges), _zones(), opts).to_dict()
    assert res["safety_functions"]
    risks = {r["hazard_zone"]: r for r in res["risks"]}
    kinds = {sf["measure"] for sf in res["safety_functions"]}
    assert {"ssm", "reduced_speed", "axis_limits", "guard_interlock"} <= kinds
    for sf in res["safety_functions"]:
        assert set(sf["measure_ids"]) <= {m["id"] for m in res["measures"]}
        assert sf["verification"] == {"status": "not verified", "pl": None, "meets_plr": None}
        for z in sf["hazard_zones"]:
            r = risks[z]
            assert PL_LEVELS.index(sf["plr"]) >= PL_LEVELS.index(sf["plr_by_zone"][z])
            if method == "iso13849":
                assert PL_LEVELS.index(sf["plr"]) >= PL_LEVELS.index(r["before"]["plr"])
                if r["after"]["plr"] is not None:
                    assert PL_LEVELS.index(sf["plr"]) >= PL_LEVELS.index(r["after"]["plr"])
            assert sf["id"] in r["residual"]["conditions"]


def test_ssm_does_not_lower_its_own_plr_with_the_2023_downgrade():
    opts = Options(iso13849_edition="2023", low_probability_downgrade=True)
    res = evaluate(_cell(), (_zones()[0],), opts)
    after = res.risks[0].after
    # SSM sets the probability to "rarely", but it is a control-system measure: no reduction
    assert after.fields["plr"] == after.fields["graph_plr"]
    assert any("no ISO 13849-1:2023 Annex A one-level" in j for j in after.justification)
    sf = next(s for s in res.safety_functions if s["measure"] == "ssm")
    assert sf["plr"] == res.risks[0].before.fields["plr"] == "e"


def test_guard_is_independent_and_residual_is_a_statement():
    res = evaluate(_cell(), (_zones()[3],)).to_dict()
    r = res["risks"][0]
    assert r["measures"] == ["rare.guard"] and r["after"]["level"] == "none"
    assert r["residual"]["independent_measures"] == ["rare.guard"]
    assert r["residual"]["standard"] == "ISO 12100:2010" and "guard" in r["residual"]["text"]
    (sf,) = res["safety_functions"]
    assert sf["measure"] == "guard_interlock" and "movable" in sf["applies_if"]


def test_risk_is_monotone_in_severity():
    """A worse tool (blunt < edged < pointed: severity at least irreversible_minor) never lowers
    the hazard's risk nor the PLr of any safety function, in all three schemes. (The risk
    *after* measures may drop: a pointed tool gets a lower PFL speed, hence P1.)"""
    rose = False
    for method, speed in itertools.product(("iso13849", "iec62061", "hrn"), (0.05, 1.0)):
        prev = None
        for edges in ("blunt", "edged", "pointed"):
            cell = _cell(method=method, tool_edges=edges, tcp_speed=speed)
            res = evaluate(cell, _zones()[:3])
            ranks = [r.before.rank for r in res.risks]
            sfs = {s["id"]: PL_LEVELS.index(s["plr"]) for s in res.safety_functions}
            if prev is not None:
                assert all(a >= b for a, b in zip(ranks, prev[0], strict=True)), (method, edges)
                assert all(sfs[k] >= v for k, v in prev[1].items() if k in sfs)
                rose |= any(a > b for a, b in zip(ranks, prev[0], strict=True))
            prev = (ranks, sfs)
    assert rose  # the property is not vacuous: a slow blunt arm zone is S1, edged S2


# ------------------------------------------------------------------ 4. S_p terms and times
def test_sp_always_contains_z_d_and_z_r_and_the_floor_level_c():
    q = protective_separation_distance(1.0, 0.15, 0.35, stopping_distance=0.25, C=1.2)
    # 1.6·(0.15 + 0.35) + 1.0·0.15 + 0.25 + 1.2 + Z_d 0.1 + Z_r 0.05
    assert q.value == pytest.approx(0.8 + 0.15 + 0.25 + 1.2 + 0.1 + 0.05)
    assert q.input("Z_d").value == 0.1 and "default" in q.input("Z_d").source
    assert q.input("Z_r").value == 0.05 and "default" in q.input("Z_r").source
    fd = protective_field_depth(_robot(), None, Options(), "2010")
    sp, S = fd.S_p, fd.S
    assert sp.input("Z_d").value == pytest.approx(0.1) and sp.input("Z_r").value == 0.05
    assert sp.input("C").value == pytest.approx(1.2)  # H = 0 (floor level): C = 1200 mm
    assert S.input("C").value == 1200 and S.input("TZ").value == 100
    # time terms: T_r = sensor response 0.1 + robot reaction 0.05; T_s = robot stop 0.35;
    # ISO 13855 T = all three
    assert sp.input("T_r").value == pytest.approx(0.15) and sp.input("T_s").value == 0.35
    assert S.input("T").value == pytest.approx(0.5)
    assert fd.times == {"sensor_response": 0.1, "robot_reaction": 0.05, "robot_stop": 0.35}
    assert S.value == pytest.approx(1600 * 0.5 + 1200 + 100)
    assert fd.depth_m == pytest.approx(max(S.value / 1000, sp.value))
    # an installed scanner's mounting height enters C: H = 0.4 m -> C = 1200 − 160 = 1040
    sc = DeviceFacts(
        "s", "laser_scanner", response_time=0.08, height=0.4, detection_capability=0.07
    )
    fd2 = protective_field_depth(_robot(), sc, Options(), "2010")
    assert fd2.S.input("C").value == pytest.approx(1040) and fd2.S_p.input(
        "C"
    ).value == pytest.approx(1.04)
    assert "scanner_response_s" not in fd2.defaults_used
    assert {"scanner_response_s", "scanner_height_mm", "scanner_resolution_mm"} <= set(
        fd.defaults_used
    )


# ------------------------------------------------------------------ 6. braking and bad input
def test_braking_is_never_cut_short():
    # v_r = 1 m/s, a = 1 m/s²: braking takes 1 s > T_s = 0.3 s; S_s = v²/(2a) = 0.5 m
    q = protective_separation_distance(1.0, 0.1, 0.3, deceleration=1.0, Z_d=0.0, Z_r=0.0)
    assert q.input("S_s").value >= 0.5
    assert q.input("T_s").value == pytest.approx(1.0)  # the longer stop, also in S_h
    assert q.input("S_h").value == pytest.approx(1.6 * (0.1 + 1.0))
    assert any("inconsistent stop data" in n for n in q.notes)
    # a robot that stops in time: S_s = v²/(2a), the stated T_s kept
    ok = protective_separation_distance(1.0, 0.1, 0.6, deceleration=2.0)
    assert ok.input("S_s").value == pytest.approx(0.25) and ok.input("T_s").value == 0.6


_BAD = [-1.0, float("nan"), float("inf"), -float("inf")]
_CALLS = {
    "ssm.v_r": lambda x: protective_separation_distance(x, 0.1, 0.3),
    "ssm.T_r": lambda x: protective_separation_distance(1.0, x, 0.3),
    "ssm.T_s": lambda x: protective_separation_distance(1.0, 0.1, x),
    "ssm.C": lambda x: protective_separation_distance(1.0, 0.1, 0.3, C=x),
    "ssm.Z_d": lambda x: protective_separation_distance(1.0, 0.1, 0.3, Z_d=x),
    "ssm.Z_r": lambda x: protective_separation_distance(1.0, 0.1, 0.3, Z_r=x),
    "ssm.v_h": lambda x: protective_separation_distance(1.0, 0.1, 0.3, v_h=x),
    "ssm.deceleration": lambda x: protective_separation_distance(1.0, 0.1, 0.3, deceleration=x),
    "ssm.stopping_distance": lambda x: protective_separation_distance(
        1.0, 0.1, 0.3, stopping_distance=x
    ),
    "perp.T": lambda x: perpendicular_distance(x, 14),
    "perp.d": lambda x: perpendicular_distance(0.3, x),
    "par.T": lambda x: parallel_distance(x, 300, 70),
    "par.H": lambda x: parallel_distance(0.3, x, 70),
    "par.d": lambda x: parallel_distance(0.3, 300, x),
    "par.tolerance_mm": lambda x: parallel_distance(0.3, 300, 70, tolerance_mm=x),
    "par.reflector_mm": lambda x: parallel_distance(0.3, 300, 70, reflector_mm=x),
    "cro.a": lambda x: reach_over_c_ro(x, 1000),
    "cro.b": lambda x: reach_over_c_ro(1000, x),
    "pfl.effective_mass": lambda x: pfl_speed("chest", x),
    "pfl.contact_area_cm2": lambda x: pfl_speed("chest", 8.0, x),
    "clamp.effective_mass": lambda x: clamping_speed("chest", x),
    "clamp.contact_area_cm2": lambda x: clamping_speed("chest", 8.0, x),
    "check.max_force": lambda x: clamping_check(("chest",), x),
    "check.tcp_speed": lambda x: clamping_check(("chest",), 10.0, tcp_speed=x, effective_mass=8.0),
}


@pytest.mark.parametrize(("call", "bad"), list(itertools.product(_CALLS, _BAD)))
def test_formulas_refuse_negative_nan_and_infinite_inputs(call, bad):
    name = call.split(".", 1)[1]
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        _CALLS[call](bad)


# ------------------------------------------------------------- 5/7. defaults are visible
def test_every_default_used_is_an_assumption_with_source_and_mark():
    res = evaluate(_cell(), (_zones()[0], ZoneFacts("x", "r", "impact", ("chest",), ()))).to_dict()
    names = {a["name"] for a in res["assumptions"]}
    assert {
        "scanner_response_s",
        "scanner_height_mm",
        "scanner_resolution_mm",
        "scanner_tolerance_mm",
        "robot_reaction_s",
        "robot_position_uncertainty_m",
        "human_speed_m_s",
        "undeclared_exposure",
        "contact_area_cm2",
    } <= names
    for a in res["assumptions"]:
        d = DEFAULTS[a["name"]]
        assert a["source"] == d.source and a["unverified"] == d.unverified and a["text"]
    vh = next(a for a in res["assumptions"] if a["name"] == "human_speed_m_s")
    assert vh["unverified"] and vh["value"] == 1.6 and "1.6 m/s" in vh["text"]
    assert all(a["value"] is not None for a in res["assumptions"])


def test_pressure_is_checked_with_the_tool_contact_area():
    zone = ZoneFacts("arm", "r", "impact", ("chest",), ("op",))
    areas = {}
    for edges in ("blunt", "edged", "pointed"):
        res = evaluate(_cell(tool_edges=edges), (zone,)).to_dict()
        pfl = next(m for m in res["measures"] if m["kind"] == "pfl")
        areas[edges] = pfl["parameters"]["speed_limit_m_s"]
        assert pfl["parameters"]["governs"]["v_max[chest]"] == "pressure"
        assert edges in pfl["parameters"]["contact_area_source"]
    # chest transient p_T = 240 N/cm²: v = 240·A / √(μ·25 000), μ = (1/40 + 1/8)⁻¹
    root = math.sqrt(1 / (1 / 40 + 1 / 8) * 25_000)
    assert areas["blunt"] == pytest.approx(240 * 1.0 / root)
    assert areas["pointed"] == pytest.approx(240 * 0.01 / root)
    assert areas["blunt"] > areas["edged"] > areas["pointed"]


def test_missing_tcp_speed_takes_the_model_bound_and_warns():
    from cara.robots import load_builtin
    from cara.rules.facts import tcp_speed as _tcp_speed

    robot = load_builtin("ur5")
    defaults: list[str] = []
    v, note = _tcp_speed(SimpleNamespace(id="ur5", tcp_speed=None), robot, defaults)
    bound = robot.tcp_speed_bound()
    assert v == pytest.approx(max(bound, 1.0)) and v > 1.0  # never the "typical" 1 m/s
    assert defaults == ["tcp_speed"] and "enter the safety-rated limited TCP speed" in note
    assert "worst case" not in note
    v2, note2 = _tcp_speed(SimpleNamespace(id="ur5", tcp_speed=0.5), robot, [])
    assert v2 == 0.5 and note2 == ""


def test_faster_robot_never_gets_a_smaller_field_or_lower_plr():
    rng = np.random.default_rng(5)
    zone = _zones()[0]
    for _ in range(5):
        v = float(rng.uniform(0.1, 2.0))
        a = evaluate(_cell(tcp_speed=v), (zone,))
        b = evaluate(_cell(tcp_speed=v + float(rng.uniform(0.01, 1.0))), (zone,))
        da = next(m for m in a.measures if m.kind == "ssm").parameters["field_depth_m"]
        db = next(m for m in b.measures if m.kind == "ssm").parameters["field_depth_m"]
        assert db >= da and b.risks[0].before.rank >= a.risks[0].before.rank


def test_layout_max_force_reaches_the_clamping_check():
    """``robots[].max_force`` enters the robot facts (the clamping check's steady force)."""
    from cara.layout import parse_layout
    from cara.robots import load_builtin
    from cara.rules.facts import cell_facts as _cell_facts

    root = Path(__file__).resolve().parents[1] / "layouts"
    text = (root / "ur5_workbench.yaml").read_text()
    text = text.replace("    tcp_speed: 1.0 ", "    max_force: 120\n    tcp_speed: 1.0 ")
    lay = parse_layout(text, root / "ur5_workbench.yaml").layout
    robot = load_builtin("ur5", payload=0.5)
    reach = SimpleNamespace(grid=SimpleNamespace(bounds=lambda: [[-1, -1, 0], [1, 1, 2]]))
    cell, _ = _cell_facts(lay, {"ur5": robot}, {"ur5": reach})
    assert cell.robot("ur5").max_force == 120.0
