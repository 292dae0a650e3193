"""``generate(context, strategy, split, n, seed) -> ScenarioSet``: training and validation sets.

Training (``split="train"``), vectorised over the whole set:

- goal: uniform over (task region box ∩ reach grid);
- obstacles: ``count`` uniform in ``[min, max]``, each dynamic with probability
  ``dynamic_share``, half sizes uniform per axis. A static obstacle's centre lies in the
  ``near`` / ``mid`` / ``far`` band of distance to the goal (shares 0.4 / 0.4 / 0.2 by default;
  near and mid: distance uniform in the band, direction uniform on the sphere; far: uniform over
  the static region outside ``far.min``); the static region is the table top rectangle from the
  table top up to the workspace ceiling. A dynamic obstacle starts in the border band outside
  the table, moving towards the goal;
- no obstacle touches the goal's clearance ball (exact box-point distance), the start keep-out
  capsules (the box replaced by its bounding sphere: conservative) or an earlier obstacle's box;
  a slot that cannot be placed after several rounds of candidates stays empty (counted in the
  set's warnings);
- a person with probability ``human.share``; of those, ``near_hazard_share`` are erroneous
  variants placed at hazard zones (see :mod:`cara.scenarios.motion`).

Validation (``split="validation"``): goals on a grid of ``validation.spacing`` (5 cm) over the
task box ∩ reach; static obstacles start at points of that same goal grid, drawn uniformly;
where a strategy has dynamic obstacles, each goal is repeated ``validation.repeats`` (10) times
with different obstacle starts, velocities and process seeds. The set's size is fixed by the
grid, so ``n`` must be None.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cara.errors import ScenarioError
from cara.scenarios.context import ScenarioContext
from cara.scenarios.dynamics import directions_to, sample_border
from cara.scenarios.motion import MOTION_APPROXIMATIONS, sample_humans
from cara.scenarios.placement import (
    AreaSampler,
    box_point_distance,
    goal_cells,
    goal_grid,
    sample_goals,
    segment_point_distance,
    uniform_sphere,
)
from cara.scenarios.strategy import Strategy, load_strategy
from cara.scenarios.types import SPLITS, ScenarioBatch

__all__ = ["ScenarioSet", "generate", "workspace_box", "APPROXIMATIONS", "MAX_OBSTACLES"]

MAX_OBSTACLES = 3
_CANDIDATES = 16
_ROUNDS = 10

APPROXIMATIONS = (
    "obstacle keep-out against the robot's start configuration uses each box's bounding sphere "
    "(conservative: never overlaps, may reject valid starts)",
    "a rotated table is replaced by its axis-aligned bounding box",
    "obstacles are axis-aligned boxes and may float above the table top",
    "goals lie in the robot's whole (conservative) reach volume, which does not guarantee that "
    "the TCP reaches them in the fixed orientation: check IK in the environment",
) + MOTION_APPROXIMATIONS


@dataclass(frozen=True)
class ScenarioSet:
    """A generated set: the batch plus what produced it.

    batch : ScenarioBatch; strategy : Strategy; split : str; seed : int;
    robot_id, task_id, layout_sha256 : str; warnings, approximations : tuple of str.
    """

    batch: ScenarioBatch
    strategy: Strategy
    split: str
    seed: int
    robot_id: str
    task_id: str
    layout_sha256: str
    warnings: tuple[str, ...] = ()
    approximations: tuple[str, ...] = field(default=APPROXIMATIONS)

    def __len__(self) -> int:
        return len(self.batch)

    def __getitem__(self, i: int):
        return self.batch[i]

    def __iter__(self):
        return iter(self.batch)


def workspace_box(ctx: ScenarioContext, strategy: Strategy) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (3,) of the obstacles' workspace: the table top grown by the
    border in x, y; from the table top up to ``max(top + height, task box top)``."""
    b = strategy.workspace.border
    top = ctx.table_top
    lo = ctx.table_center - ctx.table_half_size
    hi = ctx.table_center + ctx.table_half_size
    z_hi = max(top + strategy.workspace.height, float(ctx.task_upper[2]))
    return (
        np.array([lo[0] - b, lo[1] - b, top]),
        np.array([hi[0] + b, hi[1] + b, z_hi]),
    )


def _resolve(strategy) -> Strategy:
    if isinstance(strategy, Strategy):
        return strategy
    if isinstance(strategy, (str, Path)):
        return load_strategy(strategy)
    raise ScenarioError(
        "bad strategy",
        key_path="strategy",
        found=type(strategy).__name__,
        expected="a Strategy, a strategy name or a YAML path",
    )


