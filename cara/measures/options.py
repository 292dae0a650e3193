"""Assessment options and cara's documented defaults, each with its source.

Every default cara assumes when the layout does not give a value is listed in
:data:`DEFAULTS` with its unit, its source and whether it is unverified; ``evaluate`` writes the
ones it used into the result's ``assumptions`` (shown in the report).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from cara.risk.biomech import CONTACT_AREA_CM2

__all__ = ["Options", "Default", "DEFAULTS", "CONTACT_AREA_CM2"]


@dataclass(frozen=True)
class Default:
    """One assumed value: ``title``, ``unit``, ``source``, ``unverified`` (not from a verified
    standard or data-sheet figure: the engineer must confirm or replace it)."""

    title: str
    unit: str
    source: str
    unverified: bool


DEFAULTS: MappingProxyType = MappingProxyType(
    {
        "scanner_response_s": Default(
            "laser-scanner response time (sensor response)",
            "s",
            "cara default (typical safety laser scanners respond in 60-120 ms); enter the "
            "scanner's data-sheet response time in safety_devices[].response_time",
            True,
        ),
        "scanner_height_mm": Default(
            "scan-plane height H",
            "mm",
            "cara default: floor level (H = 0), which gives the largest ISO 13855:2010 6.3 "
            "intrusion distance C = 1200 − 0.4·H = 1200 mm; an installed scanner's height (or "
            "its mounting z) replaces it",
            False,
        ),
        "scanner_resolution_mm": Default(
            "scanner resolution d",
            "mm",
            "cara default: 50 mm, the coarsest resolution ISO 13855:2010 6.3 allows at floor "
            "level (15·(d − 50) <= H = 0)",
            False,
        ),
        "scanner_tolerance_mm": Default(
            "scanner measurement tolerance TZ (= Z_d of ISO/TS 15066)",
            "mm",
            "manufacturer example: Datalogic C_TOLERANCE 100 mm (standards.md §5); enter the "
            "scanner's tolerance zone",
            True,
        ),
        "reflector_mm": Default(
            "reflector allowance Z_R",
            "mm",
            "0 mm: no retroreflector within 6 m of the field assumed (SICK microScan3 asks "
            "350 mm otherwise)",
            True,
        ),
        "robot_reaction_s": Default(
            "robot reaction time (safety controller, scanner output to start of braking)",
            "s",
            "cara default, no standard value; enter the robot's safety-controller reaction time "
            "(added to the stated stop time in ISO 13855 T and ISO/TS 15066 T_r: on the safe "
            "side where the stated stop time already includes it)",
            True,
        ),
        "robot_position_uncertainty_m": Default(
            "robot position uncertainty Z_r",
            "m",
            "cara default allowance, no standard value (ISO/TS 15066 5.5.4.2 names the term, "
            "not a value); enter the safety controller's position tolerance",
            True,
        ),
        "human_speed_m_s": Default(
            "human approach speed v_h",
            "m/s",
            "ISO/TS 15066:2016 5.5.4.2: 1.6 m/s when the human speed is not monitored "
            "(wording [M] in standards.md §4, = ISO 13855 K = 1600 mm/s [V])",
            True,
        ),
        "undeclared_exposure": Default(
            "exposure where no area declares it",
            "1/h, s",
            "cara default, conservative: continuous presence (60 entries/h of 3600 s) for a "
            "zone without a declared area or with an area of unknown exposure",
            False,
        ),
        "contact_area_cm2": Default(
            "contact area for the PFL pressure check",
            "cm²",
            "cara default from the tool's edges: blunt 1 cm², edged 0.1 cm² (10 × 1 mm edge), "
            "pointed 0.01 cm² (1 mm² tip); ISO/TS 15066 Annex A uses the smaller of the robot's "
            "and the body's contact areas; measure per ISO/PAS 5672",
            True,
        ),
    }
)


@dataclass(frozen=True)
class Options:
    """Assessment options (defaults are cara's documented, conservative choices, see
    :data:`DEFAULTS` for their sources).

    rule_files : extra rule files (``assessment.rules``), loaded after the built-in set.
    iso13849_edition : ``2015`` | ``2023``; low_probability_downgrade : apply the 2023 one-PL
        downgrade where a measure independent of the control system lowers the probability.
    scanner_response_s : sensor response time (s) when no installed scanner gives one.
    scanner_height_mm : scan-plane height H (mm) when no installed scanner gives one.
    scanner_resolution_mm : d (mm) when no installed scanner gives one.
    scanner_tolerance_mm : TZ of ISO 13855 and Z_d of ISO/TS 15066 (mm).
    reflector_mm : Z_R of the scanner manufacturers (mm).
    robot_reaction_s : robot reaction time (s), safety controller beyond the sensor response.
    robot_position_uncertainty_m : Z_r (m).
    contact_area_cm2 : PFL contact area (cm²); None = from the tool's edges
        (:data:`CONTACT_AREA_CM2`).
    """

    rule_files: tuple[Path, ...] = ()
    iso13849_edition: str = "2015"
    low_probability_downgrade: bool = False
    scanner_response_s: float = 0.1
    scanner_height_mm: float = 0.0
    scanner_resolution_mm: float = 50.0
    scanner_tolerance_mm: float = 100.0
    reflector_mm: float = 0.0
    robot_reaction_s: float = 0.05
    robot_position_uncertainty_m: float = 0.05
    contact_area_cm2: float | None = None
