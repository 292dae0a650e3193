"""Input checks shared by every formula (ISO 13855, separation, PFL): one message format."""

from __future__ import annotations

import math

__all__ = ["check_inputs"]


def check_inputs(where: str, *, positive: tuple[str, ...] = (), **values: float) -> None:
    """Reject a NaN, infinite or negative input (and zero for the names in ``positive``)
    with a ``ValueError`` naming ``where`` (the function), the parameter and its value."""
    for name, v in values.items():
        strict = name in positive
        try:
            ok = math.isfinite(v) and (v > 0 if strict else v >= 0)
        except TypeError:
            ok = False
        if not ok:
            want = "> 0" if strict else ">= 0"
            raise ValueError(
                f"{where}: parameter {name} must be a finite number {want}; found {v!r}"
            )