def generate(
    context: ScenarioContext,
    strategy: Strategy | str | Path,
    split: str,
    n: int | None,
    seed: int,
) -> ScenarioSet:
    """Generate a scenario set (see the module docstring).

    context : ScenarioContext; strategy : a Strategy, a strategy name or a YAML path;
    split : ``train`` | ``validation``; n : number of training scenarios (None for
    validation); seed : int >= 0, the set's seed (``numpy.random.default_rng(seed)``).
    """
    strat = _resolve(strategy)
    if split not in SPLITS:
        raise ScenarioError(
            "unknown split", key_path="split", found=repr(split), expected=f"one of {list(SPLITS)}"
        )
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ScenarioError(
            "bad seed", key_path="seed", found=repr(seed), expected="an integer >= 0"
        )
    rng = np.random.default_rng(int(seed))
    warnings: list[str] = []
    ws_lo, ws_hi = workspace_box(context, strat)
    if split == "train":
        if n is None or not isinstance(n, (int, np.integer)) or n < 1:
            raise ScenarioError(
                "bad scenario count", key_path="n", found=repr(n), expected="an integer >= 1"
            )
        goal = sample_goals(rng, goal_cells(context), int(n))
        grid_pts = None
    else:
        if n is not None:
            raise ScenarioError(
                "a validation set's size is fixed by its goal grid",
                key_path="n",
                found=repr(n),
                expected="no -n / n=None",
            )
        grid_pts = goal_grid(context, strat.validation.spacing)
        o = strat.obstacles
        has_dynamic = o.count.max > 0 and o.dynamic_share > 0
        reps = strat.validation.repeats if has_dynamic else 1
        goal = np.repeat(grid_pts, reps, axis=0)
    b = len(goal)
    obs = _obstacles(rng, context, strat, goal, ws_lo, ws_hi, grid_pts, warnings)
    process_seed = rng.integers(0, 2**63 - 1, size=b, dtype=np.int64).astype(np.uint64)
    human = _humans(rng, context, strat, b, warnings)
    batch = ScenarioBatch(
        goal=goal,
        **obs,
        process_seed=process_seed,
        **human,
        workspace_lower=ws_lo,
        workspace_upper=ws_hi,
        table_center=np.asarray(context.table_center, dtype=float),
        table_half_size=np.asarray(context.table_half_size, dtype=float),
        zone_ids=tuple(z.id for z in context.zones),
        dynamics=strat.dynamics_params(),
        seed=int(seed),
        split=split,
        index=np.arange(b, dtype=np.int64),
    )
    return ScenarioSet(
        batch=batch,
        strategy=strat,
        split=split,
        seed=int(seed),
        robot_id=context.robot_id,
        task_id=context.task_id,
        layout_sha256=context.layout_sha256,
        warnings=tuple(warnings),
    )


