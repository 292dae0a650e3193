"""Measures: ISO 13855 published worked examples, SSM, PFL, guards, the scanner field, evaluate()."""

import json

import numpy as np
import pytest
from facts_support import cell_facts, robot_facts
from shapely.geometry import Point, Polygon

from cara.body import BODY_REGIONS, NO_CONTACT_REGIONS
from cara.measures import (
    Options,
    clamping_check,
    evaluate,
    minimum_gap,
    opening_safety_distance,
    parallel_distance,
    perpendicular_distance,
    pfl_speed,
    protective_separation_distance,
    reach_over_distance,
)
from cara.measures.field import protective_field_polygon
from cara.rules import AreaFacts, CellFacts, DeviceFacts, RobotFacts, ZoneFacts


# --- ISO 13855 published worked examples (standards.md "Published worked examples")
def test_example1_sick_c4000_512mm():
    q = perpendicular_distance(0.29 + 0.03, 14)
    assert q.value == pytest.approx(512.0)
    assert q.input("K").value == 1600


def test_example2_416mm():
    assert perpendicular_distance(0.208, 14).value == pytest.approx(416.0)


def test_example3_628_without_and_528_with_the_optional_step():
    assert perpendicular_distance(0.25, 30, recalculate=False).value == pytest.approx(628.0)
    assert perpendicular_distance(0.25, 30).value == pytest.approx(528.0)
    assert perpendicular_distance(0.25, 30).input("C").value == 128


def test_example4_688mm():
    assert perpendicular_distance(0.30, 40).value == pytest.approx(688.0)


def test_example5_floor_500mm_after_recalculation():
    q = perpendicular_distance(0.13 + 0.17, 14)
    assert q.value == 500.0  # 2000·0.3 = 600 > 500 -> 1600·0.3 = 480 -> floor 500
    assert any("500 mm floor" in n for n in q.notes)


def test_perpendicular_100mm_floor_and_coarse_resolution():
    assert perpendicular_distance(0.01, 14).value == 100.0
    assert perpendicular_distance(0.2, 50).value == pytest.approx(1600 * 0.2 + 850)
    with pytest.raises(ValueError, match="14 <= d <= 70"):
        perpendicular_distance(0.2, 90)


def test_parallel_both_editions():
    q10 = parallel_distance(0.45, 300, 70, edition="2010")
    assert q10.value == pytest.approx(1600 * 0.45 + 1200 - 0.4 * 300)
    assert q10.standard == "ISO 13855:2010"
    q10b = parallel_distance(0.45, 1000, 70, edition="2010")  # C = 800 -> floor 850
    assert q10b.input("C").value == 850 and q10b.value == pytest.approx(720 + 850)
    q24 = parallel_distance(0.45, 1000, 70, edition="2024")
    assert q24.input("D_DS").value == 1200 and q24.value == pytest.approx(720 + 1200)
    qs = parallel_distance(0.45, 300, 70, tolerance_mm=100, reflector_mm=350)
    assert qs.value == pytest.approx(q10.value + 450)
    with pytest.raises(ValueError, match="15"):
        parallel_distance(0.45, 200, 70)  # H >= 15 (70 - 50) = 300
    with pytest.raises(ValueError, match="edition"):
        parallel_distance(0.45, 300, 70, edition="2015")


@pytest.mark.parametrize("edition", ["2010", "2024"])
def test_faster_robot_or_longer_stop_never_gets_a_smaller_field(edition):
    rng = np.random.default_rng(7)
    foot = Polygon([(0, 0), (0.6, 0), (0.6, 0.4), (0, 0.4)])
    for _ in range(40):
        T = float(rng.uniform(0.05, 1.0))
        H = float(rng.uniform(300, 1000))
        v = float(rng.uniform(0.1, 2.0))
        dT, dv = float(rng.uniform(0, 0.5)), float(rng.uniform(0, 1.0))
        s0 = parallel_distance(T, H, edition=edition).value
        s1 = parallel_distance(T + dT, H, edition=edition).value
        assert s1 >= s0
        p0 = protective_separation_distance(v, 0.1, T).value
        assert protective_separation_distance(v + dv, 0.1, T).value >= p0
        assert protective_separation_distance(v, 0.1, T + dT).value >= p0
        a0 = Polygon(protective_field_polygon(foot, max(s0 / 1000, p0))).area
        a1 = Polygon(protective_field_polygon(foot, max(s1 / 1000, p0))).area
        assert a1 >= a0 - 1e-12


