"""Scripted reference policies for verification: what a learned policy must beat.

Every policy here has ``predict(obs, deterministic=True) -> (actions (B, 3) float32 in
[-1, 1], None)`` on a batch of Dict observations (or one observation), in any observation frame
(the action is expressed in the frame of the goal difference; every frame of :mod:`cara.envs`
has z up, so "up" is the same in all of them).

- :class:`StraightLinePolicy` -- the TCP along the straight line to the goal at full speed, the
  direction kept (the displacement is scaled down as a whole until every axis fits in
  [-1, 1]); obstacles ignored. Its safe success on a set is the share of episodes whose boxes
  never meet the arm moving along that line.
- :class:`AxisClippedPolicy` -- the earlier "straight-line" script: each axis of the
  displacement clipped to [-1, 1] separately, so the path bends (diagonal first, then along
  the remaining axes). Kept to reproduce figures measured with it (docs/results.md says which).
- :class:`LiftOverPolicy` -- lift the TCP above the highest box, cross at that height, descend
  onto the goal (the issue's "15-line script").
- :class:`RandomPolicy` -- uniform random actions from a seeded generator.

A policy that ``stationary`` marks (its action depends only on the current observation) lets
:func:`cara.verify.rollout_episodes` stop a static episode early once the state repeats.
The planner baseline is :class:`cara.planning.policy.PlannerPolicy`.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "AxisClippedPolicy",
    "LiftOverPolicy",
    "RandomPolicy",
    "SCRIPTED_POLICIES",
    "StraightLinePolicy",
    "keep_direction",
]

#: Names of the scripted policies of :func:`cara.verify.baselines` (``cara verify --policy``).
SCRIPTED_POLICIES: tuple[str, ...] = ("straight", "liftover", "random", "axisclip")


def keep_direction(a: np.ndarray) -> np.ndarray:
    """Actions (..., 3) scaled down, each row as a whole, so that every entry lies in [-1, 1]."""
    a = np.asarray(a, dtype=float)
    big = np.max(np.abs(a), axis=-1, keepdims=True)
    return (a / np.maximum(big, 1.0)).astype(np.float32)


def _check_step(step_size: float) -> float:
    if not step_size > 0:
        raise ValueError(f"step_size must be > 0 m; got {step_size!r}")
    return float(step_size)


class StraightLinePolicy:
    """Full speed along the straight line to the goal (direction kept), obstacles ignored.

    step_size : metres of TCP displacement per unit action (the env's ``config.step_size``).
    """

    stationary = True

    def __init__(self, step_size: float) -> None:
        self.step_size = _check_step(step_size)

    def predict(self, obs, deterministic: bool = True):
        delta = np.asarray(obs["desired_goal"], float) - np.asarray(obs["achieved_goal"], float)
        return keep_direction(delta / self.step_size), None


class AxisClippedPolicy:
    """Each axis of the goal displacement clipped to [-1, 1] separately (a bent path: the
    earlier ``StraightLinePolicy``); obstacles ignored."""

    stationary = True

    def __init__(self, step_size: float) -> None:
        self.step_size = _check_step(step_size)

    def predict(self, obs, deterministic: bool = True):
        delta = np.asarray(obs["desired_goal"], float) - np.asarray(obs["achieved_goal"], float)
        return np.clip(delta / self.step_size, -1.0, 1.0).astype(np.float32), None


class LiftOverPolicy:
    """Lift over the boxes, cross, descend.

    The crossing height is ``clearance`` above the highest active box top (from the observed
    box centres and half sizes), at least the goal's height, at most ``ceiling`` (the motion
    box top in the observation frame, so the script never pushes against the clip). While the
    TCP is more than ``xy_tolerance`` (m) from the goal horizontally it first rises straight up
    to that height, then moves at it towards the point above the goal; then it goes straight
    to the goal. Directions kept as in :class:`StraightLinePolicy`.

    step_size : m per unit action; n_obstacles : box slots in the observation (the env's
    ``config.n_obstacles``); ceiling : m, observation frame (None: no cap).
    """

    stationary = True

    def __init__(
        self,
        step_size: float,
        n_obstacles: int,
        ceiling: float | None = None,
        clearance: float = 0.10,
        xy_tolerance: float = 0.02,
    ) -> None:
        self.step_size = _check_step(step_size)
        self.n_obstacles = int(n_obstacles)
        self.ceiling = None if ceiling is None else float(ceiling)
        self.clearance = float(clearance)
        self.xy_tolerance = float(xy_tolerance)

    @classmethod
    def for_env(cls, env, **kwargs) -> LiftOverPolicy:
        """The script with the env's step size, box slots and motion-box ceiling."""
        origin, _ = env.frame_pose()
        ceiling = float(env.cell.motion_upper[2] - origin[2]) - 0.01
        return cls(env.config.step_size, env.config.n_obstacles, ceiling=ceiling, **kwargs)

    def predict(self, obs, deterministic: bool = True):
        tcp = np.atleast_2d(np.asarray(obs["achieved_goal"], float))
        goal = np.atleast_2d(np.asarray(obs["desired_goal"], float))
        o = np.atleast_2d(np.asarray(obs["observation"], float))
        k = self.n_obstacles
        boxes = o[:, 6 : 6 + 10 * k].reshape(len(o), k, 10)
        top = tcp[:, None, 2] + boxes[..., 2] + boxes[..., 8]  # centre z + half z, frame
        top = np.where(boxes[..., 9] > 0.5, top, -np.inf)
        cross = np.maximum(top.max(axis=1, initial=-np.inf) + self.clearance, goal[:, 2])
        if self.ceiling is not None:
            cross = np.minimum(cross, self.ceiling)
        d = goal - tcp
        far = np.hypot(d[:, 0], d[:, 1]) > self.xy_tolerance
        low = tcp[:, 2] < cross - 1e-3
        a = d.copy()
        lift = far & low
        a[lift] = 0.0
        a[lift, 2] = cross[lift] - tcp[lift, 2]
        move = far & ~low
        a[move, 2] = cross[move] - tcp[move, 2]
        out = keep_direction(a / self.step_size)
        return (out if np.ndim(obs["achieved_goal"]) > 1 else out[0]), None


class RandomPolicy:
    """Uniform random actions in [-1, 1]^3 from ``numpy.random.default_rng(seed)`` (drawn in
    the order the rollout asks: results depend on the seed and on the batching)."""

    stationary = False

    def __init__(self, seed: int = 0) -> None:
        self._rng = np.random.default_rng(int(seed))

    def predict(self, obs, deterministic: bool = True):
        shape = np.shape(obs["achieved_goal"])
        return self._rng.uniform(-1.0, 1.0, shape).astype(np.float32), None
