"""IEC 62061 Annex A: Se, Fr, Pr, Av -> class Cl = Fr + Pr + Av -> SIL / OM / none.

Fr: the interval between exposures is ``1 / per_hour`` hours (of operation); the first row whose
upper bound contains it applies; an exposure shorter than 10 min lowers Fr by one level except in
the ``<= 1 h`` row. The Pr row and the SIL matrix are [M] (unverified) and flagged as such.
"""

from __future__ import annotations

import math

from cara.risk.elements import RiskElements
from cara.risk.result import SchemeResult
from cara.risk.tables import load_standard, marked

__all__ = ["SIL_ORDER", "frequency_class", "sil_for", "estimate_iec62061"]

SIL_ORDER: tuple[str, ...] = ("-", "OM", "SIL 1", "SIL 2", "SIL 3")


def frequency_class(per_hour: float, duration_s: float) -> tuple[int, str]:
    """Fr value and the row text for ``per_hour`` exposures/h, each ``duration_s`` s long."""
    t = load_standard("iec62061")
    interval_h = math.inf if per_hour <= 0 else 1.0 / per_hour
    short = duration_s < marked(t["short_duration_s"]).value
    for row in t["frequency"]:
        top = row["max_interval_h"]
        if top is None or interval_h <= top:
            value = row["value"]
            text = row["text"]
            if short and row["reducible"]:
                return value - 1, f"{text}, exposure < 10 min: reduced by one"
            return value, text
    raise AssertionError("IEC 62061 frequency table has no open last row")  # table bug


def sil_for(se: int, cl: int) -> str:
    """SIL matrix cell for severity ``se`` (1..4) and class ``cl`` (3..15)."""
    t = load_standard("iec62061")
    for col, (lo, hi) in enumerate(t["class_bands"]):
        if lo <= cl <= hi:
            return t["sil_matrix"]["rows"][se][col]
    raise ValueError(f"class Cl {cl} outside 3..15")


def estimate_iec62061(e: RiskElements) -> SchemeResult:
    """Map ISO 12100 elements to IEC 62061:2021 Annex A (see module docstring)."""
    t = load_standard("iec62061")
    std = f"IEC 62061:{t.edition}"
    if not e.exposed:
        return SchemeResult.not_exposed("iec62061", std, {"sil": None})
    se_row = next(r for r in t["severity"] if r["key"] == e.severity)
    pr_row = next(r for r in t["probability"] if r["key"] == e.probability)
    av_row = next(r for r in t["avoidance"] if r["key"] == e.avoidance)
    fr, fr_text = frequency_class(e.per_hour, e.duration_s)
    cl = fr + pr_row["value"] + av_row["value"]
    sil = sil_for(se_row["value"], cl)
    unverified = []
    if pr_row["mark"] == "M":
        unverified.append(f"IEC 62061 Pr = {pr_row['value']} ({pr_row['text']})")
    if t["sil_matrix"]["mark"] == "M":
        unverified.append(f"IEC 62061 SIL matrix cell Se {se_row['value']}, Cl {cl} -> {sil}")
    fields = {
        "Se": se_row["value"],
        "Fr": fr,
        "Pr": pr_row["value"],
        "Av": av_row["value"],
        "Cl": cl,
        "sil": sil,
    }
    just = (
        f"Se {se_row['value']}: {se_row['text']}",
        f"Fr {fr}: interval {('%.3g h' % (1 / e.per_hour)) if e.per_hour > 0 else 'never'} ({fr_text})",
        f"Pr {pr_row['value']}: {pr_row['text']}",
        f"Av {av_row['value']}: {av_row['text']}",
    )
    return SchemeResult.on_scale(
        "iec62061", std, fields, sil, SIL_ORDER, tuple(unverified), just + e.justification
    )