def test_field_polygon_contains_the_exact_offset_and_is_clipped():
    foot = [(0, 0), (1, 0), (1, 1), (0, 1)]
    floor = [(-3, -3), (1.5, -3), (1.5, 3), (-3, 3)]
    ring = protective_field_polygon(foot, 1.0, floor)
    field = Polygon(ring)
    assert field.buffer(1e-9).contains(
        Polygon(foot).buffer(1.0, quad_segs=256).intersection(Polygon(floor))
    )
    assert max(x for x, _ in ring) <= 1.5 + 1e-12


def test_ssm_terms_and_sign_of_deceleration():
    q = protective_separation_distance(
        1.0, 0.1, 0.3, stopping_distance=0.2, C=0.85, Z_d=0.05, Z_r=0.01
    )
    assert q.value == pytest.approx(1.6 * 0.4 + 1.0 * 0.1 + 0.2 + 0.85 + 0.05 + 0.01)
    assert q.unverified  # v_h = 1.6 m/s is [M]
    q2 = protective_separation_distance(1.0, 0.1, 0.6, deceleration=2.0)
    assert q2.input("S_s").value == pytest.approx(1.0**2 / (2 * 2.0))  # stops after 0.5 s
    assert not q2.notes
    q3 = protective_separation_distance(1.0, 0.1, 0.3)
    assert q3.input("S_s").value == pytest.approx(0.15)
    q4 = protective_separation_distance(1.0, 0.1, 0.3, v_h=0.5)
    assert not q4.unverified and q4.input("v_h").value == 0.5


def test_pfl_speed_formula_and_not_permissible_regions():
    q = pfl_speed("back_shoulders", 10.0)
    mu = 1 / (1 / 40 + 1 / 10)
    assert q.value == pytest.approx(420 / np.sqrt(mu * 35_000))
    qa = pfl_speed("back_shoulders", 10.0, contact_area_cm2=1.0)
    assert qa.value == pytest.approx(min(420, 320) / np.sqrt(mu * 35_000))
    for r in NO_CONTACT_REGIONS:
        assert pfl_speed(r, 10.0).value is None


def test_pfl_speed_decreases_with_effective_mass_for_every_region():
    masses = np.sort(np.random.default_rng(3).uniform(0.5, 80.0, 30))
    for r in BODY_REGIONS:
        if r in NO_CONTACT_REGIONS:
            continue
        v = [pfl_speed(r, float(m)).value for m in masses]
        assert all(a > b for a, b in zip(v, v[1:], strict=False)), r
        # at the limit speed the transferred energy equals F_T²/2k: below it for lower speeds
        q = pfl_speed(r, 15.0)
        mu, k = q.input("mu").value, q.input("k").value
        assert 0.5 * mu * q.value**2 == pytest.approx(q.input("F_T").value ** 2 / (2 * k))
        assert 0.5 * mu * (0.99 * q.value) ** 2 < q.input("F_T").value ** 2 / (2 * k)


def test_clamping_check():
    assert clamping_check(["hands_fingers", "chest"], 120.0).value == 1.0
    assert clamping_check(["hands_fingers", "chest"], 141.0).value == 0.0
    q = clamping_check(["hands_fingers"], None)
    assert q.value is None and "ISO/PAS 5672" in q.notes[0]


def test_guards():
    assert opening_safety_distance(25, "slot").value == 850
    assert opening_safety_distance(25, "slot", slot_length=60).value == 200
    assert opening_safety_distance(35, "square").value == 200
    assert opening_safety_distance(4, "round").value == 2
    with pytest.raises(ValueError, match="reach-over"):
        opening_safety_distance(130, "square")
    assert reach_over_distance(1400).value == 850
    assert reach_over_distance(900).value is None
    assert minimum_gap("finger").value == 25


def _cell(**robot_kw):
    return cell_facts(
        robot_facts("ur5", **robot_kw),
        rare_area="maint",
        devices=(DeviceFacts("s1", "laser_scanner", response_time=0.08),),
    )


