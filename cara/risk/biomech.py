"""ISO/TS 15066:2016 Annex A body model: limits per body region and the transient-contact speed.

Region ids are those of :data:`cara.body.BODY_REGIONS`. Units: forces N, pressures N/cm²,
spring constants N/mm in the table (converted to N/m for the formulas), masses kg, speeds m/s,
energies J.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cara.body import BODY_REGIONS
from cara.risk.tables import load_standard

__all__ = ["RegionLimits", "region_limits", "reduced_mass", "transient_speed_limit"]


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
    if not (m_h > 0 and m_r > 0):
        raise ValueError(f"masses must be > 0 kg; found m_H={m_h}, m_R={m_r}")
    return 1.0 / (1.0 / m_h + 1.0 / m_r)


def transient_speed_limit(
    region: str, effective_mass_kg: float, contact_area_cm2: float | None = None
) -> float | None:
    """Highest relative speed (m/s) for transient contact with ``region``.

    v = F_T / sqrt(μ k), and when ``contact_area_cm2`` is given also v = p_T·A / sqrt(μ k),
    whichever is lower; k in N/m. None where contact with the region is not permissible
    (skull/forehead, face).
    """
    lim = region_limits(region)
    if not lim.transient_permitted:
        return None
    mu = reduced_mass(lim.m_H_kg, effective_mass_kg)
    root = math.sqrt(mu * lim.k_N_mm * 1000.0)
    v = lim.transient_force_N / root
    if contact_area_cm2 is not None:
        if not contact_area_cm2 > 0:
            raise ValueError(f"contact area must be > 0 cm²; found {contact_area_cm2}")
        v = min(v, lim.transient_pressure_N_cm2 * contact_area_cm2 / root)
    return v
