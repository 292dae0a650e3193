"""The result of one risk-estimation scheme for one hazard."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

__all__ = ["SchemeResult"]


@dataclass(frozen=True)
class SchemeResult:
    """Risk parameters of one hazard in one scheme.

    scheme : str
        ``iso13849`` | ``iec62061`` | ``hrn``.
    standard : str
        Standard and edition, e.g. ``"ISO 13849-1:2015"``.
    fields : mapping
        The scheme's parameters (``severity``, ``frequency``, ``avoidance``, ``plr`` for
        ``iso13849``; ``Se``, ``Fr``, ``Pr``, ``Av``, ``Cl``, ``sil`` for ``iec62061``;
        ``LO``, ``FE``, ``DPH``, ``NP``, ``hrn``, ``band`` for ``hrn``).
    level : str
        The headline result (PLr letter, SIL / OM / ``-``, HRN band, or ``none`` when nobody is
        exposed).
    rank : float
        A number that orders results of the same scheme by risk (higher = more risk).
    unverified : tuple of str
        Table values used that are marked [M] (unverified).
    justification : tuple of str
        How each parameter was chosen.
    """

    scheme: str
    standard: str
    fields: MappingProxyType
    level: str
    rank: float
    unverified: tuple[str, ...] = ()
    justification: tuple[str, ...] = field(default_factory=tuple)

    @classmethod
    def on_scale(
        cls,
        scheme: str,
        standard: str,
        fields: dict,
        level: str,
        scale: tuple[str, ...],
        unverified: tuple[str, ...],
        justification: tuple[str, ...],
    ) -> SchemeResult:
        """The result of a scheme whose headline ``level`` is a step of an ordered ``scale``
        (lowest first: PLr a..e, or '-', OM, SIL 1..3): rank = its position + 1, so that 0
        stays the rank of a hazard nobody is exposed to."""
        return cls(
            scheme,
            standard,
            MappingProxyType(fields),
            level,
            float(scale.index(level) + 1),
            unverified,
            justification,
        )

    @classmethod
    def not_exposed(cls, scheme: str, standard: str, fields: dict) -> SchemeResult:
        """The result of every scheme where nobody is exposed: level ``none``, rank 0, the
        scheme's ``fields`` (its headline parameter at its no-risk value)."""
        return cls(
            scheme,
            standard,
            MappingProxyType(fields),
            "none",
            0.0,
            (),
            ("nobody is exposed: the hazard zone cannot be reached",),
        )

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = dict(self.fields)
        out.update(
            scheme=self.scheme,
            standard=self.standard,
            level=self.level,
            rank=self.rank,
            unverified=list(self.unverified),
            justification=list(self.justification),
        )
        return out