def _obstacles(rng, ctx, strat, goal, ws_lo, ws_hi, grid_pts, warnings) -> dict:
    o = strat.obstacles
    b, k = len(goal), MAX_OBSTACLES
    count = rng.integers(o.count.min, o.count.max + 1, size=b)
    active = np.arange(k)[None] < count[:, None]
    dynamic = active & (rng.random((b, k)) < o.dynamic_share)
    half = rng.uniform(np.asarray(o.half_size.min), np.asarray(o.half_size.max), (b, k, 3))
    bands = o.bands
    shares = np.array([bands.near.share, bands.mid.share, bands.far.share])
    band = rng.choice(3, size=(b, k), p=shares).astype(np.int8)
    if grid_pts is not None:
        band[:] = 3
    band[~active | dynamic] = -1
    center = np.zeros((b, k, 3))
    velocity = np.zeros((b, k, 3))
    dyn = strat.dynamics_params()
    t_lo = ctx.table_center - ctx.table_half_size
    t_hi = ctx.table_center + ctx.table_half_size
    s_lo = np.array([t_lo[0], t_lo[1], ws_lo[2]])
    s_hi = np.array([t_hi[0], t_hi[1], ws_hi[2]])
    far_max = bands.far.max if bands.far.max is not None else np.inf
    clearance = strat.goal.clearance
    failed = 0
    for slot in range(k):
        todo = np.flatnonzero(active[:, slot])
        for _round in range(_ROUNDS):
            if len(todo) == 0:
                break
            m, c = len(todo), _CANDIDATES
            g = goal[todo][:, None]  # (m, 1, 3)
            h = half[todo, slot][:, None]  # (m, 1, 3)
            bd = band[todo, slot][:, None]
            is_dyn = dynamic[todo, slot][:, None, None]
            cand = np.empty((m, c, 3))
            dyn_rows = is_dyn[:, 0, 0]
            st = np.flatnonzero(~dyn_rows)
            # Static candidates.
            if grid_pts is not None:
                cand[st] = grid_pts[rng.integers(0, len(grid_pts), (len(st), c))]
            else:
                bs = bd[st]
                r_lo = np.where(bs == 0, bands.near.min, bands.mid.min)
                r_hi = np.where(bs == 0, bands.near.max, bands.mid.max)
                r = r_lo + rng.random((len(st), c)) * (r_hi - r_lo)
                shell = g[st] + r[..., None] * uniform_sphere(rng, (len(st), c))
                far_rows = np.flatnonzero(bs[:, 0] == 2)
                shell[far_rows] = s_lo + rng.random((len(far_rows), c, 3)) * (s_hi - s_lo)
                cand[st] = shell
            # Dynamic candidates: border band, z between table top and ceiling.
            dr = np.flatnonzero(dyn_rows)
            if len(dr):
                xy = sample_border(rng, len(dr) * c, t_lo[:2], t_hi[:2], dyn.border)
                hz = h[dr, :, 2]
                z = (
                    ws_lo[2]
                    + hz
                    + rng.random((len(dr), c)) * np.maximum(ws_hi[2] - ws_lo[2] - 2 * hz, 0)
                )
                cand[dr] = np.concatenate([xy.reshape(len(dr), c, 2), z[..., None]], axis=-1)
            ok = box_point_distance(cand, h, g) > clearance
            dist = np.linalg.norm(cand - g, axis=-1)
            far_ok = (dist > bands.far.min) & (dist <= far_max)
            ok &= np.where((bd == 2) & ~is_dyn[..., 0], far_ok, True)
            inside = np.all((cand - h >= s_lo - 1e-12) & (cand + h <= s_hi + 1e-12), axis=-1)
            ok &= np.where(is_dyn[..., 0], True, inside)
            radius = np.linalg.norm(h, axis=-1)
            for seg, rad in zip(ctx.keepout_segments, ctx.keepout_radii, strict=True):
                ok &= segment_point_distance(seg[0], seg[1], cand) > rad + radius
            for prev in range(slot):
                pa = active[todo, prev][:, None]
                pc, ph = center[todo, prev][:, None], half[todo, prev][:, None]
                overlap = np.all(np.abs(cand - pc) < (h + ph), axis=-1)
                ok &= ~(pa & overlap)
            any_ok = ok.any(axis=1)
            first = np.argmax(ok, axis=1)
            rows = todo[any_ok]
            center[rows, slot] = cand[np.flatnonzero(any_ok), first[any_ok]]
            todo = todo[~any_ok]
        if len(todo):
            failed += len(todo)
            active[todo, slot] = False
            dynamic[todo, slot] = False
            band[todo, slot] = -1
    # Initial velocities of dynamic obstacles: towards the goal.
    d = dynamic
    if d.any():
        speed = rng.uniform(dyn.min_speed, dyn.max_speed, int(d.sum()))
        gi = np.broadcast_to(goal[:, None], (b, k, 3))[d]
        velocity[d] = directions_to(center[d], gi) * speed[:, None]
    half[~active] = 0.0
    if failed:
        warnings.append(f"{failed} obstacle slot(s) could not be placed and were left empty")
    return {
        "obstacle_center": center,
        "obstacle_half_size": half,
        "obstacle_velocity": velocity,
        "obstacle_active": active,
        "obstacle_dynamic": dynamic,
        "obstacle_band": band,
    }


def _humans(rng, ctx, strat, b, warnings) -> dict:
    h = strat.human
    present = rng.random(b) < h.share
    near = present & (rng.random(b) < h.near_hazard_share)
    if near.any() and not ctx.zones:
        warnings.append(
            f"{int(near.sum())} scenario(s) were to be drawn near hazard zones, but the context "
            "has none: they use normal motion"
        )
        near[:] = False
    m = int(present.sum())
    t_count = int(round(h.horizon / h.dt)) + 1 if present.any() else 0
    times = h.dt * np.arange(t_count)
    out = {
        "near_hazard": near,
        "human_present": present,
        "human_kind": np.full(b, -1, dtype=np.int8),
        "human_stature": np.zeros(b),
        "human_zone": np.full(b, -1, dtype=np.int16),
        "human_times": times,
        "human_root": np.zeros((b, t_count, 3)),
        "human_yaw": np.zeros((b, t_count)),
        "human_lean": np.zeros((b, t_count)),
        "human_hand_target": np.zeros((b, t_count, 3)),
    }
    if m == 0:
        return out
    weights = np.array([h.kinds.reach_into_zone, h.kinds.lean_over_table, h.kinds.sudden_approach])
    if weights.sum() <= 0:
        raise ScenarioError(
            "no erroneous-motion kind has a weight",
            key_path="human.kinds",
            found=str(weights.tolist()),
            expected="at least one weight > 0",
        )
    kinds = np.zeros(m, dtype=np.int8)
    near_rows = near[present]
    kinds[near_rows] = 1 + rng.choice(3, size=int(near_rows.sum()), p=weights / weights.sum())
    zone = np.full(m, -1)
    if ctx.zones:
        zone[near_rows] = rng.integers(0, len(ctx.zones), int(near_rows.sum()))
    arrays = sample_humans(rng, ctx, h, AreaSampler(ctx.areas), kinds, zone, times)
    out["human_kind"][present] = arrays.kind
    out["human_stature"][present] = arrays.stature
    out["human_zone"][present] = arrays.zone
    out["human_root"][present] = arrays.root
    out["human_yaw"][present] = arrays.yaw
    out["human_lean"][present] = arrays.lean
    out["human_hand_target"][present] = arrays.hand_target
    return out
