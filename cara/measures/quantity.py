"""The computed-quantity record (docs/architecture.md): one defensible number with its formula,
inputs (value, unit, source), standard, clause and whether it rests on unverified values."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cara.risk.checks import check_inputs

__all__ = ["Input", "Quantity", "check_inputs"]


@dataclass(frozen=True)
class Input:
    """One formula input: ``value`` in ``unit``, and where it came from (``source``)."""

    value: float | None
    unit: str
    source: str

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "unit": self.unit, "source": self.source}


@dataclass(frozen=True)
class Quantity:
    """A computed quantity; ``to_dict()`` gives the JSON record of docs/architecture.md."""

    name: str
    title: str
    value: float | None
    unit: str
    formula: str
    inputs: tuple[tuple[str, Input], ...]
    standard: str
    clause: str
    unverified: bool = False
    notes: tuple[str, ...] = field(default_factory=tuple)

    def input(self, name: str) -> Input:
        return dict(self.inputs)[name]

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "title": self.title,
            "value": self.value,
            "unit": self.unit,
            "formula": self.formula,
            "inputs": {k: v.to_dict() for k, v in self.inputs},
            "standard": self.standard,
            "clause": self.clause,
            "unverified": self.unverified,
            "notes": list(self.notes),
        }