def test_evaluate_end_to_end_is_json_and_lowers_risk():
    cell = _cell()
    zones = (
        ZoneFacts("z_arm", "ur5", "impact", ("hands_fingers", "chest"), ("op",)),
        ZoneFacts("z_head", "ur5", "impact", ("face", "chest"), ("op",)),
        ZoneFacts("z_back", "ur5", "impact", ("chest",), ("maint",)),
    )
    res = evaluate(cell, zones)
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    risks = {r["hazard_zone"]: r for r in d["risks"]}
    arm = risks["z_arm"]
    assert arm["before"]["plr"] == "e"
    assert arm["after"]["severity"] == "S1" and arm["after"]["plr"] in "abc"
    assert set(arm["measures"]) == {"z_arm.ssm", "z_arm.pfl", "z_arm.reduced_speed"}
    assert risks["z_head"]["after"]["severity"] == "S2" and risks["z_head"]["attention"]
    assert "z_head.axis_limits" in risks["z_head"]["measures"]
    assert (
        risks["z_back"]["measures"] == ["z_back.guard"]
        and risks["z_back"]["after"]["level"] == "none"
    )
    meas = {m["id"]: m for m in d["measures"]}
    ssm = meas["z_arm.ssm"]
    S = next(q for q in ssm["quantities"] if q["name"] == "S")
    # T = sensor response 0.08 + robot reaction 0.05 + robot stop 0.35; no height given: the
    # floor-level default H = 0 gives C = 1200; TZ = 100
    assert S["value"] == pytest.approx(1600 * (0.08 + 0.05 + 0.35) + 1200 + 100)
    assert ssm["parameters"]["field_depth_m"] >= S["value"] / 1000
    ring = Polygon(ssm["parameters"]["protective_field"])
    assert ring.contains(Point(0, 0)) and ring.bounds[0] >= -1.5 - 1e-9
    v = meas["z_arm.reduced_speed"]["parameters"]["reduced_speed_m_s"]
    # blunt tool: A = 1 cm², p_T·A = 240 N < F_T = 280 N, pressure governs
    assert v == pytest.approx(240 / np.sqrt(1 / (1 / 40 + 1 / 8) * 25_000))
    assert meas["z_arm.pfl"]["parameters"]["governs"]["v_max[chest]"] == "pressure"
    head = [f for f in d["findings"] if f["rule"] == "HZ-HEAD-FACE" and f["phase"] == "before"]
    assert (
        head
        and head[0]["hazard_zone"] == "z_head"
        and head[0]["facts"] == {"head_face_exposed": True}
    )
    assert head[0]["standard"] == "ISO/TS 15066:2016" and head[0]["clause"]
    assert any(s["id"] == "ISO 13855" and s["edition"] == "2010" for s in d["standards"])
    assert any("15 min" in u for u in d["unverified"])


@pytest.mark.parametrize("method,field", [("iec62061", "sil"), ("hrn", "hrn")])
def test_evaluate_other_schemes(method, field):
    cell = CellFacts(
        robots=_cell().robots, areas=_cell().areas, method=method, iso13855_edition="2024"
    )
    res = evaluate(cell, (ZoneFacts("z", "ur5", "impact", ("hands_fingers",), ("op",)),)).to_dict()
    before, after = res["risks"][0]["before"], res["risks"][0]["after"]
    assert field in before and field in after
    assert before["scheme"] == method and after["rank"] < before["rank"]
    ssm = next(m for m in res["measures"] if m["kind"] == "ssm")
    assert ssm["standard"].startswith("ISO 13855:2024")


def test_evaluate_crushing_flags_force_and_gap():
    res = evaluate(
        _cell(),
        (
            ZoneFacts(
                "c",
                "ur5",
                "crushing",
                ("hands_fingers",),
                ("op",),
                clamping_objects=("jig",),
                min_gap_m=0.05,
            ),
        ),
    ).to_dict()
    rules = {f["rule"] for f in res["findings"]}
    assert {"HZ-CRUSH", "HZ-GAP-ISO13854", "HZ-FORCE-UNKNOWN", "AV-CLAMPED"} <= rules
    assert any("ISO/PAS 5672" in a for a in res["risks"][0]["attention"])
    ok = evaluate(
        _cell(max_force=100.0, tcp_speed=0.15),  # clamping limit 140/√(8·75000) = 0.181 m/s
        (
            ZoneFacts(
                "c",
                "ur5",
                "crushing",
                ("hands_fingers",),
                ("op",),
                clamping_objects=("jig",),
                min_gap_m=0.2,
            ),
        ),
    ).to_dict()
    assert ok["risks"][0]["before"]["severity"] == "S1"


