"""The one place that chains the assessment steps.

``assess(layout)``: layout → robots → grid → reach volumes → human access → hazard zones →
facts → rules, risk and measures → the assessment document (``assessment.json``) and the voxel
grids (``zones.npz``). ``write_outputs`` renders ``report.html`` and writes the three files
as one set, only after everything was computed (a failed or killed run leaves an earlier
report untouched). This module computes no geometry or risk itself: it converts between the
modules' types and assembles the document.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cara import __version__
from cara.errors import ConfigError

__all__ = [
    "Assessment",
    "assess",
    "write_outputs",
    "residual_at_or_above",
    "fail_on_rank",
    "RISK_KEYS",
]

#: The level field of each risk scheme in ``risks[].before/after``.
RISK_KEYS = {"iso13849": "plr", "iec62061": "sil", "hrn": "band"}

#: Directions (cell frame) in which the effective mass at the TCP is evaluated.
_DIRECTIONS = np.array(
    [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1]],
    dtype=float,
)


@dataclass(frozen=True)
class Assessment:
    """A complete assessment.

    loaded : the LoadedLayout; spec : the GridSpec every grid lives on; robots {id: RobotModel};
    reaches {id: ReachVolume}; access : AccessVolume; zones : tuple of HazardZone;
    risk : RiskResult; document : the JSON-able assessment document (``assessment.json``).
    """

    loaded: object
    spec: object
    robots: Mapping
    reaches: Mapping
    access: object
    zones: tuple
    risk: object
    document: dict

    @property
    def method(self) -> str:
        return self.document["assessment"]["method"]

    @property
    def risk_key(self) -> str:
        return RISK_KEYS[self.method]

    def to_dict(self) -> dict:
        return self.document

    def grids(self) -> dict[str, np.ndarray]:
        """The arrays of ``zones.npz``: ``<robot>_reach``, ``<zone id>``, ``origin``, ``voxel_size``."""
        out: dict[str, np.ndarray] = {}
        for rid, rv in self.reaches.items():
            out[f"{rid}_reach"] = rv.grid.occupancy
        for z in self.zones:
            out[z.id] = z.grid.occupancy
        out["origin"] = np.asarray(self.spec.origin, dtype=float)
        out["voxel_size"] = np.asarray(self.spec.voxel_size, dtype=float)
        return out


class _NoProgress:
    @contextlib.contextmanager
    def step(self, name: str):
        yield


def assess(
    layout, *, resolution: float | None = None, progress=None, max_memory: int | None = None
) -> Assessment:
    """Assess a cell layout (a path, a ``LoadedLayout`` or a :class:`cara.preflight.Prepared`).

    resolution : voxel edge (m), overrides ``assessment.resolution``.
    progress : an object with a ``step(name)`` context manager (``cara.terminal.Progress``).
    max_memory : refuse grids estimated above this many bytes (default: a share of the
        machine's memory, :func:`cara.preflight.default_memory_limit`).
    Raises a :class:`cara.errors.CaraError` for bad input; every check that needs no geometry
    runs first, in :func:`cara.preflight.prepare` (the same checks as ``cara check``).
    """
    from cara.access import accessible_volume, fixed_objects_grid, scene_from_layout
    from cara.geometry.reach import ReachCache, reach_volume
    from cara.hazards import hazard_zones
    from cara.measures import Options, evaluate
    from cara.preflight import Prepared, prepare

    progress = progress or _NoProgress()
    with progress.step("loading layout"):
        if not isinstance(layout, Prepared):
            layout = prepare(layout, resolution=resolution, max_memory=max_memory)
        loaded, res, spec = layout.loaded, layout.resolution, layout.spec
        lay = loaded.layout
        robots = dict(layout.robots)
        scene = scene_from_layout(loaded)
        solids = cell_solids(lay, scene, spec)
        reach_kw = {"solids": solids, "joint_cells": _joint_cells(lay)}
    reaches = {}
    reach_cache = ReachCache()  # joint sweeps reused by the axis-limit re-runs
    for rid, robot in robots.items():
        with progress.step(f"reach volume of {rid}"):
            reaches[rid] = reach_volume(robot, spec, cache=reach_cache, **reach_kw)
    with progress.step("human-accessible volume"):
        access = accessible_volume(loaded, spec)
    with progress.step("hazard zones"):
        fixed = fixed_objects_grid(scene, spec)
        zones = hazard_zones(
            loaded, list(robots), {k: v.grid for k, v in reaches.items()}, access, spec, fixed
        )
    with progress.step("risk estimation and measures"):
        cell_facts, robot_notes = _cell_facts(lay, robots, reaches, access)
        zone_facts = tuple(_zone_facts(z, robots[z.robot]) for z in zones)
        rule_files = tuple(Path(p) for p in (getattr(lay.assessment, "rules", None) or ()))
        # ISO 13849-1:2023 (current edition); its one-PL downgrade for a low probability of
        # occurrence applies only where the rules lower the probability (after measures).
        options = Options(
            rule_files=rule_files, iso13849_edition="2023", low_probability_downgrade=True
        )
        risk = evaluate(cell_facts, zone_facts, options)
    axis_checks = {}
    if any(m.kind == "axis_limits" for m in risk.measures):
        with progress.step("axis limits: re-running the reach geometry"):
            axis_checks = _check_axis_limits(
                loaded, spec, robots, reaches, zones, risk, reach_cache, reach_kw
            )
    document = _document(loaded, res, spec, robots, reaches, access, zones, risk, robot_notes)
    _apply_axis_checks(document, axis_checks)
    _apply_protective_fields(document, lay, zones, access)
    from cara.signoff import document_section, record_unverified, verify_safety_functions

    document["safety_functions"] = _jsonable(verify_safety_functions(lay, document))
    record_unverified(document, document["safety_functions"])
    document["document"] = _jsonable(document_section(loaded, document))
    return Assessment(loaded, spec, robots, reaches, access, tuple(zones), risk, document)


# --------------------------------------------------------------------------- grid


def _above_floor(spec):
    """The grid cut at the floor (z = 0): nothing is below it, neither people nor the robot
    (the floor is solid), so voxels below it would only cost time."""
    from cara.geometry.grid import GridSpec

    k0 = int(round(-spec.origin[2] / spec.voxel_size))
    if k0 <= 0:
        return spec
    nz = max(spec.shape[2] - k0, 1)
    return GridSpec(
        (spec.origin[0], spec.origin[1], spec.origin[2] + k0 * spec.voxel_size),
        spec.voxel_size,
        (spec.shape[0], spec.shape[1], nz),
    )


def cell_solids(lay, scene, spec):
    """The fixed solids the robots cannot penetrate (``cara.geometry.solids.CellSolids``:
    closed box objects and the floor under the grid), or None when the layout's
    ``assessment.reach_collisions`` is 'none' (the free-space reach)."""
    from cara.geometry.solids import solids_from_obstacles

    if lay.assessment.reach_collisions == "none":
        return None
    lo, hi = spec.origin_array[:2], spec.upper[:2]
    return solids_from_obstacles(scene.obstacles, lo, hi, lay.assessment.contact_tolerance)


def _joint_cells(lay):
    """The joint-space cell options when ``assessment.reach_collisions`` is 'joint_cells'."""
    from cara.geometry.configspace import CollisionOptions

    return CollisionOptions() if lay.assessment.reach_collisions == "joint_cells" else None


def _clipped_above_floor(robot, spec) -> bool:
    """Whether the robot's conservative reach box leaves the grid anywhere but below the floor."""
    from cara.geometry.reach import reach_bounds

    lo, hi = reach_bounds(robot)
    up = spec.upper
    org = spec.origin_array
    return bool(np.any(lo[:2] < org[:2] - 1e-9) or np.any(hi > up + 1e-9))


# --------------------------------------------------------------------------- facts


def _load_robot(loaded, i, spec_r):
    """The layout's robot; without a layout ``payload`` the model's rated payload (its worst
    case) is carried, so the effective mass and the PFL speeds are on the safe side."""
    from cara.robots import load_robot

    robot = load_robot(spec_r, loaded.root, file=loaded.path, key_path=f"robots[{i}]")
    rated = _fig(robot, "payload")
    if spec_r.payload is None and rated is not None and float(rated.value) > 0:
        spec_r = spec_r.model_copy(update={"payload": float(rated.value)})
        robot = load_robot(spec_r, loaded.root, file=loaded.path, key_path=f"robots[{i}]")
    return robot


def _fig(robot, name: str):
    ds = getattr(robot, "datasheet", None)
    return getattr(ds, name, None) if ds is not None else None


def _effective_mass(robot, seed: int = 0, n: int = 64) -> tuple[float, dict]:
    """Worst effective mass at the TCP (kg) over ``n`` seeded configurations within the limits
    and the directions of ``_DIRECTIONS``; capped at the moving mass plus tool and payload
    (near a singularity the effective mass in the blocked direction grows without bound: such
    a contact is quasi-static against the structure, which the clamping check covers); the
    moving mass holds tool and payload once.

    Per configuration one Jacobian and one mass matrix give the TCP's inverse Cartesian inertia
    Λ⁻¹ = J_v M⁻¹ J_vᵀ (3, 3); m_u = 1 / (uᵀ Λ⁻¹ u) for every direction at once (the same
    quantity as ``robot.effective_mass(q, u)``, same samples, so the same worst case)."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(robot.lower), np.asarray(robot.upper)
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    # moving_mass already holds the tool and the payload (the model carries them as a point
    # mass at the TCP): adding them again would count them twice
    cap = float(robot.moving_mass)
    units = _DIRECTIONS / np.linalg.norm(_DIRECTIONS, axis=1, keepdims=True)  # (8, 3)
    worst = 0.0
    for _ in range(n):
        q = lo + (hi - lo) * rng.random(len(lo))
        try:
            jv = np.asarray(robot.jacobian(q), dtype=float)[:3]  # (3, nq)
            lam_inv = jv @ np.linalg.solve(np.asarray(robot.mass_matrix(q), dtype=float), jv.T)
        except (np.linalg.LinAlgError, ValueError):
            continue
        inv = np.einsum("di,ij,dj->d", units, lam_inv, units)  # (8,) 1/kg
        with np.errstate(divide="ignore"):
            m = np.where(inv > 1e-12, 1.0 / inv, np.inf)
        m = m[np.isfinite(m)]
        if len(m):
            worst = max(worst, float(np.minimum(m, cap).max()))
    worst = worst if worst > 0 else cap
    return worst, {
        "value": round(worst, 3),
        "unit": "kg",
        "source": f"max over {n} seeded configurations × {len(_DIRECTIONS)} directions of "
        "1/(uᵀ J_v M⁻¹ J_vᵀ u) at the TCP (tool and payload included once, as a point mass "
        f"at the TCP), capped at the moving mass (tool and payload included) = {cap:.2f} kg",
    }


def _tcp_speed(spec_r, robot, defaults: list[str]) -> tuple[float, str]:
    """The TCP speed (m/s) for the assessment and, when the layout gives none, the warning.
    Without ``tcp_speed`` the highest of the model's proven speed bound (joint speed limits ×
    lever arms) and the datasheet maximum is used: a typical tool speed is no bound."""
    if spec_r.tcp_speed is not None:
        return float(spec_r.tcp_speed), ""
    fig = _fig(robot, "max_tcp_speed")
    bound = robot.tcp_speed_bound() if hasattr(robot, "tcp_speed_bound") else None
    cands = {}
    if bound is not None and math.isfinite(bound) and bound > 0:
        cands["the model's speed bound from its joint speed limits"] = float(bound)
    if fig is not None:
        cands[f"the datasheet figure ({fig.source})"] = float(fig.value)
    if not cands:
        raise ConfigError(
            f"robot {spec_r.id}: no tcp_speed given and the model has no speed bound or datasheet figure",
            key_path=f"robots[{spec_r.id}].tcp_speed",
            expected="tcp_speed in the layout (m/s, the safety-rated limited speed)",
        )
    src, v = max(cands.items(), key=lambda kv: kv[1])
    defaults.append("tcp_speed")
    return v, (
        f"robot {spec_r.id}: no tcp_speed in the layout: {v:.3g} m/s used, {src}; enter the "
        "safety-rated limited TCP speed (robots[].tcp_speed), the distances and speed limits "
        "depend on it"
    )


def _undeclared_area(access):
    """AreaFacts of the accessible floor outside the declared areas (None if there is none):
    exposure unknown, so the rules see continuous presence (``WORST_EXPOSURE``), one person."""
    from cara.rules.facts import AreaFacts

    aid = getattr(access, "undeclared", None)
    if aid is None:
        return None
    return AreaFacts(
        id=aid,
        per_hour=None,
        duration_s=None,
        persons=1,
        activity="undeclared accessible floor (exposure unknown: continuous presence assumed)",
    )


def _cell_facts(lay, robots, reaches, access=None):
    from cara.rules.facts import AreaFacts, CellFacts, DeviceFacts, RobotFacts

    rfs, notes = [], {}
    for spec_r in lay.robots:
        robot = robots[spec_r.id]
        defaults = []

        def pick(value, figure_name, label, _defaults=defaults, robot=robot, spec_r=spec_r):
            if value is not None:
                return float(value)
            fig = _fig(robot, figure_name)
            if fig is None:
                raise ConfigError(
                    f"robot {spec_r.id}: no {label} given and the model has no default",
                    key_path=f"robots[{spec_r.id}].{label}",
                    expected=f"{label} in the layout",
                )
            _defaults.append(label)
            return float(fig.value)

        stopping = spec_r.stopping
        tcp_speed, speed_note = _tcp_speed(spec_r, robot, defaults)
        stop_t = pick(getattr(stopping, "time", None), "stop_time", "stopping.time")
        stop_d = pick(getattr(stopping, "distance", None), "stop_distance", "stopping.distance")
        if spec_r.payload is None:
            defaults.append("payload")
        tool = spec_r.tool
        m_eff, m_eff_record = _effective_mass(robot)
        lo, hi = reaches[spec_r.id].grid.bounds() or [[0, 0, 0], [0, 0, 0]]
        base_xy = tuple(float(v) for v in np.asarray(robot.base)[:2, 3])
        reach_r = max(
            abs(lo[0] - base_xy[0]),
            abs(hi[0] - base_xy[0]),
            abs(lo[1] - base_xy[1]),
            abs(hi[1] - base_xy[1]),
        )
        rfs.append(
            RobotFacts(
                id=spec_r.id,
                tcp_speed=tcp_speed,
                stopping_time=stop_t,
                stopping_distance=stop_d,
                payload=float(robot.payload),
                tool_edges=getattr(tool, "edges", None) or "pointed",
                tool_mass=float(getattr(tool, "mass", None) or 0.0),
                effective_mass=m_eff,
                moving_mass=float(robot.moving_mass),
                reach_radius=float(reach_r),
                base_xy=base_xy,
                joint_limits=tuple(
                    (n, float(a), float(b))
                    for n, a, b in zip(robot.joint_names, robot.lower, robot.upper, strict=True)
                ),
                max_force=None if spec_r.max_force is None else float(spec_r.max_force),
                stopping_is_default=any(d.startswith("stopping") for d in defaults),
                defaults_used=tuple(defaults),
            )
        )
        notes[spec_r.id] = {
            "defaults_used": defaults,
            "effective_mass": m_eff_record,
            "tcp_speed": tcp_speed,
            "tcp_speed_note": speed_note,
            "stopping": (stop_t, stop_d),
        }
    areas = []
    ha = lay.human_access
    for a in ha.areas if ha is not None and ha.areas else ():
        ex = a.exposure
        areas.append(
            AreaFacts(
                id=a.id,
                per_hour=getattr(ex, "per_hour", None),
                duration_s=getattr(ex, "duration_s", None),
                persons=int(a.persons or 1),
                polygon=tuple(tuple(map(float, p)) for p in a.polygon),
                activity=a.activity or "",
            )
        )
    undeclared = _undeclared_area(access)
    if undeclared is not None:
        areas.append(undeclared)
    devices = []
    for d in lay.safety_devices or ():
        devices.append(
            DeviceFacts(
                id=d.id,
                kind=d.kind,
                response_time=d.response_time,
                detection_capability=d.detection_capability,
                approach=d.approach,
                # the scan plane's height H above the floor: the device's height, else its
                # mounting z (cell frame, floor at z = 0)
                height=d.height
                if d.height is not None or d.pose is None
                else max(0.0, float(d.pose.xyz[2])),
                heights=tuple(d.heights) if d.heights is not None else None,
                robots=tuple(d.robots or ()),
                field=tuple(tuple(map(float, p)) for p in (d.field or ())),
            )
        )
    cell = CellFacts(
        robots=tuple(rfs),
        areas=tuple(areas),
        devices=tuple(devices),
        floor=tuple(tuple(map(float, p)) for p in lay.cell.floor),
        method=lay.assessment.method,
        iso13855_edition=str(lay.assessment.iso13855_edition),
    )
    return cell, notes


def footprint_polygon(grid) -> list[list[float]]:
    """Floor footprint of a voxel grid as one polygon exterior (the convex hull of the occupied
    columns, a superset), (n, 2) metres, cell frame. Only each x row's first and last occupied
    column can be a hull vertex, so the hull is taken over their cell corners."""
    from shapely.geometry import MultiPoint

    cols = grid.occupancy.any(axis=2)
    rows = np.flatnonzero(cols.any(axis=1))
    if len(rows) == 0:
        return []
    first = cols[rows].argmax(axis=1)
    last = cols.shape[1] - 1 - cols[rows, ::-1].argmax(axis=1)
    ends = np.concatenate([np.stack([rows, first], 1), np.stack([rows, last], 1)])
    s = grid.spec.voxel_size
    o = grid.spec.origin_array[:2]
    corners = np.concatenate([ends, ends + [1, 0], ends + [0, 1], ends + [1, 1]]) * s + o
    hull = MultiPoint([tuple(p) for p in corners]).convex_hull
    if hull.geom_type != "Polygon":
        hull = hull.buffer(s / 2)
    return [[float(x), float(y)] for x, y in list(hull.exterior.coords)[:-1]]


def _zone_facts(zone, robot):
    from cara.rules.facts import ZoneFacts

    b = zone.bounds
    return ZoneFacts(
        id=zone.id,
        robot=zone.robot,
        type=zone.type,
        body_regions=tuple(zone.body_regions),
        areas=tuple(zone.areas),
        volume_m3=float(zone.volume_m3),
        bounds=(tuple(b[0]), tuple(b[1])) if b else None,
        clamping_objects=tuple(zone.clamping_objects),
        min_gap_m=zone.min_gap_m,
        nearest_approach_m=float(zone.nearest_approach_m),
        height_range_m=tuple(zone.height_range_m),
        footprint=tuple(tuple(p) for p in footprint_polygon(zone.grid)),
        joints=tuple(robot.joint_names),
    )


# --------------------------------------------------------------------------- axis limits


def _check_axis_limits(
    loaded, spec, robots, reaches, zones, risk, reach_cache=None, reach_kw=None
) -> dict:
    """{measure id: AxisLimitCheck | None} for every proposed axis-limit measure."""
    from cara.axis_limits import find_base_axis_limits
    from cara.geometry.reach import reach_volume

    lay = loaded.layout
    specs = {r.id: (i, r) for i, r in enumerate(lay.robots)}
    by_zone = {z.id: z for z in zones}
    cache: dict = {}

    def reload_for(rid):
        i, spec_r = specs[rid]

        def reload(limits_rad):
            key = (
                rid,
                tuple(sorted((k, round(a, 9), round(b, 9)) for k, (a, b) in limits_rad.items())),
            )
            if key not in cache:
                jl = dict(spec_r.joint_limits or {})
                jl.update(
                    {k: (math.degrees(a), math.degrees(b)) for k, (a, b) in limits_rad.items()}
                )
                cache[key] = _load_robot(loaded, i, spec_r.model_copy(update={"joint_limits": jl}))
            return cache[key]

        return reload

    grids: dict = {}

    def reach_fn_for(rid):
        def reach_fn(robot):
            # narrowed limits: a subset of the full reach (within=), sweeps shared (cache=)
            if id(robot) not in grids:
                grids[id(robot)] = reach_volume(
                    robot, spec, within=reaches[rid].grid, cache=reach_cache, **(reach_kw or {})
                ).grid
            return grids[id(robot)]

        return reach_fn

    out = {}
    for m in risk.measures:
        if m.kind != "axis_limits" or m.hazard_zone not in by_zone:
            continue
        zone = by_zone[m.hazard_zone]
        tasks = [
            (t.id, t.region.box.xyz)
            for t in lay.tasks
            if t.robot == zone.robot and getattr(t.region, "box", None) is not None
        ]
        out[m.id] = find_base_axis_limits(
            robots[zone.robot],
            zone.grid,
            reaches[zone.robot].grid,
            reload_for(zone.robot),
            reach_fn_for(zone.robot),
            tasks,
            zone_id=zone.id,
        )
    return out


def _apply_axis_checks(document: dict, checks: dict) -> None:
    """Record the geometric confirmation in each axis-limit measure and its risk's attention."""
    confirmed_zones = {}
    for m in document.get("measures", []):
        if m["id"] not in checks:
            continue
        check = checks[m["id"]]
        params = m.setdefault("parameters", {})
        if check is None:
            params["status"] = "not applicable: the robot has no revolute base joint"
            continue
        params["geometry_check"] = _jsonable(check.to_dict())
        params["status"] = check.note
        confirmed_zones[m["hazard_zone"]] = check
    for r in document.get("risks", []):
        check = confirmed_zones.get(r["hazard_zone"])
        if check is None:
            continue
        att = [a for a in r.get("attention", []) if "confirm the axis limits" not in a]
        if check.confirmed:
            lim = f"[{math.degrees(check.lower):.1f}°, {math.degrees(check.upper):.1f}°]"
            lost = [t for t, ok in check.tasks_reachable.items() if not ok]
            att.append(
                f"axis limits {check.joint} {lim} confirmed by re-running the reach: the zone is "
                "excluded" + (f"; but task(s) {', '.join(lost)} become unreachable" if lost else "")
            )
        else:
            att.append(f"axis limits cannot remove this zone: {check.note}")
        r["attention"] = att


