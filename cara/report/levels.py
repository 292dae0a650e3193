"""Risk levels as the report shows them: a label, an order and a colour.

The level is read from the document (it is never computed here): ``plr`` for ``iso13849``,
``sil`` for ``iec62061``, ``band`` for ``hrn``, else a generic ``level``.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["LEVEL_KEYS", "level_of", "level_rank", "level_colour", "UNKNOWN_COLOUR"]

#: Keys tried, in order, to find the risk level in a ``before`` / ``after`` record.
LEVEL_KEYS: tuple[str, ...] = ("plr", "sil", "band", "level")

_ORDER: dict[str, int] = {
    # ISO 13849-1 PLr
    "a": 1,
    "b": 2,
    "c": 3,
    "d": 4,
    "e": 5,
    # IEC 62061
    "-": 0,
    "none": 0,
    "om": 1,
    "sil 1": 3,
    "sil 2": 4,
    "sil 3": 5,
    "1": 3,
    "2": 4,
    "3": 5,
    # HRN bands and generic words
    "negligible": 0,
    "very low": 1,
    "low": 2,
    "significant": 3,
    "medium": 3,
    "high": 4,
    "very high": 4,
    "extreme": 5,
    "unacceptable": 5,
}
_COLOURS = ("#2e7d32", "#7cb342", "#c0ca33", "#f9a825", "#ef6c00", "#c62828")
UNKNOWN_COLOUR = "#757575"


def level_of(params: Mapping | None) -> str | None:
    """The risk level string of a ``before`` / ``after`` record, or None."""
    if not isinstance(params, Mapping):
        return None
    for key in LEVEL_KEYS:
        v = params.get(key)
        if v is not None and not isinstance(v, (dict, list)):
            return str(v)
    return None


def level_rank(level: str | None) -> int | None:
    """0 (lowest) .. 5 (highest), or None if the level is unknown to the report."""
    if level is None:
        return None
    return _ORDER.get(level.strip().lower())


def level_colour(level: str | None) -> str:
    """A colour (hex) from green (low) to red (high); grey when unknown."""
    r = level_rank(level)
    return UNKNOWN_COLOUR if r is None else _COLOURS[r]
