"""PL verification of safety functions (ISO 13849-1 simplified method; IEC 62061 SIL), as
SISTEMA does it, on plain data. Pure: no geometry, robot or engine import.

A safety function is a chain of subsystems in series (sensor → logic → actuator, or the
robot's safety controller). Each subsystem carries either

* the manufacturer's figures: ``pl`` and/or ``pfh`` (1/h; ``pfh_bound`` when the datasheet
  gives "PFH < x"), with ``category`` and ``source``; or
* the design data of the simplified method: ``category`` (B, 1..4), ``mttfd`` (years, per
  channel) or ``b10d`` (cycles) with ``n_op`` (operations per year), ``dcavg`` (fraction) and
  the CCF score ``ccf`` (points, needed for categories 2..4).

A subsystem with neither is *missing*: the result says which datasheet value to enter;
nothing is assumed.

Per subsystem: Cat B and 1 get PFH = 1/(MTTFd · 8760 h) exactly (the Annex K columns of
these categories, [V]); Cat 2..4 get the Figure 5 single-value PL (most cells [M], flagged),
no PFH (Table K.1 has no public copy). The function's PL: the band of the PFH sum when every
subsystem has a PFH (a value or a bound), never above the lowest subsystem PL; otherwise
ISO 13849-1:2015 Table 11 over the subsystem PLs. The SIL (IEC 62061 scheme) is the band of
the PFH sum ([V]), never above the lowest subsystem SIL (from the PL ↔ SIL correspondence
[M] where no SIL is published); without a PFH sum it is the correspondence of the Table 11
PL ([M]). Tables: ``cara/data/standards/iso13849-1-pl.yaml``; built-in component data:
``cara/data/safety/builtin.yaml``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from cara.io import load_yaml_data
from cara.risk.iec62061 import SIL_ORDER as _SIL_LEVELS
from cara.risk.iso13849 import PL_LEVELS
from cara.risk.tables import load_standard, marked

__all__ = [
    "PL_ORDER",
    "SIL_ORDER",
    "CATEGORIES",
    "ROLES",
    "Subsystem",
    "SubsystemResult",
    "SafetyFunctionVerification",
    "builtin_component",
    "builtin_for_robot",
    "pl_from_pfh",
    "sil_from_pfh",
    "mttfd_band",
    "dc_band",
    "n_op_per_year",
    "mttfd_from_b10d",
    "mttfd_channel",
    "table11",
    "ccf_score",
    "ccf_measures",
    "figure5",
    "verify_subsystem",
    "verify_safety_function",
    "format_pfh",
]

PL_ORDER: tuple[str, ...] = PL_LEVELS
SIL_ORDER: tuple[str, ...] = tuple(s for s in _SIL_LEVELS if s.startswith("SIL "))
CATEGORIES: tuple[str, ...] = ("B", "1", "2", "3", "4")
ROLES: tuple[str, ...] = ("sensor", "logic", "actuator", "robot")

_BUILTIN = Path(__file__).resolve().parent.parent / "data" / "safety" / "builtin.yaml"


def _t():
    return load_standard("iso13849-1-pl")


def format_pfh(pfh: float | None, bound: bool = False) -> str:
    """``"< 1.8e-07"`` / ``"2.31e-09"`` (3 significant digits) or ``"—"``."""
    if pfh is None:
        return "—"
    return ("< " if bound else "") + f"{pfh:.3g}"


# --------------------------------------------------------------------------- bands


def pl_from_pfh(pfh: float) -> tuple[str | None, bool]:
    """(PL, unverified) of a PFH (1/h). ``None`` for PFH ≥ 1e-4 (no PL). Below 1e-8 PL e,
    an implementation choice marked [M] (unverified)."""
    if not (isinstance(pfh, (int, float)) and math.isfinite(pfh) and pfh >= 0):
        raise ValueError(f"PFH {pfh!r} is not a finite number >= 0 (1/h)")
    bands = _t()["pl_bands"]
    for pl in PL_ORDER:
        if bands[pl]["lo"] <= pfh < bands[pl]["hi"]:
            return pl, bands[pl]["mark"] == "M"
    if pfh < bands["e"]["lo"]:
        m = marked(_t()["below_e"])
        return m.value, m.unverified
    return None, False


def sil_from_pfh(pfh: float) -> tuple[str | None, bool]:
    """(SIL, unverified) by IEC 62061 (high demand). ``None`` for PFH ≥ 1e-5; below 1e-8
    SIL 3 (IEC 62061 stops at SIL 3, [M])."""
    bands = _t()["sil_bands"]
    for sil in SIL_ORDER:
        if bands[sil]["lo"] <= pfh < bands[sil]["hi"]:
            return sil, bands[sil]["mark"] == "M"
    if pfh < bands["SIL 3"]["lo"]:
        return marked(_t()["sil_max"]).value, True
    return None, False


def _band(bands, value: float, closed_top: str | None = None) -> str | None:
    for name, b in bands.items():
        if b["lo"] <= value < b["hi"] or (name == closed_top and value == b["hi"]):
            return name
    return None


def mttfd_band(years: float) -> str | None:
    """``low`` (3–10 y), ``medium`` (10–30 y), ``high`` (30–100 y, after the cap); None below
    3 y (not acceptable)."""
    return _band(_t()["mttfd_bands"], min(float(years), 100.0), closed_top="high")


def dc_band(dc: float) -> str:
    """``none`` (< 60 %), ``low`` (60–90 %), ``medium`` (90–99 %), ``high`` (≥ 99 %); dc is a
    fraction 0..1."""
    if not (0.0 <= dc <= 1.0):
        raise ValueError(f"DCavg {dc!r} is not a fraction in [0, 1]")
    return _band(_t()["dc_bands"], dc, closed_top="high") or "high"


def n_op_per_year(days_per_year: float, hours_per_day: float, cycle_s: float) -> float:
    """n_op = d_op · h_op · 3600 / t_cycle (operations per year) [V]."""
    return days_per_year * hours_per_day * 3600.0 / cycle_s


def mttfd_from_b10d(b10d: float, n_op: float) -> tuple[float, float]:
    """(MTTFd, T10d) in years from B10d (cycles) and n_op (operations/year):
    MTTFd = B10d / (0.1 · n_op) [V]; T10d = B10d / n_op [M]."""
    if not (b10d > 0 and n_op > 0):
        raise ValueError(f"B10d {b10d!r} and n_op {n_op!r} must be > 0")
    frac = marked(_t()["b10d_fraction"]).value
    return b10d / (frac * n_op), b10d / n_op


def mttfd_channel(mttfds: list[float] | tuple[float, ...]) -> float:
    """Parts count of one channel: 1/MTTFd = Σ 1/MTTFd,i [V] (years)."""
    if not mttfds or any(not m > 0 for m in mttfds):
        raise ValueError(f"component MTTFd values {mttfds!r} must all be > 0 years")
    return 1.0 / sum(1.0 / m for m in mttfds)


def ccf_measures() -> tuple[str, ...]:
    """Names of the ISO 13849-1 Annex F measures cara knows (``iso13849-1-pl.yaml``)."""
    return tuple(_t()["ccf_measures"])


def ccf_score(measures) -> tuple[int, str, list[str]]:
    """(score, explanation, unverified) of the Annex F measures taken (all-or-nothing points,
    at most 100). The points of most measures are [M] and flagged."""
    table = _t()["ccf_measures"]
    unknown = [m for m in measures if m not in table]
    if unknown:
        raise ValueError(f"unknown CCF measure(s) {unknown}; known: {list(table)}")
    chosen = list(dict.fromkeys(measures))
    score = min(100, sum(int(table[m]["points"]) for m in chosen))
    text = "CCF score " + " + ".join(f"{table[m]['points']} ({m})" for m in chosen) + f" = {score}"
    unv = [f"CCF points of {m}" for m in chosen if table[m]["mark"] == "M"]
    return score, text, unv


def table11(pls: list[str] | tuple[str, ...]) -> tuple[str | None, str]:
    """ISO 13849-1:2015 Table 11 [V]: (resulting PL, explanation) for subsystem PLs in series.
    ``None`` = not allowed (more than 3 subsystems at PL a)."""
    if not pls:
        raise ValueError("Table 11 needs at least one subsystem PL")
    low = min(pls, key=PL_ORDER.index)
    n = sum(1 for p in pls if p == low)
    row = _t()["table11"]["rows"][low]
    if n <= row["max_n"]:
        return low, f"Table 11: PL_low = {low}, N_low = {n} ≤ {row['max_n']} → PL {low}"
    res = row["above"]
    return res, (
        f"Table 11: PL_low = {low}, N_low = {n} > {row['max_n']} → "
        + (f"PL {res}" if res else "not allowed")
    )


def figure5(category: str, dc: str, mttfd: str) -> tuple[str | None, bool, str]:
    """Figure 5 single-value reading: (PL or None when not covered, unverified, column)."""
    col = {"B": "B/none", "1": "1/none"}.get(category)
    if col is None:
        if category == "4":
            col = "4/high"
        else:
            col = f"{category}/{'medium' if dc in ('medium', 'high') else 'low'}"
    f5 = _t()["figure5"]
    cell = f5[mttfd][list(f5["columns"]).index(col)]
    return cell["pl"], cell["mark"] == "M", col


# --------------------------------------------------------------------------- builtin data


@functools.cache
def _builtin() -> MappingProxyType:
    with open(_BUILTIN, encoding="utf-8") as fh:
        raw = load_yaml_data(fh)
    return MappingProxyType(raw)


def builtin_component(name: str) -> dict:
    """Published data of a built-in component (``cara/data/safety/builtin.yaml``); KeyError
    naming the choices."""
    comps = _builtin()["components"]
    if name not in comps:
        raise KeyError(f"no built-in safety component {name!r}; known: {sorted(comps)}")
    return dict(comps[name])


def builtin_component_names() -> tuple[str, ...]:
    return tuple(sorted(_builtin()["components"]))


def builtin_for_robot(model: str | None) -> str | None:
    """The built-in component id of a robot model's safety functions, or None if unknown."""
    return (_builtin().get("robots") or {}).get(model or "")


