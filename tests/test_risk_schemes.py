"""Risk schemes: monotonicity over seeded grids, the 2023 downgrade, flags of unverified values."""

import itertools

import numpy as np
import pytest

from cara.risk import AVOIDANCE, PROBABILITY, SEVERITY, RiskElements
from cara.risk.hrn import estimate_hrn
from cara.risk.iec62061 import estimate_iec62061
from cara.risk.iso13849 import estimate_iso13849

SCHEMES = {
    "iso13849": lambda e: estimate_iso13849(e),
    "iso13849-2023": lambda e: estimate_iso13849(e, edition="2023", low_probability_downgrade=True),
    "iec62061": estimate_iec62061,
    "hrn": estimate_hrn,
}


def _grid(seed: int, n: int):
    rng = np.random.default_rng(seed)
    per_hour = np.concatenate([[0.0, 1e-5, 1 / 24, 1, 4, 4.0001, 60], 10 ** rng.uniform(-5, 2, n)])
    duration = np.concatenate([[0.0, 1, 599, 600, 3600], rng.uniform(0, 3600, n)])
    persons = [1, 2, 3, 8, 16, 60]
    return per_hour, duration, persons


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_worse_elements_never_lower_the_risk(scheme):
    est = SCHEMES[scheme]
    per_hour, duration, persons = _grid(1, 6)
    rng = np.random.default_rng(2)
    for _ in range(150):
        base = dict(
            severity=SEVERITY[rng.integers(4)],
            probability=PROBABILITY[rng.integers(5)],
            avoidance=AVOIDANCE[rng.integers(3)],
            per_hour=float(rng.choice(per_hour)),
            duration_s=float(rng.choice(duration)),
            persons=int(rng.choice(persons)),
        )
        r0 = est(RiskElements(**base)).rank
        for name, scale in (
            ("severity", SEVERITY),
            ("probability", PROBABILITY),
            ("avoidance", AVOIDANCE),
        ):
            for worse in scale[scale.index(base[name]) :]:
                assert est(RiskElements(**{**base, name: worse})).rank >= r0, (name, base, worse)
        for ph in per_hour[per_hour >= base["per_hour"]]:
            assert est(RiskElements(**{**base, "per_hour": float(ph)})).rank >= r0
        for d in duration[duration >= base["duration_s"]]:
            assert est(RiskElements(**{**base, "duration_s": float(d)})).rank >= r0
        for p in persons:
            if p >= base["persons"]:
                assert est(RiskElements(**{**base, "persons": p})).rank >= r0


def test_iso13849_parameters_and_criterion():
    e = RiskElements("irreversible_minor", "very_high", "rarely", per_hour=30, duration_s=20)
    r = estimate_iso13849(e)
    assert dict(r.fields) == {
        "severity": "S2",
        "frequency": "F2",
        "avoidance": "P2",
        "plr": "e",
        "graph_plr": "e",
    }
    assert r.standard == "ISO 13849-1:2015"
    assert any("15 min" in u for u in r.unverified)
    rare = RiskElements("medical", "very_high", "likely", per_hour=4, duration_s=20)
    assert estimate_iso13849(rare).fields["frequency"] == "F1"
    assert estimate_iso13849(rare).level == "a"
    long = RiskElements("medical", "very_high", "likely", per_hour=1, duration_s=181)  # 5.03 %
    assert estimate_iso13849(long).fields["frequency"] == "F2"


def test_iso13849_2023_downgrade_is_an_explicit_option():
    e = RiskElements("irreversible_major", "rarely", "rarely", per_hour=30, duration_s=20)
    assert estimate_iso13849(e).level == "e"
    assert estimate_iso13849(e, edition="2023").level == "e"
    assert estimate_iso13849(e, edition="2015", low_probability_downgrade=True).level == "e"
    r = estimate_iso13849(e, edition="2023", low_probability_downgrade=True)
    assert r.level == "d" and r.fields["graph_plr"] == "e" and r.standard == "ISO 13849-1:2023"
    low = RiskElements("first_aid", "negligible", "likely", per_hour=0.1, duration_s=5)
    assert estimate_iso13849(low, edition="2023", low_probability_downgrade=True).level == "a"
    with pytest.raises(ValueError, match="2019"):
        estimate_iso13849(e, edition="2019")


def test_iec62061_example_and_flags():
    e = RiskElements("irreversible_minor", "possible", "rarely", per_hour=2, duration_s=60)
    r = estimate_iec62061(e)
    assert (r.fields["Se"], r.fields["Fr"], r.fields["Pr"], r.fields["Av"], r.fields["Cl"]) == (
        3,
        5,
        3,
        3,
        11,
    )
    assert r.level == "SIL 2"
    assert any("Pr" in u for u in r.unverified) and any("SIL matrix" in u for u in r.unverified)


def test_hrn_product_and_band():
    e = RiskElements(
        "irreversible_major", "possible", "likely", per_hour=2, duration_s=10, persons=3
    )
    r = estimate_hrn(e)
    assert (r.fields["LO"], r.fields["FE"], r.fields["DPH"], r.fields["NP"]) == (2, 4, 15, 2)
    assert r.fields["hrn"] == pytest.approx(240) and r.level == "high"
    assert (
        estimate_hrn(RiskElements("first_aid", "negligible", "likely", 0.0001, 1)).level
        == "negligible"
    )


def test_unexposed_hazard_has_no_risk_in_every_scheme():
    for est in SCHEMES.values():
        r = est(
            RiskElements("irreversible_major", "very_high", "impossible", 60, 3600, exposed=False)
        )
        assert r.level == "none" and r.rank == 0.0


def test_bad_elements_are_rejected():
    with pytest.raises(ValueError, match="severity 'deadly'"):
        RiskElements("deadly", "likely", "likely", 1, 1)
    with pytest.raises(ValueError, match="non-negative"):
        RiskElements("medical", "likely", "likely", -1, 1)


def test_all_combinations_are_defined():
    for s, p, a in itertools.product(SEVERITY, PROBABILITY, AVOIDANCE):
        e = RiskElements(s, p, a, per_hour=1, duration_s=10)
        for est in SCHEMES.values():
            assert est(e).level
