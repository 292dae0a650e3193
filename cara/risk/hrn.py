"""Hazard Rating Number HRN = LO x FE x DPH x NP, CE-CON / Stuga variant ([V2]; sources:
safety-manual.ce-con.de "Hazard Rating Numbers", stuga.dokit.app "Hazard Rating System").

cara's mapping of the ISO 12100 elements (marked [C] in the docs, cara's own choice, on the safe
side):
- LO from the probability of the hazardous event: negligible -> highly unlikely (1), rarely ->
  unlikely (1.5), possible -> possible (2), likely -> likely (10), very_high -> certain (15);
  one step higher when avoidance is not ``likely`` (HRN has no avoidance factor).
- FE from exposure: constantly when >= 50 % of the time or >= 60 entries/h; hourly for >= 1/h;
  daily >= 1/24 h; weekly >= 1/168 h; monthly >= 1/720 h; annually otherwise.
- DPH from severity: first_aid -> scratch/bruise 0.1, medical -> laceration 0.5,
  irreversible_minor -> major fracture 4, irreversible_major -> fatality 15.
- NP from the number of persons (1-2 -> 1, 3-7 -> 2, 8-15 -> 4, 16-50 -> 8, > 50 -> 12).
"""

from __future__ import annotations

from types import MappingProxyType

from cara.risk.elements import RiskElements
from cara.risk.result import SchemeResult
from cara.risk.tables import load_standard

__all__ = ["LO_FROM_PROBABILITY", "DPH_FROM_SEVERITY", "exposure_key", "band_for", "estimate_hrn"]

LO_FROM_PROBABILITY: MappingProxyType = MappingProxyType(
    {
        "negligible": "highly_unlikely",
        "rarely": "unlikely",
        "possible": "possible",
        "likely": "likely",
        "very_high": "certain",
    }
)
DPH_FROM_SEVERITY: MappingProxyType = MappingProxyType(
    {
        "first_aid": "scratch_bruise",
        "medical": "laceration",
        "irreversible_minor": "major_fracture",
        "irreversible_major": "fatality",
    }
)


def exposure_key(per_hour: float, exposure_fraction: float) -> str:
    """The FE row key for an exposure (see module docstring)."""
    if exposure_fraction >= 0.5 or per_hour >= 60:
        return "constantly"
    for key, rate in (
        ("hourly", 1.0),
        ("daily", 1 / 24),
        ("weekly", 1 / 168),
        ("monthly", 1 / 720),
    ):
        if per_hour >= rate:
            return key
    return "annually"


def band_for(hrn: float) -> str:
    """The HRN band (negligible, low, high, unacceptable) of a rating."""
    for row in load_standard("hrn")["bands"]:
        if row["max"] is None or hrn <= row["max"]:
            return row["key"]
    raise AssertionError("HRN band table has no open last row")  # table bug


def _row(table: str, key: str):
    return next(r for r in load_standard("hrn")[table] if r["key"] == key)


def estimate_hrn(e: RiskElements) -> SchemeResult:
    """Map ISO 12100 elements to the HRN (see module docstring)."""
    t = load_standard("hrn")
    std = f"HRN ({t.edition} variant)"
    if not e.exposed or e.persons == 0:
        return SchemeResult.not_exposed("hrn", std, {"hrn": 0.0})
    lo_keys = [r["key"] for r in t["likelihood"]]
    lo_i = lo_keys.index(LO_FROM_PROBABILITY[e.probability])
    if e.avoidance != "likely":
        lo_i = min(lo_i + 1, len(lo_keys) - 1)
    lo = t["likelihood"][lo_i]
    fe = _row("frequency", exposure_key(e.per_hour, e.exposure_fraction))
    dph = _row("harm", DPH_FROM_SEVERITY[e.severity])
    np_row = next(
        r for r in t["persons"] if r["max_persons"] is None or e.persons <= r["max_persons"]
    )
    hrn = lo["value"] * fe["value"] * dph["value"] * np_row["value"]
    band = band_for(hrn)
    fields = {
        "LO": lo["value"],
        "FE": fe["value"],
        "DPH": dph["value"],
        "NP": np_row["value"],
        "hrn": round(hrn, 6),
        "band": band,
    }
    just = (
        f"LO {lo['value']} ({lo['key']}): probability {e.probability}, avoidance {e.avoidance}",
        f"FE {fe['value']} ({fe['key']}): {e.per_hour:g} entries/h, {e.duration_s:g} s each",
        f"DPH {dph['value']} ({dph['key']}): severity {e.severity}",
        f"NP {np_row['value']}: {e.persons} person(s)",
    )
    return SchemeResult(
        "hrn", std, MappingProxyType(fields), band, float(hrn), (), just + e.justification
    )