# --------------------------------------------------------------------------- subsystems


@dataclass(frozen=True)
class Subsystem:
    """One subsystem of a safety function (see the module docstring for the two routes).

    mttfd, mission times in years; b10d in cycles; n_op operations per year; dcavg a fraction;
    ccf points; pfh in 1/h. ``label`` is what the report shows; ``source`` where the data come
    from; ``unverified`` True for data marked [M] (one public source only)."""

    id: str
    role: str
    label: str = ""
    pl: str | None = None
    pfh: float | None = None
    pfh_bound: bool = False
    sil: str | None = None
    category: str | None = None
    mttfd: float | None = None
    b10d: float | None = None
    n_op: float | None = None
    dcavg: float | None = None
    ccf: int | None = None
    ccf_measures: tuple[str, ...] = ()
    source: str = ""
    unverified: bool = False
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class SubsystemResult:
    """The verification of one subsystem.

    pl / pfh (1/h, ``pfh_bound`` = upper bound) / sil: what the subsystem achieves (None when
    not determinable); method: ``manufacturer`` | ``simplified`` | ``missing``;
    steps: how each value was found; missing: datasheet values to enter; problems: category
    requirements not met; unverified: [M] values used."""

    subsystem: Subsystem
    pl: str | None
    pfh: float | None
    pfh_bound: bool
    sil: str | None
    method: str
    mttfd: float | None = None
    mttfd_band: str | None = None
    dc_band: str | None = None
    t10d: float | None = None
    steps: tuple[str, ...] = ()
    missing: tuple[str, ...] = ()
    problems: tuple[str, ...] = ()
    unverified: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        s = self.subsystem
        return {
            "id": s.id,
            "role": s.role,
            "label": s.label or s.id,
            "source": s.source,
            "data_unverified": s.unverified,
            "category": s.category,
            "pl": self.pl,
            "pfh": self.pfh,
            "pfh_bound": self.pfh_bound,
            "pfh_text": format_pfh(self.pfh, self.pfh_bound),
            "sil": self.sil,
            "method": self.method,
            "mttfd_years": None if self.mttfd is None else round(self.mttfd, 1),
            "mttfd_band": self.mttfd_band,
            "dcavg": s.dcavg,
            "dc_band": self.dc_band,
            "ccf": s.ccf,
            "ccf_measures": list(s.ccf_measures),
            "t10d_years": None if self.t10d is None else round(self.t10d, 1),
            "steps": list(self.steps),
            "missing": list(self.missing),
            "problems": list(self.problems),
            "unverified": list(self.unverified),
            "notes": list(s.notes),
        }


