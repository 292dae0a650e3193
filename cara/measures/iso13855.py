"""ISO 13855 minimum (2010) / separation (2024) distances, both editions behind ``edition=``.

All distances in mm, times in s, as in the standard. Table constants come from
``cara/data/standards/iso13855.yaml`` with their verification marks.
"""

from __future__ import annotations

import bisect

from cara.measures.quantity import Input, Quantity, check_inputs
from cara.risk.tables import Marked, load_standard, marked

__all__ = [
    "EDITIONS",
    "perpendicular_distance",
    "parallel_distance",
    "parallel_height_range",
    "reach_over_c_ro",
]

EDITIONS: tuple[str, ...] = ("2010", "2024")


def _ed(edition: str):
    if edition not in EDITIONS:
        raise ValueError(f"ISO 13855 edition {edition!r} is not one of {EDITIONS}")
    return load_standard("iso13855")["editions"][edition]


def perpendicular_distance(
    T: float,
    d: float,
    *,
    edition: str = "2010",
    recalculate: bool = True,
    t_source: str = "overall system stopping performance: device response + robot reaction + robot stop",
) -> Quantity:
    """Minimum distance S (mm) of an ESPE (light curtain) approached perpendicularly.

    T : overall system stopping performance (s) = machine stop + device response.
    d : detection capability (mm), <= 70. d <= 40: S = 2000·T + 8(d − 14), at least 100 mm;
    if S > 500 it may (``recalculate=True``) be recalculated with K = 1600, at least 500 mm.
    40 < d <= 70: S = 1600·T + 850.
    """
    check_inputs("perpendicular_distance", T=T, d=d)
    e = _ed(edition)
    p = e["perpendicular"]
    vals = {k: marked(v) for k, v in p.items()}
    unverified = any(v.unverified for v in vals.values())
    std = f"ISO 13855:{edition}"
    notes: list[str] = []
    if edition == "2024":
        notes.append(
            "2024 perpendicular formulas (d_e) not reproduced: 2010 constants applied, unverified"
        )
    if d <= vals["max_d_fine_mm"].value:
        if d < vals["d_offset_mm"].value:
            raise ValueError(f"detection capability d must be >= 14 mm; found {d}")
        C = vals["c_per_mm"].value * (d - vals["d_offset_mm"].value)
        K = float(marked(e["K_hand_mm_s"]).value)
        S = K * T + C
        floor = vals["min_S_mm"].value
        formula = "S = 2000·T + 8(d − 14), S >= 100"
        if S < floor:
            notes.append(f"S = {S:g} raised to its {floor:g} mm floor")
            S = float(floor)
        elif S > vals["recalc_threshold_mm"].value and recalculate:
            K2 = float(marked(e["K_walk_mm_s"]).value)
            S2 = K2 * T + C
            lo = vals["recalc_threshold_mm"].value
            notes.append(f"S = {S:g} > 500: recalculated with K = 1600 -> {S2:g}")
            K, formula = K2, "S = 1600·T + 8(d − 14), S >= 500 (recalculation for S > 500)"
            S = S2
            if S < lo:
                notes.append(f"recalculated S raised to its {lo:g} mm floor")
                S = float(lo)
        c_src = f"8(d − 14), d = {d:g} mm"
    elif d <= vals["max_d_coarse_mm"].value:
        K = float(marked(e["K_walk_mm_s"]).value)
        C = float(vals["c_coarse_mm"].value)
        S = K * T + C
        formula = "S = 1600·T + 850 (40 < d <= 70)"
        c_src = "850 mm for arm / leg detection"
    else:
        raise ValueError(
            f"detection capability d = {d} mm outside the perpendicular formulas; expected 14 <= d <= 70"
        )
    return Quantity(
        "S",
        "minimum distance, perpendicular approach",
        float(S),
        "mm",
        formula,
        (
            ("K", Input(K, "mm/s", f"ISO 13855:{edition} approach speed")),
            ("T", Input(T, "s", t_source)),
            ("C", Input(C, "mm", c_src)),
            ("d", Input(d, "mm", "detection capability")),
        ),
        std,
        "6.2.3" if edition == "2010" else "6",
        unverified,
        tuple(notes),
    )


def parallel_height_range(d: float, *, edition: str = "2010") -> tuple[float, float]:
    """Allowed detection-plane heights (mm) of a parallel approach for ESPE resolution ``d``
    (mm): ``(max(0, 15·(d − 50)), 1000)``."""
    check_inputs("parallel_height_range", d=d)
    h_min, h_max = _parallel_heights(_ed(edition)["parallel"], d)
    return h_min, float(h_max.value)


def _parallel_heights(p, d: float) -> tuple[float, Marked]:
    """(lowest, highest) detection-plane height (mm) of a parallel approach for ESPE resolution
    ``d`` (mm) from the edition's ``parallel`` table ``p``: max(0, 15·(d − 50)), and the
    highest with its verification mark."""
    h_min = marked(p["H_min_per_d"]).value * (d - marked(p["H_min_d_offset_mm"]).value)
    return max(0.0, float(h_min)), marked(p["H_max_mm"])


