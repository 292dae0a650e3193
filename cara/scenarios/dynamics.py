"""Seeded motion of dynamic box obstacles, stepped by the environment.

Model (cell frame, metres, m/s):

- A dynamic obstacle starts in the border band outside the table (see :func:`sample_border`),
  with a velocity aimed towards the goal, tilted uniformly within a cone of half-angle
  ``direction_jitter`` rad (:func:`aimed_directions`), and a speed drawn uniformly from
  ``[min_speed, max_speed]``.
- Direction changes come as a Poisson process of rate ``change_rate`` (1/s): at each change the
  new direction points towards the goal with probability ``toward_probability``, else away from
  it, tilted uniformly within the same cone; the speed is drawn again.
- The speed never exceeds ``max_speed`` (0.6 m/s by default): every velocity is clipped.
- Vertically, an obstacle bounces between the table top and the workspace ceiling; when its
  centre leaves the workspace box in x or y it has left the workplace, and a new obstacle (same
  size) replaces it, starting in the border band with a velocity aimed towards the goal with
  the same jitter as at the start (not exactly at it: a replacement aimed exactly at the goal
  would hit an arm holding the goal almost surely).

The process is deterministic: the same seed and the same sequence of ``dt`` give the same
trajectory. Static obstacles and empty slots never move.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "DynamicObstacleProcess",
    "DynamicsParams",
    "ObstacleTrajectory",
    "aimed_directions",
    "cone_directions",
    "directions_to",
    "sample_border",
]


@dataclass(frozen=True)
class DynamicsParams:
    """Parameters of the dynamic-obstacle process (shared by a whole scenario set).

    max_speed : float, m/s -- no obstacle ever moves faster (default 0.6).
    min_speed : float, m/s -- slowest speed drawn at a (re)start or a direction change.
    change_rate : float, 1/s -- mean rate of random direction changes (Poisson process).
    toward_probability : float -- probability that a new direction points towards the goal
        (otherwise away from it).
    direction_jitter : float, rad -- half-angle of the cone around the goal direction (or the
        direction away from it) in which a start, replacement or new direction is drawn
        uniformly.
    border : float, metres -- width of the band outside the table edge where dynamic obstacles
        (re)start.
    """

    max_speed: float = 0.6
    min_speed: float = 0.1
    change_rate: float = 0.5
    toward_probability: float = 0.5
    direction_jitter: float = 0.35
    border: float = 0.20


def sample_border(
    rng: np.random.Generator,
    n: int,
    table_lo_xy: np.ndarray,
    table_hi_xy: np.ndarray,
    border: float,
) -> np.ndarray:
    """Points uniformly distributed over the band of width ``border`` around a rectangle.

    table_lo_xy, table_hi_xy : (2,) float, metres -- the table top's corners (cell frame).
    Returns (n, 2) float, metres: x, y outside the table and at most ``border`` beyond its edge
    (in the max norm: the band is the grown rectangle minus the table).
    """
    lo = np.asarray(table_lo_xy, dtype=float)
    hi = np.asarray(table_hi_xy, dtype=float)
    w, h = hi - lo
    b = float(border)
    # Four strips: bottom and top (full outer width), left and right (table height).
    areas = np.array([(w + 2 * b) * b, (w + 2 * b) * b, b * h, b * h])
    strip = rng.choice(4, size=n, p=areas / areas.sum())
    u = rng.random((n, 2))
    out = np.empty((n, 2))
    # x, y ranges of each strip.
    x0 = np.array([lo[0] - b, lo[0] - b, lo[0] - b, hi[0]])
    xw = np.array([w + 2 * b, w + 2 * b, b, b])
    y0 = np.array([lo[1] - b, hi[1], lo[1], lo[1]])
    yw = np.array([b, b, h, h])
    out[:, 0] = x0[strip] + u[:, 0] * xw[strip]
    out[:, 1] = y0[strip] + u[:, 1] * yw[strip]
    return out


def directions_to(start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Unit vectors from ``start`` (..., 3) to ``target`` (..., 3); +x where they coincide."""
    d = np.asarray(target, dtype=float) - np.asarray(start, dtype=float)
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    fallback = np.zeros_like(d)
    fallback[..., 0] = 1.0
    return np.where(norm > 1e-12, d / np.maximum(norm, 1e-12), fallback)