def _pl_min(*pls: str | None) -> str | None:
    vals = [p for p in pls if p is not None]
    return min(vals, key=PL_ORDER.index) if vals else None


def _pl_to_sil(pl: str | None) -> str | None:
    if pl is None:
        return None
    return _t()["pl_to_sil"][pl]


def verify_subsystem(s: Subsystem, *, edition: str = "2023") -> SubsystemResult:
    """The PL (and PFH, SIL) one subsystem achieves; see the module docstring."""
    if s.role not in ROLES:
        raise ValueError(f"subsystem {s.id}: role {s.role!r} is not one of {ROLES}")
    if s.category is not None and s.category not in CATEGORIES:
        raise ValueError(f"subsystem {s.id}: category {s.category!r} is not one of {CATEGORIES}")
    unv = ["component data from one public source only"] if s.unverified else []
    if s.pl is not None or s.pfh is not None:
        return _manufacturer(s, unv)
    if s.category is None or (s.mttfd is None and s.b10d is None):
        need = []
        if s.category is None:
            need.append("category (B, 1, 2, 3, 4)")
        if s.mttfd is None and s.b10d is None:
            need.append("MTTFd (years) or B10d (cycles) with operations per year")
        return SubsystemResult(
            s,
            None,
            None,
            False,
            None,
            "missing",
            missing=(
                f"{s.label or s.id}: enter the datasheet value: PL and PFH with category "
                "and source, or "
                + ", ".join(need)
                + (", DCavg and CCF score" if s.category not in ("B", "1") else ""),
            ),
        )
    return _simplified(s, unv, edition)


