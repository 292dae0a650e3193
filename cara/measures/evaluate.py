"""``evaluate``: rules -> ISO 12100 risk estimation -> measures with computed parameters ->
residual risk, for every hazard zone of a cell. Pure: plain fact records in, a frozen
:class:`RiskResult` out (``.to_dict()`` is JSON-serialisable)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from cara.measures.axis_limits import propose_axis_limits
from cara.measures.devices import installed_device_distances
from cara.measures.field import protective_field_polygon
from cara.measures.guards import reach_over_distance
from cara.measures.iso13855 import parallel_distance, parallel_height_range
from cara.measures.pfl import clamping_check, pfl_speed
from cara.measures.quantity import Quantity
from cara.measures.ssm import protective_separation_distance
from cara.risk.elements import AVOIDANCE, PROBABILITY, SEVERITY, RiskElements, worst
from cara.risk.hrn import estimate_hrn
from cara.risk.iec62061 import estimate_iec62061
from cara.risk.iso13849 import estimate_iso13849
from cara.risk.result import SchemeResult
from cara.rules.engine import Finding, RuleSet, builtin_rules, load_rules
from cara.rules.facts import CellFacts, ZoneFacts
from cara.rules.record import zone_record

__all__ = ["Options", "MeasureRecord", "ZoneRisk", "RiskResult", "evaluate", "estimate"]

_DEFAULTS = MappingProxyType(
    {"severity": SEVERITY[-1], "probability": PROBABILITY[-1], "avoidance": AVOIDANCE[-1]}
)


@dataclass(frozen=True)
class Options:
    """Assessment options (defaults are cara's documented, conservative choices).

    rule_files : extra rule files (``assessment.rules``), loaded after the built-in set.
    iso13849_edition : ``2015`` | ``2023``; low_probability_downgrade : apply the 2023 one-PL
        downgrade where the probability of occurrence is low.
    scanner_response_s : scanner response time (s) when no device gives one.
    scanner_height_mm : scan-plane height H (mm); scanner_resolution_mm : d (mm).
    scanner_tolerance_mm, reflector_mm : manufacturer supplements (mm).
    robot_reaction_s : SSM reaction time of the robot control beyond the scanner (s).
    position_uncertainty_m : Z_d and Z_r (m) each.
    contact_area_cm2 : contact area for the PFL pressure check (cm²), None = force only.
    """

    rule_files: tuple[Path, ...] = ()
    iso13849_edition: str = "2015"
    low_probability_downgrade: bool = False
    scanner_response_s: float = 0.1
    scanner_height_mm: float = 300.0
    scanner_resolution_mm: float = 70.0
    scanner_tolerance_mm: float = 100.0
    reflector_mm: float = 0.0
    robot_reaction_s: float = 0.05
    position_uncertainty_m: float = 0.0
    contact_area_cm2: float | None = None


@dataclass(frozen=True)
class MeasureRecord:
    """A recommended measure: ``id``, ``kind`` (ssm | pfl | guard | axis_limits |
    reduced_speed), ``hazard_zone``, ``parameters`` (plain values), ``quantities``
    (computed-quantity records), ``standard`` (with edition)."""

    id: str
    kind: str
    hazard_zone: str
    parameters: MappingProxyType
    quantities: tuple[Quantity, ...]
    standard: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "hazard_zone": self.hazard_zone,
            "parameters": _plain(self.parameters),
            "quantities": [q.to_dict() for q in self.quantities],
            "standard": self.standard,
        }


@dataclass(frozen=True)
class ZoneRisk:
    """Risk of one hazard zone before and after its measures; ``attention`` lists what still
    needs the engineer (empty when the residual risk is handled)."""

    hazard_zone: str
    before: SchemeResult
    measures: tuple[str, ...]
    after: SchemeResult
    attention: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "hazard_zone": self.hazard_zone,
            "before": self.before.to_dict(),
            "measures": list(self.measures),
            "after": self.after.to_dict(),
            "attention": list(self.attention),
        }


@dataclass(frozen=True)
class RiskResult:
    """Everything ``evaluate`` found. ``standards``: ({id, edition, unverified_values}, ...)."""

    risks: tuple[ZoneRisk, ...]
    measures: tuple[MeasureRecord, ...]
    findings: tuple[Finding, ...]
    warnings: tuple[str, ...]
    unverified: tuple[str, ...]
    standards: tuple[MappingProxyType, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        return {
            "risks": [r.to_dict() for r in self.risks],
            "measures": [m.to_dict() for m in self.measures],
            "findings": [f.to_dict() for f in self.findings],
            "warnings": list(self.warnings),
            "unverified": list(self.unverified),
            "standards": [_plain(s) for s in self.standards],
        }


def _plain(obj: Any) -> Any:
    if isinstance(obj, (dict, MappingProxyType)):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def estimate(method: str, elements: RiskElements, options: Options = Options()) -> SchemeResult:
    """Map ISO 12100 elements to ``method`` (``iso13849`` | ``iec62061`` | ``hrn``)."""
    if method == "iso13849":
        return estimate_iso13849(
            elements,
            edition=options.iso13849_edition,
            low_probability_downgrade=options.low_probability_downgrade,
        )
    if method == "iec62061":
        return estimate_iec62061(elements)
    if method == "hrn":
        return estimate_hrn(elements)
    raise ValueError(f"risk method {method!r} is not one of iso13849, iec62061, hrn")


def _elements(findings, record, warnings: list[str], exposed: bool) -> RiskElements:
    chosen: dict[str, str] = {}
    just: list[str] = []
    for name in ("severity", "probability", "avoidance"):
        setters = [f for f in findings if name in f.sets]
        if setters:
            value = worst(name, [f.sets[name] for f in setters])
            who = [f.rule for f in setters if f.sets[name] == value]
            just.append(f"{name} {value}: rule {', '.join(who)}")
        else:
            value = _DEFAULTS[name]
            warnings.append(
                f"zone {record['zone_id']}: no rule determined {name}; worst case {value} assumed"
            )
            just.append(f"{name} {value}: no rule fired, worst case assumed")
        chosen[name] = value
    return RiskElements(
        severity=chosen["severity"],
        probability=chosen["probability"],
        avoidance=chosen["avoidance"],
        per_hour=record["per_hour"],
        duration_s=record["duration_s"],
        persons=int(record["persons"]),
        exposed=exposed,
        justification=tuple(just),
    )


def _choose(recommended: set[str]) -> list[str]:
    """Guards for rare access replace the collaborative measures; otherwise all apply."""
    if "guard" in recommended:
        return ["guard"] + [k for k in ("axis_limits",) if k in recommended]
    order = ("ssm", "pfl", "reduced_speed", "axis_limits")
    return [k for k in order if k in recommended]


def _measure(kind, mid, cell, zone, record, options) -> tuple[MeasureRecord, float | None]:
    robot = cell.robot(zone.robot)
    edition = cell.iso13855_edition
    if kind == "ssm":
        scanners = [
            d
            for d in cell.devices
            if d.kind == "laser_scanner" and (not d.robots or zone.robot in d.robots)
        ]
        sc = scanners[0] if scanners else None
        resp = sc.response_time if sc and sc.response_time else options.scanner_response_s
        H = sc.height * 1000.0 if sc and sc.height is not None else options.scanner_height_mm
        d_mm = (
            sc.detection_capability * 1000.0
            if sc and sc.detection_capability
            else options.scanner_resolution_mm
        )
        T = robot.stopping_time + resp
        h_lo, h_hi = parallel_height_range(d_mm, edition=edition)
        h_note = None
        if not h_lo <= H <= h_hi:
            # the installed scanner is mounted outside the ISO 13855 range for its resolution:
            # say so, and size the field for the nearest height the standard allows
            H_used = min(max(H, h_lo), h_hi)
            h_note = (
                f"scanner {sc.id if sc else '(default)'}: scan plane H = {H:g} mm is outside "
                f"{h_lo:g} <= H <= {h_hi:g} mm for d = {d_mm:g} mm (ISO 13855:{edition}): the "
                f"installation does not comply; the field is sized for H = {H_used:g} mm"
            )
            H = H_used
        S = parallel_distance(
            T,
            H,
            d_mm,
            edition=edition,
            tolerance_mm=options.scanner_tolerance_mm,
            reflector_mm=options.reflector_mm,
        )
        sp = protective_separation_distance(
            robot.tcp_speed,
            resp + options.robot_reaction_s,
            robot.stopping_time,
            stopping_distance=robot.stopping_distance,
            C=S.input("C" if edition == "2010" else "D_DS").value / 1000.0,
            Z_d=options.position_uncertainty_m,
            Z_r=options.position_uncertainty_m,
            stop_source="robot stop data (model default)"
            if robot.stopping_is_default
            else "robot stop data (layout)",
        )
        depth_m = max(S.value / 1000.0, sp.value)
        footprint = zone.footprint or _reach_disc(robot)
        poly = protective_field_polygon(footprint, depth_m, cell.floor or None)
        params = {
            "field_depth_m": depth_m,
            "protective_field": [list(p) for p in poly],
            "T_s": T,
            "edition": edition,
            "footprint": "hazard zone" if zone.footprint else "robot reach disc",
        }
        if h_note is not None:
            params["noncompliant"] = h_note
        if sc is not None and len(sc.field) >= 3:
            params["installed_field_check"] = _installed_field_check(sc, poly)
        return MeasureRecord(
            mid,
            kind,
            zone.id,
            MappingProxyType(params),
            (S, sp),
            f"ISO 13855:{edition}; ISO/TS 15066:2016",
        ), None
    if kind in ("pfl", "reduced_speed"):
        qs = tuple(
            pfl_speed(r, robot.effective_mass, options.contact_area_cm2) for r in zone.body_regions
        )
        allowed = [q.value for q in qs if q.value is not None]
        v = min(allowed) if allowed else None
        if zone.type == "crushing" and zone.body_regions:
            qs = qs + (clamping_check(zone.body_regions, robot.max_force),)
        params = {
            "speed_limit_m_s": v,
            "tcp_speed_m_s": robot.tcp_speed,
            "regions": list(zone.body_regions),
        }
        if kind == "reduced_speed":
            params["reduced_speed_m_s"] = None if v is None else min(v, robot.tcp_speed)
        return MeasureRecord(
            mid, kind, zone.id, MappingProxyType(params), qs, "ISO/TS 15066:2016"
        ), v
    if kind == "guard":
        q = reach_over_distance(1400.0)
        params = {
            "fence_height_mm": 1400.0,
            "distance_mm": q.value,
            "openings": "ISO 13857 Table 4 (see cara.measures.guards.opening_safety_distance)",
        }
        return MeasureRecord(
            mid, kind, zone.id, MappingProxyType(params), (q,), "ISO 13857:2019"
        ), None
    if kind == "axis_limits":
        proposals = ()
        if zone.joint_intervals and robot.joint_limits:
            proposals = propose_axis_limits(robot, zone)
        params = {
            "robot": zone.robot,
            "exclude_zone": zone.id,
            "joints": list(zone.joints),
            "proposals": [p.to_dict() for p in proposals],
            "status": "proposed: the pipeline re-runs reach and hazards with the limits",
        }
        return MeasureRecord(
            mid, kind, zone.id, MappingProxyType(params), (), "ISO 10218-1:2011"
        ), None
    raise ValueError(f"unknown measure kind {kind!r}")


def _installed_field_check(sc, required) -> dict:
    """How much of the required protective field the installed scanner's field covers."""
    from shapely.geometry import Polygon

    need = Polygon(required).buffer(0)
    have = Polygon(sc.field).buffer(0)
    share = need.intersection(have).area / need.area if need.area > 0 else 1.0
    ok = share >= 1.0 - 1e-6
    return {
        "device": sc.id,
        "covered_share": round(share, 4),
        "sufficient": ok,
        "text": (
            f"the installed field of {sc.id} covers the required protective field"
            if ok
            else f"the installed field of {sc.id} covers only {share:.0%} of the required "
            "protective field: enlarge it to the required polygon"
        ),
    }


def _reach_disc(robot):
    from shapely.geometry import Point

    return Point(robot.base_xy).buffer(robot.reach_radius, quad_segs=32)


def _rules(options: Options) -> RuleSet:
    rs = builtin_rules()
    for p in options.rule_files:
        rs = rs + load_rules(p)
    return rs


def evaluate(cell_facts: CellFacts, zone_facts, options: Options = Options()) -> RiskResult:
    """Assess every zone of ``zone_facts`` (iterable of :class:`ZoneFacts`) in ``cell_facts``
    with the scheme ``cell_facts.method``; installed light curtains / beams also get their
    required ISO 13855 distance (measure kind ``espe_distance``, ``hazard_zone`` '')."""
    zone_facts = tuple(zone_facts)
    rules = _rules(options)
    warnings: list[str] = []
    risks, measures, findings = [], [], []
    unverified: set[str] = set()
    for r in cell_facts.robots:
        if r.defaults_used:
            warnings.append(f"robot {r.id}: defaults used for {', '.join(r.defaults_used)}")
    for zone in zone_facts:
        if not isinstance(zone, ZoneFacts):
            raise TypeError(f"zone facts must be ZoneFacts; found {type(zone).__name__}")
        record = zone_record(cell_facts, zone)
        if record["exposure_is_default"]:
            warnings.append(
                f"zone {zone.id}: exposure unknown (areas {list(zone.areas)}); continuous "
                f"presence assumed ({record['per_hour']:g}/h, {record['duration_s']:g} s)"
            )
        f_before = rules.evaluate(record)
        findings.extend(f_before)
        before = estimate(cell_facts.method, _elements(f_before, record, warnings, True), options)
        recommended = {k for f in f_before for k in f.recommend}
        kinds = _choose(recommended)
        mids, speed = [], None
        for kind in kinds:
            mid = f"{zone.id}.{kind}"
            m, v = _measure(kind, mid, cell_facts, zone, record, options)
            measures.append(m)
            mids.append(mid)
            unverified.update(
                f"{mid}: {q.name} ({q.standard})" for q in m.quantities if q.unverified
            )
            if kind == "reduced_speed" and v is not None:
                speed = min(v, record["tcp_speed"])
        rec_after = zone_record(
            cell_facts, zone, measures=tuple(kinds) or ("none",), tcp_speed=speed
        )
        f_after = rules.evaluate(rec_after)
        seen = {f.rule for f in f_before}
        findings.extend(f for f in f_after if f.sets or f.rule not in seen)
        exposed = "guard" not in kinds
        after = estimate(
            cell_facts.method, _elements(f_after, rec_after, warnings, exposed), options
        )
        attention = []
        if rec_after["head_face_exposed"] and exposed:
            attention.append(
                "head/face can still be reached: confirm the axis limits by re-running the geometry"
            )
        if zone.type == "crushing" and not rec_after["force_within_limit"] and exposed:
            attention.append(
                "clamping forces not demonstrated within ISO/TS 15066 limits: measure per ISO/PAS 5672"
            )
        if after.rank >= before.rank and exposed:
            attention.append("measures did not lower the estimated risk")
        unverified.update(before.unverified + after.unverified)
        risks.append(ZoneRisk(zone.id, before, tuple(mids), after, tuple(attention)))
    for dd in installed_device_distances(cell_facts, tuple(zone_facts)):
        mid = f"{dd.device}.{dd.robot}.espe_distance"
        measures.append(
            MeasureRecord(
                mid,
                "espe_distance",
                "",
                dd.parameters(),
                dd.quantities,
                f"ISO 13855:{cell_facts.iso13855_edition}",
            )
        )
        if dd.skipped:
            warnings.append(f"device {dd.device}: ISO 13855 distance not computed ({dd.skipped})")
        unverified.update(f"{mid}: {q.name} ({q.standard})" for q in dd.quantities if q.unverified)
    stds = {}
    for rk in risks:
        for res in (rk.before, rk.after):
            stds.setdefault(res.standard, set()).update(res.unverified)
    for m in measures:
        for q in m.quantities:
            stds.setdefault(q.standard, set()).update({q.name} if q.unverified else set())
    for f in findings:
        stds.setdefault(f.standard, set())
    standards = tuple(
        MappingProxyType(
            {
                "id": k.split(":")[0],
                "edition": k.split(":")[1] if ":" in k else "",
                "unverified_values": sorted(v),
            }
        )
        for k, v in sorted(stds.items())
    )
    return RiskResult(
        tuple(risks),
        tuple(measures),
        tuple(findings),
        tuple(dict.fromkeys(warnings)),
        tuple(sorted(unverified)),
        standards,
    )
