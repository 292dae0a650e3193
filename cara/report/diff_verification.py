"""What changed in the ``verification`` sections of two assessments (part of ``cara diff``).

The section is written by ``cara verify --assessment`` (:mod:`cara.verify.report_section`).
A section that came or went is one change (a re-assessment drops it: verify again). Otherwise
the run settings (policy, strategy, seed, robot, task), the totals of the validation and
blocked splits and each hazard zone's counts are compared as the documents give them; zones are
paired as the hazard diff paired them (a renamed zone keeps its counts). A rate's change says
whether the two Wilson 95 % intervals are disjoint -- overlapping intervals are no evidence of
a real change (:attr:`VerificationChange.significant`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

__all__ = ["VerificationChange", "verification_changes"]

_RUN = ("policy", "strategy", "seed", "robot", "task")
#: (key, interval key or None) of the totals of a split.
_TOTALS = (
    ("episodes", None),
    ("safe_success", "safe_success_ci95"),
    ("success", None),
    ("collisions", None),
    ("collision_rate", "collision_rate_ci95"),
)
_ZONE = (
    ("episodes", None),
    ("contacts", None),
    ("person_contacts", None),
    ("collision_rate", "collision_rate_ci95"),
    ("safe_success", None),
    ("max_contact_force_n", None),
)


@dataclass(frozen=True)
class VerificationChange:
    """One difference of the verification sections.

    scope : ``section`` (it came or went), ``run``, ``validation``, ``blocked`` or
        ``zone <id>``; item : the key (``collision_rate``, ``policy``, ...); old, new : the
        values as text ('—' where absent); significant : for a rate with intervals on both
        sides, whether the two 95 % intervals are disjoint; None otherwise.
    """

    scope: str
    item: str
    old: str
    new: str
    significant: bool | None = None

    def describe(self) -> str:
        s = f"{self.scope}: {self.item} {self.old} → {self.new}"
        if self.significant is True:
            s += " (95 % intervals disjoint)"
        elif self.significant is False:
            s += " (95 % intervals overlap: no evidence of a real change)"
        return s


def _fmt(v, ci=None) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        s = f"{v:.4g}" if abs(v) >= 10 else f"{v:.3f}"
    else:
        s = str(v)
    if _interval(ci):
        s += f" [{ci[0]:.3f}, {ci[1]:.3f}]"
    return s


def _interval(ci) -> bool:
    return (
        isinstance(ci, (list, tuple))
        and len(ci) == 2
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in ci)
    )


def _compare(scope: str, a: Mapping, b: Mapping, keys, out: list) -> None:
    for key, ci_key in keys:
        va, vb = a.get(key), b.get(key)
        ca, cb = (a.get(ci_key), b.get(ci_key)) if ci_key else (None, None)
        if va == vb:
            continue
        sig = None
        if _interval(ca) and _interval(cb) and va is not None and vb is not None:
            sig = ca[1] < cb[0] or cb[1] < ca[0]
        out.append(VerificationChange(scope, key, _fmt(va, ca), _fmt(vb, cb), sig))


def verification_changes(
    old: Mapping, new: Mapping, zone_pairs: Iterable[tuple[str | None, str | None]] = ()
) -> tuple[VerificationChange, ...]:
    """The differences of ``old["verification"]`` and ``new["verification"]`` (assessment
    documents). zone_pairs : (old zone id, new zone id) of the hazard diff; zones of the
    sections not in a pair are paired by id."""
    va, vb = old.get("verification"), new.get("verification")
    if not isinstance(va, Mapping) and not isinstance(vb, Mapping):
        return ()
    if not isinstance(va, Mapping) or not isinstance(vb, Mapping):
        gone = not isinstance(vb, Mapping)
        what = (
            "removed (a new assessment has none until `cara verify --assessment` runs again)"
            if gone
            else "added"
        )
        side = va if gone else vb
        summary = f"{side.get('policy', '?')}, {side.get('episodes', '?')} episodes"
        return (
            VerificationChange("section", what, summary if gone else "—", "—" if gone else summary),
        )
    out: list[VerificationChange] = []
    for key in _RUN:
        if va.get(key) != vb.get(key):
            out.append(VerificationChange("run", key, _fmt(va.get(key)), _fmt(vb.get(key))))
    _compare("validation", va, vb, _TOTALS, out)
    ba, bb = va.get("blocked"), vb.get("blocked")
    if isinstance(ba, Mapping) and isinstance(bb, Mapping):
        _compare("blocked", ba, bb, _TOTALS, out)
    elif isinstance(ba, Mapping) or isinstance(bb, Mapping):
        out.append(
            VerificationChange(
                "blocked",
                "episodes",
                _fmt(ba.get("episodes")) if isinstance(ba, Mapping) else "not run",
                _fmt(bb.get("episodes")) if isinstance(bb, Mapping) else "not run",
            )
        )
    za = va.get("hazard_zones") if isinstance(va.get("hazard_zones"), Mapping) else {}
    zb = vb.get("hazard_zones") if isinstance(vb.get("hazard_zones"), Mapping) else {}
    pairs = [(o, n) for o, n in zone_pairs if o in za or n in zb]
    seen_a = {o for o, _ in pairs}
    seen_b = {n for _, n in pairs}
    pairs += [(z, z if z in zb else None) for z in za if z not in seen_a]
    pairs += [(None, z) for z in zb if z not in seen_b and z not in za]
    for o, n in pairs:
        a = za.get(o) if o is not None else None
        b = zb.get(n) if n is not None else None
        scope = f"zone {n if n is not None else o}"
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            _compare(scope, a, b, _ZONE, out)
        elif isinstance(a, Mapping) or isinstance(b, Mapping):
            out.append(
                VerificationChange(
                    scope,
                    "episodes",
                    _fmt(a.get("episodes")) if isinstance(a, Mapping) else "not listed",
                    _fmt(b.get("episodes")) if isinstance(b, Mapping) else "not listed",
                )
            )
    return tuple(out)
