"""Verification of trained policies: rollouts over validation scenarios, safe success, measured risk.

:func:`cara.verify.rollout.rollout_episodes` runs a policy (anything with
``predict(obs, deterministic=True)``) on a fixed set of episodes, each pinned by a seed or a
:class:`cara.scenarios.Scenario`, on one env or several in lockstep, and returns one
:class:`EpisodeRecord` per episode; :func:`cara.verify.rollout.evaluate` sums them up as
success, collisions and safe success (the goal reached with no collision in the whole episode,
the seed paper's metric).

:mod:`cara.verify.measured_risk`: :func:`verification_rollouts` counts collisions per obstacle
and per hazard zone over validation scenarios (from the same records), :func:`measured_risk`
turns the counts into the ``verification`` section of the assessment document (collision rate
with its :func:`wilson_interval`), :func:`attach_verification` adds it to a copy of the
document.

:class:`cara.verify.baselines.StraightLinePolicy` is the scripted reference (straight to the goal,
obstacles ignored) that a learned policy's avoidance is measured against.
"""

from cara.verify.baselines import StraightLinePolicy
from cara.verify.measured_risk import (
    attach_verification,
    measured_risk,
    verification_rollouts,
    wilson_interval,
)
from cara.verify.rollout import EpisodeRecord, RolloutStats, evaluate, rollout_episodes

__all__ = [
    "EpisodeRecord",
    "RolloutStats",
    "StraightLinePolicy",
    "attach_verification",
    "evaluate",
    "measured_risk",
    "rollout_episodes",
    "verification_rollouts",
    "wilson_interval",
]
