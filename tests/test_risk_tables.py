"""Every shipped standards table asserted cell by cell against shared/reference/standards.md."""

import pytest

from cara.body import BODY_REGIONS
from cara.risk.biomech import region_limits
from cara.risk.iec62061 import frequency_class, sil_for
from cara.risk.iso13849 import plr_from_graph
from cara.risk.tables import load_standard, marked


def test_iso13849_graph_cell_by_cell():
    expected = {
        ("S1", "F1", "P1"): "a",
        ("S1", "F1", "P2"): "b",
        ("S1", "F2", "P1"): "b",
        ("S1", "F2", "P2"): "c",
        ("S2", "F1", "P1"): "c",
        ("S2", "F1", "P2"): "d",
        ("S2", "F2", "P1"): "d",
        ("S2", "F2", "P2"): "e",
    }
    rows = load_standard("iso13849-1")["graph"]
    assert len(rows) == 8
    for path, plr in expected.items():
        assert plr_from_graph(*path) == plr
    assert all(r["mark"] == "V2" for r in rows)
    g = load_standard("iso13849-1")["frequency_guidance"]
    assert marked(g["max_per_hour_f1"]).value == 4.0 and marked(g["max_per_hour_f1"]).unverified


def test_iec62061_parameter_tables():
    t = load_standard("iec62061")
    assert [(r["key"], r["value"]) for r in t["severity"]] == [
        ("irreversible_major", 4),
        ("irreversible_minor", 3),
        ("medical", 2),
        ("first_aid", 1),
    ]
    assert [(r["max_interval_h"], r["value"], r["reducible"]) for r in t["frequency"]] == [
        (1.0, 5, False),
        (24.0, 5, True),
        (336.0, 4, True),
        (8760.0, 3, True),
        (None, 2, True),
    ]
    assert [(r["key"], r["value"], r["mark"]) for r in t["probability"]] == [
        ("very_high", 5, "M"),
        ("likely", 4, "M"),
        ("possible", 3, "M"),
        ("rarely", 2, "M"),
        ("negligible", 1, "M"),
    ]
    assert [(r["key"], r["value"], r["mark"]) for r in t["avoidance"]] == [
        ("impossible", 5, "V"),
        ("rarely", 3, "V"),
        ("likely", 1, "V"),
    ]


@pytest.mark.parametrize(
    "per_hour,duration_s,fr",
    [
        (2, 900, 5),
        (2, 60, 5),
        (1 / 5, 900, 5),
        (1 / 5, 60, 4),
        (1 / 48, 900, 4),
        (1 / 48, 60, 3),
        (1 / 1000, 900, 3),
        (1 / 1000, 60, 2),
        (1 / 10000, 900, 2),
        (1 / 10000, 60, 1),
    ],
)
def test_iec62061_frequency_rows(per_hour, duration_s, fr):
    assert frequency_class(per_hour, duration_s)[0] == fr


def test_iec62061_sil_matrix_cell_by_cell():
    bands = [(3, 4), (5, 7), (8, 10), (11, 13), (14, 15)]
    expected = {
        4: ["SIL 2", "SIL 2", "SIL 2", "SIL 3", "SIL 3"],
        3: ["-", "OM", "SIL 1", "SIL 2", "SIL 3"],
        2: ["-", "-", "OM", "SIL 1", "SIL 2"],
        1: ["-", "-", "-", "OM", "SIL 1"],
    }
    for se, row in expected.items():
        for (lo, hi), cell in zip(bands, row, strict=True):
            for cl in range(lo, hi + 1):
                assert sil_for(se, cl) == cell, (se, cl)
    assert load_standard("iec62061")["sil_matrix"]["mark"] == "M"


def test_hrn_factors_ce_con_variant():
    t = load_standard("hrn")
    assert [r["value"] for r in t["likelihood"]] == [0.033, 1, 1.5, 2, 5, 8, 10, 15]
    assert [r["value"] for r in t["frequency"]] == [0.5, 1, 1.5, 2.5, 4, 5]
    assert [r["value"] for r in t["harm"]] == [0.1, 0.5, 2, 4, 6, 10, 15]
    assert [(r["value"], r["max_persons"]) for r in t["persons"]] == [
        (1, 2),
        (2, 7),
        (4, 15),
        (8, 50),
        (12, None),
    ]
    assert [(r["max"], r["key"]) for r in t["bands"]] == [
        (5, "negligible"),
        (50, "low"),
        (500, "high"),
        (None, "unacceptable"),
    ]


A2 = {  # region: (force N, lowest pressure N/cm², transient permitted)
    "skull_forehead": (130, 110, False),
    "face": (65, 110, False),
    "neck": (150, 140, True),
    "back_shoulders": (210, 160, True),
    "chest": (140, 120, True),
    "abdomen": (110, 140, True),
    "pelvis": (180, 210, True),
    "upper_arms_elbows": (150, 190, True),
    "lower_arms_wrists": (160, 180, True),
    "hands_fingers": (140, 190, True),
    "thighs_knees": (220, 220, True),
    "lower_legs": (130, 210, True),
}
A3 = {
    "skull_forehead": (150, 4.4),
    "face": (75, 4.4),
    "neck": (50, 1.2),
    "back_shoulders": (35, 40),
    "chest": (25, 40),
    "abdomen": (10, 40),
    "pelvis": (25, 40),
    "upper_arms_elbows": (30, 3),
    "lower_arms_wrists": (40, 2),
    "hands_fingers": (75, 0.6),
    "thighs_knees": (50, 75),
    "lower_legs": (60, 75),
}
AREAS = {
    "1 middle of forehead": 130,
    "2 temple": 110,
    "3 masticatory muscle": 110,
    "4 neck muscle": 140,
    "5 seventh neck muscle": 210,
    "6 shoulder joint": 160,
    "7 fifth lumbar vertebra": 210,
    "8 sternum": 120,
    "9 pectoral muscle": 170,
    "10 abdominal muscle": 140,
    "11 pelvic bone": 210,
    "12 deltoid muscle": 190,
    "13 humerus": 220,
    "14 radial bone": 190,
    "15 forearm muscle": 180,
    "16 arm nerve": 180,
    "17 forefinger pad D": 300,
    "18 forefinger pad ND": 270,
    "19 forefinger end joint D": 280,
    "20 forefinger end joint ND": 220,
    "21 thenar eminence": 200,
    "22 palm D": 260,
    "23 palm ND": 260,
    "24 back of hand D": 200,
    "25 back of hand ND": 190,
    "26 thigh muscle": 250,
    "27 kneecap": 220,
    "28 middle of shin": 220,
    "29 calf muscle": 210,
}


