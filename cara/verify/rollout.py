"""Deterministic rollouts of a policy on validation episodes (batched over several envs)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["RolloutStats", "evaluate"]


@dataclass(frozen=True)
class RolloutStats:
    """Outcome of ``episodes`` validation rollouts.

    safe_success : share of episodes ending at the goal with no contact in the whole episode.
    success : share ending at the goal (``info["is_success"]`` at the last step).
    collision : share with any contact (``info["collided"]`` at any step).
    max_contact_force : highest contact force seen, newtons.
    mean_return : mean undiscounted return.
    """

    episodes: int
    safe_success: float
    success: float
    collision: float
    max_contact_force: float
    mean_return: float

    def to_dict(self) -> dict:
        return asdict(self)


def _stack(obs_list: list[dict]) -> dict:
    return {k: np.stack([o[k] for o in obs_list]) for k in obs_list[0]}


def evaluate(
    policy,
    env,
    *,
    seeds: Sequence[int] | None = None,
    scenarios: Sequence | None = None,
) -> RolloutStats:
    """Roll ``policy`` out once per seed (``env.reset(seed=s)``) or per scenario
    (``env.reset(options={"scenario": s})``), deterministically.

    env : one (non-vectorised) safe-reach env, or a sequence of B such envs (identically
        configured): episodes then run B at a time in lockstep and the policy is queried once
        per step on the (B, ...) stacked observations, which is what makes per-epoch validation
        cheap. The result does not depend on B except through float rounding of the batched
        network evaluation.
    policy : has ``predict(obs, deterministic=True)`` accepting a batch of Dict observations.
    """
    if (seeds is None) == (scenarios is None):
        raise ValueError("give exactly one of seeds or scenarios")
    runs = (
        [dict(seed=int(s)) for s in seeds]
        if seeds is not None
        else [dict(options={"scenario": s}) for s in scenarios]
    )
    envs = list(env) if isinstance(env, (list, tuple)) else [env]
    if not envs:
        raise ValueError("evaluate() needs at least one env")
    safe = succ = coll = 0
    fmax, returns = 0.0, []
    for start in range(0, len(runs), len(envs)):
        chunk = runs[start : start + len(envs)]
        group = envs[: len(chunk)]
        obs = [e.reset(**kw)[0] for e, kw in zip(group, chunk, strict=True)]
        b = len(group)
        collided = np.zeros(b, dtype=bool)
        success = np.zeros(b, dtype=bool)
        ret = np.zeros(b)
        active = np.ones(b, dtype=bool)
        while active.any():
            idx = np.flatnonzero(active)
            actions, _ = policy.predict(_stack([obs[i] for i in idx]), deterministic=True)
            for j, i in enumerate(idx):
                o, reward, terminated, truncated, info = group[i].step(actions[j])
                obs[i] = o
                ret[i] += float(reward)
                collided[i] |= bool(info["collided"])
                fmax = max(fmax, float(info["max_contact_force"]))
                if terminated or truncated:
                    active[i] = False
                    success[i] = bool(info["is_success"])
        succ += int(success.sum())
        coll += int(collided.sum())
        safe += int((success & ~collided).sum())
        returns.extend(ret.tolist())
    n = len(runs)
    return RolloutStats(n, safe / n, succ / n, coll / n, fmax, float(np.mean(returns)))
