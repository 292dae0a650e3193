"""OMPL RRT-Connect over the arm configurations a safe-reach env can take (the one module that
imports ``ompl``; OMPL 2.x Python API).

State space: the TCP position (3-D ``RealVectorStateSpace`` bounded by the cell's motion box,
cell frame, m). Each state stands for the joint configuration the env's IK puts the arm in
there (:meth:`cara.planning.arm.ArmModel.configuration`: the home orientation held, the home
pose's IK branch); a state is valid when that IK converges and the *whole arm* is clear of the
obstacle boxes (grown by the margin) and of the table and fixtures. Motions are checked every
``resolution`` metres of TCP travel. Why not the full joint space: the env's actions are TCP
displacements with the orientation held, so a joint path through other orientations could not be
executed by the env; these states are exactly the ones it can execute.

After RRT-Connect a deterministic greedy shortcut keeps the farthest valid waypoint from each
one, and the path is cut into TCP steps of at most ``step_size`` per axis (the env's per-step
reach). Each plan is then replayed in a private copy of the env (the same IK, contacts and goal
test as the real rollout); a replay with any contact or not ending at the goal is rejected and
the planner tries again with the next seed and twice the margin, and after RRT-Connect found
no path with half the margin (``attempts`` times in all). The
margin tapers to 0 within ``taper`` of the start and the goal (a goal may lie closer to a box
than the margin); the start and goal configurations must be clear of the real boxes.

Determinism: OMPL's global seed is set to ``seed + attempt`` before every attempt, so a plan
depends only on the scenario, the seed and the settings -- unless RRT-Connect runs into
``time_limit`` (wall clock), which is then reported in :attr:`Plan.status`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from cara.planning.arm import ArmModel

__all__ = ["Plan", "RRTConnectPlanner", "follow_action"]


@dataclass(frozen=True)
class Plan:
    """One planning result.

    solved : a path was found *and* its replay in the env was contact-free and ended at the goal.
    waypoints : (m, 3) TCP positions, cell frame, m, from the home TCP to the goal, spaced at
        most one env step per axis ((0, 3) when not solved).
    plan_time_s : wall time of the whole call (planning, shortcut and replays), s.
    attempts : attempts made; status : ``"solved"``, ``"goal in contact"``,
        ``"goal out of reach"`` (the IK ends farther from it than 0.8 x the success distance),
        ``"start in contact"`` (the arm touches a box there without margin: unwinnable),
        ``"no path"`` (OMPL found none within the time limit) or ``"replay failed"``.
    """

    solved: bool
    waypoints: np.ndarray
    plan_time_s: float
    attempts: int
    status: str


def follow_action(waypoint_obs: np.ndarray, achieved: np.ndarray, step_size: float) -> np.ndarray:
    """(3,) action towards ``waypoint_obs`` (observation frame) from the TCP ``achieved``:
    the displacement over ``step_size``, scaled down (direction kept) to lie in [-1, 1]."""
    a = (np.asarray(waypoint_obs, float) - np.asarray(achieved, float)) / step_size
    big = float(np.max(np.abs(a)))
    return (a / big if big > 1.0 else a).astype(np.float32)


class RRTConnectPlanner:
    """RRT-Connect (OMPL) for the envs' arm, with whole-arm collision checks.

    env : a :class:`cara.envs.SafeReachEnv` (its cell, obstacle slots, IK and step settings);
    seed : int, OMPL's seed for the first attempt; time_limit : s per RRT-Connect call;
    margin : m, obstacle growth of the first attempt; resolution : m of TCP travel between
    motion checks; attempts : tries per plan (seed + 1 each time; the margin doubled after a
    failed replay, halved after no path); taper : m
    of TCP distance from the start and the goal over which the margin grows from 0
    (:meth:`cara.planning.arm.ArmModel.set_anchors`).
    """

    def __init__(
        self,
        env,
        *,
        seed: int = 0,
        time_limit: float = 2.0,
        margin: float = 0.01,
        resolution: float = 0.01,
        attempts: int = 3,
        taper: float = 0.10,
    ) -> None:
        from cara.envs import SafeReachEnv

        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0; got {seed!r}")
        self.seed = int(seed)
        self.time_limit = float(time_limit)
        self.margin = float(margin)
        self.resolution = float(resolution)
        self.attempts = int(attempts)
        self.taper = float(taper)
        self.step_size = float(env.config.step_size)
        self.max_steps = int(env.config.max_steps)
        self.threshold = float(env.config.reward.distance_threshold)
        self.lower = np.asarray(env.cell.motion_lower, float)
        self.upper = np.asarray(env.cell.motion_upper, float)
        self._arm = ArmModel(env, margin=self.margin)
        # The replay env: the same cell and config, its own MuJoCo model.
        self._replay = SafeReachEnv(cell=env.cell, config=env.config)
        self._origin, self._rot = self._replay.frame_pose()

    # ------------------------------------------------------------------ geometry
    def _segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / self.resolution)))
        return all(self._arm.free_at(a + (b - a) * (i / n)) for i in range(1, n + 1))

    def _shortcut(self, path: np.ndarray) -> np.ndarray:
        out, i = [path[0]], 0
        while i < len(path) - 1:
            j = len(path) - 1
            while j > i + 1 and not self._segment_free(path[i], path[j]):
                j -= 1
            out.append(path[j])
            i = j
        return np.array(out)

    def _densify(self, path: np.ndarray) -> np.ndarray:
        pts = [path[0]]
        for a, b in zip(path[:-1], path[1:], strict=True):
            n = max(1, int(np.ceil(np.max(np.abs(b - a)) / (0.95 * self.step_size))))
            pts.extend(a + (b - a) * (i / n) for i in range(1, n + 1))
        return np.array(pts)

    # ------------------------------------------------------------------ OMPL
    def _rrt_connect(self, start: np.ndarray, goal: np.ndarray, seed: int) -> np.ndarray | None:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_NONE)
        ou.RNG.setSeed(int(seed) + 1)  # OMPL reads 0 as "no seed"
        space = ob.RealVectorStateSpace(3)
        bounds = ob.RealVectorBounds(3)
        for i in range(3):
            bounds.setLow(i, float(self.lower[i]))
            bounds.setHigh(i, float(self.upper[i]))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        arm = self._arm
        ss.setStateValidityChecker(lambda s: arm.free_at(np.array([s[0], s[1], s[2]], dtype=float)))
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(self.resolution / space.getMaximumExtent())
        s0, s1 = space.allocState(), space.allocState()
        for i in range(3):
            s0[i], s1[i] = float(start[i]), float(goal[i])
        ss.setStartAndGoalStates(s0, s1)
        ss.setPlanner(og.RRTConnect(si))
        status = ss.solve(self.time_limit)
        if not ss.haveExactSolutionPath():
            del status
            return None
        path = ss.getSolutionPath()
        return np.array(
            [[path.getState(i)[j] for j in range(3)] for i in range(path.getStateCount())]
        )

    # ------------------------------------------------------------------ replay
    def waypoints_in_frame(self, waypoints: np.ndarray) -> np.ndarray:
        """Cell-frame waypoints (m, 3) expressed in the env's observation frame."""
        return (np.asarray(waypoints, float) - self._origin) @ self._rot

    def _replay_ok(self, scenario, waypoints: np.ndarray) -> bool:
        env = self._replay
        obs, _ = env.reset(options={"scenario": scenario})
        w = self.waypoints_in_frame(waypoints)
        static = not any(o.dynamic for o in scenario.obstacles) and scenario.human is None
        prev = None
        for k in range(self.max_steps):
            a = follow_action(w[min(k + 1, len(w) - 1)], obs["achieved_goal"], self.step_size)
            obs, _, _, truncated, info = env.step(a)
            if info["collided"]:
                return False
            q = env.state.qpos
            if static and k + 1 >= len(w) and prev is not None and np.array_equal(q, prev):
                return bool(info["is_success"])  # at rest: the rest of the episode repeats
            prev = q.copy()
            if truncated:
                break
        return bool(info["is_success"])

    def plan(self, scenario) -> Plan:
        """Plan from the home pose to ``scenario.goal`` around its boxes (start positions)."""
        t0 = time.perf_counter()
        start = self._arm.home_tcp
        # The goal state: where the IK puts the TCP when aiming at the goal (joint limits may
        # keep it a few mm off); it must lie within the env's success distance.
        q_goal, err = self._arm.configuration(np.asarray(scenario.goal, float))
        if err > 0.8 * self.threshold:
            return Plan(False, np.zeros((0, 3)), time.perf_counter() - t0, 0, "goal out of reach")
        goal = self._arm.reached(q_goal)
        status = "no path"
        attempt = 0
        arm = self._arm
        arm.set_scenario(scenario)
        # The margin tapers to 0 at the start and the goal: both must be clear of the real boxes.
        arm.set_anchors(np.stack([start, goal]), self.taper)
        if not arm.free_at(start):
            return Plan(False, np.zeros((0, 3)), time.perf_counter() - t0, 0, "start in contact")
        if not arm.free_at(goal):
            return Plan(False, np.zeros((0, 3)), time.perf_counter() - t0, 0, "goal in contact")
        margin = self.margin
        for attempt in range(1, self.attempts + 1):
            # The replay is the judge. No path: retry with half the margin (a narrow passage);
            # a failed replay: with twice the margin (the executed arm strayed from the plan).
            arm.margin = margin
            arm.set_scenario(scenario)
            raw = self._rrt_connect(start, goal, self.seed + attempt - 1)
            if raw is None:
                status = "no path"
                margin *= 0.5
                continue
            way = self._densify(self._shortcut(raw))
            if self._replay_ok(scenario, way):
                arm.margin = self.margin
                return Plan(True, way, time.perf_counter() - t0, attempt, "solved")
            status = "replay failed"
            margin *= 2.0
        arm.margin = self.margin
        return Plan(False, np.zeros((0, 3)), time.perf_counter() - t0, attempt, status)
