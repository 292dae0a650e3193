"""The computed-quantity record (docs/architecture.md): one defensible number with its formula,
inputs (value, unit, source), standard, clause and whether it rests on unverified values."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cara.records import Record
from cara.risk.checks import check_inputs

__all__ = ["Input", "Quantity", "check_inputs"]


@dataclass(frozen=True)
class Input(Record):
    """One formula input: ``value`` in ``unit``, and where it came from (``source``)."""

    value: float | None
    unit: str
    source: str


@dataclass(frozen=True)
class Quantity(Record):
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
        """The record; ``inputs`` as ``{name: input record}``."""
        return super().to_dict() | {"inputs": {k: v.to_dict() for k, v in self.inputs}}
