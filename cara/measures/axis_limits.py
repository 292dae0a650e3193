"""Safety-rated software axis limits that exclude a hazard zone (ISO 10218-1:2011 5.12.3).

This module only *proposes* limits from the zone's joint intervals; the axis-limit step
(:func:`cara.axis_limits.check_axis_limits`) re-runs the reach geometry with base-joint limits
to confirm that the zone is gone, and :func:`apply_axis_checks` records its outcome in the
risk result. Angles in rad (prismatic joints in m), as everywhere inside cara.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from cara.rules.facts import RobotFacts, ZoneFacts

__all__ = ["AxisLimitProposal", "propose_axis_limits", "DEFAULT_MARGIN", "apply_axis_checks"]

#: Margin kept between a proposed limit and the zone's joint interval (rad): 2°.
DEFAULT_MARGIN: float = math.radians(2.0)


@dataclass(frozen=True)
class AxisLimitProposal:
    """Proposed limits ``lower``, ``upper`` (rad or m) for ``joint`` of ``robot`` so that the
    robot cannot enter ``exclude_zone``; ``feasible`` False (limits None) when no interval of
    the joint's range avoids the zone; ``kept_fraction`` of the current range that remains."""

    robot: str
    joint: str
    exclude_zone: str
    lower: float | None
    upper: float | None
    current: tuple[float, float]
    feasible: bool
    kept_fraction: float
    note: str

    def to_dict(self) -> dict:
        return {
            "robot": self.robot,
            "joint": self.joint,
            "exclude_zone": self.exclude_zone,
            "lower": self.lower,
            "upper": self.upper,
            "current": list(self.current),
            "feasible": self.feasible,
            "kept_fraction": self.kept_fraction,
            "note": self.note,
            "unit": "rad (m for prismatic joints)",
            "status": "proposed: re-run the geometry with these limits to confirm",
        }


def propose_axis_limits(
    robot: RobotFacts, zone: ZoneFacts, joint: str | None = None, *, margin: float = DEFAULT_MARGIN
) -> tuple[AxisLimitProposal, ...]:
    """Limits that keep each joint (or only ``joint``) out of its zone interval, keeping the
    larger remaining side of the current range, ``margin`` away from the interval.

    Needs ``robot.joint_limits`` and ``zone.joint_intervals``; raises ``ValueError`` naming the
    joint when either lacks it."""
    if not margin >= 0:
        raise ValueError(f"margin must be >= 0; found {margin}")
    limits = {n: (lo, hi) for n, lo, hi in robot.joint_limits}
    intervals = {n: (lo, hi) for n, lo, hi in zone.joint_intervals}
    names = [joint] if joint is not None else list(intervals)
    out = []
    for name in names:
        if name not in intervals:
            raise ValueError(
                f"zone {zone.id!r} has no joint interval for {name!r}; known: {sorted(intervals)}"
            )
        if name not in limits:
            raise ValueError(
                f"robot {robot.id!r} has no limits for joint {name!r}; known: {sorted(limits)}"
            )
        lo, hi = limits[name]
        a, b = intervals[name]
        below = (lo, a - margin)
        above = (b + margin, hi)
        sides = [s for s in (below, above) if s[1] > s[0]]
        span = hi - lo
        if not sides:
            out.append(
                AxisLimitProposal(
                    robot.id,
                    name,
                    zone.id,
                    None,
                    None,
                    (lo, hi),
                    False,
                    0.0,
                    "the zone interval covers the whole joint range",
                )
            )
            continue
        best = max(sides, key=lambda s: s[1] - s[0])
        kept = (best[1] - best[0]) / span if span > 0 else 0.0
        out.append(
            AxisLimitProposal(
                robot.id,
                name,
                zone.id,
                best[0],
                best[1],
                (lo, hi),
                True,
                kept,
                f"keeps the {'lower' if best is below else 'upper'} side",
            )
        )
    return tuple(out)


def apply_axis_checks(risk, checks: Mapping):
    """``risk`` (a :class:`cara.measures.evaluate.RiskResult`) with the outcome of the
    axis-limit step: ``checks`` {measure id: ``cara.axis_limits.AxisLimitCheck`` or None (the
    robot has no revolute base joint)}. Each checked measure's parameters get ``status`` and
    ``geometry_check``; the risk of each zone with a check gets the outcome as its last
    attention item, in place of the open "confirm the axis limits" item."""
    from cara.measures.evaluate import HEAD_FACE_ATTENTION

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
    risks = []
    for r in risk.risks:
        check = by_zone.get(r.hazard_zone)
        if check is not None:
            att = [a for a in r.attention if a != HEAD_FACE_ATTENTION]
            att.append(_outcome(check))
            r = dataclasses.replace(r, attention=tuple(att))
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