def _manufacturer(s: Subsystem, unv: list[str]) -> SubsystemResult:
    steps, problems = [], []
    pl = s.pl
    sil = s.sil
    if s.pfh is not None:
        band, u = pl_from_pfh(s.pfh)
        if u:
            unv.append("PFH below 1e-8 reported as PL e")
        steps.append(f"PFH {format_pfh(s.pfh, s.pfh_bound)} /h → PL {band or 'none'} (PFH bands)")
        if pl is None:
            pl = band
        elif band is not None and PL_ORDER.index(band) < PL_ORDER.index(pl):
            problems.append(
                f"the stated PL {pl} is better than its PFH {format_pfh(s.pfh, s.pfh_bound)} "
                f"allows (PL {band}): PL {band} is used"
            )
            pl = band
        if sil is None:
            sil, u2 = sil_from_pfh(s.pfh)
            if u2:
                unv.append("PFH below 1e-8 reported as SIL 3")
    if sil is None and pl is not None:
        sil = _pl_to_sil(pl)
        if sil is not None:
            unv.append("PL ↔ SIL correspondence (ISO 13849-1 Table 4)")
    if s.category is not None and pl is not None:
        cap = _t()["pl_max_by_category"][s.category]
        if PL_ORDER.index(pl) > PL_ORDER.index(cap):
            problems.append(f"PL {pl} is above what Category {s.category} allows (PL {cap})")
            unv.append("highest PL per category")
            pl = cap
    steps.insert(
        0,
        f"manufacturer data: PL {s.pl or '—'}, Category {s.category or '—'}, "
        f"PFH {format_pfh(s.pfh, s.pfh_bound)}",
    )
    missing = () if s.source else (f"{s.label or s.id}: enter the source of the datasheet values",)
    return SubsystemResult(
        s,
        pl,
        s.pfh,
        s.pfh_bound and s.pfh is not None,
        sil,
        "manufacturer",
        steps=tuple(steps),
        missing=missing,
        problems=tuple(problems),
        unverified=tuple(unv),
    )


