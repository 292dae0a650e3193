"""``evaluate``: rules -> ISO 12100 risk estimation -> measures with computed parameters ->
residual risk, for every hazard zone of a cell. Pure: plain fact records in, a frozen
:class:`RiskResult` out (``.to_dict()`` is JSON-serialisable)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from cara.body import NO_CONTACT_REGIONS
from cara.measures.devices import installed_device_distances
from cara.measures.field import ssm_field
from cara.measures.guards import reach_over_distance
from cara.measures.options import DEFAULTS, Options
from cara.measures.pfl import NOT_ADMISSIBLE, clamping_check, clamping_speed, pfl_speed
from cara.measures.quantity import Quantity
from cara.measures.separation import protective_field_depth, scanner_for
from cara.records import Record
from cara.risk.biomech import contact_area_cm2
from cara.risk.elements import AVOIDANCE, PROBABILITY, SEVERITY, RiskElements, worst
from cara.risk.hrn import estimate_hrn
from cara.risk.iec62061 import estimate_iec62061
from cara.risk.iso13849 import estimate_iso13849
from cara.risk.result import SchemeResult
from cara.rules.engine import Finding, RuleSet, builtin_rules, load_rules
from cara.rules.facts import CellFacts, ZoneFacts
from cara.rules.record import zone_record

__all__ = ["Options", "MeasureRecord", "ZoneRisk", "RiskResult", "evaluate", "estimate"]

_DEFAULT_OPTIONS = Options()

_DEFAULTS = MappingProxyType(
    {"severity": SEVERITY[-1], "probability": PROBABILITY[-1], "avoidance": AVOIDANCE[-1]}
)


#: Measures carried out by the control system: safety functions (rated by the PLr of the hazard
#: they protect against, never credited with a PLr reduction). kind -> what the function does.
SAFETY_FUNCTIONS = MappingProxyType(
    {
        "ssm": "protective stop when a person enters the protective field (speed and "
        "separation monitoring, ISO/TS 15066 5.5.4)",
        "pfl": "power and force limiting: safety-rated limiting of the robot's force and "
        "power (ISO/TS 15066 5.5.5)",
        "reduced_speed": "safety-rated monitored speed: the TCP speed in the zone is held at "
        "the PFL limit (ISO 10218-1 5.6.4 [2011 numbering])",
        "axis_limits": "safety-rated soft axis and space limiting (ISO 10218-1 5.12.3 [2011 "
        "numbering])",
        "guard_interlock": "interlocking of the guard's movable part (door): the robot stops "
        "when it opens (ISO 14119); a fixed guard needs none",
    }
)
#: Measures independent of the control system (ISO 13849-1:2023 Annex A: taken into account
#: first; only these may lower the probability for the one-level PLr reduction).
INDEPENDENT_MEASURES: frozenset[str] = frozenset({"guard"})
_LOW_PROBABILITY = ("negligible", "rarely")
#: The attention item of a zone whose head/face region stays reachable after the measures;
#: the axis-limit step (:func:`cara.measures.axis_limits.apply_axis_checks`) replaces it
#: with its outcome.
HEAD_FACE_ATTENTION = (
    "head/face can still be reached (power and force limiting is not admissible "
    "there): confirm the axis limits by re-running the geometry"
)


@dataclass(frozen=True)
class MeasureRecord(Record):
    """A recommended measure: ``id``, ``kind`` (ssm | pfl | guard | axis_limits |
    reduced_speed), ``hazard_zone``, ``parameters`` (plain values), ``quantities``
    (computed-quantity records), ``standard`` (with edition)."""

    id: str
    kind: str
    hazard_zone: str
    parameters: MappingProxyType
    quantities: tuple[Quantity, ...]
    standard: str


@dataclass(frozen=True)
class ZoneRisk(Record):
    """Risk of one hazard zone before and after its measures; ``attention`` lists what still
    needs the engineer (empty when the residual risk is handled); ``residual`` the ISO 12100
    residual-risk statement; ``clamping`` the ``clamping_ok`` quantity of a crushing zone."""

    hazard_zone: str
    before: SchemeResult
    measures: tuple[str, ...]
    after: SchemeResult
    attention: tuple[str, ...] = ()
    residual: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    clamping: Quantity | None = None

    def to_dict(self) -> dict[str, Any]:
        out = super().to_dict()
        clamping = out.pop("clamping")  # the last field; the document names it clamping_ok
        if clamping is not None:
            out["clamping_ok"] = clamping
        return out


@dataclass(frozen=True)
class RiskResult(Record):
    """Everything ``evaluate`` found. ``standards``: ({id, edition, unverified_values}, ...);
    ``safety_functions``: the rated safety functions (docs/risk-and-measures.md);
    ``assumptions``: every default used ({name, title, value, unit, source, unverified, text})."""

    risks: tuple[ZoneRisk, ...]
    measures: tuple[MeasureRecord, ...]
    findings: tuple[Finding, ...]
    warnings: tuple[str, ...]
    unverified: tuple[str, ...]
    standards: tuple[MappingProxyType, ...] = field(default_factory=tuple)
    safety_functions: tuple[MappingProxyType, ...] = field(default_factory=tuple)
    assumptions: tuple[MappingProxyType, ...] = field(default_factory=tuple)


def estimate(
    method: str, elements: RiskElements, options: Options = _DEFAULT_OPTIONS
) -> SchemeResult:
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


@dataclass(frozen=True)
class _PflLimits:
    """Speed limits of one zone: ``quantities`` per region (transient or clamping),
    ``speed`` the lowest admissible (m/s, None if none), ``admissible`` (no head/face),
    ``area`` (cm²) and its source."""

    quantities: tuple[Quantity, ...]
    speed: float | None
    admissible: bool
    area: float
    area_source: str


def _pfl_limits(zone, robot, options) -> _PflLimits:
    if options.contact_area_cm2 is not None:
        area, src = float(options.contact_area_cm2), "contact area (assessment option)"
    else:
        area = contact_area_cm2(robot.tool_edges)
        src = f"default for a {robot.tool_edges} tool: {DEFAULTS['contact_area_cm2'].source}"
    fn = clamping_speed if zone.type == "crushing" else pfl_speed
    qs = tuple(fn(r, robot.effective_mass, area, area_source=src) for r in zone.body_regions)
    allowed = [q.value for q in qs if q.value is not None]
    admissible = not (set(zone.body_regions) & NO_CONTACT_REGIONS)
    return _PflLimits(qs, min(allowed) if allowed else None, admissible, area, src)


def _clamping(zone, robot, lim: _PflLimits, speed: float) -> Quantity | None:
    if zone.type != "crushing" or not zone.body_regions:
        return None
    return clamping_check(
        zone.body_regions,
        robot.max_force,
        tcp_speed=speed,
        effective_mass=robot.effective_mass,
        contact_area_cm2=lim.area,
        area_source=lim.area_source,
    )


def _measure(kind, mid, cell, zone, options, lim: _PflLimits, speed_after: float, warnings):
    robot = cell.robot(zone.robot)
    edition = cell.iso13855_edition
    if kind == "ssm":
        sc = scanner_for(cell.devices, zone.robot)
        fd = protective_field_depth(robot, sc, options, edition)
        pf = ssm_field(cell, zone, robot, fd)
        params = {
            "field_depth_m": fd.depth_m,
            "governs": fd.governs,
            "protective_field": pf.outline,
            "times_s": dict(fd.times),
            "T_iso13855_s": sum(fd.times.values()),  # sensor response + robot reaction + stop
            "edition": edition,
            "scanner": fd.scanner,
            "defaults_used": list(fd.defaults_used),
            "footprint": pf.footprint,
        }
        if fd.noncompliant:
            params["noncompliant"] = fd.noncompliant
        if sc is not None and len(sc.field) >= 3:
            params["installed_field_check"] = _installed_field_check(sc, pf.required)
        params.update(pf.parameters)
        if pf.warning:
            warnings.append(f"measure {mid}: {pf.warning}")
        return MeasureRecord(
            mid,
            kind,
            zone.id,
            MappingProxyType(params),
            (fd.S, fd.S_p),
            f"ISO 13855:{edition}; ISO/TS 15066:2016",
        )
    if kind in ("pfl", "reduced_speed"):
        qs = lim.quantities
        clamp = _clamping(zone, robot, lim, speed_after)
        if clamp is not None:
            qs = qs + (clamp,)
        params = {
            "speed_limit_m_s": lim.speed,
            "limit_kind": "quasi-static clamping" if zone.type == "crushing" else "transient",
            "tcp_speed_m_s": robot.tcp_speed,
            "regions": list(zone.body_regions),
            "contact_area_cm2": lim.area,
            "contact_area_source": lim.area_source,
            "governs": {
                q.name: ("pressure" if q.notes and q.notes[0].startswith("pressure") else "force")
                for q in lim.quantities
                if q.value is not None
            },
            "admissible": lim.admissible,
        }
        if not lim.admissible:
            params["not_admissible"] = NOT_ADMISSIBLE
        if kind == "reduced_speed":
            params["reduced_speed_m_s"] = (
                None if lim.speed is None else min(lim.speed, robot.tcp_speed)
            )
        return MeasureRecord(mid, kind, zone.id, MappingProxyType(params), qs, "ISO/TS 15066:2016")
    if kind == "guard":
        q = reach_over_distance(1400.0)
        params = {
            "fence_height_mm": 1400.0,
            "distance_mm": q.value,
            "openings": "ISO 13857 Table 4 (see cara.measures.guards.opening_safety_distance)",
            "independent_of_control_system": "a fixed guard is; a movable guard's interlock "
            "is a safety function (listed in safety_functions)",
        }
        return MeasureRecord(mid, kind, zone.id, MappingProxyType(params), (q,), "ISO 13857:2019")
    if kind == "axis_limits":
        params = {
            "robot": zone.robot,
            "exclude_zone": zone.id,
            "joints": list(zone.joints),
            "status": "proposed: the axis-limit step (cara.axis_limits) finds base-joint "
            "limits and re-runs the reach with them",
        }
        return MeasureRecord(mid, kind, zone.id, MappingProxyType(params), (), "ISO 10218-1:2011")
    raise ValueError(f"unknown measure kind {kind!r}")


def _installed_field_check(sc, need) -> dict:
    """How much of the required protective field ``need`` (shapely) the installed scanner's
    field covers."""
    from shapely.geometry import Polygon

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


def _rules(options: Options) -> RuleSet:
    rs = builtin_rules()
    for p in options.rule_files:
        rs = rs + load_rules(p)
    return rs


def _after(cell, zone, rules, kinds, speed, options, warnings, exposed):
    """Findings and scheme result with the measures applied. The ISO 13849-1:2023 one-level
    reduction counts only a probability lowered by measures independent of the control system
    (Annex A); a safety function cannot lower its own PLr."""
    rec = zone_record(cell, zone, measures=tuple(kinds) or ("none",), tcp_speed=speed)
    f_after = rules.evaluate(rec)
    elements = _elements(f_after, rec, warnings, exposed)
    ind = tuple(k for k in kinds if k in INDEPENDENT_MEASURES)
    rec_ind = zone_record(cell, zone, measures=ind or ("none",))
    prob_ind = _elements(rules.evaluate(rec_ind), rec_ind, [], exposed).probability
    allow = prob_ind in _LOW_PROBABILITY
    opts = dataclasses.replace(
        options, low_probability_downgrade=options.low_probability_downgrade and allow
    )
    after = estimate(cell.method, elements, opts)
    ctrl = [k for k in kinds if k in SAFETY_FUNCTIONS]
    if (
        cell.method == "iso13849"
        and options.low_probability_downgrade
        and not allow
        and elements.probability in _LOW_PROBABILITY
    ):
        after = dataclasses.replace(
            after,
            justification=after.justification
            + (
                f"no ISO 13849-1:2023 Annex A one-level PLr reduction: the probability "
                f"{elements.probability} rests on control-system measures ({', '.join(ctrl)}), "
                "which are safety functions rated by this hazard's PLr; only measures "
                "independent of the control system (guards, inherently safe design) count",
            ),
        )
    return rec, f_after, elements, after


def residual_statement(zone_id, kinds, mids, before, after, attention, exposed, sf_ids) -> dict:
    """The ISO 12100:2010 residual-risk statement of hazard zone ``zone_id`` after all its
    measures (``mids``, of ``kinds``) with what is still open (``attention``)."""
    independent = [m for m, k in zip(mids, kinds, strict=True) if k in INDEPENDENT_MEASURES]
    if not exposed:
        text = (
            f"After the guard(s) {', '.join(independent)} nobody can reach zone {zone_id} in "
            "operation; residual risk: access for rare tasks (setting, maintenance) through "
            "the guard, to be covered by its interlock and by safe working procedures "
            "(information for use, ISO 12100 6.4)"
        )
    else:
        text = (
            f"After the measures the estimated risk of zone {zone_id} is {after.level} "
            f"({after.standard}; before: {before.level})"
        )
        if sf_ids:
            text += (
                f", valid only if the safety functions {', '.join(sf_ids)} achieve their PLr "
                "(PL verification per ISO 13849-1 clause 4.5 / 6)"
            )
        if attention:
            text += "; still open: " + "; ".join(attention)
        else:
            text += "; remaining: information for use and training (ISO 12100 6.4)"
    return {
        "text": text,
        "level": after.level,
        "conditions": list(sf_ids),
        "independent_measures": independent,
        "standard": "ISO 12100:2010",
        "clause": "5.6 (risk evaluation), 6.1 (three-step method), 6.4 (information for use)",
    }


def _sf_id(robot: str, kind: str) -> str:
    return f"SF-{robot}-{kind}"


def _safety_functions(cell, zone_data, options) -> tuple[MappingProxyType, ...]:
    """Group the control-system measures per robot and kind; PLr = the highest before-PLr
    (ISO 13849-1 risk graph, no reduction) of the zones they protect."""
    from cara.risk.iso13849 import PL_LEVELS

    groups: dict[tuple[str, str], dict] = {}
    for zone, kinds, mids, elements, before in zone_data:
        plr = estimate(
            "iso13849",
            elements,
            dataclasses.replace(options, low_probability_downgrade=False),
        ).fields["graph_plr"]
        for kind, mid in zip(kinds, mids, strict=True):
            sf_kind = "guard_interlock" if kind == "guard" else kind
            if sf_kind not in SAFETY_FUNCTIONS:
                continue
            g = groups.setdefault(
                (zone.robot, sf_kind),
                {"measure_ids": [], "plr_by_zone": {}, "required_by_zone": {}},
            )
            g["measure_ids"].append(mid)
            g["plr_by_zone"][zone.id] = plr
            g["required_by_zone"][zone.id] = (before.rank, before.level)
    out = []
    std = f"ISO 13849-1:{options.iso13849_edition}"
    for (robot, kind), g in groups.items():
        plr = max(g["plr_by_zone"].values(), key=PL_LEVELS.index)
        req = max(g["required_by_zone"].values())[1]
        sc = scanner_for(cell.devices, robot) if kind == "ssm" else None
        entry = {
            "id": _sf_id(robot, kind),
            "measure": kind,
            "measure_ids": g["measure_ids"],
            "robot": robot,
            "function": SAFETY_FUNCTIONS[kind],
            "hazard_zones": list(g["plr_by_zone"]),
            "plr": plr,
            "plr_by_zone": dict(g["plr_by_zone"]),
            "required": {"scheme": cell.method, "level": plr if cell.method == "iso13849" else req},
            "standard": std,
            "clause": "4.3, Annex A (PLr from the risk graph of the hazard the function "
            "protects against; a safety function cannot lower its own PLr)",
            "devices": [sc.id] if sc is not None else [],
            "verification": {"status": "not verified", "pl": None, "meets_plr": None},
        }
        if kind == "guard_interlock":
            entry["applies_if"] = "the guard has a movable part (door); a fixed guard needs none"
        out.append(MappingProxyType(entry))
    return tuple(out)


def _assumption(name: str, value, text: str | None = None) -> MappingProxyType:
    d = DEFAULTS[name]
    shown = f"{value:g} {d.unit}" if isinstance(value, (int, float)) else str(value)
    return MappingProxyType(
        {
            "name": name,
            "title": d.title,
            "value": value,
            "unit": d.unit,
            "source": d.source,
            "unverified": d.unverified,
            "text": text or f"{d.title}: {shown} (cara default)",
        }
    )


def evaluate(cell_facts: CellFacts, zone_facts, options: Options = _DEFAULT_OPTIONS) -> RiskResult:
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
    zone_data, used_defaults, areas_used = [], {}, {}
    pending = []
    for zone in zone_facts:
        if not isinstance(zone, ZoneFacts):
            raise TypeError(f"zone facts must be ZoneFacts; found {type(zone).__name__}")
        robot = cell_facts.robot(zone.robot)
        record = zone_record(cell_facts, zone)
        if record["exposure_is_default"]:
            warnings.append(
                f"zone {zone.id}: exposure unknown (areas {list(zone.areas)}); continuous "
                f"presence assumed ({record['per_hour']:g}/h, {record['duration_s']:g} s)"
            )
            used_defaults["undeclared_exposure"] = (
                f"{record['per_hour']:g}/h, {record['duration_s']:g} s"
            )
        f_before = rules.evaluate(record)
        findings.extend(f_before)
        el_before = _elements(f_before, record, warnings, True)
        before = estimate(cell_facts.method, el_before, options)
        recommended = {k for f in f_before for k in f.recommend}
        kinds = _choose(recommended)
        lim = _pfl_limits(zone, robot, options)
        speed = None
        if "reduced_speed" in kinds and lim.speed is not None:
            speed = min(lim.speed, record["tcp_speed"])
        speed_after = record["tcp_speed"] if speed is None else speed
        mids = []
        for kind in kinds:
            mid = f"{zone.id}.{kind}"
            m = _measure(kind, mid, cell_facts, zone, options, lim, speed_after, warnings)
            measures.append(m)
            mids.append(mid)
            unverified.update(
                f"{mid}: {q.name} ({q.standard})" for q in m.quantities if q.unverified
            )
            if kind == "ssm":
                v_h = m.quantities[1].input("v_h").value  # (S, S_p): from the standards table
                for n in m.parameters["defaults_used"]:
                    used_defaults[n] = v_h if n == "human_speed_m_s" else getattr(options, n)
            if kind in ("pfl", "reduced_speed") and options.contact_area_cm2 is None:
                areas_used[robot.id] = f"{lim.area:g} cm² for {robot.id} ({robot.tool_edges} tool)"
        exposed = "guard" not in kinds
        rec_after, f_after, _, after = _after(
            cell_facts, zone, rules, kinds, speed, options, warnings, exposed
        )
        seen = {f.rule for f in f_before}
        findings.extend(f for f in f_after if f.sets or f.rule not in seen)
        clamp = _clamping(zone, robot, lim, speed_after)
        attention = []
        if rec_after["head_face_exposed"] and exposed:
            attention.append(HEAD_FACE_ATTENTION)
        if clamp is not None and clamp.value != 1.0 and exposed:
            attention.append(
                "clamping not within ISO/TS 15066 Table A.2 (clamping_ok "
                f"{'0' if clamp.value == 0.0 else 'not demonstrable'}): {'; '.join(clamp.notes)}"
            )
        if after.rank >= before.rank and exposed:
            attention.append("measures did not lower the estimated risk")
        unverified.update(before.unverified + after.unverified)
        zone_data.append((zone, kinds, mids, el_before, before))
        pending.append((zone, before, tuple(mids), after, tuple(attention), exposed, kinds, clamp))
    safety_functions = _safety_functions(cell_facts, zone_data, options)
    for zone, before, mids, after, attention, exposed, kinds, clamp in pending:
        sf_ids = [sf["id"] for sf in safety_functions if zone.id in sf["hazard_zones"]]
        res = residual_statement(zone.id, kinds, mids, before, after, attention, exposed, sf_ids)
        risks.append(
            ZoneRisk(zone.id, before, mids, after, attention, MappingProxyType(res), clamp)
        )
    if areas_used:
        used_defaults["contact_area_cm2"] = "; ".join(areas_used.values())
    assumptions = tuple(_assumption(n, v) for n, v in used_defaults.items())
    for dd in installed_device_distances(cell_facts, tuple(zone_facts), options.robot_reaction_s):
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
        safety_functions,
        assumptions,
    )
