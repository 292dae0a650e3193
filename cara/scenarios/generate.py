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
from cara.scenarios.dynamics import aimed_directions, sample_border
from cara.scenarios.motion import MOTION_APPROXIMATIONS, sample_humans
from cara.scenarios.placement import (
    AreaSampler,
    box_point_distance,
    goal_cells,
    goal_grid,
    outside_capsules,
    sample_goals,
    uniform_sphere,
)
from cara.scenarios.strategy import Strategy, load_strategy
from cara.scenarios.types import SPLITS, ScenarioBatch

__all__ = [
    "APPROXIMATIONS",
    "MAX_OBSTACLES",
    "ScenarioSet",
    "WinnabilityRecord",
    "generate",
    "workspace_box",
]

MAX_OBSTACLES = 3
_CANDIDATES = 16
_ROUNDS = 10
#: Redraw rounds of the winnability check: goals (training), then obstacle positions.
_GOAL_ROUNDS = 50
_OBSTACLE_ROUNDS = 100
_GOAL_AFTER = 8

APPROXIMATIONS = (
    "obstacle keep-out against the robot's start configuration uses each box's bounding sphere "
    "(conservative: never overlaps, may reject valid starts)",
    "a rotated table is replaced by its axis-aligned bounding box",
    "obstacles are axis-aligned boxes and may float above the table top",
    "goals lie in the robot's whole (conservative) reach volume, which does not guarantee that "
    "the TCP reaches them in the fixed orientation: check IK in the environment",
) + MOTION_APPROXIMATIONS


@dataclass(frozen=True)
class WinnabilityRecord:
    """How a set was made winnable (see ``ScenarioContext.winnability``).

    checked : whether every scenario passed the context's winnability check; method : the
    check's description. goal_redraws : training goals drawn again because the arm cannot
    reach them without contact (table, fixtures), or whose obstacles could not be placed or
    stayed unwinnable after ``_GOAL_AFTER`` obstacle redraws; obstacle_redraws : scenarios whose obstacle
    positions were drawn again (same count, kinds, sizes and bands) because no contact-free goal
    configuration remained or a slot found no position in its band; dropped_goals : validation
    grid goals left out (unreachable); unresolved : scenarios whose static obstacles were
    removed after ``_OBSTACLE_ROUNDS`` redraws (also in ``warnings``).
    """

    checked: bool
    method: str = ""
    goal_redraws: int = 0
    obstacle_redraws: int = 0
    dropped_goals: int = 0
    unresolved: int = 0

    @property
    def redraws(self) -> int:
        """Goal plus obstacle redraws."""
        return self.goal_redraws + self.obstacle_redraws

    def as_dict(self) -> dict:
        """JSON-able record (the file header's ``winnability``)."""
        return {
            "checked": self.checked,
            "method": self.method,
            "redraws": self.redraws,
            "goal_redraws": self.goal_redraws,
            "obstacle_redraws": self.obstacle_redraws,
            "dropped_goals": self.dropped_goals,
            "unresolved": self.unresolved,
        }