def _simplified(s: Subsystem, unv: list[str], edition: str) -> SubsystemResult:
    t = _t()
    steps, problems, missing = [], [], []
    cat = s.category
    t10d = None
    mttfd = mband = dband = None

    def result(pl: str | None, pfh: float | None, sil: str | None) -> SubsystemResult:
        """The subsystem's result with everything this evaluation found so far."""
        return SubsystemResult(
            s,
            pl,
            pfh,
            False,
            sil,
            "simplified",
            mttfd=mttfd,
            mttfd_band=mband,
            dc_band=dband,
            t10d=t10d,
            steps=tuple(steps),
            missing=tuple(missing),
            problems=tuple(problems),
            unverified=tuple(unv),
        )

    if s.mttfd is not None:
        mttfd = float(s.mttfd)
        steps.append(f"MTTFd {mttfd:.3g} y per channel (given)")
    else:
        if s.n_op is None:
            missing.append(f"{s.label or s.id}: enter the operations per year (n_op) for B10d")
            return SubsystemResult(s, None, None, False, None, "missing", missing=tuple(missing))
        mttfd, t10d = mttfd_from_b10d(float(s.b10d), float(s.n_op))
        steps.append(
            f"MTTFd = B10d / (0.1 · n_op) = {s.b10d:.3g} / (0.1 · {s.n_op:.4g}) = {mttfd:.3g} y; "
            f"T10d = B10d / n_op = {t10d:.3g} y"
        )
        unv.append("T10d = B10d / n_op")
        mission = marked(t["mission_time_years"]).value
        if t10d < mission:
            steps.append(f"replace the component before T10d = {t10d:.3g} y (< {mission} y)")
    cap_m = (
        marked(t["mttfd_cap_cat4_years"][edition]) if cat == "4" else marked(t["mttfd_cap_years"])
    )
    if cap_m.unverified:
        unv.append(f"MTTFd cap {cap_m.value:g} y for Category 4 ({edition} edition)")
    if mttfd > cap_m.value:
        steps.append(f"MTTFd capped at {cap_m.value:g} y")
        mttfd = cap_m.value
    minimum = marked(t["mttfd_min_years"])
    if mttfd < minimum.value:
        unv.append("MTTFd < 3 y not acceptable")
        problems.append(f"MTTFd {mttfd:.3g} y is below {minimum.value:g} y: not acceptable")
        return result(None, None, None)
    mband = mttfd_band(mttfd)
    dcv = 0.0 if s.dcavg is None else float(s.dcavg)
    dband = dc_band(dcv)
    steps.append(f"MTTFd band {mband}; DCavg {100 * dcv:.3g} % → {dband}")
    if cat in ("B", "1"):
        hours = marked(t["hours_per_year"]).value
        pfh = 1.0 / (mttfd * hours)
        pl, u = pl_from_pfh(pfh)
        steps.append(f"Category {cat}: PFH = 1/(MTTFd · {hours} h) = {pfh:.3g} /h → PL {pl}")
        cap = t["pl_max_by_category"][cat]
        if pl is not None and PL_ORDER.index(pl) > PL_ORDER.index(cap):
            steps.append(f"Category {cat} reaches at most PL {cap}")
            unv.append("highest PL per category")
            pl = cap
        if cat == "1" and mband != "high":
            problems.append("Category 1 needs MTTFd high (≥ 30 y): well-tried components")
            pl = None
        f5, f5u, _ = figure5(cat, dband, mband)
        if f5 is not None and pl is not None and f5 != pl:
            steps.append(f"(Figure 5 single value would read PL {f5}; the exact PFH is used)")
        sil, _ = sil_from_pfh(pfh)
        return result(pl, pfh, _sil_cap(sil, pl, unv))
    # categories 2, 3, 4: DC minimum, CCF, Figure 5
    dmin = t["dc_min_by_category"][cat]
    order = ("none", "low", "medium", "high")
    unv.append("minimum DCavg per category")
    if order.index(dband) < order.index(dmin):
        problems.append(f"Category {cat} needs DCavg ≥ {dmin} (found {dband}, {100 * dcv:.3g} %)")
    ccf_min = marked(t["ccf_min_score"]).value
    ccf = s.ccf
    if ccf is None and s.ccf_measures:
        ccf, text, u = ccf_score(s.ccf_measures)
        steps.append(text)
        unv.extend(u)
    if ccf is None:
        missing.append(f"{s.label or s.id}: enter the CCF score (Annex F, ≥ {ccf_min} needed)")
    elif ccf < ccf_min:
        problems.append(f"CCF score {ccf} < {ccf_min}: Category {cat} not achieved")
    if s.dcavg is None:
        missing.append(f"{s.label or s.id}: enter DCavg (Annex E)")
    if problems or missing:
        return result(None, None, None)
    pl, f5u, col = figure5(cat, dband, mband)
    if f5u:
        unv.append(f"Figure 5 cell {col} × MTTFd {mband}")
    if pl is None:
        problems.append(f"Figure 5 does not cover Category {cat}, DC {dband}, MTTFd {mband}")
    else:
        steps.append(
            f"Figure 5 ({col}, MTTFd {mband}) → PL {pl}; PFH not computed (Annex K Table K.1: "
            "no public copy; enter the value from SISTEMA to sum PFH)"
        )
    return result(pl, None, _sil_cap(None, pl, unv))


