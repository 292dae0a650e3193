"""ISO/TS 15066:2016 5.5.4 speed and separation monitoring: protective separation distance.

S_p = S_h + S_r + S_s + C + Z_d + Z_r (m), with S_h = v_h·(T_r + T_s), S_r = v_r·T_r and S_s
the robot's stopping distance: from the stop data when given, else v_r·T_s − ½·a·T_s² for a
constant deceleration a (note the minus sign), else v_r·T_s/2 (linear deceleration to rest).
"""

from __future__ import annotations

from cara.measures.quantity import Input, Quantity
from cara.risk.tables import load_standard, marked

__all__ = ["protective_separation_distance"]


def protective_separation_distance(
    v_r: float,
    T_r: float,
    T_s: float,
    *,
    stopping_distance: float | None = None,
    deceleration: float | None = None,
    v_h: float | None = None,
    C: float = 0.0,
    Z_d: float = 0.0,
    Z_r: float = 0.0,
    stop_source: str = "robot stop data",
) -> Quantity:
    """S_p (m). v_r robot speed towards the person (m/s); T_r reaction time of the robot system
    (s, detection + processing + activation); T_s stopping time (s); stopping_distance S_s (m)
    or deceleration a (m/s²); v_h human speed (m/s, 1.6 when not monitored); C intrusion
    distance (m); Z_d, Z_r position uncertainties of human and robot (m)."""
    for name, v in (("v_r", v_r), ("T_r", T_r), ("T_s", T_s), ("C", C), ("Z_d", Z_d), ("Z_r", Z_r)):
        if not v >= 0:
            raise ValueError(f"{name} must be >= 0; found {v}")
    notes: list[str] = []
    unverified = False
    if v_h is None:
        vh = marked(load_standard("iso-ts-15066")["ssm_human_speed_m_s"])
        v_h, vh_src, unverified = (
            float(vh.value),
            "1.6 m/s assumed, human speed not monitored",
            vh.unverified,
        )
    else:
        vh_src = "monitored human speed"
    if stopping_distance is not None:
        S_s, ss_src = float(stopping_distance), stop_source
    elif deceleration is not None:
        if not deceleration > 0:
            raise ValueError(f"deceleration must be > 0 m/s²; found {deceleration}")
        t_stop = min(T_s, v_r / deceleration)
        S_s = v_r * t_stop - 0.5 * deceleration * t_stop**2
        ss_src = f"v_r·T_s − ½·a·T_s², a = {deceleration:g} m/s²"
    else:
        S_s, ss_src = v_r * T_s / 2.0, "v_r·T_s/2 (linear deceleration)"
        notes.append("S_s from linear deceleration: use measured stop data where available")
    S_h = v_h * (T_r + T_s)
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
            ("v_r", Input(v_r, "m/s", "robot TCP speed")),
            ("T_r", Input(T_r, "s", "robot system reaction time (scanner response + processing)")),
            ("T_s", Input(T_s, "s", stop_source)),
            ("S_s", Input(S_s, "m", ss_src)),
            ("C", Input(C, "m", "intrusion distance (ISO 13855)")),
            ("Z_d", Input(Z_d, "m", "sensor position uncertainty")),
            ("Z_r", Input(Z_r, "m", "robot position uncertainty")),
        ),
        "ISO/TS 15066:2016",
        "5.5.4.2",
        unverified,
        tuple(notes),
    )
