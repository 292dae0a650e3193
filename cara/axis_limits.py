"""Software axis limits of the base joint that keep a robot out of a hazard zone, found and
*confirmed by re-running the reach geometry* with the narrowed limits (ISO 10218-1:2011
5.12.3, safety-rated soft axis limiting).

Method (angles in radians about the base joint's axis line in the cell frame):

1. ``Z``: the zone's voxel centres; their azimuth interval ``[z_lo, z_hi]`` is the complement
   of the largest empty gap of the azimuths (each voxel widened by its angular half-size).
2. ``S0``: the robot's reach with the base joint held at 0; its azimuth interval
   ``[s_lo, s_hi]`` over the voxels that are at least as far from the axis as the nearest
   zone voxel (only those can touch the zone).
3. At base angle θ the robot lies in ``R_θ(S0)``, whose azimuths are ``θ + [s_lo, s_hi]``; it
   can touch ``Z`` only if ``θ ∈ [z_lo - s_hi, z_hi - s_lo]``. The proposal keeps the base
   joint out of that interval (plus ``margin``) modulo 2π, within the current limits.
4. The reach is recomputed with the proposed limits; the proposal is *confirmed* only if the
   new reach and the zone share no voxel. Whether each task of the robot is still reachable
   (position inverse kinematics to the task region's centre, from 16 seeded starts) is
   reported.

Zones that come within ``axis_clearance`` of the axis (above or around the base) cannot be
excluded by the base joint and are reported infeasible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "AxisLimitCheck",
    "base_axis",
    "azimuth_interval",
    "find_base_axis_limits",
    "check_axis_limits",
]


@dataclass(frozen=True)
class AxisLimitCheck:
    """Outcome for one zone: ``joint``; ``lower``/``upper`` the proposed limits (rad; None when
    infeasible); ``confirmed`` True when the re-run reach no longer meets the zone;
    ``reach_volume_m3`` before/after; ``tasks_reachable`` {task id: bool}; ``note``."""

    zone: str
    robot: str
    joint: str
    lower: float | None
    upper: float | None
    confirmed: bool
    reach_volume_before_m3: float
    reach_volume_after_m3: float | None
    tasks_reachable: dict
    note: str

    def to_dict(self) -> dict:
        def deg(v):
            return None if v is None else round(math.degrees(v), 3)

        return {
            "zone": self.zone,
            "robot": self.robot,
            "joint": self.joint,
            "lower_deg": deg(self.lower),
            "upper_deg": deg(self.upper),
            "confirmed": self.confirmed,
            "reach_volume_before_m3": self.reach_volume_before_m3,
            "reach_volume_after_m3": self.reach_volume_after_m3,
            "tasks_reachable": dict(self.tasks_reachable),
            "method": "base-joint exclusion interval from azimuth bounds, confirmed by "
            "re-running the reach geometry with the proposed limits",
            "note": self.note,
        }


def base_axis(robot):
    """(joint index in q, joint name, point (3,), unit direction (3,)) of the base joint: the
    first revolute joint, provided every moving joint before it is prismatic along its axis
    (e.g. a torso lift under a pan joint: those only slide the axis line along itself); cell
    frame. None otherwise."""
    movers = sorted((j for j in robot.chain if j.index >= 0), key=lambda j: j.index)
    poses = robot.link_poses(np.zeros(robot.nq))

    def direction(j):
        d = poses[j.child][:3, :3] @ np.asarray(j.axis, dtype=float)
        return d / np.linalg.norm(d)

    for k, j in enumerate(movers):
        if j.kind not in ("revolute", "continuous"):
            continue
        d = direction(j)
        before = movers[:k]
        if all(
            b.kind == "prismatic" and np.linalg.norm(np.cross(direction(b), d)) < 1e-9
            for b in before
        ):
            return j.index, j.name, poses[j.child][:3, 3].copy(), d
        return None
    return None


def _frame(point, direction):
    """Orthonormal (e1, e2) perpendicular to ``direction``."""
    a = np.array([1.0, 0, 0]) if abs(direction[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(direction, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(direction, e1)


def _polar(points, point, direction):
    rel = points - point
    e1, e2 = _frame(point, direction)
    x, y = rel @ e1, rel @ e2
    return np.hypot(x, y), np.arctan2(y, x)


def azimuth_interval(phi: np.ndarray, half_width: np.ndarray) -> tuple[float, float] | None:
    """Smallest circular interval ``[lo, hi]`` (rad, hi - lo ≤ 2π) covering every
    ``phi ± half_width``; None when it covers the whole circle."""
    if len(phi) == 0:
        return None
    lo_e = np.mod(phi - half_width, 2 * np.pi)
    order = np.argsort(lo_e)
    starts = lo_e[order]
    ends = starts + 2 * half_width[order]
    # sweep: merge arcs on the unrolled circle, find the largest uncovered gap
    reach_end = ends[0]
    best_gap, gap_at = -1.0, None
    for s, e in zip(starts[1:], ends[1:], strict=True):
        if s > reach_end and s - reach_end > best_gap:
            best_gap, gap_at = s - reach_end, (reach_end, s)
        reach_end = max(reach_end, e)
    wrap = starts[0] + 2 * np.pi - reach_end
    if wrap > best_gap:
        best_gap, gap_at = wrap, (reach_end, starts[0] + 2 * np.pi)
    if best_gap <= 0:
        return None
    lo = float(gap_at[1])
    shift = 2 * np.pi * math.floor(lo / (2 * np.pi))  # lo in [0, 2π)
    return lo - shift, float(gap_at[0] + 2 * np.pi) - shift


def find_base_axis_limits(
    robot,
    zone_grid,
    reach_grid,
    reload,
    reach_fn,
    tasks=(),
    *,
    zone_id: str = "",
    margin: float = math.radians(5.0),
    axis_clearance: float = 0.15,
) -> AxisLimitCheck | None:
    """Propose and confirm base-joint limits that exclude ``zone_grid`` (see module doc).

    robot : RobotModel; zone_grid, reach_grid : VoxelGrid (same spec); reload(limits_rad:
    dict[joint, (lo, hi)]) -> RobotModel with those software limits (as
    ``robot.with_limits``); reach_fn(robot) -> VoxelGrid; tasks : ((task id, centre (3,)),
    ...); zone_id names the zone in the result. Returns None when the robot has no revolute
    base joint.
    """
    ax = base_axis(robot)
    if ax is None:
        return None
    qi, name, point, direction = ax
    spec = zone_grid.spec
    h = spec.voxel_size * math.sqrt(3) / 2
    before = reach_grid.volume_m3
    zc = spec.centers(zone_grid.occupancy)

    def result(lower, upper, confirmed, after, tasks_ok, note):
        return AxisLimitCheck(
            zone=zone_id,
            robot=robot.name,
            joint=name,
            lower=lower,
            upper=upper,
            confirmed=confirmed,
            reach_volume_before_m3=before,
            reach_volume_after_m3=after,
            tasks_reachable=tasks_ok,
            note=note,
        )

    r_z, phi_z = _polar(zc, point, direction)
    if len(zc) == 0 or r_z.min() - h < axis_clearance:
        return result(
            None,
            None,
            False,
            None,
            {},
            "the zone comes within "
            f"{axis_clearance:.2f} m of the base axis: the base joint cannot exclude it",
        )
    z_int = azimuth_interval(phi_z, np.arcsin(np.minimum(1.0, h / r_z)))
    lo0, hi0 = float(robot.lower[qi]), float(robot.upper[qi])
    held = reload({name: (0.0, 0.0)})
    s0 = reach_fn(held)
    sc = spec.centers(s0.occupancy)
    r_s, phi_s = _polar(sc, point, direction)
    keep = r_s + h >= r_z.min() - h
    s_int = azimuth_interval(phi_s[keep], np.arcsin(np.minimum(1.0, h / np.maximum(r_s[keep], h))))
    if z_int is None or s_int is None:
        return result(
            None,
            None,
            False,
            None,
            {},
            "the zone or the arm spans every direction about the base axis",
        )
    forbid = (z_int[0] - s_int[1] - margin, z_int[1] - s_int[0] + margin)
    width = forbid[1] - forbid[0]
    if width >= 2 * np.pi:
        return result(None, None, False, None, {}, "every base angle can reach the zone")
    # allowed arc, modulo 2π: (forbid_hi, forbid_lo + 2π); place it inside [lo0, hi0]
    best = None
    for k in range(-3, 4):
        a = forbid[1] + 2 * np.pi * k
        b = forbid[0] + 2 * np.pi * (k + 1)
        lo, hi = max(a, lo0), min(b, hi0)
        if hi > lo and (best is None or hi - lo > best[1] - best[0]):
            best = (lo, hi)
    if best is None:
        return result(
            None, None, False, None, {}, "no part of the current joint range avoids the zone"
        )
    limited = reload({name: best})
    new_reach = reach_fn(limited)
    confirmed = not bool((new_reach.occupancy & zone_grid.occupancy).any())
    tasks_ok = {}
    rng = np.random.default_rng(0)
    lo_q, hi_q = np.asarray(limited.lower), np.asarray(limited.upper)
    starts = [0.5 * (lo_q + hi_q)] + [
        lo_q + (hi_q - lo_q) * rng.random(len(lo_q)) for _ in range(15)
    ]
    for tid, centre in tasks:
        tasks_ok[tid] = any(
            bool(limited.ik(np.asarray(centre, dtype=float), q0)[1]) for q0 in starts
        )
    note = (
        "confirmed: with these limits the re-computed reach no longer meets the zone"
        if confirmed
        else "not confirmed: the re-computed reach still meets the zone"
    )
    return result(best[0], best[1], confirmed, new_reach.volume_m3, tasks_ok, note)


def check_axis_limits(
    lay, spec, robots, reaches, zones, measures, *, reach_cache=None, reach_kw=None
) -> dict[str, AxisLimitCheck | None]:
    """The axis-limit step of the assessment: {measure id: AxisLimitCheck, or None when the
    robot has no revolute base joint} for every ``axis_limits`` measure of ``measures``
    (``MeasureRecord``s) whose zone is in ``zones``.

    lay : the layout (its tasks are checked for reachability); spec : the GridSpec;
    robots {id: RobotModel}; reaches {id: ReachVolume}; reach_cache : the run's ReachCache
    (joint sweeps shared with the first reach); reach_kw : the run's collision options of
    :func:`cara.geometry.reach.reach_volume`. The narrowed reach is computed ``within`` the
    robot's full reach, so it is a subset of it."""
    from cara.geometry.reach import reach_volume

    by_zone = {z.id: z for z in zones}
    limited: dict = {}  # one model per (robot, limits): the held base of every zone reused
    grids: dict = {}

    def reload_for(rid):
        def reload(limits_rad):
            key = (
                rid,
                tuple(sorted((k, round(a, 9), round(b, 9)) for k, (a, b) in limits_rad.items())),
            )
            if key not in limited:
                limited[key] = robots[rid].with_limits(limits_rad)
            return limited[key]

        return reload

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
    for m in measures:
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