def cone_directions(axis: np.ndarray, half_angle: float, u: np.ndarray) -> np.ndarray:
    """Unit vectors (n, 3) uniformly distributed on the spherical cap of ``half_angle`` rad
    around the unit ``axis`` (n, 3), from uniform numbers ``u`` (n, 2) in [0, 1)."""
    axis = np.asarray(axis, dtype=float).reshape(-1, 3)
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    cos_t = 1.0 - u[:, 0] * (1.0 - np.cos(float(half_angle)))
    sin_t = np.sqrt(np.maximum(1.0 - cos_t**2, 0.0))
    phi = 2.0 * np.pi * u[:, 1]
    # An orthonormal pair perpendicular to each axis.
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(axis, e1)
    return (
        cos_t[:, None] * axis
        + (sin_t * np.cos(phi))[:, None] * e1
        + (sin_t * np.sin(phi))[:, None] * e2
    )


def aimed_directions(
    rng: np.random.Generator, start: np.ndarray, target: np.ndarray, jitter: float
) -> np.ndarray:
    """Unit vectors (n, 3) from ``start`` (n, 3) towards ``target`` ((n, 3) or (3,)), tilted
    uniformly within a cone of half-angle ``jitter`` rad (:func:`cone_directions`): the rule of
    a dynamic obstacle's start and of its replacements."""
    start = np.asarray(start, dtype=float).reshape(-1, 3)
    return cone_directions(directions_to(start, target), jitter, rng.random((len(start), 2)))


@dataclass(frozen=True)
class ObstacleTrajectory:
    """A sampled run of a :class:`DynamicObstacleProcess`.

    times : (S + 1,) float, s.
    center : (S + 1, K, 3) float, metres, cell frame.
    velocity : (S + 1, K, 3) float, m/s.
    respawned : (S + 1, K) bool -- a new obstacle replaced the slot's old one at that sample.
    """

    times: np.ndarray
    center: np.ndarray
    velocity: np.ndarray
    respawned: np.ndarray