def test_axis_limit_measure_is_recommended_for_a_reachable_face_and_awaits_the_step():
    """The head/face region makes the rules recommend axis limits; evaluate leaves the check to
    the axis-limit step: the measure says so and the risk keeps the open attention item."""
    from cara.measures.evaluate import HEAD_FACE_ATTENTION

    robot = RobotFacts("r", 1.0, 0.3, 0.2)
    cell = CellFacts(robots=(robot,), areas=(AreaFacts("op", 30, 20),))
    head = ZoneFacts("h", "r", "impact", ("face",), ("op",), joints=("j1", "j2"))
    res = evaluate(cell, (head,)).to_dict()
    axis = next(m for m in res["measures"] if m["kind"] == "axis_limits")
    assert axis["parameters"]["joints"] == ["j1", "j2"]
    assert axis["parameters"]["status"].startswith("proposed: the axis-limit step")
    assert HEAD_FACE_ATTENTION in res["risks"][0]["attention"]


def test_axis_checks_replace_the_open_item_and_fill_the_measure():
    """apply_axis_checks: a confirmed check becomes the risk's last attention item in place of
    the open one and the measure's geometry_check; a robot without a base joint only changes
    the status."""
    from cara.axis_limits import AxisLimitCheck
    from cara.measures import apply_axis_checks
    from cara.measures.evaluate import HEAD_FACE_ATTENTION

    cell = CellFacts(robots=(RobotFacts("r", 1.0, 0.3, 0.2),), areas=(AreaFacts("op", 30, 20),))
    head = ZoneFacts("h", "r", "impact", ("face",), ("op",), joints=("j1",))
    risk = evaluate(cell, (head,))
    check = AxisLimitCheck(
        "h", "r", "j1", -1.0, 0.5, True, 2.0, 1.5, {"pick": True, "place": False}, "confirmed"
    )
    done = apply_axis_checks(risk, {"h.axis_limits": check}).to_dict()
    axis = next(m for m in done["measures"] if m["kind"] == "axis_limits")
    assert axis["parameters"]["status"] == "confirmed"
    assert axis["parameters"]["geometry_check"]["upper_deg"] == round(np.degrees(0.5), 3)
    att = done["risks"][0]["attention"]
    assert HEAD_FACE_ATTENTION not in att
    assert att[-1] == (
        "axis limits j1 [-57.3°, 28.6°] confirmed by re-running the reach: the zone is "
        "excluded; but task(s) place become unreachable"
    )
    before = risk.to_dict()
    assert len(att) == len(before["risks"][0]["attention"])
    # the residual-risk statement is written from the new attention list
    text = done["risks"][0]["residual"]["text"]
    assert HEAD_FACE_ATTENTION in before["risks"][0]["residual"]["text"]
    assert HEAD_FACE_ATTENTION not in text and text.endswith("; still open: " + "; ".join(att))
    none = apply_axis_checks(risk, {"h.axis_limits": None}).to_dict()
    axis = next(m for m in none["measures"] if m["kind"] == "axis_limits")
    assert axis["parameters"]["status"].startswith("not applicable")
    assert "geometry_check" not in axis["parameters"]
    assert none["risks"] == before["risks"]


def test_unknown_exposure_is_treated_as_continuous():
    cell = CellFacts(robots=_cell().robots, areas=(AreaFacts("x", None, 20),))
    for zone in (
        ZoneFacts("z", "ur5", "impact", ("chest",), ()),
        ZoneFacts("z", "ur5", "impact", ("chest",), ("x",)),
    ):
        res = evaluate(cell, (zone,))
        assert res.risks[0].before.fields["frequency"] == "F2"
        assert "z.guard" not in res.risks[0].measures
        assert any("exposure unknown" in w for w in res.warnings)


def test_faster_or_slower_stopping_robot_in_evaluate_never_shrinks_the_field():
    rng = np.random.default_rng(11)
    zone = ZoneFacts(
        "z",
        "ur5",
        "impact",
        ("chest",),
        ("op",),
        footprint=((0.2, -0.3), (0.8, -0.3), (0.8, 0.3), (0.2, 0.3)),
    )

    def field(speed, stop):
        res = evaluate(_cell(tcp_speed=speed, stopping_time=stop), (zone,)).to_dict()
        m = next(m for m in res["measures"] if m["kind"] == "ssm")
        return m["parameters"]["field_depth_m"], Polygon(m["parameters"]["protective_field"]).area

    for _ in range(8):
        v, t = float(rng.uniform(0.3, 2.0)), float(rng.uniform(0.1, 0.8))
        d0, a0 = field(v, t)
        d1, a1 = field(v + float(rng.uniform(0, 1)), t)
        d2, a2 = field(v, t + float(rng.uniform(0, 0.5)))
        assert d1 >= d0 and d2 >= d0 and a1 >= a0 - 1e-12 and a2 >= a0 - 1e-12


