"""ISO/TS 15066:2016 5.5.5 power and force limiting: speed limits per body region and the
quasi-static clamping check. Masses kg, speeds m/s, forces N, k in N/m inside the formulas."""

from __future__ import annotations

from cara.body import NO_CONTACT_REGIONS, REGION_TITLES
from cara.measures.quantity import Input, Quantity
from cara.risk.biomech import reduced_mass, region_limits, transient_speed_limit

__all__ = ["pfl_speed", "clamping_check", "transfer_energy"]


def pfl_speed(
    region: str, effective_mass: float, contact_area_cm2: float | None = None
) -> Quantity:
    """Highest TCP speed (m/s) for transient contact with ``region``: v = F_T / sqrt(μ k), and
    p_T·A / sqrt(μ k) when the contact area A (cm²) is known (the lower of the two).
    ``effective_mass`` is the robot's effective mass at the TCP, payload included (kg).
    Value None (not permissible) for skull/forehead and face."""
    lim = region_limits(region)
    std, clause = "ISO/TS 15066:2016", "Annex A.3, Tables A.2 and A.3"
    if region in NO_CONTACT_REGIONS:
        return Quantity(
            f"v_max[{region}]",
            f"PFL speed limit, {REGION_TITLES[region]}",
            None,
            "m/s",
            "not permissible",
            (),
            std,
            clause,
            False,
            ("no transient contact permitted with the skull, forehead or face",),
        )
    mu = reduced_mass(lim.m_H_kg, effective_mass)
    v = transient_speed_limit(region, effective_mass, contact_area_cm2)
    inputs = [
        ("F_T", Input(lim.transient_force_N, "N", "2 × Table A.2 quasi-static force")),
        ("k", Input(lim.k_N_mm * 1000.0, "N/m", f"Table A.3, {lim.k_N_mm:g} N/mm × 1000")),
        ("m_H", Input(lim.m_H_kg, "kg", "Table A.3 effective body mass")),
        ("m_R", Input(effective_mass, "kg", "effective robot mass at the TCP, payload included")),
        ("mu", Input(mu, "kg", "(1/m_H + 1/m_R)⁻¹")),
    ]
    formula = "v = F_T / √(μ·k)"
    if contact_area_cm2 is not None:
        inputs.append(
            ("p_T", Input(lim.transient_pressure_N_cm2, "N/cm²", "2 × lowest Table A.2 pressure"))
        )
        inputs.append(("A", Input(contact_area_cm2, "cm²", "contact area")))
        formula = "v = min(F_T, p_T·A) / √(μ·k)"
    return Quantity(
        f"v_max[{region}]",
        f"PFL speed limit, {REGION_TITLES[region]}",
        float(v),
        "m/s",
        formula,
        tuple(inputs),
        std,
        clause,
        False,
        ("validate by measurement with a PFMD per ISO/PAS 5672:2023",),
    )


def transfer_energy(region: str) -> Quantity:
    """Transferable energy E = F_T² / (2k) (J) of ``region`` computed from Tables A.2 and A.3."""
    lim = region_limits(region)
    return Quantity(
        f"E_max[{region}]",
        f"transferable energy, {REGION_TITLES[region]}",
        lim.energy_J,
        "J",
        "E = F_T² / (2k)",
        (
            ("F_T", Input(lim.transient_force_N, "N", "2 × Table A.2")),
            ("k", Input(lim.k_N_mm * 1000.0, "N/m", "Table A.3")),
        ),
        "ISO/TS 15066:2016",
        "Annex A.3",
        False,
        () if lim.transient_permitted else ("not permissible",),
    )


def clamping_check(regions, max_force: float | None) -> Quantity:
    """Whether quasi-static clamping of ``regions`` stays within the Table A.2 force limits.

    Value 1.0 (within), 0.0 (exceeded) or None (not demonstrable: ``max_force`` unknown, needs
    measurement per ISO/PAS 5672)."""
    limits = {r: region_limits(r).force_N for r in regions}
    if not limits:
        raise ValueError("clamping_check needs at least one body region")
    worst = min(limits, key=limits.get)
    F_lim = limits[worst]
    notes: list[str] = []
    if max_force is None:
        value = None
        notes.append(
            "robot's quasi-static force unknown: not demonstrable, measure per ISO/PAS 5672"
        )
    else:
        value = 1.0 if max_force <= F_lim else 0.0
    k = region_limits(worst).k_N_mm * 1000.0
    return Quantity(
        "clamping_ok",
        "quasi-static clamping within limits",
        value,
        "bool",
        "F_robot <= F_limit (most restrictive region)",
        (
            ("F_robot", Input(max_force, "N", "robot's highest quasi-static force (robot facts)")),
            ("F_limit", Input(F_lim, "N", f"Table A.2, {REGION_TITLES[worst]}")),
            ("E_limit", Input(F_lim**2 / (2 * k), "J", "F²/(2k), computed")),
        ),
        "ISO/TS 15066:2016",
        "Annex A.3, Table A.2",
        False,
        tuple(notes),
    )
