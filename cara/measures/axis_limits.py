"""Safety-rated software axis limits that exclude a hazard zone (ISO 10218-1:2011 5.12.3).

``evaluate`` recommends the measure; the axis-limit step
(:func:`cara.axis_limits.check_axis_limits`) finds base-joint limits and re-runs the reach
geometry with them to confirm that the zone is gone; :func:`apply_axis_checks` records its
outcome in the risk result. Angles in rad, as everywhere inside cara.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType

__all__ = ["apply_axis_checks"]


def apply_axis_checks(risk, checks: Mapping):
    """``risk`` (a :class:`cara.measures.evaluate.RiskResult`) with the outcome of the
    axis-limit step: ``checks`` {measure id: ``cara.axis_limits.AxisLimitCheck`` or None (the
    robot has no revolute base joint)}. Each checked measure's parameters get ``status`` and
    ``geometry_check``; the risk of each zone with a check gets the outcome as its last
    attention item, in place of the open "confirm the axis limits" item, and its residual-risk
    statement is written again from that attention list."""
    from cara.measures.evaluate import HEAD_FACE_ATTENTION, residual_statement

    measures, by_zone = [], {}
    for m in risk.measures:
        if m.id not in checks:
            measures.append(m)
            continue
        check = checks[m.id]
        if check is None:
            update = {"status": "not applicable: the robot has no revolute base joint"}
        else:
            update = {"geometry_check": check.to_dict(), "status": check.note}
            by_zone[m.hazard_zone] = check
        params = MappingProxyType(dict(m.parameters) | update)
        measures.append(dataclasses.replace(m, parameters=params))
    kind_of = {m.id: m.kind for m in risk.measures}
    risks = []
    for r in risk.risks:
        check = by_zone.get(r.hazard_zone)
        if check is not None:
            att = [a for a in r.attention if a != HEAD_FACE_ATTENTION]
            att.append(_outcome(check))
            kinds = [kind_of[mid] for mid in r.measures]
            sf_ids = [
                sf["id"] for sf in risk.safety_functions if r.hazard_zone in sf["hazard_zones"]
            ]
            residual = residual_statement(
                r.hazard_zone,
                kinds,
                r.measures,
                r.before,
                r.after,
                att,
                "guard" not in kinds,
                sf_ids,
            )
            r = dataclasses.replace(r, attention=tuple(att), residual=MappingProxyType(residual))
        risks.append(r)
    return dataclasses.replace(risk, measures=tuple(measures), risks=tuple(risks))


def _outcome(check) -> str:
    if not check.confirmed:
        return f"axis limits cannot remove this zone: {check.note}"
    lim = f"[{math.degrees(check.lower):.1f}°, {math.degrees(check.upper):.1f}°]"
    lost = [t for t, ok in check.tasks_reachable.items() if not ok]
    return (
        f"axis limits {check.joint} {lim} confirmed by re-running the reach: the zone is "
        "excluded" + (f"; but task(s) {', '.join(lost)} become unreachable" if lost else "")
    )
