"""ISO/TS 15066:2016 5.5.5 power and force limiting: speed limits per body region for transient
contact (impact) and for quasi-static contact (clamping / crushing), and the clamping check.
Masses kg, speeds m/s, forces N, pressures N/cm², areas cm², k in N/m inside the formulas.

Transient contact uses 2 × Table A.2 (footnote c) and the reduced mass μ = (1/m_H + 1/m_R)⁻¹.
Quasi-static contact uses Table A.2 as is; the clamped body part cannot recoil, so μ = m_R.
Every limit is checked by force and by pressure (contact area A from the tool's edges unless
given); the result says which governs. Skull, forehead and face: power and force limiting is
not admissible (no transient limit; clamping them must be prevented).
"""

from __future__ import annotations

from cara.body import NO_CONTACT_REGIONS, REGION_TITLES
from cara.measures.quantity import Input, Quantity, check_inputs
from cara.risk.biomech import reduced_mass, region_limits, speed_limits

__all__ = ["pfl_speed", "clamping_speed", "clamping_check", "transfer_energy", "NOT_ADMISSIBLE"]

NOT_ADMISSIBLE = (
    "power and force limiting is not admissible: contact with the skull, forehead or face "
    "must be prevented (ISO/TS 15066:2016 Table A.2 gives them no transient limit; cara also "
    "refuses their quasi-static contact, clamping of the head)"
)
_STD = "ISO/TS 15066:2016"


def _area_input(contact_area_cm2, area_source):
    return ("A", Input(contact_area_cm2, "cm²", area_source))


def _speed_quantity(
    region, effective_mass, contact_area_cm2, area_source, *, clamped: bool
) -> Quantity:
    kind = "clamping (quasi-static)" if clamped else "transient"
    name = f"v_clamp[{region}]" if clamped else f"v_max[{region}]"
    title = f"PFL speed limit, {kind}, {REGION_TITLES[region]}"
    clause = (
        "5.5.5.4, Annex A.3, Table A.2 (quasi-static) and A.3"
        if clamped
        else "5.5.5.4, Annex A.3, Tables A.2 and A.3"
    )
    check_inputs(
        "clamping_speed" if clamped else "pfl_speed",
        positive=("effective_mass", "contact_area_cm2"),
        effective_mass=effective_mass,
        **({} if contact_area_cm2 is None else {"contact_area_cm2": contact_area_cm2}),
    )
    if region in NO_CONTACT_REGIONS:
        return Quantity(
            name, title, None, "m/s", "not admissible", (), _STD, clause, False, (NOT_ADMISSIBLE,)
        )
    lim = region_limits(region)
    v_F, v_p = speed_limits(region, effective_mass, contact_area_cm2, clamped=clamped)
    if clamped:
        F, p = lim.force_N, lim.pressure_N_cm2
        f_src, p_src = "Table A.2 quasi-static force", "lowest Table A.2 pressure of the region"
        mu, mu_src = effective_mass, "m_R: the clamped body part cannot recoil (m_H → ∞)"
        fname, pname = "F_s", "p_s"
    else:
        F, p = lim.transient_force_N, lim.transient_pressure_N_cm2
        f_src, p_src = "2 × Table A.2 quasi-static force", "2 × lowest Table A.2 pressure"
        mu, mu_src = reduced_mass(lim.m_H_kg, effective_mass), "(1/m_H + 1/m_R)⁻¹"
        fname, pname = "F_T", "p_T"
    inputs = [
        (fname, Input(F, "N", f_src)),
        ("k", Input(lim.k_N_mm * 1000.0, "N/m", f"Table A.3, {lim.k_N_mm:g} N/mm × 1000")),
        ("m_H", Input(lim.m_H_kg, "kg", "Table A.3 effective body mass")),
        (
            "m_R",
            Input(
                effective_mass,
                "kg",
                "effective robot mass at the TCP, tool and payload included once",
            ),
        ),
        ("mu", Input(mu, "kg", mu_src)),
        ("v_F", Input(v_F, "m/s", f"{fname} / √(μ·k), by force")),
    ]
    notes = ["validate by measurement with a PFMD per ISO/PAS 5672:2023"]
    formula = f"v = {fname} / √(μ·k)"
    value = v_F
    if contact_area_cm2 is not None:
        inputs.append((pname, Input(p, "N/cm²", p_src)))
        inputs.append(_area_input(contact_area_cm2, area_source))
        inputs.append(("v_p", Input(v_p, "m/s", f"{pname}·A / √(μ·k), by pressure")))
        formula = f"v = min({fname}, {pname}·A) / √(μ·k)"
        value = min(v_F, v_p)
        notes.insert(
            0,
            f"pressure governs (p·A = {p * contact_area_cm2:g} N < F = {F:g} N)"
            if v_p < v_F
            else f"force governs (F = {F:g} N <= p·A = {p * contact_area_cm2:g} N)",
        )
    else:
        notes.insert(0, "force only: no contact area given, the pressure limit is not checked")
    if clamped:
        notes.append(
            "quasi-static model: ½·m_R·v² = F²/(2k) with the Table A.2 limits as is, no 2× "
            "transient allowance [C, cara's derivation from Annex A]"
        )
    return Quantity(
        name, title, float(value), "m/s", formula, tuple(inputs), _STD, clause, False, tuple(notes)
    )