class DynamicObstacleProcess:
    """The moving obstacles of one scenario; the environment calls :meth:`step` with its dt.

    center, half_size, velocity : (K, 3) float -- initial state (metres, m/s, cell frame).
    dynamic, active : (K,) bool -- which slots move / hold an obstacle.
    goal : (3,) float, metres. workspace_lower, workspace_upper : (3,) float, metres.
    table_lower_xy, table_upper_xy : (2,) float -- table top rectangle (for respawns).
    params : :class:`DynamicsParams`. seed : int.
    """

    def __init__(
        self,
        center,
        half_size,
        velocity,
        dynamic,
        active,
        goal,
        workspace_lower,
        workspace_upper,
        table_lower_xy,
        table_upper_xy,
        params: DynamicsParams,
        seed: int,
    ) -> None:
        self._center = np.array(center, dtype=float).reshape(-1, 3)
        self._half = np.array(half_size, dtype=float).reshape(-1, 3)
        self._velocity = np.array(velocity, dtype=float).reshape(-1, 3)
        self._moving = np.asarray(dynamic, dtype=bool) & np.asarray(active, dtype=bool)
        self._goal = np.array(goal, dtype=float).reshape(3)
        self._ws_lo = np.array(workspace_lower, dtype=float).reshape(3)
        self._ws_hi = np.array(workspace_upper, dtype=float).reshape(3)
        self._table_lo = np.array(table_lower_xy, dtype=float).reshape(2)
        self._table_hi = np.array(table_upper_xy, dtype=float).reshape(2)
        self._p = params
        self._rng = np.random.default_rng(int(seed))
        self._time = 0.0
        self._velocity[~self._moving] = 0.0
        self._velocity = _clip_speed(self._velocity, params.max_speed)

    @classmethod
    def from_scenario(cls, scenario) -> DynamicObstacleProcess:
        """The process of a :class:`~cara.scenarios.types.Scenario` (its obstacles, goal, seed)."""
        obs = scenario.obstacles
        k = len(obs)
        top = scenario.table_center + scenario.table_half_size
        low = scenario.table_center - scenario.table_half_size
        return cls(
            center=np.array([o.center for o in obs]).reshape(k, 3),
            half_size=np.array([o.half_size for o in obs]).reshape(k, 3),
            velocity=np.array([o.velocity for o in obs]).reshape(k, 3),
            dynamic=np.array([o.dynamic for o in obs], dtype=bool),
            active=np.ones(k, dtype=bool),
            goal=scenario.goal,
            workspace_lower=scenario.workspace_lower,
            workspace_upper=scenario.workspace_upper,
            table_lower_xy=low[:2],
            table_upper_xy=top[:2],
            params=scenario.dynamics,
            seed=scenario.process_seed,
        )

    @property
    def time(self) -> float:
        """Seconds stepped so far."""
        return self._time

    @property
    def center(self) -> np.ndarray:
        """(K, 3) float, metres -- current centres (a copy)."""
        return self._center.copy()

    @property
    def velocity(self) -> np.ndarray:
        """(K, 3) float, m/s -- current velocities (a copy)."""
        return self._velocity.copy()

    @property
    def half_size(self) -> np.ndarray:
        """(K, 3) float, metres (a copy)."""
        return self._half.copy()

    def step(self, dt: float) -> np.ndarray:
        """Advance by ``dt`` seconds (> 0); returns (K,) bool: slots replaced by a new obstacle."""
        if not dt > 0:
            raise ValueError(f"dt must be > 0 s, got {dt!r}")
        p, rng, m = self._p, self._rng, self._moving
        k = len(self._center)
        # Fixed draws per step keep the random stream aligned whatever happens.
        u_change = rng.random(k)
        u_toward = rng.random(k)
        u_cone = rng.random((k, 2))
        speed = rng.uniform(p.min_speed, p.max_speed, k)
        change = m & (u_change < -np.expm1(-p.change_rate * dt))
        if change.any():
            to_goal = directions_to(self._center[change], self._goal)
            sign = np.where(u_toward[change] < p.toward_probability, 1.0, -1.0)[:, None]
            d = cone_directions(sign * to_goal, p.direction_jitter, u_cone[change])
            self._velocity[change] = d * speed[change, None]
        self._center[m] += self._velocity[m] * dt
        # Bounce between the table top and the ceiling.
        z_lo = self._ws_lo[2] + self._half[:, 2]
        z_hi = self._ws_hi[2] - self._half[:, 2]
        below = m & (self._center[:, 2] < z_lo)
        above = m & (self._center[:, 2] > z_hi)
        self._center[below, 2] = np.minimum(2 * z_lo[below] - self._center[below, 2], z_hi[below])
        self._center[above, 2] = np.maximum(2 * z_hi[above] - self._center[above, 2], z_lo[above])
        self._velocity[below | above, 2] *= -1.0
        # Leaving the workplace in x or y: replace.
        xy = self._center[:, :2]
        out = m & np.any((xy < self._ws_lo[:2]) | (xy > self._ws_hi[:2]), axis=1)
        if out.any():
            n = int(out.sum())
            new_xy = sample_border(rng, n, self._table_lo, self._table_hi, p.border)
            zl, zh = z_lo[out], z_hi[out]
            new_z = zl + rng.random(n) * np.maximum(zh - zl, 0.0)
            self._center[out] = np.column_stack([new_xy, new_z])
            # Aimed towards the goal with the start's jitter (not exactly at it).
            v = aimed_directions(rng, self._center[out], self._goal, p.direction_jitter)
            self._velocity[out] = v * rng.uniform(p.min_speed, p.max_speed, n)[:, None]
        self._velocity = _clip_speed(self._velocity, p.max_speed)
        self._time += float(dt)
        return out

    def trajectory(self, n_steps: int, dt: float) -> ObstacleTrajectory:
        """Run ``n_steps`` steps of ``dt`` from the current state; returns every sample."""
        k = len(self._center)
        center = np.empty((n_steps + 1, k, 3))
        velocity = np.empty((n_steps + 1, k, 3))
        respawned = np.zeros((n_steps + 1, k), dtype=bool)
        times = self._time + dt * np.arange(n_steps + 1)
        center[0], velocity[0] = self._center, self._velocity
        for s in range(1, n_steps + 1):
            respawned[s] = self.step(dt)
            center[s], velocity[s] = self._center, self._velocity
        return ObstacleTrajectory(times, center, velocity, respawned)


def _clip_speed(v: np.ndarray, vmax: float) -> np.ndarray:
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(s > vmax, v * (vmax / np.maximum(s, 1e-12)), v)