def _sil_cap(sil: str | None, pl: str | None, unv: list[str]) -> str | None:
    """The SIL claim of a subsystem: its PFH band, never above the SIL its PL corresponds to."""
    by_pl = _pl_to_sil(pl)
    if by_pl is None:
        return None
    if sil is None or SIL_ORDER.index(by_pl) < SIL_ORDER.index(sil):
        unv.append("PL ↔ SIL correspondence (ISO 13849-1 Table 4)")
        return by_pl
    return sil


# --------------------------------------------------------------------------- safety functions


@dataclass(frozen=True)
class SafetyFunctionVerification:
    """PL (SIL) achieved by one safety function against its requirement.

    status: ``pass`` | ``fail`` | ``incomplete`` (data missing) | ``no requirement``;
    method: ``PFH sum`` | ``Table 11`` | ``—``; pfh (1/h) the sum (``pfh_bound``: an upper
    bound); shortfall: why it fails; remedies: what would close it."""

    id: str
    title: str
    subsystems: tuple[SubsystemResult, ...]
    plr: str | None
    pl: str | None
    pfh: float | None
    pfh_bound: bool
    method: str
    sil_required: str | None
    sil: str | None
    status: str
    steps: tuple[str, ...] = ()
    shortfall: tuple[str, ...] = ()
    remedies: tuple[str, ...] = ()
    missing: tuple[str, ...] = ()
    unverified: tuple[str, ...] = ()
    scheme: str = "iso13849"

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "title": self.title,
            "scheme": self.scheme,
            "plr": self.plr,
            "pl": self.pl,
            "pfh": self.pfh,
            "pfh_bound": self.pfh_bound,
            "pfh_text": format_pfh(self.pfh, self.pfh_bound),
            "method": self.method,
            "sil_required": self.sil_required,
            "sil": self.sil,
            "status": self.status,
            "steps": list(self.steps),
            "shortfall": list(self.shortfall),
            "remedies": list(self.remedies),
            "missing": list(self.missing),
            "unverified": sorted(set(self.unverified)),
            "subsystems": [r.to_dict() for r in self.subsystems],
        }


