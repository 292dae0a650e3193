"""Observation normalisation inside the networks (``agent.normalize_observations``).

:class:`RunningNormExtractor` is a stable-baselines3 features extractor for Dict observations:
it flattens and concatenates the keys as SB3's ``CombinedExtractor`` does, then maps each entry
``x`` to ``clip((x - mean) / max(std, min_std), -clip, clip)`` with the running mean and
standard deviation of every entry it has seen in training mode (the replay batches of the
gradient steps; the count, mean and variance combined batch by batch, Chan et al.'s parallel
formula). In evaluation mode (``predict``, validation, ``cara verify``) the statistics are
fixed. They are torch buffers named ``running_*``, so they are saved in ``model.zip`` with the
weights, and SB3's TD3 copies them to the target networks as it does batch-norm statistics.

Why (docs/results.md, issue #19): the HER baselines normalise observations; without it, the
187 person-capsule inputs of the UR5 workbench env (positions and velocities relative to the
TCP, up to ~30 m/s where the person model's arm switches pose within a step, and constant
flags) outweigh the 9 goal and TCP inputs, and the TD3 actor saturated at a constant action in
the first 1,000 gradient steps. Before the first gradient step the extractor is the identity.
"""

from __future__ import annotations

import gymnasium as gym
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

__all__ = ["RunningNormExtractor"]


class RunningNormExtractor(BaseFeaturesExtractor):
    """Flatten + concatenate a Dict observation, then normalise by running statistics.

    observation_space : a ``gymnasium.spaces.Dict`` of Box spaces; clip : bound of a normalised
    entry (HER baselines: 5); min_std : smallest standard deviation divided by (in the
    observation's units: metres, m/s), so a constant entry maps to 0 instead of dividing by 0.
    Output: (batch, sum of the keys' sizes) float.
    """

    def __init__(
        self, observation_space: gym.spaces.Dict, clip: float = 5.0, min_std: float = 1e-2
    ):
        keys = list(observation_space.spaces)
        dim = sum(int(th.tensor(observation_space.spaces[k].shape).prod()) for k in keys)
        super().__init__(observation_space, features_dim=dim)
        self.keys = keys
        self.clip = float(clip)
        self.min_std = float(min_std)
        self.register_buffer("running_count", th.zeros((), dtype=th.float64))
        self.register_buffer("running_mean", th.zeros(dim, dtype=th.float64))
        self.register_buffer("running_m2", th.zeros(dim, dtype=th.float64))

    def _update(self, x: th.Tensor) -> None:
        """Fold a batch (B, dim) into the running count, mean and sum of squared deviations."""
        x = x.detach().to(th.float64)
        n_b = x.shape[0]
        if n_b == 0:
            return
        mean_b = x.mean(dim=0)
        m2_b = ((x - mean_b) ** 2).sum(dim=0)
        n_a = self.running_count
        n = n_a + n_b
        delta = mean_b - self.running_mean
        self.running_mean += delta * (n_b / n)
        self.running_m2 += m2_b + delta**2 * (n_a * n_b / n)
        self.running_count.fill_(float(n))

    def forward(self, observations: dict) -> th.Tensor:
        x = th.cat([th.flatten(observations[k], start_dim=1) for k in self.keys], dim=1)
        if self.training:
            self._update(x)
        if float(self.running_count) < 2:
            return x
        std = th.sqrt(self.running_m2 / self.running_count).clamp_min(self.min_std)
        z = (x.to(th.float64) - self.running_mean) / std
        return z.clamp(-self.clip, self.clip).to(x.dtype)