def pfl_speed(
    region: str,
    effective_mass: float,
    contact_area_cm2: float | None = None,
    *,
    area_source: str = "contact area",
) -> Quantity:
    """Highest TCP speed (m/s) for transient contact with ``region``: v = F_T / √(μk), and
    p_T·A / √(μk) when the contact area A (cm²) is known (the lower; the notes say which
    governs). ``effective_mass``: effective robot mass at the TCP, tool and payload included
    (kg). Value None (not admissible) for skull/forehead and face."""
    return _speed_quantity(region, effective_mass, contact_area_cm2, area_source, clamped=False)


def clamping_speed(
    region: str,
    effective_mass: float,
    contact_area_cm2: float | None = None,
    *,
    area_source: str = "contact area",
) -> Quantity:
    """Highest TCP speed (m/s) towards ``region`` trapped against a fixed object: the
    quasi-static Table A.2 force F_s (and pressure p_s·A) with μ = m_R, v = min(F_s, p_s·A) /
    √(m_R·k). Value None (not admissible) for skull/forehead and face."""
    return _speed_quantity(region, effective_mass, contact_area_cm2, area_source, clamped=True)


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
        _STD,
        "Annex A.3",
        False,
        () if lim.transient_permitted else ("not permissible",),
    )


def clamping_check(
    regions,
    max_force: float | None,
    *,
    tcp_speed: float | None = None,
    effective_mass: float | None = None,
    contact_area_cm2: float | None = None,
    area_source: str = "contact area",
) -> Quantity:
    """``clamping_ok``: whether quasi-static clamping of ``regions`` stays within Table A.2.

    Value 1.0 (within), 0.0 (exceeded, or not admissible: skull, forehead or face can be
    clamped) or None (not demonstrable), with the reason in the notes. Checked: the robot's
    steady quasi-static force ``max_force`` (N) against the lowest Table A.2 force and, with a
    contact area, its pressure; and, with ``tcp_speed`` and ``effective_mass``, the speed
    against the clamping speed limit (the peak force of the moving robot). None only where the
    speed check passes (or was not asked for) and ``max_force`` is unknown."""
    regions = tuple(regions)
    if not regions:
        raise ValueError("clamping_check needs at least one body region")
    where = "clamping_check"
    for name, v in (("max_force", max_force), ("tcp_speed", tcp_speed)):
        if v is not None:
            check_inputs(where, **{name: v})
    if contact_area_cm2 is not None:
        check_inputs(where, positive=("contact_area_cm2",), contact_area_cm2=contact_area_cm2)
    notes: list[str] = []
    fails: list[str] = []
    inputs: list[tuple[str, Input]] = []
    head = [r for r in regions if r in NO_CONTACT_REGIONS]
    others = [r for r in regions if r not in NO_CONTACT_REGIONS] or list(regions)
    if head:
        fails.append(
            f"{', '.join(REGION_TITLES[r] for r in head)} can be clamped: {NOT_ADMISSIBLE}"
        )
    limits = {r: region_limits(r) for r in others}
    worst_f = min(limits, key=lambda r: limits[r].force_N)
    F_lim = limits[worst_f].force_N
    worst_p = min(limits, key=lambda r: limits[r].pressure_N_cm2)
    p_lim = limits[worst_p].pressure_N_cm2
    inputs.append(
        ("F_robot", Input(max_force, "N", "robot's highest quasi-static force (robot facts)"))
    )
    inputs.append(
        ("F_limit", Input(F_lim, "N", f"Table A.2 quasi-static, {REGION_TITLES[worst_f]}"))
    )
    unknown = None
    if max_force is None:
        unknown = (
            "the robot's quasi-static (steady) clamping force is unknown: enter the safety-rated "
            "force limit or measure per ISO/PAS 5672"
        )
    elif max_force > F_lim:
        fails.append(f"quasi-static force {max_force:g} N > {F_lim:g} N ({REGION_TITLES[worst_f]})")
    if contact_area_cm2 is not None:
        inputs.append(
            ("p_limit", Input(p_lim, "N/cm²", f"Table A.2 quasi-static, {REGION_TITLES[worst_p]}"))
        )
        inputs.append(_area_input(contact_area_cm2, area_source))
        if max_force is not None:
            p = max_force / contact_area_cm2
            inputs.append(("p_robot", Input(p, "N/cm²", "F_robot / A")))
            if p > p_lim:
                fails.append(f"quasi-static pressure {p:g} N/cm² > {p_lim:g} N/cm²")
    if tcp_speed is not None and effective_mass is not None and not head:
        qs = [
            clamping_speed(r, effective_mass, contact_area_cm2, area_source=area_source)
            for r in others
        ]
        q = min(qs, key=lambda q: q.value)
        inputs.append(("v_robot", Input(tcp_speed, "m/s", "TCP speed in the zone")))
        inputs.append(("v_clamp", Input(q.value, "m/s", f"{q.name}: {q.formula}; {q.notes[0]}")))
        if tcp_speed > q.value + 1e-12:
            fails.append(
                f"TCP speed {tcp_speed:g} m/s > clamping limit {q.value:.3g} m/s ({q.name}): "
                "the peak clamping force exceeds Table A.2"
            )
    if fails:
        value = 0.0
        notes.extend(fails)
    elif unknown is not None:
        value = None
        notes.append(unknown)
    else:
        value = 1.0
    return Quantity(
        "clamping_ok",
        "quasi-static clamping within ISO/TS 15066 Table A.2",
        value,
        "bool",
        "F_robot <= F_limit, F_robot/A <= p_limit, v_robot <= v_clamp (most restrictive region)",
        tuple(inputs),
        _STD,
        "5.5.5.4, Annex A.3, Table A.2 (quasi-static contact)",
        False,
        tuple(notes),
    )
