"""ISO/TS 15066:2016 5.5.4 speed and separation monitoring: protective separation distance.

S_p = S_h + S_r + S_s + C + Z_d + Z_r (m), with S_h = v_h·(T_r + T_s), S_r = v_r·T_r and S_s
the robot's stopping distance: from the stop data when given, else v_r²/(2a) for a constant
deceleration a, else v_r·T_s/2 (linear deceleration to rest).

Time terms, named the same everywhere in cara: T_r = robot system reaction time = sensor
response (scanner) + robot reaction (safety controller); T_s = robot stopping time. A stop that
takes longer than the stated T_s (v_r/a > T_s) is never cut short: the longer stop is used for
S_s and S_h and the result says so.
"""

from __future__ import annotations

from cara.measures.options import DEFAULTS, Options
from cara.measures.quantity import Input, Quantity, check_inputs
from cara.risk.tables import load_standard, marked

__all__ = ["protective_separation_distance"]

_OPT = Options()


def protective_separation_distance(
    v_r: float,
    T_r: float,
    T_s: float,
    *,
    stopping_distance: float | None = None,
    deceleration: float | None = None,
    v_h: float | None = None,
    C: float = 0.0,
    Z_d: float | None = None,
    Z_r: float | None = None,
    stop_source: str = "robot stop data",
    reaction_source: str = "robot system reaction time = sensor response + robot reaction",
    C_source: str = "intrusion distance (ISO 13855)",
) -> Quantity:
    """S_p (m). v_r robot speed towards the person (m/s); T_r robot system reaction time (s,
    sensor response + robot reaction); T_s robot stopping time (s); stopping_distance S_s (m)
    or deceleration a (m/s²); v_h human speed (m/s, 1.6 when not monitored); C intrusion
    distance (m); Z_d (sensor measurement tolerance) and Z_r (robot position uncertainty), m:
    None takes cara's stated defaults (0.1 m, 0.05 m). Every input must be finite and >= 0
    (a > 0, v_h > 0); a ``ValueError`` names the parameter otherwise."""
    where = "protective_separation_distance"
    check_inputs(where, v_r=v_r, T_r=T_r, T_s=T_s, C=C)
    notes: list[str] = []
    zd_src, zr_src = "sensor measurement tolerance (given)", "robot position uncertainty (given)"
    if Z_d is None:
        Z_d = _OPT.scanner_tolerance_mm / 1000.0
        zd_src = f"default: {DEFAULTS['scanner_tolerance_mm'].source}"
    if Z_r is None:
        Z_r = _OPT.robot_position_uncertainty_m
        zr_src = f"default: {DEFAULTS['robot_position_uncertainty_m'].source}"
    check_inputs(where, Z_d=Z_d, Z_r=Z_r)
    unverified = False
    if v_h is None:
        vh = marked(load_standard("iso-ts-15066")["ssm_human_speed_m_s"])
        v_h, vh_src, unverified = (
            float(vh.value),
            "1.6 m/s assumed, human speed not monitored (ISO/TS 15066 5.5.4.2, [M] unverified)",
            vh.unverified,
        )
    else:
        check_inputs(where, positive=("v_h",), v_h=v_h)
        vh_src = "monitored human speed"
    T_stop, ts_src = float(T_s), stop_source
    if stopping_distance is not None:
        check_inputs(where, stopping_distance=stopping_distance)
        S_s, ss_src = float(stopping_distance), stop_source
        if stopping_distance > v_r * T_s + 1e-12:
            notes.append(
                f"stop data: S_s = {stopping_distance:g} m > v_r·T_s = {v_r * T_s:g} m, i.e. "
                "the stop was measured at a higher speed than v_r; the larger S_s is kept"
            )
    elif deceleration is not None:
        check_inputs(where, positive=("deceleration",), deceleration=deceleration)
        t_brake = v_r / deceleration
        S_s = v_r**2 / (2.0 * deceleration)
        ss_src = f"v_r²/(2a), a = {deceleration:g} m/s² (braking to rest)"
        if t_brake > T_s + 1e-12:
            T_stop = t_brake
            ts_src = f"v_r/a = {t_brake:g} s (longer than the stated T_s = {T_s:g} s)"
            notes.append(
                f"inconsistent stop data: braking from v_r = {v_r:g} m/s at a = "
                f"{deceleration:g} m/s² takes {t_brake:g} s > T_s = {T_s:g} s; the longer stop "
                f"is used (S_s = {S_s:g} m, not v_r·T_s − ½·a·T_s²)"
            )
    else:
        S_s, ss_src = v_r * T_s / 2.0, "v_r·T_s/2 (linear deceleration)"
        notes.append("S_s from linear deceleration: use measured stop data where available")
    S_h = v_h * (T_r + T_stop)
    S_r = v_r * T_r
    S_p = S_h + S_r + S_s + C + Z_d + Z_r
    return Quantity(
        "S_p",
        "protective separation distance",
        float(S_p),
        "m",
        "S_p = v_h·(T_r + T_s) + v_r·T_r + S_s + C + Z_d + Z_r",
        (
            ("v_h", Input(v_h, "m/s", vh_src)),
            ("v_r", Input(v_r, "m/s", "robot TCP speed towards the person")),
            ("T_r", Input(T_r, "s", reaction_source)),
            ("T_s", Input(T_stop, "s", f"robot stopping time: {ts_src}")),
            ("S_h", Input(S_h, "m", "v_h·(T_r + T_s), human approach")),
            ("S_r", Input(S_r, "m", "v_r·T_r, robot travel during the reaction")),
            ("S_s", Input(S_s, "m", ss_src)),
            ("C", Input(C, "m", C_source)),
            ("Z_d", Input(Z_d, "m", zd_src)),
            ("Z_r", Input(Z_r, "m", zr_src)),
        ),
        "ISO/TS 15066:2016",
        "5.5.4.2",
        unverified,
        tuple(notes),
    )
