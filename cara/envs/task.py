"""The safe-reach task: reward and success of the seed paper, section IV.A, eq. (5)-(7).
Pure numpy, no engine.

:class:`SafeReachTask` is what an environment asks about a step (:meth:`SafeReachTask.evaluate`:
reward components, goal distance, success, collision), about the end of an episode
(:meth:`SafeReachTask.terminates`) and, for HER, about relabelled goals
(:meth:`SafeReachTask.compute_reward_components`); the vectorised terms underneath are
:func:`reward_components`, :func:`goal_distance` and :func:`obstacle_forces_from_info`.

The collision information is read from ``info`` (never from the goals), so relabelling the
desired goal (HER) changes the goal term only and keeps the collision penalty.

Shapes: ``achieved``, ``desired`` are (3,) or (B, 3) float, metres, cell frame; ``info`` is one
dict (whose ``"obstacle_forces"`` is (n,) or (B, n) newtons) or a sequence / object array of B
such dicts (as stable-baselines3's HER passes them).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from cara.envs.config import FORCE_INDICATOR_CAP_N, RewardConfig, check_end_at_success
from cara.errors import ConfigError

__all__ = [
    "SafeReachTask",
    "StepOutcome",
    "goal_distance",
    "obstacle_forces_from_info",
    "reward_components",
]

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


@dataclass(frozen=True)
class StepOutcome:
    """What the task makes of one step (:meth:`SafeReachTask.evaluate`).

    forces : (n,) N -- the contact-force indicators per collision object, capped at
        :data:`cara.envs.config.FORCE_INDICATOR_CAP_N`; max_force : N, their maximum (0 if n = 0).
    components : (k,) reward components (:func:`reward_components`); their sum is the reward.
    distance : m, TCP to goal; success : ``distance <= delta``; collided : ``max_force >
        force_threshold``.
    """

    forces: np.ndarray
    max_force: float
    components: np.ndarray
    distance: float
    success: bool
    collided: bool

    @property
    def reward(self) -> float:
        """The step reward: the sum of :attr:`components`."""
        return float(np.sum(self.components))


@dataclass(frozen=True)
class SafeReachTask:
    """Reach the goal with the TCP without touching a box or the person (seed paper IV.A).

    reward : :class:`cara.envs.config.RewardConfig` (mode, weights, thresholds);
    n_objects : collision objects the collision terms count (box slots, plus the person as one);
    end_at_success : one of :data:`cara.envs.config.END_AT_SUCCESS` (see :meth:`terminates`).
    """

    reward: RewardConfig
    n_objects: int
    end_at_success: str = "dynamic"

    def __post_init__(self) -> None:
        check_end_at_success(self.end_at_success)

    @classmethod
    def from_config(cls, config) -> SafeReachTask:
        """The task of a :class:`cara.envs.config.EnvConfig`."""
        return cls(config.reward, config.n_collision_objects, config.end_at_success)

    @property
    def n_components(self) -> int:
        """Number of reward components (1 ``sparse``, 2 ``hra2``, 1 + n ``hran``)."""
        return self.reward.n_components(self.n_objects)

    def evaluate(self, achieved, desired, forces) -> StepOutcome:
        """The :class:`StepOutcome` of a step: achieved, desired (3,) m; forces (n,) N (raw
        solver forces per collision object; capped here)."""
        f = np.minimum(forces, FORCE_INDICATOR_CAP_N)
        fmax = float(f.max()) if f.size else 0.0
        dist = float(goal_distance(achieved, desired))
        return StepOutcome(
            forces=f,
            max_force=fmax,
            components=reward_components(achieved, desired, f, self.reward),
            distance=dist,
            success=bool(dist <= self.reward.distance_threshold),
            collided=bool(fmax > self.reward.force_threshold),
        )

    def terminates(self, safe_success: bool, moving_scene: bool) -> bool:
        """Whether an episode ends at this step: at its first safe success, when
        ``end_at_success`` is ``always``, or ``dynamic`` and ``moving_scene`` (a moving box or
        a person in the scenario); never with ``never``."""
        if not safe_success:
            return False
        if self.end_at_success == "dynamic":
            return bool(moving_scene)
        return self.end_at_success == "always"

    def compute_reward_components(self, achieved, desired, info) -> np.ndarray:
        """(batch, k) (or (k,) for one transition) reward components of achieved / desired
        goals (..., 3); the collision terms come from ``info["obstacle_forces"]`` (recorded at
        the step), so a relabelled ``desired`` changes the goal term only."""
        forces = obstacle_forces_from_info(info)
        return reward_components(achieved, desired, forces, self.reward)

    def compute_reward(self, achieved, desired, info):
        """The reward, vectorised: (batch,) float, or a float for one transition."""
        total = self.compute_reward_components(achieved, desired, info).sum(axis=-1)
        return float(total) if np.ndim(total) == 0 else total
