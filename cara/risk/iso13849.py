"""ISO 13849-1 Annex A risk graph: S, F, P -> required performance level PLr.

F criterion (ISO 13849-1:2015 guidance, [M] unverified): F2 when the zone is entered more often
than once per 15 min (``per_hour > 4``) or the accumulated exposure exceeds 1/20 of the
operating time; F1 otherwise. P1 only where avoidance is ``likely``. S1 for reversible harm
(``first_aid``, ``medical``), S2 otherwise. With ``edition="2023"`` and
``low_probability_downgrade=True``, a hazardous event of ``negligible`` or ``rarely``
probability lowers the PLr by one level (ISO 13849-1:2023 Annex A [V]), never below ``a``.
"""

from __future__ import annotations

from cara.risk.elements import RiskElements
from cara.risk.result import SchemeResult
from cara.risk.tables import load_standard, marked

__all__ = ["PL_LEVELS", "EDITIONS", "plr_from_graph", "estimate_iso13849"]

PL_LEVELS: tuple[str, ...] = ("a", "b", "c", "d", "e")
EDITIONS: tuple[str, ...] = ("2015", "2023")


def plr_from_graph(s: str, f: str, p: str) -> str:
    """PLr for the graph path ``s`` (S1|S2), ``f`` (F1|F2), ``p`` (P1|P2)."""
    for row in load_standard("iso13849-1")["graph"]:
        if (row["S"], row["F"], row["P"]) == (s, f, p):
            return row["PLr"]
    raise ValueError(f"no risk-graph path {s}/{f}/{p}; expected S1|S2, F1|F2, P1|P2")


def estimate_iso13849(
    e: RiskElements, *, edition: str = "2015", low_probability_downgrade: bool = False
) -> SchemeResult:
    """Map ISO 12100 elements to the ISO 13849-1 risk graph (see module docstring)."""
    if edition not in EDITIONS:
        raise ValueError(f"ISO 13849-1 edition {edition!r} is not one of {EDITIONS}")
    std = f"ISO 13849-1:{edition}"
    if not e.exposed:
        return SchemeResult.not_exposed("iso13849", std, {"plr": None})
    table = load_standard("iso13849-1")
    guid = table["frequency_guidance"]
    max_ph = marked(guid["max_per_hour_f1"])
    max_frac = marked(guid["max_exposure_fraction_f1"])
    s = "S1" if e.severity in ("first_aid", "medical") else "S2"
    f2 = e.per_hour > max_ph.value or e.exposure_fraction > max_frac.value
    f = "F2" if f2 else "F1"
    p = "P1" if e.avoidance == "likely" else "P2"
    plr = plr_from_graph(s, f, p)
    just = [
        f"{s}: severity {e.severity}",
        f"{f}: {e.per_hour:g} entries/h, {e.duration_s:g} s each "
        f"(exposure {100 * e.exposure_fraction:.1f} % of operating time; F2 above "
        f"{max_ph.value:g}/h or {100 * max_frac.value:g} %)",
        f"{p}: avoidance {e.avoidance}",
    ]
    unverified = []
    if max_ph.unverified or max_frac.unverified:
        unverified.append(
            "ISO 13849-1:2015 F1/F2 guidance (once per 15 min, 1/20 of operating time)"
        )
    graph_plr = plr
    if (
        low_probability_downgrade
        and edition == "2023"
        and e.probability in ("negligible", "rarely")
        and plr != "a"
    ):
        plr = PL_LEVELS[PL_LEVELS.index(plr) - 1]
        just.append(
            f"PLr {graph_plr} -> {plr}: low probability of occurrence ({e.probability}), ISO 13849-1:2023 Annex A"
        )
    fields = {"severity": s, "frequency": f, "avoidance": p, "plr": plr, "graph_plr": graph_plr}
    return SchemeResult.on_scale(
        "iso13849", std, fields, plr, PL_LEVELS, tuple(unverified), tuple(just) + e.justification
    )
