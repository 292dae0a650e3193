"""PL verification (cara.risk.plverify): test vectors from shared/reference/safety-functions.md.

Only values marked [V] there are exact expectations here: PL bands, MTTFd and DC bands, the
Cat B/1 PFH = 1/MTTFd rule (3 y → 3.80e-5 ... 100 y → 1.14e-6), the five [V] PL c cells of
Figure 5, the B10d worked example (72 000 op/y → 2778 y, 55.6 y, T10d 5.6 y, channel 54.5 y),
Table 11, the CCF threshold 65, the SIL bands and the UR data (PL d, Cat 3, PFH < 1.8e-7).
"""

from __future__ import annotations

import pytest

from cara.risk.plverify import (
    Subsystem,
    builtin_component,
    builtin_for_robot,
    dc_band,
    figure5,
    mttfd_band,
    mttfd_channel,
    mttfd_from_b10d,
    n_op_per_year,
    pl_from_pfh,
    sil_from_pfh,
    table11,
    verify_safety_function,
    verify_subsystem,
)


@pytest.mark.parametrize(
    "pfh, pl",
    [
        (9.99e-5, "a"),
        (1e-5, "a"),
        (9.99e-6, "b"),
        (3e-6, "b"),
        (2.99e-6, "c"),
        (1e-6, "c"),
        (9.99e-7, "d"),
        (1e-7, "d"),
        (9.99e-8, "e"),
        (1e-8, "e"),
        (1e-4, None),
    ],
)
def test_pl_bands_are_closed_below_open_above(pfh, pl):
    assert pl_from_pfh(pfh) == (pl, False)


def test_below_1e8_is_pl_e_but_flagged_unverified():
    assert pl_from_pfh(5e-9) == ("e", True)


@pytest.mark.parametrize(
    "years, band",
    [
        (2.99, None),
        (3, "low"),
        (9.99, "low"),
        (10, "medium"),
        (29.9, "medium"),
        (30, "high"),
        (100, "high"),
        (2500, "high"),
    ],
)
def test_mttfd_bands(years, band):
    assert mttfd_band(years) == band


@pytest.mark.parametrize(
    "dc, band",
    [
        (0.0, "none"),
        (0.599, "none"),
        (0.6, "low"),
        (0.899, "low"),
        (0.9, "medium"),
        (0.989, "medium"),
        (0.99, "high"),
        (1.0, "high"),
    ],
)
def test_dc_bands(dc, band):
    assert dc_band(dc) == band


@pytest.mark.parametrize(
    "years, pfh, pl",
    [(3, 3.80e-5, "a"), (10, 1.14e-5, "a"), (30, 3.80e-6, "b"), (100, 1.14e-6, "c")],
)
def test_category_1_pfh_is_one_over_mttfd(years, pfh, pl):
    r = verify_subsystem(Subsystem("k1", "actuator", category="1", mttfd=years, dcavg=0.0))
    assert r.pfh == pytest.approx(pfh, rel=5e-3)
    assert r.pfh == pytest.approx(1 / (years * 8760), rel=1e-12)
    if years >= 30:
        assert r.pl == pl
    else:  # Category 1 needs MTTFd high (well-tried components): no PL below 30 y
        assert r.pl is None and r.problems


def test_category_1_at_the_low_end_of_high_is_pl_b_not_figure5s_c():
    """30-38 y: PFH ≥ 3e-6 → PL b, though the Figure 5 single value reads c (reference §1.4)."""
    r = verify_subsystem(Subsystem("k1", "actuator", category="1", mttfd=35))
    assert r.pl == "b"
    assert figure5("1", "none", "high")[0] == "c"
    assert verify_subsystem(Subsystem("k1", "actuator", category="1", mttfd=39)).pl == "c"


def test_category_b_never_above_pl_b():
    r = verify_subsystem(Subsystem("x", "sensor", category="B", mttfd=500))
    assert r.pfh == pytest.approx(1 / (100 * 8760))  # capped at 100 y
    assert r.pl == "b"


@pytest.mark.parametrize(
    "cat, dc, mttfd",
    [
        ("3", "medium", "low"),
        ("2", "medium", "medium"),
        ("3", "low", "medium"),
        ("1", "none", "high"),
        ("2", "low", "high"),
    ],
)
def test_figure5_verified_pl_c_cells(cat, dc, mttfd):
    pl, unverified, _ = figure5(cat, dc, mttfd)
    assert (pl, unverified) == ("c", False)


