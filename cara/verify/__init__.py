"""Verification of trained policies: rollouts over validation scenarios, safe success.

:func:`cara.verify.rollout.evaluate` runs a policy (anything with
``predict(obs, deterministic=True)``) on a fixed set of episodes, each pinned by a seed or a
:class:`cara.scenarios.Scenario`, and measures success, collisions and safe success (the goal
reached with no collision in the whole episode, the seed paper's metric).
"""

from cara.verify.rollout import RolloutStats, evaluate

__all__ = ["RolloutStats", "evaluate"]
