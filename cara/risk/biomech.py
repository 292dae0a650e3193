"""ISO/TS 15066:2016 Annex A body model: limits per body region and the transient-contact speed.

Region ids are those of :data:`cara.body.BODY_REGIONS`. Units: forces N, pressures N/cm²,
spring constants N/mm in the table (converted to N/m for the formulas), masses kg, speeds m/s,
energies J.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cara.body import BODY_REGIONS
from cara.risk.checks import check_inputs
from cara.risk.tables import load_standard

__all__ = [
    "RegionLimits",
    "region_limits",
    "reduced_mass",
    "transient_speed_limit",
    "clamping_speed_limit",
    "speed_limits",
    "CONTACT_AREA_CM2",
    "contact_area_cm2",
]

#: Contact area (cm²) for the pressure check, from the tool's edges (cara defaults,
#: unverified). Blunt: a flat or rounded tool face, taken no larger than 1 cm² (the
#: ISO/TS 15066 pressure values were measured with a 1.4 × 1.4 cm probe, 1.96 cm²); edged: a
#: 10 mm long, 1 mm wide edge (0.1 cm²); pointed: a 1 mm² tip (0.01 cm²).
CONTACT_AREA_CM2 = {"blunt": 1.0, "edged": 0.1, "pointed": 0.01}


def contact_area_cm2(tool_edges: str) -> float:
    """cara's default contact area (cm²) for a tool with ``tool_edges`` (blunt | edged |
    pointed), see :data:`CONTACT_AREA_CM2`."""
    if tool_edges not in CONTACT_AREA_CM2:
        raise ValueError(f"tool edges {tool_edges!r} is not one of {tuple(CONTACT_AREA_CM2)}")
    return CONTACT_AREA_CM2[tool_edges]


@dataclass(frozen=True)
class RegionLimits:
    """ISO/TS 15066 Table A.2 and A.3 values of one body region.

    force_N : quasi-static force limit (N); pressure_N_cm2 : the lowest quasi-static pressure of
    the region's specific areas (N/cm², the most restrictive); transient_force_N and
    transient_pressure_N_cm2 : 2 x quasi-static, or None where contact is not permissible;
    k_N_mm : effective spring constant (N/mm); m_H_kg : effective body mass (kg);
    energy_J : transient transferable energy F_T² / (2k) computed from the table (None where no
    transient contact is permissible).
    """

    region: str
    force_N: float
    pressure_N_cm2: float
    transient_permitted: bool
    transient_force_N: float | None
    transient_pressure_N_cm2: float | None
    k_N_mm: float
    m_H_kg: float
    energy_J: float | None


def region_limits(region: str) -> RegionLimits:
    """Limits of ``region`` (a :data:`cara.body.BODY_REGIONS` id)."""
    if region not in BODY_REGIONS:
        raise ValueError(f"body region {region!r} is not one of {BODY_REGIONS}")
    t = load_standard("iso-ts-15066")
    r = t["regions"][region]
    a3 = t["table_a3"]["rows"][region]
    factor = t["transient_factor"]["value"]
    p_min = float(min(r["areas"].values()))
    ok = bool(r["transient"])
    ft = factor * r["force_N"] if ok else None
    k = float(a3["k_N_mm"])
    return RegionLimits(
        region=region,
        force_N=float(r["force_N"]),
        pressure_N_cm2=p_min,
        transient_permitted=ok,
        transient_force_N=ft,
        transient_pressure_N_cm2=factor * p_min if ok else None,
        k_N_mm=k,
        m_H_kg=float(a3["m_H_kg"]),
        energy_J=(ft**2 / (2 * k * 1000.0)) if ok else None,
    )


def reduced_mass(m_h: float, m_r: float) -> float:
    """μ = (1/m_H + 1/m_R)⁻¹ in kg; ``m_r`` is the effective robot mass (payload included)."""
    check_inputs("reduced_mass", positive=("m_H", "m_R"), m_H=m_h, m_R=m_r)
    return 1.0 / (1.0 / m_h + 1.0 / m_r)


def speed_limits(
    region: str,
    effective_mass_kg: float,
    contact_area_cm2: float | None = None,
    *,
    clamped: bool = False,
) -> tuple[float, float | None] | None:
    """(v_F, v_p) in m/s: the highest relative speed by force, v_F = F / √(μ·k), and by
    pressure, v_p = p·A / √(μ·k) (None without a contact area); k in N/m.

    Transient contact (``clamped=False``): F, p = 2 × Table A.2 (footnote c), μ = (1/m_H +
    1/m_R)⁻¹. Quasi-static contact (``clamped=True``, a body part trapped against a fixed
    object): F, p = Table A.2 as is, and the body part cannot recoil (m_H → ∞), so μ = m_R:
    ½·m_R·v² = F²/(2k). None where the region may take no such contact (skull, forehead, face).
    """
    where = "clamping_speed_limit" if clamped else "transient_speed_limit"
    check_inputs(where, positive=("effective_mass_kg",), effective_mass_kg=effective_mass_kg)
    if contact_area_cm2 is not None:
        check_inputs(where, positive=("contact_area_cm2",), contact_area_cm2=contact_area_cm2)
    lim = region_limits(region)
    if not lim.transient_permitted:
        return None
    if clamped:
        mu, F, p = effective_mass_kg, lim.force_N, lim.pressure_N_cm2
    else:
        mu = reduced_mass(lim.m_H_kg, effective_mass_kg)
        F, p = lim.transient_force_N, lim.transient_pressure_N_cm2
    root = math.sqrt(mu * lim.k_N_mm * 1000.0)
    v_p = None if contact_area_cm2 is None else p * contact_area_cm2 / root
    return F / root, v_p


def transient_speed_limit(
    region: str, effective_mass_kg: float, contact_area_cm2: float | None = None
) -> float | None:
    """Highest relative speed (m/s) for transient contact with ``region``.

    v = F_T / sqrt(μ k), and when ``contact_area_cm2`` is given also v = p_T·A / sqrt(μ k),
    whichever is lower; k in N/m. None where contact with the region is not permissible
    (skull/forehead, face).
    """
    v = speed_limits(region, effective_mass_kg, contact_area_cm2)
    return None if v is None else min(x for x in v if x is not None)


def clamping_speed_limit(
    region: str, effective_mass_kg: float, contact_area_cm2: float | None = None
) -> float | None:
    """Highest robot speed (m/s) towards ``region`` clamped against a fixed object: the
    quasi-static Table A.2 force (and pressure × area) with μ = m_R (see :func:`speed_limits`).
    None for the skull, forehead and face: clamping them is not admissible."""
    v = speed_limits(region, effective_mass_kg, contact_area_cm2, clamped=True)
    return None if v is None else min(x for x in v if x is not None)