def verify_safety_function(
    id: str,
    subsystems: list[Subsystem] | tuple[Subsystem, ...],
    *,
    plr: str | None,
    title: str = "",
    scheme: str = "iso13849",
    sil_required: str | None = None,
    edition: str = "2023",
) -> SafetyFunctionVerification:
    """Verify a chain of subsystems in series against ``plr`` (and ``sil_required`` when
    ``scheme == "iec62061"``)."""
    if plr is not None and plr not in PL_ORDER:
        raise ValueError(f"safety function {id}: PLr {plr!r} is not one of {PL_ORDER}")
    results = tuple(verify_subsystem(s, edition=edition) for s in subsystems)
    unv = [u for r in results for u in r.unverified]
    missing = [m for r in results for m in r.missing]
    problems = [f"{r.subsystem.label or r.subsystem.id}: {p}" for r in results for p in r.problems]
    steps: list[str] = []
    pl = pfh = sil = None
    bound = False
    method = "—"
    if not results:
        missing.append(f"{id}: no subsystems: enter the chain (sensor, logic, actuator or robot)")
    elif all(r.pl is not None for r in results):
        if all(r.pfh is not None for r in results):
            method = "PFH sum"
            pfh = sum(r.pfh for r in results)
            bound = any(r.pfh_bound for r in results)
            terms = " + ".join(format_pfh(r.pfh, r.pfh_bound) for r in results)
            lhs = f"PFH = {terms} " if len(results) > 1 else "PFH "
            lhs += "" if bound else "= "  # a bound reads "PFH ... < x"
            by_sum, u = pl_from_pfh(pfh)
            if u:
                unv.append("PFH below 1e-8 reported as PL e")
            lowest = _pl_min(*(r.pl for r in results))
            pl = _pl_min(by_sum, lowest) if by_sum is not None else None
            steps.append(
                f"{lhs}{format_pfh(pfh, bound)} /h → PL {by_sum or 'none'}"
                + (f"; capped at the lowest subsystem PL {lowest}" if pl != by_sum else "")
            )
            s_sum, _ = sil_from_pfh(pfh)
            sils = [r.sil for r in results]
            sil = _sil_min(s_sum, *sils) if s_sum is not None and None not in sils else None
        else:
            method = "Table 11"
            pl, text = table11([r.pl for r in results])
            no_pfh = [r.subsystem.label or r.subsystem.id for r in results if r.pfh is None]
            steps.append(f"{text} (no PFH for {', '.join(no_pfh)}: PFH not summed)")
            sil = _pl_to_sil(pl)
            unv.append("PL ↔ SIL correspondence (ISO 13849-1 Table 4)")
    status, shortfall, remedies = _judge(
        id, results, plr, pl, pfh, bound, method, scheme, sil_required, sil, missing, problems
    )
    return SafetyFunctionVerification(
        id=id,
        title=title,
        subsystems=results,
        plr=plr,
        pl=pl,
        pfh=pfh,
        pfh_bound=bound,
        method=method,
        sil_required=sil_required,
        sil=sil,
        status=status,
        steps=tuple(steps),
        shortfall=tuple(shortfall),
        remedies=tuple(remedies),
        missing=tuple(missing),
        unverified=tuple(dict.fromkeys(unv)),
        scheme=scheme,
    )


def _sil_min(*sils: str | None) -> str | None:
    vals = [s for s in sils if s is not None]
    if len(vals) != len(sils):
        return None
    return min(vals, key=SIL_ORDER.index) if vals else None


