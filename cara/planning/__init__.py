"""Sampling-based motion planning for the safe-reach envs (OMPL): a baseline that avoids.

- :class:`cara.planning.arm.ArmModel` -- the arm in an own MuJoCo model of an env's cell:
  TCP position -> the env's IK configuration, whole-arm contact checks (no OMPL).
- :class:`cara.planning.rrt.RRTConnectPlanner` -- OMPL RRT-Connect over those configurations,
  shortcut, cut into env steps and replayed in a private env copy (the only module that imports
  ``ompl``); :class:`cara.planning.rrt.Plan`.
- :class:`cara.planning.policy.PlannerPolicy` -- plans at each episode start and follows the
  plan through the env's Cartesian actions (for :func:`cara.verify.rollout_episodes`).

``ompl`` is imported only when a plan is made (``pip install 'cara[planning]'``).
"""

__all__ = ["ArmModel", "Plan", "PlannerPolicy", "RRTConnectPlanner"]


def __getattr__(name: str):
    if name == "ArmModel":
        from cara.planning.arm import ArmModel

        return ArmModel
    if name in ("Plan", "RRTConnectPlanner"):
        from cara.planning import rrt

        return getattr(rrt, name)
    if name == "PlannerPolicy":
        from cara.planning.policy import PlannerPolicy

        return PlannerPolicy
    raise AttributeError(name)