# --------------------------------------------------------------------------- protective fields


def _separation_distance(measure: dict) -> float | None:
    """D (m) an SSM measure's field is grown by: its ``field_depth_m`` (cara.measures) or, without
    it, its S_p quantity; the larger where both are given. None when it has neither."""
    vals = [q["value"] for q in measure.get("quantities", []) if q.get("name") == "S_p"]
    depth = (measure.get("parameters") or {}).get("field_depth_m")
    if depth is not None:
        vals.append(depth)
    vals = [float(v) for v in vals if v is not None and math.isfinite(float(v))]
    return max(vals) if vals else None


def _apply_protective_fields(document: dict, lay, zones, access) -> None:
    """Replace each SSM measure's field by the geometric one of :mod:`cara.hazards.field`:
    the zone's floor footprint grown by the separation distance, clipped to the floor people
    can reach, with its feasibility; in the scanner's frame too when one with a pose acts on
    the robot. ``protective_field`` stays one outline (the largest part) for drawing."""
    from cara.hazards.field import protective_field, zone_footprint

    fl = getattr(access, "floor", None)
    if fl is None:
        return
    by_zone = {z.id: z for z in zones}
    scanners = [d for d in lay.safety_devices or () if d.kind == "laser_scanner"]
    for m in document.get("measures", []):
        zone = by_zone.get(m.get("hazard_zone"))
        depth = _separation_distance(m)
        if m.get("kind") != "ssm" or zone is None or depth is None:
            continue
        sc = next(
            (
                d
                for d in scanners
                if d.pose is not None and (not d.robots or zone.robot in d.robots)
            ),
            None,
        )
        scanner = None
        if sc is not None:
            z = sc.height if sc.height is not None else sc.pose.xyz[2]
            scanner = (sc.id, sc.pose.matrix(), float(z))
        g = zone.grid
        pf = protective_field(
            zone.id,
            zone_footprint(g.occupancy, g.spec.origin, g.spec.voxel_size),
            depth,
            fl,
            scanner=scanner,
        )
        params = m.setdefault("parameters", {})
        params.update(_jsonable(pf.as_dict()))
        parts = params["protective_field_cell"]
        params["protective_field"] = parts[0]["exterior"] if parts else []
        params["footprint"] = "hazard zone floor footprint, clipped to the accessible floor"
        for note in pf.notes:
            if "not feasible" in note:
                document.setdefault("warnings", []).append(f"measure {m['id']}: {note}")
    _recheck_installed_fields(document)