def _judge(id, results, plr, pl, pfh, bound, method, scheme, sil_req, sil, missing, problems):
    shortfall: list[str] = list(problems)
    remedies: list[str] = []
    if missing or (results and any(r.pl is None for r in results) and not problems):
        remedies.extend(missing)
        return "incomplete", shortfall, remedies
    if scheme == "iec62061":
        if sil_req in (None, "-", "OM"):
            return ("no requirement" if pl is not None else "fail"), shortfall, remedies
        ok = sil is not None and SIL_ORDER.index(sil) >= SIL_ORDER.index(sil_req)
        if not ok:
            shortfall.append(f"SIL achieved {sil or 'none'} < required {sil_req}")
            target = _t()["sil_bands"][sil_req]["hi"]
            remedies.extend(_remedies(results, target, _sil_to_pl(sil_req), method))
        return ("pass" if ok and not problems else "fail"), shortfall, remedies
    if plr is None:
        return "no requirement", shortfall, remedies
    if pl is None:
        if not shortfall:
            shortfall.append("no PL achieved")
        remedies.extend(_remedies(results, _t()["pl_bands"][plr]["hi"], plr, method))
        return "fail", shortfall, remedies
    if PL_ORDER.index(pl) >= PL_ORDER.index(plr) and not problems:
        return "pass", shortfall, remedies
    if PL_ORDER.index(pl) < PL_ORDER.index(plr):
        shortfall.append(f"PL achieved {pl} < PLr {plr}" + (f" ({method})" if method else ""))
    remedies.extend(_remedies(results, _t()["pl_bands"][plr]["hi"], plr, method))
    return "fail", shortfall, remedies


def _sil_to_pl(sil: str) -> str:
    for pl in reversed(PL_ORDER):
        if _t()["pl_to_sil"][pl] == sil:
            return pl
    return "e"


def _remedies(results, pfh_limit: float, plr: str, method: str) -> list[str]:
    """What would close the gap: each subsystem below the PLr, and for a PFH sum the budget."""
    out = []
    for r in results:
        name = r.subsystem.label or r.subsystem.id
        if r.pl is None or PL_ORDER.index(r.pl) < PL_ORDER.index(plr):
            if r.subsystem.role == "robot":
                out.append(
                    f"{name} is PL {r.pl or 'none'} (the robot's rating): add an external "
                    f"PL {plr} safety function that stops the robot independently (e.g. "
                    f"safe torque off through a PL {plr} logic), or choose a robot rated PL {plr}"
                )
            else:
                out.append(
                    f"{name} is PL {r.pl or 'none'}: replace it with a PL {plr} device, or "
                    f"design it for PL {plr} ({_cheapest_route(plr)})"
                )
    if method == "Table 11" and not out:
        n = len(results)
        out.append(
            f"{n} subsystems at PL {plr} exceed Table 11's count: enter their PFH values "
            "(PFH sum) or use fewer/better subsystems"
        )
    if method == "PFH sum" and not out:
        worst = max(results, key=lambda r: r.pfh or 0.0)
        rest = sum(r.pfh for r in results if r is not worst)
        budget = pfh_limit - rest
        name = worst.subsystem.label or worst.subsystem.id
        if budget > 0:
            out.append(
                f"the PFH sum must stay below {pfh_limit:.3g} /h for PL {plr}: the largest share "
                f"is {name} ({format_pfh(worst.pfh, worst.pfh_bound)}); it needs PFH < "
                f"{budget:.3g} /h"
            )
        else:
            out.append(
                f"the other subsystems alone use the PL {plr} budget ({pfh_limit:.3g} /h): "
                "lower their PFH"
            )
    out.append(
        f"or reduce the risk so that a lower PLr than {plr} suffices (ISO 12100 3-step method: "
        "less frequent or shorter access, F1; a slower robot, P1)"
    )
    return out


def _cheapest_route(plr: str) -> str:
    """The simplified-method columns that give ``plr``, e.g. 'Category 3, DCavg medium,
    MTTFd high' (marks as in Figure 5)."""
    f5 = _t()["figure5"]
    routes = []
    for mband in ("low", "medium", "high"):
        for col, cell in zip(f5["columns"], f5[mband], strict=True):
            if cell["pl"] == plr:
                cat, dc = col.split("/")
                routes.append(
                    f"Category {cat}, DCavg {dc}, MTTFd {mband}"
                    + (" [unverified]" if cell["mark"] == "M" else "")
                )
    return (
        "; or ".join(routes[:2]) if routes else "no simplified-method route: use a certified device"
    )
