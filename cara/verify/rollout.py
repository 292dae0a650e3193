"""Deterministic rollouts of a policy on validation episodes."""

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


def evaluate(
    policy,
    env,
    *,
    seeds: Sequence[int] | None = None,
    scenarios: Sequence | None = None,
) -> RolloutStats:
    """Roll ``policy`` out once per seed (``env.reset(seed=s)``) or per scenario
    (``env.reset(options={"scenario": s})``), deterministically.

    env : a single (non-vectorised) safe-reach env; policy : has ``predict(obs, deterministic)``.
    """
    if (seeds is None) == (scenarios is None):
        raise ValueError("give exactly one of seeds or scenarios")
    runs = (
        [dict(seed=int(s)) for s in seeds]
        if seeds is not None
        else [dict(options={"scenario": s}) for s in scenarios]
    )
    safe = succ = coll = 0
    fmax, returns = 0.0, []
    for kwargs in runs:
        obs, info = env.reset(**kwargs)
        collided, ret, done = False, 0.0, False
        while not done:
            action, _ = policy.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, info = env.step(action)
            ret += float(reward)
            collided |= bool(info["collided"])
            fmax = max(fmax, float(info["max_contact_force"]))
            done = terminated or truncated
        success = bool(info["is_success"])
        succ += success
        coll += collided
        safe += success and not collided
        returns.append(ret)
    n = len(runs)
    return RolloutStats(n, safe / n, succ / n, coll / n, fmax, float(np.mean(returns)))