def test_device_kinds_match_the_layout_format():
    from cara.layout.schema import layout_json_schema
    from cara.rules.facts import DEVICE_KINDS

    kind = layout_json_schema()["$defs"]["SafetyDevice"]["properties"]["kind"]
    assert tuple(kind["enum"]) == DEVICE_KINDS
    assert "laser_scanner" in DEVICE_KINDS and "two_hand_control" in DEVICE_KINDS
    for k in DEVICE_KINDS:
        assert DeviceFacts("s", k).kind == k
    with pytest.raises(ValueError, match="laser_scanner"):
        DeviceFacts("s", "scanner")


def test_installed_light_curtain_gets_its_iso13855_distance():
    cell = CellFacts(
        robots=(RobotFacts("ur5", 1.0, 0.29, 0.2),),
        areas=(AreaFacts("op", 30, 20),),
        devices=(
            DeviceFacts(
                "lc",
                "light_curtain",
                response_time=0.03,
                detection_capability=0.014,
                heights=(0.3, 1.4),
            ),
            DeviceFacts("lb", "light_beam", response_time=None),
        ),
    )
    zone = ZoneFacts("z", "ur5", "impact", ("chest",), ("op",), height_range_m=(0.8, 1.15))
    # the worked example's 290 ms machine stop includes the reaction: no separate robot reaction
    res = evaluate(cell, (zone,), Options(robot_reaction_s=0.0)).to_dict()
    lc = next(m for m in res["measures"] if m["id"] == "lc.ur5.espe_distance")
    S, c_ro = lc["quantities"]
    assert S["value"] == pytest.approx(512.0)  # worked example 1
    assert c_ro["name"] == "C_RO" and c_ro["value"] == 800  # a = 1150 -> rows 1000/1200, b = 1400
    assert lc["parameters"]["required_distance_mm"] == pytest.approx(1312.0)
    assert any("lb" in w and "response time" in w for w in res["warnings"])
    # with cara's default robot reaction 0.05 s: T = 0.03 + 0.05 + 0.29 = 0.37 s, S = 592 mm
    res = evaluate(cell, (zone,)).to_dict()
    lc = next(m for m in res["measures"] if m["id"] == "lc.ur5.espe_distance")
    assert lc["quantities"][0]["value"] == pytest.approx(1600 * 0.37)


def test_installed_scanner_field_is_checked_against_the_required_field():
    import dataclasses

    small = ((-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2))
    cell = _cell()
    zone = ZoneFacts("z", "ur5", "impact", ("chest",), ("op",), footprint=small)
    for field, sufficient in ((small, False), (tuple(cell.floor), True)):
        dev = DeviceFacts("s1", "laser_scanner", response_time=0.08, field=field)
        res = evaluate(dataclasses.replace(cell, devices=(dev,)), (zone,)).to_dict()
        ssm = next(m for m in res["measures"] if m["kind"] == "ssm")
        chk = ssm["parameters"]["installed_field_check"]
        assert chk["sufficient"] is sufficient and chk["device"] == "s1"
        need = Polygon(ssm["parameters"]["protective_field"])
        expected = need.intersection(Polygon(field)).area / need.area
        assert chk["covered_share"] == pytest.approx(expected, abs=1e-4)
        assert (chk["covered_share"] < 0.5) is (not sufficient)


def test_quantity_record_is_its_fields_in_order_with_inputs_by_name():
    from types import MappingProxyType

    from cara.measures.quantity import Input, Quantity
    from cara.records import plain

    q = Quantity(
        "S",
        "minimum distance",
        512.0,
        "mm",
        "S = K·T + C",
        (("K", Input(1600.0, "mm/s", "walking")), ("T", Input(0.3, "s", "stop"))),
        "ISO 13855:2010",
        "6.3",
        True,
        ("raised",),
    )
    d = q.to_dict()
    assert list(d) == [
        "name", "title", "value", "unit", "formula", "inputs", "standard", "clause",
        "unverified", "notes",
    ]  # fmt: skip
    assert d["inputs"] == {
        "K": {"value": 1600.0, "unit": "mm/s", "source": "walking"},
        "T": {"value": 0.3, "unit": "s", "source": "stop"},
    }
    assert d["notes"] == ["raised"] and d["unverified"] is True and d["value"] == 512.0
    nested = plain(MappingProxyType({"a": (1, (q,)), "b": MappingProxyType({"c": ("x",)})}))
    assert nested == {"a": [1, [d]], "b": {"c": ["x"]}}