def _recheck_installed_fields(document: dict) -> None:
    """An installed field's coverage is compared with the geometric field (not the old one)."""
    from shapely.geometry import Polygon

    for m in document.get("measures", []):
        params = m.get("parameters") or {}
        chk = params.get("installed_field_check")
        cell = params.get("protective_field_cell")
        if not chk or cell is None:
            continue
        dev = next((d for d in document["cell"]["devices"] if d["id"] == chk["device"]), None)
        if dev is None or len(dev.get("field") or []) < 3:
            continue
        need = shapely_union(cell)
        have = Polygon(dev["field"]).buffer(0)
        share = need.intersection(have).area / need.area if need.area > 0 else 1.0
        ok = share >= 1.0 - 1e-6
        old = f"measure {m['id']}: {chk['text']}"
        document["warnings"] = [w for w in document.get("warnings", []) if w != old]
        chk["covered_share"] = round(share, 4)
        chk["sufficient"] = ok
        chk["text"] = (
            f"the installed field of {dev['id']} covers the required protective field"
            if ok
            else f"the installed field of {dev['id']} covers only {share:.0%} of the required "
            "protective field: enlarge it to the required polygon"
        )
        if not ok:
            document.setdefault("warnings", []).append(f"measure {m['id']}: {chk['text']}")


