"""The blocked split: scenarios the straight line loses and a planner wins.

:func:`blocked_split` draws candidate scenarios from a *static* strategy's training distribution
(:func:`cara.scenarios.generate`, ``split="train"``, in rounds of ``round_size`` with seeds
derived from ``seed``) and keeps, in draw order, those that

1. are winnable (:func:`cara.envs.winnable.winnable`: a contact-free arm configuration with
   the TCP at the goal exists);
2. are *blocked*: the truly straight motion (:class:`cara.verify.baselines.StraightLinePolicy`,
   direction kept) rolled out in the env touches a box with some part of the arm;
3. are *solved*: :class:`cara.planning.rrt.RRTConnectPlanner` (seed ``planner_seed``) found a
   path whose replay in the env is contact-free and ends at the goal,

until ``n`` are kept. The set's ``split`` is ``"blocked"``; its warnings record the candidate
counts of every stage (the file header of ``cara scenarios --split blocked``).

The planner seed of the split defaults to ``seed + SPLIT_PLANNER_SEED_OFFSET``, so a planner
verified on the split with a small seed (``cara verify --policy planner --seed S``) plans
afresh rather than replaying the plans that selected the scenarios.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from cara.errors import ScenarioError

__all__ = [
    "BLOCKED",
    "SPLIT_PLANNER_SEED_OFFSET",
    "BlockedStats",
    "blocked_split",
    "straight_line_blocked",
]

BLOCKED = "blocked"
SPLIT_PLANNER_SEED_OFFSET = 7919
#: ScenarioBatch arrays shared by all scenarios of a set (not stacked per scenario).
_SHARED = ("human_times", "workspace_lower", "workspace_upper", "table_center", "table_half_size")


@dataclass(frozen=True)
class BlockedStats:
    """Counts of :func:`blocked_split`: candidates drawn, winnable, blocked (straight line
    touched a box), solved (planner), kept (= n); rounds; plan times (s) of the blocked ones."""

    candidates: int
    winnable: int
    blocked: int
    solved: int
    kept: int
    rounds: int
    plan_time_mean_s: float
    plan_time_max_s: float

    def note(self, planner_seed: int) -> str:
        return (
            f"blocked split: {self.candidates} candidates drawn in {self.rounds} round(s), "
            f"{self.winnable} winnable, {self.blocked} of those blocked for the straight line, "
            f"{self.solved} solved by RRT-Connect (seed {planner_seed}; plan time mean "
            f"{self.plan_time_mean_s:.3f} s, max {self.plan_time_max_s:.3f} s); kept {self.kept}"
        )


def _round_seed(seed: int, r: int) -> int:
    return int(np.random.SeedSequence([int(seed), int(r)]).generate_state(1, np.uint32)[0])


def _concat(batches: list, picks: list[np.ndarray], seed: int):
    first = batches[0]
    fields = {}
    for name in first.ARRAY_FIELDS:
        if name in _SHARED:
            fields[name] = getattr(first, name)
        elif name == "index":
            continue
        else:
            fields[name] = np.concatenate(
                [np.asarray(getattr(b, name))[p] for b, p in zip(batches, picks, strict=True)]
            )
    n = len(fields["goal"])
    return dataclasses.replace(
        first, **fields, index=np.arange(n, dtype=np.int64), seed=int(seed), split=BLOCKED
    )


def straight_line_blocked(env, scenarios) -> np.ndarray:
    """(n,) bool: whether the truly straight motion (:class:`StraightLinePolicy`, direction
    kept) rolled out in ``env`` touches an obstacle with some part of the arm, per scenario
    (criterion 2 of the module docstring; no planner)."""
    from cara.verify.baselines import StraightLinePolicy
    from cara.verify.rollout import rollout_episodes

    recs = rollout_episodes(StraightLinePolicy(env.config.step_size), env, scenarios=scenarios)
    return np.array([rec.collided for rec in recs], dtype=bool)


def blocked_split(
    env,
    context,
    strategy,
    n: int,
    seed: int,
    *,
    planner_seed: int | None = None,
    round_size: int = 1000,
    max_candidates: int = 200_000,
    progress=None,
):
    """``(ScenarioSet, BlockedStats)``: ``n`` blocked scenarios (see the module docstring).

    env : the :class:`cara.envs.SafeReachEnv` of ``context``'s cell (with >= 3 box slots);
    context : :class:`cara.scenarios.ScenarioContext`; strategy : a static strategy (no moving
    boxes, no person) -- a Strategy, a name or a YAML path; n : >= 1; seed : >= 0.
    Raises ScenarioError for a non-static strategy, bad n / seed, or when ``max_candidates``
    draws yield fewer than ``n``.
    """
    from cara.envs.winnable import winnable
    from cara.planning.rrt import RRTConnectPlanner
    from cara.scenarios.generate import ScenarioSet, WinnabilityRecord, _resolve, generate

    strat = _resolve(strategy)
    o = strat.obstacles
    if (o.count.max > 0 and o.dynamic_share > 0) or strat.human.share > 0:
        raise ScenarioError(
            "the blocked split needs a static strategy",
            key_path="strategy",
            found=f"{strat.name}: dynamic_share {o.dynamic_share}, human.share {strat.human.share}",
            expected="static boxes only (e.g. static3)",
        )
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
        raise ScenarioError("bad scenario count", key_path="n", found=repr(n), expected=">= 1")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ScenarioError("bad seed", key_path="seed", found=repr(seed), expected=">= 0")
    pseed = int(seed) + SPLIT_PLANNER_SEED_OFFSET if planner_seed is None else int(planner_seed)
    planner = RRTConnectPlanner(env, seed=pseed)
    batches, picks, times = [], [], []
    counts = dict(candidates=0, winnable=0, blocked=0, solved=0)
    kept, r = 0, 0
    while kept < n:
        if counts["candidates"] >= max_candidates:
            raise ScenarioError(
                "too few blocked scenarios",
                key_path="n",
                found=f"{kept} after {counts['candidates']} candidates",
                expected=f"{n} (raise max_candidates, or use a strategy that blocks more)",
            )
        cand = generate(context, strat, "train", round_size, _round_seed(seed, r))
        r += 1
        scen = list(cand)
        counts["candidates"] += len(scen)
        ok = np.flatnonzero(winnable(env, scen).ok)
        counts["winnable"] += len(ok)
        hit = straight_line_blocked(env, [scen[i] for i in ok])
        pick = []
        for i, blocked in zip(ok, hit, strict=True):
            if kept >= n:
                break
            if not blocked:
                continue
            counts["blocked"] += 1
            plan = planner.plan(scen[i])
            times.append(plan.plan_time_s)
            if plan.solved:
                counts["solved"] += 1
                pick.append(i)
                kept += 1
        batches.append(cand.batch)
        picks.append(np.array(pick, dtype=int))
        if progress is not None:
            progress(kept, n, counts["candidates"])
    stats = BlockedStats(
        **counts,
        kept=kept,
        rounds=r,
        plan_time_mean_s=float(np.mean(times)) if times else 0.0,
        plan_time_max_s=float(np.max(times)) if times else 0.0,
    )
    result = ScenarioSet.of_context(
        _concat(batches, picks, seed),
        strat,
        context,
        warnings=(stats.note(pseed),),
        winnability=WinnabilityRecord(
            checked=True,
            method=str(getattr(env.winnability_check(), "description", "cara.envs.winnable")),
        ),
    )
    return result, stats