def test_iso_ts_15066_tables_a2_a3_cell_by_cell():
    t = load_standard("iso-ts-15066")
    got_areas = {a: p for r in BODY_REGIONS for a, p in t["regions"][r]["areas"].items()}
    assert got_areas == AREAS
    for region in BODY_REGIONS:
        lim = region_limits(region)
        f, p, ok = A2[region]
        assert (lim.force_N, lim.pressure_N_cm2, lim.transient_permitted) == (f, p, ok)
        assert (lim.k_N_mm, lim.m_H_kg) == A3[region]
        if ok:
            assert lim.transient_force_N == 2 * f and lim.transient_pressure_N_cm2 == 2 * p
            assert lim.energy_J == pytest.approx((2 * f) ** 2 / (2 * A3[region][0] * 1000))
        else:
            assert lim.transient_force_N is None and lim.energy_J is None
    # STIMBA's transient forces [V]
    stimba = {
        "back_shoulders": 420,
        "chest": 280,
        "abdomen": 220,
        "pelvis": 360,
        "upper_arms_elbows": 300,
        "lower_arms_wrists": 320,
        "hands_fingers": 280,
    }
    for r, ft in stimba.items():
        assert region_limits(r).transient_force_N == ft
    # [C] energies computed from F and k (hand 0.523, lower arm 1.28, upper arm 1.50, chest 1.57)
    assert round(region_limits("hands_fingers").energy_J, 3) == 0.523
    assert round(region_limits("lower_arms_wrists").energy_J, 2) == 1.28
    assert round(region_limits("upper_arms_elbows").energy_J, 2) == 1.50
    assert round(region_limits("chest").energy_J, 2) == 1.57


def test_iso13854_gaps():
    g = load_standard("iso13854")["gaps_mm"]
    assert {k: v["value"] for k, v in g.items()} == {
        "body": 500,
        "head": 300,
        "leg": 180,
        "foot": 120,
        "toes": 50,
        "arm": 120,
        "hand_wrist_fist": 100,
        "finger": 25,
    }


def test_iso13857_table4_cell_by_cell():
    rows = load_standard("iso13857")["table4"]["rows"]
    expected = [
        (4, 2, 2, 2),
        (6, 10, 5, 5),
        (8, 20, 15, 5),
        (10, 80, 25, 20),
        (12, 100, 80, 80),
        (20, 120, 120, 120),
        (30, 850, 120, 120),
        (40, 850, 200, 120),
        (120, 850, 850, 850),
    ]
    assert [(r["max_e"], r["slot"], r["square"], r["round"]) for r in rows] == expected


C_RO = {
    2600: [0] * 12,
    2500: [400, 400, 350, 300, 300, 300, 300, 300, 250, 150, 100, 0],
    2400: [550, 550, 550, 500, 450, 450, 400, 400, 300, 250, 100, 0],
    2200: [800, 750, 750, 700, 650, 650, 600, 550, 400, 250, 0, 0],
    2000: [950, 950, 850, 850, 800, 750, 700, 550, 400, 0, 0, 0],
    1800: [1100, 1100, 950, 950, 850, 800, 750, 550, 0, 0, 0, 0],
    1600: [1150, 1150, 1100, 1000, 900, 850, 750, 450, 0, 0, 0, 0],
    1400: [1200, 1200, 1100, 1000, 900, 850, 650, 0, 0, 0, 0, 0],
    1200: [1200, 1200, 1100, 1000, 850, 800, 0, 0, 0, 0, 0, 0],
    1000: [1200, 1150, 1050, 950, 750, 700, 0, 0, 0, 0, 0, 0],
    800: [1150, 1050, 950, 800, 500, 450, 0, 0, 0, 0, 0, 0],
    600: [1050, 950, 750, 550, 0, 0, 0, 0, 0, 0, 0, 0],
    400: [900, 700, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    200: [600, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    0: [0] * 12,
}


def test_iso13855_c_ro_table_cell_by_cell():
    from cara.measures.iso13855 import reach_over_c_ro

    t = load_standard("iso13855")["c_ro"]
    cols = [900, 1000, 1100, 1200, 1300, 1400, 1600, 1800, 2000, 2200, 2400, 2600]
    assert list(t["b"]) == cols
    assert {a: list(v) for a, v in t["rows"].items()} == C_RO
    for a, row in C_RO.items():
        for b, v in zip(cols, row, strict=True):
            q = reach_over_c_ro(a, b)
            assert q.value == v
            assert q.unverified == ((a, b) == (1200, 1300))