def shapely_union(parts: list[dict]):
    """The shapely (Multi)Polygon of a ``polygons_dict`` list."""
    import shapely
    from shapely.geometry import Polygon

    polys = [Polygon(p["exterior"], p["holes"]) for p in parts]
    return shapely.union_all(polys) if polys else Polygon()


# --------------------------------------------------------------------------- document


def _pose_dict(pose) -> dict:
    if pose is None:
        return {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    return {"xyz": [float(v) for v in pose.xyz], "rpy": [float(v) for v in (pose.rpy or (0, 0, 0))]}


def _object_dict(o) -> dict:
    out = {"id": o.id, "kind": o.kind}
    if o.box is not None:
        out["box"] = {
            "size": list(o.box.size),
            "xyz": list(o.box.xyz),
            "rpy": list(o.box.rpy or (0, 0, 0)),
        }
    else:
        import trimesh

        m = trimesh.load(o.mesh.file, force="mesh")
        m.apply_scale(float(o.mesh.scale or 1.0))
        from cara.layout.schema import rpy_matrix

        T = np.eye(4)
        T[:3, :3] = rpy_matrix(o.mesh.rpy or (0, 0, 0))
        T[:3, 3] = o.mesh.xyz
        m.apply_transform(T)
        out["bounds"] = [[float(v) for v in m.bounds[0]], [float(v) for v in m.bounds[1]]]
        out["mesh"] = Path(o.mesh.file).name
    return out


def _device_dict(d) -> dict:
    out = {"id": d.id, "kind": d.kind, "installed": True}
    if d.pose is not None:
        out["xyz"] = [float(v) for v in d.pose.xyz]
        out["rpy"] = [float(v) for v in (d.pose.rpy or (0, 0, 0))]
    if d.robots:
        out["robots"] = list(d.robots)
    for k in ("response_time", "detection_capability", "approach", "height", "performance_level"):
        v = getattr(d, k, None)
        if v is not None:
            out[k] = v
    if d.field:
        out["field"] = [list(map(float, p)) for p in d.field]
    return out


def _robot_dict(spec_r, robot, reach, note) -> dict:
    ds = {}
    if robot.datasheet is not None:
        for name, fig in robot.datasheet.figures().items():
            ds[name] = fig.to_dict()
    ds["effective_mass"] = note["effective_mass"]
    model = {
        "id": spec_r.model or (Path(spec_r.urdf or spec_r.mjcf).name),
        "name": getattr(robot.source, "title", None) or robot.name,
        "source": "builtin" if spec_r.model else ("urdf" if spec_r.urdf else "mjcf"),
        "datasheet": ds,
        "defaults_used": list(note["defaults_used"]),
    }
    tool = None
    if spec_r.tool is not None:
        tool = spec_r.tool.model_dump(mode="json", exclude_none=True)
    return {
        "id": spec_r.id,
        "model": model,
        "base": _pose_dict(spec_r.base),
        "tool": tool,
        "payload_kg": float(robot.payload),
        "tcp_speed": note["tcp_speed"],
        "stopping": {"time": note["stopping"][0], "distance": note["stopping"][1]},
        "joint_limits": {
            n: [math.degrees(a), math.degrees(b)]
            for n, a, b in zip(robot.joint_names, robot.lower, robot.upper, strict=True)
        },
        "reach": {
            "volume_m3": round(reach.grid.volume_m3, 6),
            "bounds": reach.grid.bounds(),
            "voxel_size_m": reach.grid.spec.voxel_size,
            "dilation_m": reach.dilation_m,
            "method": reach.method,
        },
        "approximations": list(getattr(robot, "approximations", ())),
        "warnings": list(getattr(robot, "warnings", ())),
    }


def _document(loaded, res, spec, robots, reaches, access, zones, risk, notes) -> dict:
    lay = loaded.layout
    rd = risk.to_dict()
    warnings = [str(w) for w in loaded.warnings] + [str(w) for w in rd.get("warnings", [])]
    for r in robots.values():
        warnings.extend(f"robot {r.name}: {w}" for w in getattr(r, "warnings", ()))
    for rid in reaches:
        if _clipped_above_floor(robots[rid], spec):
            warnings.append(f"robot {rid}: its reach extends beyond the assessment grid")
    warnings.extend(n["tcp_speed_note"] for n in notes.values() if n.get("tcp_speed_note"))
    for m in rd.get("measures", []):
        chk = (m.get("parameters") or {}).get("installed_field_check")
        if chk and not chk.get("sufficient", True):
            warnings.append(f"measure {m['id']}: {chk['text']}")
    assumptions = list(access.assumptions)
    assumptions.append(
        "The voxel grid starts at the floor (z = 0): the floor is solid, so neither the robot "
        "nor a person can be below it; reach below the floor is not represented."
    )
    for rid, rv in reaches.items():
        assumptions.append(
            f"Reach of {rid}: {rv.method}; proven dilation bound {rv.dilation_m * 1000:.1f} mm "
            "(over-approximates: every reachable point is inside, see docs/reach.md)."
        )
    for rid, robot in robots.items():
        assumptions.extend(f"Robot {rid}: {a}" for a in getattr(robot, "approximations", ()))
        ds = getattr(robot, "datasheet", None)
        assumptions.extend(f"Robot {rid} model: {n}" for n in (getattr(ds, "notes", ()) or ()))
    for rid, note in notes.items():
        assumptions.append(f"Effective mass of {rid} for PFL: {note['effective_mass']['source']}.")
    assumptions = [
        {"text": a, "source": "cara model", "unverified": "[unverified]" in a or "[M]" in a}
        for a in assumptions
    ]
    for rid, note in notes.items():
        if note.get("tcp_speed_note"):
            assumptions.append(
                {
                    "name": "tcp_speed",
                    "title": f"TCP speed of {rid}",
                    "value": note["tcp_speed"],
                    "unit": "m/s",
                    "text": note["tcp_speed_note"],
                    "source": "robot model (not in the layout)",
                    "unverified": True,
                }
            )
    assumptions.extend(rd.get("assumptions", []))
    if getattr(access, "undeclared", None) is not None:
        from cara.rules.facts import WORST_EXPOSURE

        per_hour, duration = WORST_EXPOSURE
        assumptions.append(
            {
                "name": "undeclared_floor",
                "title": "accessible floor outside the declared areas",
                "text": f"Exposure of the undeclared accessible floor (area '{access.undeclared}'): unknown, "
                f"so continuous presence is assumed ({per_hour:g} entries/h × {duration:g} s, 1 "
                "person; cara default: the worst case of the exposure element of ISO 12100:2010 "
                "5.5.2, F2 in the ISO 13849-1 risk graph). Declare the areas people use, with their exposure, or declare floor not "
                "accessible with the measure that ensures it, to replace this assumption.",
                "source": "cara default (cara.rules.facts.WORST_EXPOSURE), conservative",
                "unverified": False,
            }
        )
    ha = lay.human_access
    doc = {
        "schema": "cara.assessment/1",
        "cara_version": __version__,
        "generated": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        "layout": {"name": lay.name, "sha256": loaded.sha256, "path": str(loaded.path)},
        "assessment": {
            "method": lay.assessment.method,
            "resolution": res,
            "iso13855_edition": str(lay.assessment.iso13855_edition),
            "grid": {
                "origin": list(spec.origin),
                "voxel_size": spec.voxel_size,
                "shape": list(spec.shape),
            },
        },
        "cell": {
            "floor": [list(map(float, p)) for p in lay.cell.floor],
            "objects": [_object_dict(o) for o in lay.objects],
            "areas": [
                {
                    "id": a.id,
                    "polygon": [list(map(float, p)) for p in a.polygon],
                    "activity": a.activity,
                    "persons": a.persons,
                    "exposure": a.exposure.model_dump(mode="json") if a.exposure else None,
                }
                for a in (ha.areas if ha is not None and ha.areas else ())
            ]
            + _undeclared_area_dict(access),
            "devices": [_device_dict(d) for d in lay.safety_devices or ()],
            **_floor_dict(access),
            "tasks": [
                {
                    "id": t.id,
                    "robot": t.robot,
                    "region": t.region.model_dump(mode="json", exclude_none=True),
                }
                for t in lay.tasks
            ],
        },
        "robots": [_robot_dict(s, robots[s.id], reaches[s.id], notes[s.id]) for s in lay.robots],
        "hazard_zones": [z.as_dict() | {"footprint": footprint_polygon(z.grid)} for z in zones],
        "findings": rd.get("findings", []),
        "risks": rd.get("risks", []),
        "measures": rd.get("measures", []),
        "safety_functions": rd.get("safety_functions", []),
        "warnings": warnings,
        "assumptions": assumptions,
        "standards": rd.get("standards", []),
        "unverified": rd.get("unverified", []),
        "population": access.population.as_dict() | {"source": _population_source(lay)},
    }
    return _jsonable(doc)


def _undeclared_area_dict(access) -> list[dict]:
    """The undeclared accessible floor as one more ``cell.areas`` entry (``declared: false``;
    no polygon, it has holes: its floor is ``cell.accessible_floor`` less the declared areas)."""
    aid = getattr(access, "undeclared", None)
    if aid is None:
        return []
    area = _undeclared_area(access)
    return [
        {
            "id": aid,
            "polygon": [],
            "activity": area.activity,
            "persons": area.persons,
            "exposure": None,
            "declared": False,
        }
    ]


def _floor_dict(access) -> dict:
    """``cell.accessible_floor`` (the floor people can walk onto), ``cell.enclosed_floor``
    (closed off by fences), ``cell.not_accessible`` (declared), ``cell.undeclared_area``: each
    floor a list of ``{exterior: [[x, y], ...], holes: [[[x, y], ...], ...]}`` (m, cell frame)."""
    from cara.hazards.field import polygons_dict

    fl = getattr(access, "floor", None)
    if fl is None:
        return {}
    return {
        "accessible_floor": polygons_dict(fl.standing),
        "enclosed_floor": polygons_dict(fl.enclosed),
        "not_accessible": polygons_dict(fl.closed),
        "undeclared_area": access.undeclared,
    }


def _population_source(lay) -> str:
    ha = lay.human_access
    pop = getattr(ha, "population", None) if ha is not None else None
    src = getattr(pop, "source", None)
    if src:
        return str(src)
    return (
        "cara default: P5 female to P95 male statures, British adults 19-65 (Pheasant, via "
        "CityU online anthropometry), +25 mm shoes"
    )


def _jsonable(obj):
    """Plain JSON types (tuples → lists, numpy scalars → Python, non-finite → None)."""
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


# --------------------------------------------------------------------------- outputs


#: Files of an assessment's output set that a run writes only sometimes (``--pdf``, installed
#: scanners): a run that does not write one removes an earlier run's copy.
OPTIONAL_OUTPUTS = ("report.pdf", "scanner_fields.json", "scanner_field_*.csv")


def write_outputs(result: Assessment, out_dir: str | Path, *, pdf: bool = False) -> dict[str, Path]:
    """Render the report, then write ``report.html``, ``assessment.json`` and ``zones.npz`` to
    ``out_dir`` as one set (:func:`cara.io.write_file_set`: written into a fresh sibling folder
    that replaces ``out_dir`` in one step, so a reader, or a run killed at any point, never
    leaves files of two runs together). The scanner fields (``scanner_fields.json``, CSV) and,
    with ``pdf``, ``report.pdf`` (headless Chromium, :func:`cara.report.pdf.html_to_pdf`) are
    part of the set. Returns {name: path}."""
    from cara.io import json_bytes, npz_bytes, write_file_set
    from cara.report import render_report

    grids = result.grids()
    html = render_report(
        result.document,
        {k: v for k, v in grids.items() if k not in ("origin", "voxel_size")},
        grids["origin"],
        float(grids["voxel_size"]),
    )
    from cara.report.fieldexport import field_files

    fields = field_files(result.document)  # scanner protective fields, scanner frame (mm)
    if pdf:
        from cara.report.pdf import pdf_bytes

        fields["report.pdf"] = pdf_bytes(html)
    written = write_file_set(
        out_dir,
        {
            "assessment.json": json_bytes(result.document),
            "zones.npz": npz_bytes(grids),
            "report.html": html.encode("utf-8"),
            **fields,
        },
        owned=OPTIONAL_OUTPUTS,
    )
    return {
        "assessment": written["assessment.json"],
        "zones": written["zones.npz"],
        "report": written["report.html"],
    } | {("pdf" if name == "report.pdf" else name): written[name] for name in fields}


def _levels(method: str) -> list[str]:
    """The residual-risk levels of a scheme, lowest first."""
    if method == "hrn":
        from cara.risk.tables import load_standard

        return [str(row["key"]) for row in load_standard("hrn")["bands"]]
    if method == "iec62061":
        return ["-", "OM", "SIL 1", "SIL 2", "SIL 3"]
    return ["a", "b", "c", "d", "e"]


def _norm_level(level: object) -> str:
    return str(level).lower().replace(" ", "")


def fail_on_rank(method: str, level: str) -> int:
    """Rank (0 = lowest) of a ``--fail-on`` level in the ``method``'s scheme: PLr a..e for
    iso13849, SIL 1..3 (or 1..3) for iec62061, an HRN band for hrn. Raises ConfigError naming
    the choices; ``cara assess`` calls it before computing anything."""
    order = _levels(method)
    norm = {_norm_level(v): i for i, v in enumerate(order)}
    lv = _norm_level(level)
    if method == "iec62061" and lv.isdigit():
        lv = f"sil{lv}"
    if lv not in norm or lv == "-":
        raise ConfigError(
            "unknown --fail-on level",
            key_path="--fail-on",
            found=repr(level),
            expected=f"one of {[v for v in order if v != '-']} (method {method})",
        )
    return norm[lv]


def residual_at_or_above(result: Assessment, level: str) -> bool:
    """Whether any residual (``after``) risk is at or above ``level`` in the assessment's
    scheme. Raises ConfigError naming the choices for an unknown level."""
    target = fail_on_rank(result.method, level)
    norm = {_norm_level(v): i for i, v in enumerate(_levels(result.method))}
    key = result.risk_key
    for r in result.document.get("risks", []):
        rank = norm.get(_norm_level((r.get("after") or {}).get(key, "")))
        if rank is not None and rank >= target:
            return True
    return False