def parallel_distance(
    T: float,
    H: float,
    d: float = 70.0,
    *,
    edition: str = "2010",
    tolerance_mm: float = 0.0,
    reflector_mm: float = 0.0,
    t_source: str = "overall system stopping performance: sensor response + robot reaction + robot stop",
) -> Quantity:
    """Protective-field depth S (mm) for a parallel approach (horizontal scanner / curtain).

    2010: S = 1600·T + C + TZ + Z_R with C = 1200 − 0.4·H, C >= 850. 2024: S = 1600·T + D_DS +
    TZ + Z_R with D_DS = 1200. H (mm): height of the detection plane, 15(d − 50) <= H <= 1000;
    ``tolerance_mm`` (TZ, scanner measurement tolerance) and ``reflector_mm`` (Z_R, reflector
    allowance) are manufacturer supplements.
    Every input must be finite and >= 0 (``ValueError`` naming the parameter otherwise).
    """
    check_inputs(
        "parallel_distance", T=T, H=H, d=d, tolerance_mm=tolerance_mm, reflector_mm=reflector_mm
    )
    e = _ed(edition)
    p = e["parallel"]
    h_min, h_max = _parallel_heights(p, d)
    if not (h_min <= H <= h_max.value):
        raise ValueError(
            f"detection-plane height H = {H} mm outside {h_min:g} <= H <= {h_max.value:g} "
            f"(15(d − 50) for d = {d} mm)"
        )
    K = float(marked(e["K_walk_mm_s"]).value)
    notes: list[str] = []
    unverified = h_max.unverified
    if edition == "2010":
        c = 1200.0 - 0.4 * H
        cmin = float(marked(p["c_min_mm"]).value)
        if c < cmin:
            notes.append(f"C = {c:g} raised to its {cmin:g} mm floor")
            c = cmin
        cname, csrc, formula = (
            "C",
            f"1200 − 0.4·H, H = {H:g} mm; floor 850",
            "S = 1600·T + C + TZ + Z_R",
        )
        clause = "6.3"
    else:
        c = float(marked(p["D_DS_mm"]).value)
        cname, csrc, formula = (
            "D_DS",
            "fixed 1200 mm (1200 − 0.4·H discontinued)",
            "S = 1600·T + D_DS + TZ + Z_R",
        )
        clause = "6.3"
    if H > 300:
        notes.append("H > 300 mm: assess the risk of crawling beneath the detection plane")
    S = K * T + c + tolerance_mm + reflector_mm
    return Quantity(
        "S",
        "protective field depth, parallel approach",
        float(S),
        "mm",
        formula,
        (
            ("K", Input(K, "mm/s", f"ISO 13855:{edition}, walking speed")),
            ("T", Input(T, "s", t_source)),
            (cname, Input(c, "mm", csrc)),
            ("H", Input(H, "mm", "height of the detection plane")),
            ("TZ", Input(tolerance_mm, "mm", "scanner tolerance zone (manufacturer data sheet)")),
            (
                "Z_R",
                Input(
                    reflector_mm,
                    "mm",
                    "reflector allowance (manufacturer, e.g. 350 mm SICK microScan3)",
                ),
            ),
        ),
        f"ISO 13855:{edition}",
        clause,
        unverified,
        tuple(notes),
    )


def reach_over_c_ro(a: float, b: float) -> Quantity:
    """C_RO (mm) of ISO 13855:2010 Table 1 for hazard height ``a`` and upper edge ``b`` of the
    detection zone (mm). Between table values the next value on the safe side is used: ``b``
    rounds down to the next lower column (a lower edge allows more reach-over) and ``a`` to
    the row giving the larger C_RO of its two neighbours."""
    check_inputs("reach_over_c_ro", a=a, b=b)
    t = load_standard("iso13855")["c_ro"]
    cols = list(t["b"])
    rows = sorted(t["rows"])
    if not (0 <= a <= rows[-1]):
        raise ValueError(f"hazard height a = {a} mm outside 0..{rows[-1]}")
    if b < cols[0]:
        raise ValueError(f"upper edge b = {b} mm below {cols[0]} mm: not covered by Table 1")
    ci = bisect.bisect_right(cols, b) - 1
    i = bisect.bisect_left(rows, a)
    cand = {rows[i]} | ({rows[i - 1]} if i > 0 and rows[i] != a else set())
    best = max(cand, key=lambda r: t["rows"][r][ci])
    value = float(t["rows"][best][ci])
    unverified = [best, cols[ci]] in [list(c) for c in t["unverified_cells"]]
    notes = []
    if best != a or cols[ci] != b:
        notes.append(f"between table values: used row a = {best}, column b = {cols[ci]}")
    return Quantity(
        "C_RO",
        "additional distance for reaching over a vertical ESPE",
        value,
        "mm",
        "ISO 13855:2010 Table 1 lookup",
        (
            ("a", Input(a, "mm", "height of the hazard point")),
            ("b", Input(b, "mm", "height of the upper edge of the detection zone")),
        ),
        "ISO 13855:2010",
        "Table 1",
        unverified,
        tuple(notes),
    )
