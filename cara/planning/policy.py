"""The planner as a policy: plan at each episode start, follow the plan through the env's actions.

:class:`PlannerPolicy` implements the optional protocol of :func:`cara.verify.rollout_episodes`:
``begin_episode(slot, env)`` plans (``RRTConnectPlanner.plan``) for the scenario the env was just
reset to, and ``predict(obs, slots=)`` returns, per row, the action towards the plan's next
waypoint (:func:`cara.planning.rrt.follow_action`); after the last waypoint it keeps commanding
the goal. Without a plan (none found) the arm stays where it is (zero actions): the episode
counts as failed, without contact.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PlannerPolicy"]


class PlannerPolicy:
    """Plans with :class:`cara.planning.rrt.RRTConnectPlanner` (one per env, built on first use,
    same keyword settings) and follows the plans.

    plans : list of every :class:`cara.planning.rrt.Plan` made, in episode order.
    """

    stationary = False

    def __init__(self, **planner_kwargs) -> None:
        self._kwargs = planner_kwargs
        self._planners: dict[int, object] = {}
        self._slots: dict[int, tuple[np.ndarray, int, float]] = {}
        self.plans: list = []

    def _planner(self, env):
        from cara.planning.rrt import RRTConnectPlanner

        key = id(env)
        if key not in self._planners:
            self._planners[key] = RRTConnectPlanner(env, **self._kwargs)
        return self._planners[key]

    def begin_episode(self, slot: int, env) -> None:
        planner = self._planner(env)
        plan = planner.plan(env.scenario)
        self.plans.append(plan)
        way = planner.waypoints_in_frame(plan.waypoints) if plan.solved else np.zeros((0, 3))
        self._slots[int(slot)] = (way, 0, planner.step_size)

    def predict(self, obs, deterministic: bool = True, slots=None):
        from cara.planning.rrt import follow_action

        ag = np.atleast_2d(np.asarray(obs["achieved_goal"], float))
        if slots is None:
            raise ValueError(
                "PlannerPolicy needs the rollout's slots (cara.verify.rollout_episodes)"
            )
        out = np.zeros((len(ag), 3), dtype=np.float32)
        for row, slot in enumerate(slots):
            way, k, step = self._slots[int(slot)]
            if len(way):
                out[row] = follow_action(way[min(k + 1, len(way) - 1)], ag[row], step)
            self._slots[int(slot)] = (way, k + 1, step)
        return out, None
