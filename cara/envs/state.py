"""The state of one safe-reach episode: a typed, mutable record the environment steps.

Frames and units: cell frame, metres, m/s, seconds, radians. The MuJoCo model mirrors it
(:meth:`cara.envs.sim.Sim.sync`), never the other way round, so a pickled environment carries
its episode in this record and rebuilds the model from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["EpisodeState"]

#: Half size (m) of an empty box slot (it is parked below the floor; the size only has to be valid).
_EMPTY_HALF_M = 0.01


@dataclass(eq=False)
class EpisodeState:
    """One episode's state (see the module docstring).

    qpos : (nq,) -- the full MuJoCo configuration (arm joints set by the IK, the rest fixed).
    goal : (3,) m; rot : (3, 3) -- the home TCP orientation the IK holds.
    tcp, tcp_prev : (3,) m -- TCP now and one step earlier (the observed TCP velocity).
    center, half, velocity : (K, 3) m, m, m/s -- box slots; active : (K,) bool (slots in use).
    process : the scenario's ``cara.scenarios.DynamicObstacleProcess`` when a box moves, else
        None (static scenes are not stepped); human : ``cara.scenarios.HumanMotion`` or None.
    time : s since the start; steps : steps taken; collided_so_far : any collision so far.
    caps_prev : (C, 3) m -- person capsule midpoints one step earlier (None before the first
        step, or without a person); ik_error : m, position error of the last IK solve.
    clearance : m, the robot-obstacle distance last reported (``info["min_obstacle_distance_m"]``;
        None before the first report), so the env can report the previous state's.

    :meth:`capsules` keeps its last result (read-only arrays) for its time: a step asks for
    the capsules of the same time up to three times (previous midpoints, MuJoCo sync,
    observation), and the pose computation is most of a step's cost with a person.
    """

    qpos: np.ndarray
    goal: np.ndarray
    rot: np.ndarray
    tcp: np.ndarray
    tcp_prev: np.ndarray
    center: np.ndarray
    half: np.ndarray
    velocity: np.ndarray
    active: np.ndarray
    process: object | None = None
    human: object | None = None
    time: float = 0.0
    steps: int = 0
    collided_so_far: bool = False
    caps_prev: np.ndarray | None = None
    ik_error: float = 0.0
    clearance: float | None = None
    _caps_cache: tuple | None = field(default=None, repr=False)

    @classmethod
    def start(
        cls, scenario, n_slots: int, qpos: np.ndarray, tcp: np.ndarray, rot: np.ndarray
    ) -> EpisodeState:
        """The state at the start of ``scenario`` (a ``cara.scenarios.Scenario``) with
        ``n_slots`` box slots, the home configuration ``qpos`` (nq,) and home TCP ``tcp`` (3,),
        ``rot`` (3, 3)."""
        k = n_slots
        n = len(scenario.obstacles)
        center = np.zeros((k, 3))
        half = np.full((k, 3), _EMPTY_HALF_M)
        velocity = np.zeros((k, 3))
        active = np.zeros(k, dtype=bool)
        process = None
        if n:
            first = scenario.dynamic_process()
            center[:n] = first.center
            half[:n] = first.half_size
            velocity[:n] = first.velocity
            active[:n] = True
            # Static-only scenes need no stepping (nothing moves).
            if any(o.dynamic for o in scenario.obstacles):
                process = first
        return cls(
            qpos=np.array(qpos, dtype=float),
            goal=np.array(scenario.goal, dtype=float),
            rot=rot,
            tcp=tcp,
            tcp_prev=tcp.copy(),
            center=center,
            half=half,
            velocity=velocity,
            active=active,
            process=process,
            human=scenario.human,
        )

    @property
    def moving(self) -> bool:
        """Whether the scene has a moving box or a person."""
        return self.process is not None or self.human is not None

    def capsules(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The person's capsules now: ``(segments (C, 2, 3) m, radii (C,) m)``, or None."""
        if self.human is None:
            return None
        cache = self._caps_cache
        if cache is not None and cache[0] == self.time and cache[1] is self.human:
            return cache[2]
        seg, radii, _ = self.human.capsules_at(self.time)
        seg = np.array(seg, dtype=float)
        radii = np.array(radii, dtype=float)
        seg.flags.writeable = radii.flags.writeable = False
        self._caps_cache = (self.time, self.human, (seg, radii))
        return seg, radii

    def advance(self, dt: float, track_capsules: bool) -> None:
        """Move the boxes and the clock on by ``dt`` s (the arm is set separately); with
        ``track_capsules``, remember the capsule midpoints of now as :attr:`caps_prev`."""
        if self.process is not None:
            self.process.step(dt)
            n = int(self.active.sum())
            self.center[:n] = self.process.center
            self.velocity[:n] = self.process.velocity
        if track_capsules:
            caps = self.capsules()
            self.caps_prev = None if caps is None else 0.5 * caps[0].sum(axis=1)
        self.time += dt
        self.steps += 1
