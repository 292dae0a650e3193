"""ISO 12100:2010 5.5.2 risk elements on scheme-neutral ordered scales.

Risk = f(severity, probability of occurrence of harm), where probability of occurrence = f(exposure
(frequency ``per_hour`` and ``duration_s``), probability of the hazardous event, possibility to
avoid). Each scheme (:mod:`cara.risk.schemes`) maps these neutral values to its own parameters.
Scales are ordered from least to most risk.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["SEVERITY", "PROBABILITY", "AVOIDANCE", "RiskElements", "worst"]

#: Severity of harm (same classes as IEC 62061 Se 1..4).
SEVERITY: tuple[str, ...] = ("first_aid", "medical", "irreversible_minor", "irreversible_major")
#: Probability of occurrence of the hazardous event (IEC 62061 Pr 1..5).
PROBABILITY: tuple[str, ...] = ("negligible", "rarely", "possible", "likely", "very_high")
#: Possibility of avoiding or limiting the harm, least risk first (IEC 62061 Av 1, 3, 5).
AVOIDANCE: tuple[str, ...] = ("likely", "rarely", "impossible")

SCALES = {"severity": SEVERITY, "probability": PROBABILITY, "avoidance": AVOIDANCE}


def worst(scale_name: str, values) -> str:
    """The highest-risk value of ``values`` on the named scale (``ValueError`` if not on it)."""
    scale = SCALES[scale_name]
    vals = list(values)
    for v in vals:
        if v not in scale:
            raise ValueError(f"{scale_name} {v!r} is not one of {scale}")
    return max(vals, key=scale.index)


@dataclass(frozen=True)
class RiskElements:
    """The ISO 12100 elements of one hazard, before mapping to a scheme.

    severity, probability, avoidance : str
        Values of :data:`SEVERITY`, :data:`PROBABILITY`, :data:`AVOIDANCE`.
    per_hour : float
        Exposure frequency, entries into the hazard zone per hour of operation (1/h, >= 0).
    duration_s : float
        Duration of each exposure (s, >= 0).
    persons : int
        Number of persons exposed (>= 0).
    exposed : bool
        False where a measure (a guard) removes exposure entirely.
    justification : tuple of str
        Why each value was chosen (rule ids and facts).
    """

    severity: str
    probability: str
    avoidance: str
    per_hour: float
    duration_s: float
    persons: int = 1
    exposed: bool = True
    justification: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        for name, scale in SCALES.items():
            if getattr(self, name) not in scale:
                raise ValueError(f"{name} {getattr(self, name)!r} is not one of {scale}")
        if not (self.per_hour >= 0 and self.duration_s >= 0 and self.persons >= 0):
            raise ValueError(
                f"exposure must be non-negative; found per_hour={self.per_hour}, "
                f"duration_s={self.duration_s}, persons={self.persons}"
            )

    @property
    def exposure_fraction(self) -> float:
        """Share of operating time spent in the zone (per_hour * duration_s / 3600, capped at 1)."""
        return min(1.0, self.per_hour * self.duration_s / 3600.0)
