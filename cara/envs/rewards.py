"""Vectorised rewards of the seed paper, section IV.A, eq. (5)-(7). Pure numpy, no engine.

The collision information is read from ``info`` (never from the goals), so relabelling the
desired goal (HER) changes the goal term only and keeps the collision penalty.

Shapes: ``achieved``, ``desired`` are (3,) or (B, 3) float, metres, cell frame; ``info`` is one
dict (whose ``"obstacle_forces"`` is (n,) or (B, n) newtons) or a sequence / object array of B
such dicts (as stable-baselines3's HER passes them).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from cara.envs.config import RewardConfig
from cara.errors import ConfigError

__all__ = ["obstacle_forces_from_info", "reward_components", "goal_distance"]

_FORCES_KEY = "obstacle_forces"


def goal_distance(achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """Euclidean distance, (...,) metres, of (..., 3) achieved and desired goals."""
    a = np.asarray(achieved, dtype=float)
    d = np.asarray(desired, dtype=float)
    return np.linalg.norm(a - d, axis=-1)


def obstacle_forces_from_info(info) -> np.ndarray:
    """Per-obstacle contact forces from ``info``: (n,) for one dict, (B, n) for a batch.

    Raises ConfigError if ``info`` lacks ``"obstacle_forces"`` (the collision term must come
    from the environment's contact measurement, never be guessed).
    """
    if isinstance(info, Mapping):
        if _FORCES_KEY not in info:
            raise ConfigError(
                "info has no collision information",
                key_path=f"info[{_FORCES_KEY!r}]",
                found=repr(sorted(info)),
                expected=(
                    f"a dict with {_FORCES_KEY!r} from SafeReachEnv.step (with SB3's "
                    "HerReplayBuffer pass replay_buffer_kwargs={'copy_info_dict': True})"
                ),
            )
        return np.asarray(info[_FORCES_KEY], dtype=float)
    items = list(np.asarray(info, dtype=object).reshape(-1))
    if not items:
        raise ConfigError(
            "info is empty", key_path="info", found="[]", expected="one dict per transition"
        )
    return np.stack([obstacle_forces_from_info(item) for item in items])


def reward_components(
    achieved: np.ndarray, desired: np.ndarray, forces: np.ndarray, cfg: RewardConfig
) -> np.ndarray:
    """Reward components, (..., k) float, for the goals and (..., n) obstacle forces (N).

    ``k`` is 1 (``sparse``: the sum), 2 (``hra2``: goal, collision) or 1 + n (``hran``: goal,
    then one per obstacle). The leading shapes broadcast (one force row against a batch of goals).
    """
    d = goal_distance(achieved, desired)
    f = np.asarray(forces, dtype=float)
    goal = -cfg.alpha_goal * (d > cfg.distance_threshold).astype(float)
    hit = f > cfg.force_threshold  # (..., n)
    if cfg.mode == "hran":
        coll = -cfg.alpha_collision * hit.astype(float)
        lead = np.broadcast_shapes(goal.shape, coll.shape[:-1])
        goal = np.broadcast_to(goal, lead)[..., None]
        coll = np.broadcast_to(coll, lead + coll.shape[-1:])
        return np.concatenate([goal, coll], axis=-1)
    any_hit = hit.any(axis=-1) if hit.shape[-1] else np.zeros(hit.shape[:-1], dtype=bool)
    coll = -cfg.alpha_collision * any_hit.astype(float)
    goal, coll = np.broadcast_arrays(goal, coll)
    if cfg.mode == "hra2":
        return np.stack([goal, coll], axis=-1)
    return (goal + coll)[..., None]
