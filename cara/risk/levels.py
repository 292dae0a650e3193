"""The order of the risk levels of each scheme, in one place.

``iso13849``: PLr a..e (:data:`cara.risk.iso13849.PL_LEVELS`); ``iec62061``: '-', OM,
SIL 1..3 (:data:`cara.risk.iec62061.SIL_ORDER`); ``hrn``: the bands of the HRN table
(``cara/data/standards/hrn.yaml``), lowest first. A level is compared case- and space-blind
('SIL 2' = 'sil2'); for ``iec62061`` a bare digit names the SIL ('2' = 'SIL 2').
"""

from __future__ import annotations

from collections.abc import Mapping

from cara.errors import ConfigError
from cara.risk.iec62061 import SIL_ORDER
from cara.risk.iso13849 import PL_LEVELS

__all__ = ["RISK_KEYS", "levels", "rank", "fail_on_rank", "residual_at_or_above"]

#: The level field of each risk scheme in ``risks[].before/after``.
RISK_KEYS: Mapping[str, str] = {"iso13849": "plr", "iec62061": "sil", "hrn": "band"}


def levels(method: str) -> list[str]:
    """The risk levels of a scheme, lowest first."""
    if method == "hrn":
        from cara.risk.tables import load_standard

        return [str(row["key"]) for row in load_standard("hrn")["bands"]]
    if method == "iec62061":
        return list(SIL_ORDER)
    return list(PL_LEVELS)


def _norm(level: object) -> str:
    return str(level).lower().replace(" ", "")


def rank(method: str, level: object) -> int | None:
    """Rank (0 = lowest) of ``level`` in the scheme of ``method``, None if it is not one."""
    order = {_norm(v): i for i, v in enumerate(levels(method))}
    return order.get(_norm(level))


def fail_on_rank(method: str, level: str) -> int:
    """Rank (0 = lowest) of a ``--fail-on`` level in the ``method``'s scheme: PLr a..e for
    iso13849, SIL 1..3 (or 1..3) for iec62061, an HRN band for hrn. Raises ConfigError naming
    the choices; ``cara assess`` calls it before computing anything."""
    order = levels(method)
    lv = _norm(level)
    if method == "iec62061" and lv.isdigit():
        lv = f"sil{lv}"
    got = rank(method, lv)
    if got is None or lv == "-":
        raise ConfigError(
            "unknown --fail-on level",
            key_path="--fail-on",
            found=repr(level),
            expected=f"one of {[v for v in order if v != '-']} (method {method})",
        )
    return got


def residual_at_or_above(document: Mapping, level: str) -> bool:
    """Whether any residual (``after``) risk of an assessment document is at or above
    ``level`` in its scheme (``assessment.method``). Raises ConfigError naming the choices
    for an unknown level."""
    method = document["assessment"]["method"]
    target = fail_on_rank(method, level)
    key = RISK_KEYS[method]
    for r in document.get("risks", []):
        got = rank(method, (r.get("after") or {}).get(key, ""))
        if got is not None and got >= target:
            return True
    return False