@dataclass(frozen=True)
class ScenarioSet:
    """A generated set: the batch plus what produced it.

    batch : ScenarioBatch; strategy : Strategy; split : str; seed : int;
    robot_id, task_id, layout_sha256 : str; warnings, approximations : tuple of str;
    winnability : :class:`WinnabilityRecord` (whether the set was checked, and its redraw counts).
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
    winnability: WinnabilityRecord = field(default_factory=lambda: WinnabilityRecord(checked=False))

    @classmethod
    def of_context(
        cls,
        batch: ScenarioBatch,
        strategy: Strategy,
        context: ScenarioContext,
        *,
        warnings: tuple[str, ...],
        winnability: WinnabilityRecord,
    ) -> ScenarioSet:
        """The set of ``batch`` (its split and seed) drawn for ``context``'s robot, task and
        layout."""
        return cls(
            batch=batch,
            strategy=strategy,
            split=batch.split,
            seed=int(batch.seed),
            robot_id=context.robot_id,
            task_id=context.task_id,
            layout_sha256=context.layout_sha256,
            warnings=tuple(warnings),
            winnability=winnability,
        )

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
    check = context.winnability
    record = {"goal_redraws": 0, "obstacle_redraws": 0, "dropped_goals": 0, "unresolved": 0}
    ws_lo, ws_hi = workspace_box(context, strat)
    if split == "train":
        if n is None or not isinstance(n, (int, np.integer)) or n < 1:
            raise ScenarioError(
                "bad scenario count", key_path="n", found=repr(n), expected="an integer >= 1"
            )
        cells = goal_cells(context)

        def new_goals(m: int) -> np.ndarray:
            """``m`` goals (m, 3), redrawn until the check passes them without boxes."""
            g = sample_goals(rng, cells, m)
            if check is None:
                return g
            for _round in range(_GOAL_ROUNDS):
                bad = np.flatnonzero(~_goal_ok(check, g))
                if len(bad) == 0:
                    return g
                record["goal_redraws"] += len(bad)
                g[bad] = sample_goals(rng, cells, len(bad))
            raise ScenarioError(
                "the goal region has too few goals the arm can reach without contact",
                key_path=f"tasks[{context.task_id}].region",
                found=f"{len(bad)} of {m} goals still unreachable after {_GOAL_ROUNDS} redraws",
                expected="a task region the robot reaches with its TCP (winnability check)",
            )

        goal = new_goals(int(n))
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
        goals = grid_pts
        if check is not None:
            keep = _goal_ok(check, grid_pts)
            record["dropped_goals"] = int((~keep).sum())
            goals = grid_pts[keep]
            if len(goals) == 0:
                raise ScenarioError(
                    "no goal of the validation grid is reachable without contact",
                    key_path=f"tasks[{context.task_id}].region",
                    found=f"0 of {len(grid_pts)} grid goals pass the winnability check",
                    expected="a task region the robot reaches with its TCP",
                )
        goal = np.repeat(goals, reps, axis=0)
    b = len(goal)
    slots = _draw_slots(rng, strat, b, grid_pts is not None)
    redraw_goal = new_goals if split == "train" else None
    obs = _obstacles(
        rng,
        context,
        strat,
        goal,
        slots,
        ws_lo,
        ws_hi,
        grid_pts,
        warnings,
        check,
        record,
        redraw_goal,
    )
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
    return ScenarioSet.of_context(
        batch,
        strat,
        context,
        warnings=tuple(warnings),
        winnability=WinnabilityRecord(
            checked=check is not None,
            method=str(getattr(check, "description", "")) if check is not None else "",
            **record,
        ),
    )


def _draw_slots(rng, strat, b: int, grid: bool) -> dict:
    """What each of the ``(b, K)`` obstacle slots holds, drawn once per obstacle (redraws keep
    it): ``active``, ``dynamic`` (B, K) bool, ``half`` (B, K, 3) m, ``band`` (B, K) int8 (index
    into OBSTACLE_BANDS; 3 = grid for validation; -1 for dynamic or empty slots)."""
    o = strat.obstacles
    k = MAX_OBSTACLES
    count = rng.integers(o.count.min, o.count.max + 1, size=b)
    active = np.arange(k)[None] < count[:, None]
    dynamic = active & (rng.random((b, k)) < o.dynamic_share)
    half = rng.uniform(np.asarray(o.half_size.min), np.asarray(o.half_size.max), (b, k, 3))
    bands = o.bands
    shares = np.array([bands.near.share, bands.mid.share, bands.far.share])
    band = rng.choice(3, size=(b, k), p=shares).astype(np.int8)
    if grid:
        band[:] = 3
    band[~active | dynamic] = -1
    return {"active": active, "dynamic": dynamic, "half": half, "band": band}


def _goal_ok(check, goal: np.ndarray) -> np.ndarray:
    """(B,) bool: the winnability check of ``goal`` (B, 3) with no boxes (table, fixtures)."""
    b = len(goal)
    return np.asarray(
        check(goal, np.zeros((b, 0, 3)), np.zeros((b, 0, 3)), np.zeros((b, 0), bool)), bool
    )


def _obstacles(
    rng, ctx, strat, goal, slots, ws_lo, ws_hi, grid_pts, warnings, check, record, redraw_goal
) -> dict:
    """Place the obstacles of ``slots`` (in place: ``goal`` may be redrawn, training only).

    A training scenario with a slot that found no valid position in its band gets a new goal
    (``redraw_goal``), so the realised band shares stay those drawn. With a ``check``, a
    scenario without a contact-free goal configuration gets new obstacle positions (same
    count, kinds, sizes and bands), and a new goal after ``_GOAL_AFTER`` such redraws; after
    ``_OBSTACLE_ROUNDS`` rounds the static obstacles of a still unwinnable scenario are removed
    (counted in ``unresolved``, with a warning).
    """
    b, k = len(goal), MAX_OBSTACLES
    dyn = strat.dynamics_params()
    center = np.zeros((b, k, 3))
    placed = np.zeros((b, k), dtype=bool)
    tries = np.zeros(b, dtype=int)
    _place(rng, ctx, strat, goal, slots, np.arange(b), center, placed, ws_lo, ws_hi, grid_pts)
    stuck = np.zeros(0, dtype=int)
    pending = np.ones(b, dtype=bool)  # rows placed since their last check
    for _round in range(_OBSTACLE_ROUNDS + 1):
        unplaced = (slots["active"] & ~placed).any(axis=1) & pending
        bad = unplaced.copy() if redraw_goal is not None else np.zeros(b, dtype=bool)
        if check is not None:
            static = placed & ~slots["dynamic"]
            sub = np.flatnonzero(static.any(axis=1) & ~bad & pending)
            ok = np.asarray(check(goal[sub], center[sub], slots["half"][sub], static[sub]), bool)
            bad[sub[~ok]] = True
        rows = np.flatnonzero(bad)
        pending[:] = False
        pending[rows] = True
        if len(rows) == 0 or _round == _OBSTACLE_ROUNDS:
            stuck = rows
            break
        if redraw_goal is not None:
            fresh = rows[unplaced[rows] | (tries[rows] >= _GOAL_AFTER)]
            if len(fresh):
                record["goal_redraws"] += len(fresh)
                goal[fresh] = redraw_goal(len(fresh))
                tries[fresh] = 0
        record["obstacle_redraws"] += len(rows)
        tries[rows] += 1
        _place(rng, ctx, strat, goal, slots, rows, center, placed, ws_lo, ws_hi, grid_pts)
    failed = int((slots["active"] & ~placed).sum())
    if check is not None and len(stuck):
        static = placed & ~slots["dynamic"]
        sub = stuck[static[stuck].any(axis=1)]
        blocked = sub[~np.asarray(check(goal[sub], center[sub], slots["half"][sub], static[sub]))]
        if len(blocked):
            record["unresolved"] += len(blocked)
            placed[blocked] &= slots["dynamic"][blocked]
            warnings.append(
                f"{len(blocked)} scenario(s) stayed unwinnable after {_OBSTACLE_ROUNDS} "
                "redraws: their static obstacles were removed"
            )
    active = placed
    dynamic = slots["dynamic"] & placed
    band = np.where(placed, slots["band"], -1).astype(np.int8)
    half = np.where(placed[..., None], slots["half"], 0.0)
    velocity = np.zeros((b, k, 3))
    if dynamic.any():
        gi = np.broadcast_to(goal[:, None], (b, k, 3))[dynamic]
        speed = rng.uniform(dyn.min_speed, dyn.max_speed, int(dynamic.sum()))
        velocity[dynamic] = aimed_directions(rng, center[dynamic], gi, dyn.direction_jitter)
        velocity[dynamic] *= speed[:, None]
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


def _place(rng, ctx, strat, goal, slots, rows, center, placed, ws_lo, ws_hi, grid_pts) -> None:
    """Draw the centres of every wanted slot of ``rows`` (again), in place: ``center`` and
    ``placed`` (False for a slot with no valid candidate in ``_ROUNDS`` rounds)."""
    o = strat.obstacles
    k = MAX_OBSTACLES
    bands = o.bands
    half, band = slots["half"], slots["band"]
    dyn = strat.dynamics_params()
    t_lo = ctx.table_center - ctx.table_half_size
    t_hi = ctx.table_center + ctx.table_half_size
    s_lo = np.array([t_lo[0], t_lo[1], ws_lo[2]])
    s_hi = np.array([t_hi[0], t_hi[1], ws_hi[2]])
    far_max = bands.far.max if bands.far.max is not None else np.inf
    clearance = strat.goal.clearance
    placed[rows] = False
    for slot in range(k):
        todo = rows[slots["active"][rows, slot]]
        for _round in range(_ROUNDS):
            if len(todo) == 0:
                break
            m, c = len(todo), _CANDIDATES
            g = goal[todo][:, None]  # (m, 1, 3)
            h = half[todo, slot][:, None]  # (m, 1, 3)
            bd = band[todo, slot][:, None]
            is_dyn = slots["dynamic"][todo, slot][:, None, None]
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
            radius = np.broadcast_to(np.linalg.norm(h, axis=-1), ok.shape)
            ok &= outside_capsules(cand, radius, ctx.keepout_segments, ctx.keepout_radii)
            for prev in range(slot):
                pa = placed[todo, prev][:, None]
                pc, ph = center[todo, prev][:, None], half[todo, prev][:, None]
                overlap = np.all(np.abs(cand - pc) < (h + ph), axis=-1)
                ok &= ~(pa & overlap)
            any_ok = ok.any(axis=1)
            first = np.argmax(ok, axis=1)
            done = todo[any_ok]
            center[done, slot] = cand[np.flatnonzero(any_ok), first[any_ok]]
            placed[done, slot] = True
            todo = todo[~any_ok]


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
