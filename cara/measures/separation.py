"""The protective-field depth of speed and separation monitoring, one function for everyone
who needs it (the SSM measure, the protective-field polygon of ``cara.access``/``cara.hazards``).

The depth is the larger of ISO 13855 S (parallel approach: S = 1600·T + C + TZ + Z_R, T =
sensor response + robot reaction + robot stop) and ISO/TS 15066 S_p (= v_h·(T_r + T_s) +
v_r·T_r + S_s + C + Z_d + Z_r, T_r = sensor response + robot reaction, T_s = robot stop). The
same C (ISO 13855 intrusion distance from the scan-plane height H: 1200 − 0.4·H >= 850 in
2010, D_DS = 1200 in 2024) and the same sensor tolerance (TZ = Z_d) enter both. Metres out.
"""

from __future__ import annotations

from dataclasses import dataclass

from cara.measures.iso13855 import parallel_distance, parallel_height_range
from cara.measures.options import DEFAULTS, Options
from cara.measures.quantity import Quantity
from cara.measures.ssm import protective_separation_distance
from cara.rules.facts import DeviceFacts, RobotFacts

__all__ = ["FieldDepth", "protective_field_depth", "scanner_for"]

_DEFAULT_OPTIONS = Options()


@dataclass(frozen=True)
class FieldDepth:
    """Depth of the protective field (m) and how it was obtained.

    depth_m : max(S, S_p) in metres. S : the ISO 13855 quantity (mm). S_p : the ISO/TS 15066
    quantity (m). scanner : id of the installed scanner used, or None (cara's defaults).
    defaults_used : names of :data:`cara.measures.options.DEFAULTS` that entered.
    noncompliant : why the installed scanner's mounting does not comply ('' if it does).
    times : {"sensor_response", "robot_reaction", "robot_stop"} in s.
    """

    depth_m: float
    S: Quantity
    S_p: Quantity
    scanner: str | None
    defaults_used: tuple[str, ...]
    noncompliant: str
    times: dict

    @property
    def governs(self) -> str:
        """``S`` or ``S_p``: which of the two sets the depth."""
        return "S" if self.S.value / 1000.0 >= self.S_p.value else "S_p"


def scanner_for(devices, robot_id: str) -> DeviceFacts | None:
    """The first installed laser scanner that stops ``robot_id`` (None if there is none)."""
    for d in devices:
        if d.kind == "laser_scanner" and (not d.robots or robot_id in d.robots):
            return d
    return None


def protective_field_depth(
    robot: RobotFacts,
    scanner: DeviceFacts | None = None,
    options: Options = _DEFAULT_OPTIONS,
    edition: str = "2010",
    *,
    tcp_speed: float | None = None,
) -> FieldDepth:
    """Protective-field depth for ``robot`` monitored by ``scanner`` (None: cara's defaults,
    each listed in ``defaults_used``). ``tcp_speed`` overrides the robot's speed (m/s)."""
    used: list[str] = []

    def pick(value, name, scale=1.0):
        if value is not None:
            return float(value) * scale
        used.append(name)
        return float(getattr(options, name))

    sc = scanner
    t_sensor = pick(sc.response_time if sc else None, "scanner_response_s")
    H = pick(sc.height if sc else None, "scanner_height_mm", 1000.0)
    d_mm = pick(sc.detection_capability if sc else None, "scanner_resolution_mm", 1000.0)
    TZ = options.scanner_tolerance_mm
    used.append("scanner_tolerance_mm")
    if options.reflector_mm == 0.0:
        used.append("reflector_mm")
    t_react = options.robot_reaction_s
    used += ["robot_reaction_s", "robot_position_uncertainty_m", "human_speed_m_s"]
    v_r = robot.tcp_speed if tcp_speed is None else float(tcp_speed)
    h_lo, h_hi = parallel_height_range(d_mm, edition=edition)
    note = ""
    if not h_lo <= H <= h_hi:
        H_used = min(max(H, h_lo), h_hi)
        note = (
            f"scanner {sc.id if sc else '(default)'}: scan plane H = {H:g} mm is outside "
            f"{h_lo:g} <= H <= {h_hi:g} mm for d = {d_mm:g} mm (ISO 13855:{edition} 6.3): the "
            f"installation does not comply; the field is sized for H = {H_used:g} mm"
        )
        H = H_used
    src = (
        "robot stop data (model default)"
        if robot.stopping_is_default
        else "robot stop data (layout)"
    )
    sp = protective_separation_distance(
        v_r,
        t_sensor + t_react,
        robot.stopping_time,
        stopping_distance=robot.stopping_distance,
        C=_intrusion_mm(H, d_mm, edition) / 1000.0,
        Z_d=TZ / 1000.0,
        Z_r=options.robot_position_uncertainty_m,
        stop_source=src,
        reaction_source=(f"T_r = sensor response {t_sensor:g} s + robot reaction {t_react:g} s"),
        C_source=f"ISO 13855:{edition} 6.3 intrusion distance for H = {H:g} mm",
    )
    t_stop = sp.input("T_s").value  # the longer stop where the stop data were inconsistent
    T = t_sensor + t_react + t_stop
    S = parallel_distance(
        T,
        H,
        d_mm,
        edition=edition,
        tolerance_mm=TZ,
        reflector_mm=options.reflector_mm,
        t_source=(
            f"T = sensor response {t_sensor:g} s + robot reaction {t_react:g} s + robot stop "
            f"{t_stop:g} s"
        ),
    )
    return FieldDepth(
        depth_m=max(S.value / 1000.0, sp.value),
        S=S,
        S_p=sp,
        scanner=sc.id if sc else None,
        defaults_used=tuple(n for n in dict.fromkeys(used) if n in DEFAULTS),
        noncompliant=note,
        times={"sensor_response": t_sensor, "robot_reaction": t_react, "robot_stop": t_stop},
    )


def _intrusion_mm(H: float, d_mm: float, edition: str) -> float:
    """C (2010) or D_DS (2024) in mm, read off the ISO 13855 quantity itself (one formula)."""
    q = parallel_distance(0.0, H, d_mm, edition=edition)
    return q.input("C" if edition == "2010" else "D_DS").value