def test_figure5_other_cells_are_flagged_unverified():
    pl, unverified, col = figure5("3", "medium", "high")
    assert (pl, unverified, col) == ("d", True, "3/medium")
    r = verify_subsystem(Subsystem("s", "sensor", category="3", mttfd=50, dcavg=0.95, ccf=75))
    assert r.pl == "d" and r.pfh is None
    assert any("Figure 5" in u for u in r.unverified)


def test_b10d_worked_example():
    n_op = n_op_per_year(300, 16, 240)
    assert n_op == 72_000
    switch, _ = mttfd_from_b10d(2e7, n_op)
    contactor, t10d = mttfd_from_b10d(4e5, n_op)
    assert switch == pytest.approx(2778, abs=0.5)
    assert contactor == pytest.approx(55.6, abs=0.05)
    assert t10d == pytest.approx(5.6, abs=0.05)
    assert mttfd_channel([switch, contactor]) == pytest.approx(54.5, abs=0.05)


def test_b10d_subsystem_reports_t10d_replacement():
    r = verify_subsystem(
        Subsystem("k", "actuator", category="3", b10d=4e5, n_op=72_000, dcavg=0.95, ccf=70)
    )
    assert r.mttfd == pytest.approx(55.6, abs=0.05) and r.mttfd_band == "high"
    assert r.t10d == pytest.approx(5.6, abs=0.05)
    assert any("replace the component before T10d" in s for s in r.steps)
    assert r.pl == "d"


@pytest.mark.parametrize(
    "pls, result",
    [
        (["d", "d", "d"], "d"),
        (["d", "d", "d", "d"], "c"),
        (["e", "e", "e", "e"], "d"),
        (["c", "c"], "c"),
        (["c", "c", "c"], "b"),
        (["b", "b"], "b"),
        (["b", "b", "b"], "a"),
        (["a", "a", "a"], "a"),
        (["a", "a", "a", "a"], None),
        (["e", "d", "e"], "d"),
    ],
)
def test_table11(pls, result):
    assert table11(pls)[0] == result


def test_ccf_below_65_fails_the_category():
    ok = verify_subsystem(Subsystem("l", "logic", category="3", mttfd=50, dcavg=0.95, ccf=65))
    low = verify_subsystem(Subsystem("l", "logic", category="3", mttfd=50, dcavg=0.95, ccf=60))
    assert ok.pl == "d"
    assert low.pl is None and any("CCF score 60 < 65" in p for p in low.problems)


def test_sil_bands():
    assert sil_from_pfh(5e-6) == ("SIL 1", False)
    assert sil_from_pfh(1e-7) == ("SIL 2", False)
    assert sil_from_pfh(9.9e-8) == ("SIL 3", False)
    assert sil_from_pfh(1e-5) == (None, False)


def test_ur_builtin_data():
    ur = builtin_component(builtin_for_robot("ur5"))
    assert (ur["pl"], ur["category"], ur["pfh"], ur["pfh_bound"]) == ("d", "3", 1.8e-7, True)
    assert "universal-robots.com" in ur["source"]
    assert builtin_for_robot("panda") is None


def _chain(**robot):
    return [
        Subsystem("curtain", "sensor", pl="e", category="4", pfh=6.6e-9, source="SICK"),
        Subsystem("relay", "logic", pl="e", category="4", pfh=2.31e-9, source="Pilz"),
        Subsystem(
            "robot",
            "robot",
            **(
                {"pl": "d", "category": "3", "pfh": 1.8e-7, "pfh_bound": True, "source": "UR"}
                | robot
            ),
        ),
    ]


def test_pfh_sum_of_a_real_chain_passes_pl_d():
    v = verify_safety_function("sf", _chain(), plr="d")
    assert v.method == "PFH sum"
    assert v.pfh == pytest.approx(6.6e-9 + 2.31e-9 + 1.8e-7)
    assert v.pfh_bound and v.pl == "d" and v.status == "pass"
    assert v.to_dict()["pfh_text"] == "< 1.89e-07"


