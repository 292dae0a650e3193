"""Oversampling of straight-line-blocked scenarios for training (``train_scenarios``).

On the static3 training distribution only ~10 % of winnable UR5 scenarios are *blocked* (the
straight motion of the arm touches a box; docs/results.md section 0), so a learner sees few
episodes where avoiding matters. :func:`training_mix` draws ``candidates`` scenarios from the
env's own generator (:func:`cara.scenarios.generate` on :meth:`SafeReachEnv.scenario_context`
with :func:`cara.envs.scenario_source.training_strategy`, split ``train``, winnable), classifies
each with :func:`cara.planning.blocked.straight_line_blocked`, and returns a
:class:`ScenarioMix`: an env given it as ``scenarios`` draws a blocked scenario with probability
``blocked_share`` and one of the others otherwise.

Which check: the straight-line check only, not the planner of ``cara scenarios --split
blocked``. The straight-line rollout costs a few ms per scenario (an early-ended scripted
rollout), a plan 0.1-0.7 s (and a 2 s limit per attempt); for training, a blocked scenario the
planner would not solve (~20 % of the blocked UR5 candidates, mostly RRT-Connect time-outs)
still teaches what the cost teaches -- not to push through the box -- and its goal is winnable
(a contact-free goal configuration exists). The evaluation split keeps the planner check.
The candidates come from the generator's ``train`` split with their own seed, so they are not
the validation grid or a blocked split file (those use other splits and seeds).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cara.errors import ConfigError

__all__ = ["ScenarioMix", "blocked_fraction", "training_mix"]

#: Virtual length of a mix: the env draws an index uniformly in [0, _SPAN).
_SPAN = 1_000_000


@dataclass(frozen=True)
class ScenarioMix(Sequence):
    """A scenario source for :class:`cara.envs.SafeReachEnv` (``scenarios=``).

    The env draws ``mix[i]`` with ``i`` uniform in ``[0, len(mix))``; indices below
    ``blocked_share * len(mix)`` give ``blocked[i % len(blocked)]``, the others
    ``other[i % len(other)]``, so a draw is blocked with probability ``blocked_share`` (to
    within 1e-6) and uniform within its group.
    """

    blocked: tuple
    other: tuple
    blocked_share: float

    def __post_init__(self) -> None:
        if not 0.0 <= self.blocked_share <= 1.0:
            raise ValueError(f"blocked_share must be in [0, 1], got {self.blocked_share}")
        if (self.blocked_share > 0 and not self.blocked) or (
            self.blocked_share < 1 and not self.other
        ):
            raise ValueError(
                f"blocked_share {self.blocked_share} needs scenarios of both groups; got "
                f"{len(self.blocked)} blocked, {len(self.other)} other"
            )

    def __len__(self) -> int:
        return _SPAN

    def __getitem__(self, i):  # type: ignore[override]
        i = int(i)
        if not 0 <= i < _SPAN:
            raise IndexError(i)
        if i < round(self.blocked_share * _SPAN):
            return self.blocked[i % len(self.blocked)]
        return self.other[i % len(self.other)]


def training_mix(env, blocked_share: float, candidates: int, seed: int) -> ScenarioMix:
    """The training mix of ``env``'s own scenario distribution (see the module docstring).

    Raises ConfigError when ``blocked_share > 0`` and no candidate is blocked.
    """
    from cara.envs.scenario_source import training_strategy
    from cara.planning.blocked import straight_line_blocked
    from cara.scenarios.generate import generate

    scen = list(
        generate(env.scenario_context(), training_strategy(env.config), "train", candidates, seed)
    )
    hit = straight_line_blocked(env, scen)
    blocked = tuple(s for s, h in zip(scen, hit, strict=True) if h)
    other = tuple(s for s, h in zip(scen, hit, strict=True) if not h)
    if blocked_share > 0 and not blocked:
        raise ConfigError(
            "no straight-line-blocked scenario among the candidates",
            key_path="train_scenarios.candidates",
            found=f"{candidates} candidates, 0 blocked",
            expected="more candidates, or more obstacles (env.n_obstacles)",
        )
    if blocked_share < 1 and not other:
        blocked_share = 1.0
    return ScenarioMix(blocked, other, float(blocked_share))


def blocked_fraction(mix: ScenarioMix) -> float:
    """Share of the candidates that were blocked (for the run's log)."""
    return len(mix.blocked) / max(len(mix.blocked) + len(mix.other), 1)
