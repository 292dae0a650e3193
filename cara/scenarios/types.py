"""The scenario types the environments consume.

Frames and units: every position is in the **cell frame** (x, y on the floor, z up, floor at
z = 0), in metres; velocities in m/s; times in seconds; angles in radians.

Two forms of the same data:

- :class:`ScenarioBatch`: structure of arrays, ``B`` scenarios with up to ``K`` obstacle slots
  and ``T`` human samples. This is what the generator produces and what the files hold; use it
  for speed (vectorised environments index it directly).
- :class:`Scenario`: one scenario as frozen dataclasses (:class:`BoxObstacle`,
  :class:`HumanMotion`), from ``batch[i]``. Arrays in it are read-only views/copies.

A dynamic obstacle's later motion is not stored: it is produced by
:class:`cara.scenarios.dynamics.DynamicObstacleProcess`, seeded with
``Scenario.process_seed``, which the environment steps with its own ``dt``. The same seed and the
same sequence of ``dt`` give the same trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.scenarios.dynamics import DynamicObstacleProcess, DynamicsParams

__all__ = [
    "SPLITS",
    "HUMAN_KINDS",
    "OBSTACLE_BANDS",
    "BoxObstacle",
    "HumanMotion",
    "Scenario",
    "ScenarioBatch",
]

#: The two scenario splits.
SPLITS: tuple[str, ...] = ("train", "validation")

#: Human motion kinds; the index is the code stored in ``ScenarioBatch.human_kind``.
HUMAN_KINDS: tuple[str, ...] = ("normal", "reach_into_zone", "lean_over_table", "sudden_approach")

#: Distance bands of static obstacles to the goal; index = code in ``ScenarioBatch.obstacle_band``
#: (-1: dynamic obstacle or empty slot; 3: validation placement on the goal grid).
OBSTACLE_BANDS: tuple[str, ...] = ("near", "mid", "far", "grid")


def _ro(a, dtype=float) -> np.ndarray:
    out = np.array(a, dtype=dtype, copy=True)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class BoxObstacle:
    """An axis-aligned box obstacle at the start of an episode.

    center : (3,) float, metres, cell frame.
    half_size : (3,) float, metres (half the edge lengths along x, y, z).
    velocity : (3,) float, m/s, cell frame; zeros for a static obstacle.
    dynamic : bool -- whether it moves (then its later motion comes from
        :class:`~cara.scenarios.dynamics.DynamicObstacleProcess`).
    band : str -- ``near`` / ``mid`` / ``far`` / ``grid`` for a static obstacle, ``border`` for a
        dynamic one (starts in the border band outside the table).
    """

    center: np.ndarray
    half_size: np.ndarray
    velocity: np.ndarray
    dynamic: bool
    band: str = ""

    def __post_init__(self) -> None:
        for name in ("center", "half_size", "velocity"):
            arr = _ro(getattr(self, name))
            if arr.shape != (3,):
                raise ValueError(f"BoxObstacle.{name} must have shape (3,), got {arr.shape}")
            object.__setattr__(self, name, arr)

    @property
    def lower(self) -> np.ndarray:
        """(3,) float, metres -- lower corner."""
        return self.center - self.half_size

    @property
    def upper(self) -> np.ndarray:
        """(3,) float, metres -- upper corner."""
        return self.center + self.half_size


@dataclass(frozen=True)
class HumanMotion:
    """A person's motion over an episode, in a compact parametric form the env can step.

    The body is a set of capsules (one per ISO/TS 15066 body region and side) sized from
    ``stature``; :func:`cara.scenarios.human.body_capsules` turns one sample of the pose
    parameters below into capsules, and :meth:`capsules_at` interpolates in time.

    kind : str -- one of :data:`HUMAN_KINDS`.
    stature : float, metres -- barefoot stature of this person.
    times : (T,) float, s -- sample times, from 0, increasing.
    root : (T, 3) float, metres, cell frame -- point on the floor under the pelvis (z = 0).
    yaw : (T,) float, rad -- heading of the person's front (0 = +x, counter-clockwise).
    lean : (T,) float, rad -- forward bend of the trunk about the hips (0 upright).
    hand_target : (T, 3) float, metres, cell frame -- where the leading (right) hand reaches;
        NaN where the arms hang.
    zone : str -- id of the hazard zone this motion was placed at ('' for none).
    """

    kind: str
    stature: float
    times: np.ndarray
    root: np.ndarray
    yaw: np.ndarray
    lean: np.ndarray
    hand_target: np.ndarray
    zone: str = ""

    def __post_init__(self) -> None:
        if self.kind not in HUMAN_KINDS:
            raise ValueError(f"HumanMotion.kind must be one of {HUMAN_KINDS}, got {self.kind!r}")
        for name in ("times", "root", "yaw", "lean", "hand_target"):
            object.__setattr__(self, name, _ro(getattr(self, name)))
        t = len(self.times)
        if self.root.shape != (t, 3) or self.hand_target.shape != (t, 3):
            raise ValueError("HumanMotion.root and hand_target must have shape (T, 3)")
        if self.yaw.shape != (t,) or self.lean.shape != (t,):
            raise ValueError("HumanMotion.yaw and lean must have shape (T,)")

    def capsules_at(self, t: float) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        """Body capsules at time ``t`` (s; clamped to the sampled span).

        Returns ``(segments (C, 2, 3) float metres cell frame, radii (C,) float metres,
        regions (C,) str)``; the pose parameters are interpolated linearly between samples.
        """
        from cara.scenarios.human import motion_capsules_at

        return motion_capsules_at(self, t)


@dataclass(frozen=True)
class Scenario:
    """One episode's start: a goal, obstacles, maybe a person.

    goal : (3,) float, metres, cell frame -- target TCP position (fixed orientation).
    obstacles : tuple of :class:`BoxObstacle` (0 to ``K``).
    human : :class:`HumanMotion` or None.
    workspace_lower, workspace_upper : (3,) float, metres, cell frame -- the box in which
        obstacles live (table top grown by the border band); an obstacle whose centre leaves it
        has left the workplace and is replaced.
    table_center, table_half_size : (3,) float, metres -- the table's box (cell frame).
    process_seed : int -- seed of the :class:`DynamicObstacleProcess` of this scenario.
    dynamics : :class:`DynamicsParams`.
    index : int -- position in its set; seed : int -- seed of the set; split : str.
    near_hazard : bool -- whether this scenario was drawn near a hazard zone.
    """

    goal: np.ndarray
    obstacles: tuple[BoxObstacle, ...]
    human: HumanMotion | None
    workspace_lower: np.ndarray
    workspace_upper: np.ndarray
    table_center: np.ndarray
    table_half_size: np.ndarray
    process_seed: int
    dynamics: DynamicsParams
    index: int
    seed: int
    split: str
    near_hazard: bool = False

    def __post_init__(self) -> None:
        for name in (
            "goal",
            "workspace_lower",
            "workspace_upper",
            "table_center",
            "table_half_size",
        ):
            object.__setattr__(self, name, _ro(getattr(self, name)))

    def dynamic_process(self):
        """A fresh :class:`~cara.scenarios.dynamics.DynamicObstacleProcess` for this scenario."""
        return DynamicObstacleProcess.from_scenario(self)


@dataclass(frozen=True)
class ScenarioBatch:
    """``B`` scenarios as arrays (structure of arrays); all frames cell frame, metres, m/s.

    goal : (B, 3) float.
    obstacle_center, obstacle_half_size, obstacle_velocity : (B, K, 3) float.
    obstacle_active : (B, K) bool -- slot holds an obstacle.
    obstacle_dynamic : (B, K) bool.
    obstacle_band : (B, K) int8 -- index into :data:`OBSTACLE_BANDS`, -1 for dynamic/empty.
    process_seed : (B,) uint64 -- seed of each scenario's dynamic-obstacle process.
    near_hazard : (B,) bool.
    human_present : (B,) bool; human_kind : (B,) int8 (index into :data:`HUMAN_KINDS`, -1 none);
    human_stature : (B,) float, metres; human_zone : (B,) int16 (index into ``zone_ids``, -1).
    human_times : (T,) float, s (shared); human_root : (B, T, 3); human_yaw, human_lean : (B, T)
        rad; human_hand_target : (B, T, 3) (NaN: arms hanging). Rows without a human are zeros.
    workspace_lower, workspace_upper, table_center, table_half_size : (3,) float.
    zone_ids : tuple of str -- hazard-zone ids of the context.
    dynamics : DynamicsParams; seed : int; split : str; index : (B,) int64.
    """

    goal: np.ndarray
    obstacle_center: np.ndarray
    obstacle_half_size: np.ndarray
    obstacle_velocity: np.ndarray
    obstacle_active: np.ndarray
    obstacle_dynamic: np.ndarray
    obstacle_band: np.ndarray
    process_seed: np.ndarray
    near_hazard: np.ndarray
    human_present: np.ndarray
    human_kind: np.ndarray
    human_stature: np.ndarray
    human_zone: np.ndarray
    human_times: np.ndarray
    human_root: np.ndarray
    human_yaw: np.ndarray
    human_lean: np.ndarray
    human_hand_target: np.ndarray
    workspace_lower: np.ndarray
    workspace_upper: np.ndarray
    table_center: np.ndarray
    table_half_size: np.ndarray
    zone_ids: tuple[str, ...]
    dynamics: DynamicsParams
    seed: int
    split: str
    index: np.ndarray

    #: Names of the array fields, in file order.
    ARRAY_FIELDS = (
        "goal",
        "obstacle_center",
        "obstacle_half_size",
        "obstacle_velocity",
        "obstacle_active",
        "obstacle_dynamic",
        "obstacle_band",
        "process_seed",
        "near_hazard",
        "human_present",
        "human_kind",
        "human_stature",
        "human_zone",
        "human_times",
        "human_root",
        "human_yaw",
        "human_lean",
        "human_hand_target",
        "workspace_lower",
        "workspace_upper",
        "table_center",
        "table_half_size",
        "index",
    )

    def __len__(self) -> int:
        return int(self.goal.shape[0])

    @property
    def max_obstacles(self) -> int:
        """K, the number of obstacle slots."""
        return int(self.obstacle_center.shape[1])

    def __getitem__(self, i: int) -> Scenario:
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"scenario index {i} out of range for {n} scenarios")
        i = int(i) % n
        obstacles = []
        for k in range(self.max_obstacles):
            if not self.obstacle_active[i, k]:
                continue
            code = int(self.obstacle_band[i, k])
            obstacles.append(
                BoxObstacle(
                    center=self.obstacle_center[i, k],
                    half_size=self.obstacle_half_size[i, k],
                    velocity=self.obstacle_velocity[i, k],
                    dynamic=bool(self.obstacle_dynamic[i, k]),
                    band=OBSTACLE_BANDS[code] if code >= 0 else "border",
                )
            )
        human = None
        if self.human_present[i]:
            z = int(self.human_zone[i])
            human = HumanMotion(
                kind=HUMAN_KINDS[int(self.human_kind[i])],
                stature=float(self.human_stature[i]),
                times=self.human_times,
                root=self.human_root[i],
                yaw=self.human_yaw[i],
                lean=self.human_lean[i],
                hand_target=self.human_hand_target[i],
                zone=self.zone_ids[z] if z >= 0 else "",
            )
        return Scenario(
            goal=self.goal[i],
            obstacles=tuple(obstacles),
            human=human,
            workspace_lower=self.workspace_lower,
            workspace_upper=self.workspace_upper,
            table_center=self.table_center,
            table_half_size=self.table_half_size,
            process_seed=int(self.process_seed[i]),
            dynamics=self.dynamics,
            index=int(self.index[i]),
            seed=self.seed,
            split=self.split,
            near_hazard=bool(self.near_hazard[i]),
        )

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]
