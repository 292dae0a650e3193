"""Seeded, vectorised human motion for scenarios (cell frame, metres, seconds, radians).

Kinds (see :data:`~cara.scenarios.types.HUMAN_KINDS`):

- ``normal``: walks at a constant speed (drawn from ``walking_speed``) through ``waypoints``
  points drawn uniformly in the access areas, facing the direction of travel, arms hanging.
- ``reach_into_zone``: walks to the point of the access areas nearest to a target point of a
  hazard zone (a random voxel centre of it), turns to it, leans forward (up to ``lean_deg``,
  more the farther the target) and reaches the right hand into it.
- ``lean_over_table``: walks to the access-area point nearest a point of the table top (below
  the hazard zone where there is one), turns to it, bends the trunk by ``lean_deg`` and puts
  the right hand on the table.
- ``sudden_approach``: stands still for 0 to 2 s, then moves straight at ``approach_speed``
  (1.6 m/s, ISO 13855's walking speed) towards the hazard zone, stopping at the edge of the
  access areas.

Approximations (stated in every scenario file): paths are straight between waypoints and may
cut across a non-convex area's corners; the posture is kinematic (no balance, no collisions
with the table); the reaching arm is straight.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.scenarios.context import ScenarioContext
from cara.scenarios.placement import AreaSampler
from cara.scenarios.types import HUMAN_KINDS

__all__ = ["HumanArrays", "sample_humans", "MOTION_APPROXIMATIONS"]

MOTION_APPROXIMATIONS = (
    "human paths are straight lines between waypoints and may cut corners of non-convex areas",
    "human postures are kinematic (straight reaching arm, trunk bent about the hips); the body "
    "capsules over-approximate the limbs",
)

_KIND = {k: i for i, k in enumerate(HUMAN_KINDS)}


@dataclass(frozen=True)
class HumanArrays:
    """m people over T samples (see ScenarioBatch's human_* fields)."""

    kind: np.ndarray  # (m,) int8
    stature: np.ndarray  # (m,)
    zone: np.ndarray  # (m,) int16
    root: np.ndarray  # (m, T, 3)
    yaw: np.ndarray  # (m, T)
    lean: np.ndarray  # (m, T)
    hand_target: np.ndarray  # (m, T, 3)


def _piecewise(wp: np.ndarray, speed: np.ndarray, delay: np.ndarray, times: np.ndarray):
    """Positions (m, T, 2), headings (m, T) and arrival times (m,) along waypoints (m, W, 2)."""
    seg = np.diff(wp, axis=1)  # (m, W-1, 2)
    length = np.linalg.norm(seg, axis=-1)
    dur = length / speed[:, None]
    cum = np.concatenate([delay[:, None], delay[:, None] + np.cumsum(dur, axis=1)], axis=1)
    t = times[None, :, None]
    j = np.clip(np.sum(cum[:, None, 1:-1] <= t, axis=-1), 0, wp.shape[1] - 2)  # (m, T)
    rows = np.arange(len(wp))[:, None]
    c0, c1 = cum[rows, j], cum[rows, j + 1]
    frac = np.clip((times[None] - c0) / np.maximum(c1 - c0, 1e-12), 0.0, 1.0)
    pos = wp[rows, j] + frac[..., None] * seg[rows, j]
    heading = np.arctan2(seg[rows, j, 1], seg[rows, j, 0])
    return pos, heading, cum[:, -1]


def sample_humans(
    rng: np.random.Generator,
    ctx: ScenarioContext,
    strategy_human,
    areas: AreaSampler,
    kinds: np.ndarray,
    zone_index: np.ndarray,
    times: np.ndarray,
) -> HumanArrays:
    """Motions for m people of the given ``kinds`` (m,) int (codes of HUMAN_KINDS).

    zone_index : (m,) int -- hazard zone of each (index into ``ctx.zones``; -1 for ``normal``).
    times : (T,) float, s.
    """
    h = strategy_human
    m, t_count = len(kinds), len(times)
    s_lo, s_hi = (h.stature.min, h.stature.max) if h.stature else ctx.stature_range
    stature = rng.uniform(s_lo, s_hi, m)
    speed = rng.uniform(h.walking_speed.min, h.walking_speed.max, m)
    root = np.zeros((m, t_count, 3))
    yaw = np.zeros((m, t_count))
    lean = np.zeros((m, t_count))
    target = np.full((m, t_count, 3), np.nan)
    lean_max = np.deg2rad(h.lean_deg)

    normal = kinds == _KIND["normal"]
    if normal.any():
        k = int(normal.sum())
        wp = areas.sample(rng, (k, h.waypoints))
        pos, head, _ = _piecewise(wp, speed[normal], np.zeros(k), times)
        root[normal, :, :2] = pos
        yaw[normal] = head

    erroneous = ~normal
    if erroneous.any():
        k = int(erroneous.sum())
        zi = zone_index[erroneous]
        # A target point per person: a random voxel centre of its zone.
        goal_pts = np.empty((k, 3))
        for z in np.unique(zi):
            rows = np.flatnonzero(zi == z)
            pts = ctx.zones[z].points
            goal_pts[rows] = pts[rng.integers(0, len(pts), len(rows))]
        kind_e = kinds[erroneous]
        lean_mask = kind_e == _KIND["lean_over_table"]
        # Leaning over the table: the target is on the table top, under the zone point.
        tlo = ctx.table_center - ctx.table_half_size + 0.05
        thi = ctx.table_center + ctx.table_half_size - 0.05
        goal_pts[lean_mask, :2] = np.clip(goal_pts[lean_mask, :2], tlo[:2], thi[:2])
        goal_pts[lean_mask, 2] = ctx.table_top
        stand = areas.nearest(goal_pts[:, :2])
        start = areas.sample(rng, (k,))
        wp = np.stack([start, stand], axis=1)
        sudden = kind_e == _KIND["sudden_approach"]
        spd = np.where(sudden, h.approach_speed, speed[erroneous])
        delay = np.where(sudden, rng.uniform(0.0, 2.0, k), 0.0)
        pos, head, arrive = _piecewise(wp, spd, delay, times)
        face = np.arctan2(goal_pts[:, 1] - stand[:, 1], goal_pts[:, 0] - stand[:, 0])
        after = times[None] >= arrive[:, None]  # (k, T)
        ramp = np.clip((times[None] - arrive[:, None]) / 0.5, 0.0, 1.0)
        dxy = np.linalg.norm(goal_pts[:, :2] - stand, axis=1)
        lean_goal = np.where(lean_mask, lean_max, np.clip((dxy - 0.25) / 0.45, 0.0, 1.0) * lean_max)
        lean_goal = np.where(sudden, 0.0, lean_goal)
        reaching = ~sudden
        e_yaw = np.where(after & reaching[:, None], face[:, None], head)
        e_lean = ramp * lean_goal[:, None]
        e_target = np.full((k, t_count, 3), np.nan)
        sel = after & reaching[:, None]
        e_target[sel] = np.broadcast_to(goal_pts[:, None], (k, t_count, 3))[sel]
        root[erroneous, :, :2] = pos
        yaw[erroneous] = e_yaw
        lean[erroneous] = e_lean
        target[erroneous] = e_target
    return HumanArrays(
        kind=kinds.astype(np.int8),
        stature=stature,
        zone=np.where(normal, -1, zone_index).astype(np.int16),
        root=root,
        yaw=yaw,
        lean=lean,
        hand_target=target,
    )