def test_same_chain_fails_pl_e_and_says_what_closes_it():
    v = verify_safety_function("sf", _chain(), plr="e")
    assert v.status == "fail" and v.pl == "d"
    assert any("PL achieved d < PLr e" in s for s in v.shortfall)
    assert any("robot is PL d" in r and "PL e" in r for r in v.remedies)


def test_pfh_sum_above_the_band_lowers_the_pl():
    chain = [
        Subsystem("a", "sensor", pl="d", pfh=6e-7, source="x"),
        Subsystem("b", "logic", pl="d", pfh=5e-7, source="x"),
    ]
    v = verify_safety_function("sf", chain, plr="d")
    assert v.pfh == pytest.approx(1.1e-6) and v.pl == "c" and v.status == "fail"
    assert any("needs PFH <" in r for r in v.remedies)


def test_only_pls_known_uses_table11():
    chain = [Subsystem(f"s{i}", "sensor", pl="d", source="x") for i in range(4)]
    v = verify_safety_function("sf", chain, plr="d")
    assert v.method == "Table 11" and v.pl == "c" and v.status == "fail"


def test_unknown_data_is_asked_for_never_assumed():
    chain = _chain()[:2] + [Subsystem("robot", "robot", label="Panda safety stop")]
    v = verify_safety_function("sf", chain, plr="d")
    assert v.status == "incomplete" and v.pl is None
    assert any("Panda safety stop: enter the datasheet value" in m for m in v.missing)


def test_iec62061_sil_from_the_pfh_sum():
    v = verify_safety_function("sf", _chain(), plr=None, scheme="iec62061", sil_required="SIL 2")
    assert v.sil == "SIL 2" and v.status == "pass"
    v3 = verify_safety_function("sf", _chain(), plr=None, scheme="iec62061", sil_required="SIL 3")
    assert v3.status == "fail" and any(
        "SIL achieved SIL 2 < required SIL 3" in s for s in v3.shortfall
    )


def test_stated_pl_better_than_its_pfh_is_corrected():
    r = verify_subsystem(Subsystem("x", "sensor", pl="e", pfh=5e-7, source="x"))
    assert r.pl == "d" and r.problems


def test_ccf_measures_sum_their_points_and_flag_the_unverified_ones():
    from cara.risk.plverify import ccf_score

    score, text, unv = ccf_score(
        ["separation", "diversity", "emc_contamination", "overvoltage_protection", "competence"]
    )
    assert score == 15 + 20 + 25 + 15 + 5 and "= 80" in text
    assert "CCF points of separation" not in unv and "CCF points of diversity" in unv
    low = verify_subsystem(
        Subsystem(
            "l",
            "logic",
            category="3",
            mttfd=50,
            dcavg=0.95,
            ccf_measures=(
                "separation",
                "well_tried_components",
                "fmea",
                "competence",
                "other_environment",
            ),
        )
    )
    assert low.pl is None and any("CCF score 40 < 65" in p for p in low.problems)
    with pytest.raises(ValueError, match="unknown CCF measure"):
        ccf_score(["prayer"])


def test_layout_ccf_measure_names_are_the_tables():
    import typing

    from cara.layout.schema import SafetyData
    from cara.risk.plverify import ccf_measures

    ann = SafetyData.model_fields["ccf_measures"].annotation
    (lit,) = typing.get_args(ann)[:1]
    assert set(typing.get_args(lit)) == set(ccf_measures())


def test_pfh_sum_step_reads_as_a_bound_or_a_value():
    one = verify_safety_function("sf", _chain()[2:], plr="d")
    assert one.steps == ("PFH < 1.8e-07 /h → PL d",)
    three = verify_safety_function("sf", _chain(), plr="d")
    assert three.steps == ("PFH = 6.6e-09 + 2.31e-09 + < 1.8e-07 < 1.89e-07 /h → PL d",)
    exact = verify_safety_function("sf", _chain()[:2], plr="e")
    assert exact.steps == ("PFH = 6.6e-09 + 2.31e-09 = 8.91e-09 /h → PL e",)


def test_plverify_is_pure():
    """No geometry, numpy, robot or engine import (pure data in, data out)."""
    import subprocess
    import sys

    code = (
        "import sys, cara.risk.plverify\n"
        "bad = [m for m in ('numpy', 'shapely', 'trimesh', 'pinocchio', 'mujoco', 'rule_engine') "
        "if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
