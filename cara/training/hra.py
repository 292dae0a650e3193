"""Hybrid Reward Architecture (van Seijen et al. 2017) on TD3 / DDPG, with HER.

The critic has one head per reward component, ``Q_c(s, a)`` for c = 1..k; each head is trained
on its own component, ``y_c = r_c + γ (1 - done) Q'_c(s', π'(s'))``, and the actor maximises
the sum ``Σ_c Q_c(s, π(s))``. With k = 1 this is exactly TD3 (or DDPG with
``policy_delay=1, target_policy_noise=0, n_critics=1``): one code path for the paper's HER
baseline and HRA-2 / HRA-n.

With several critic networks (TD3's clipped double-Q), the target takes the minimum over the
networks *per head* (each component is estimated pessimistically); documented in
docs/training.md.

With ``lagrangian`` (:mod:`cara.training.lagrangian`) the critic has one more head, the *cost
critic* ``Q_c``, trained on the step cost ``info["cost"]`` (the buffer's last reward column,
``cost=True``) with the *maximum* over the networks in the target (pessimistic for a cost), and
the actor maximises ``Σ_c Q_c(s, π(s)) - λ Q_cost(s, π(s))``; λ is updated from the measured
episode costs at the start of every ``train`` call in which episodes ended.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.td3.policies import MultiInputPolicy
from torch import nn
from torch.nn import functional as F

from cara.training.ensemble import EnsembleMLP
from cara.training.lagrangian import LagrangeMultiplier

__all__ = ["MultiHeadCritic", "HRAMultiInputPolicy", "HRA"]


class MultiHeadCritic(ContinuousCritic):
    """ContinuousCritic whose Q networks output ``n_heads`` values: (batch, n_heads) each.

    ``ensemble=True``: the ``n_critics`` networks are one :class:`EnsembleMLP` (one batched
    matmul per layer for all of them), initialised with the same values as the separate
    networks (they are built first, then copied in), so the same seed gives the same agent.
    ``forward`` returns the same tuple of (batch, n_heads) tensors either way;
    :meth:`forward_all` gives them stacked, (n_critics, batch, n_heads).
    """

    def __init__(self, *args, n_heads: int = 1, ensemble: bool = False, **kwargs):
        super().__init__(*args, **kwargs)
        if n_heads < 1:
            raise ValueError(f"n_heads must be >= 1, got {n_heads}")
        self.n_heads = n_heads
        self.ensemble: EnsembleMLP | None = None
        activation_fn = kwargs.get("activation_fn", nn.ReLU)
        if n_heads > 1:
            features_dim = kwargs.get("features_dim", args[4] if len(args) > 4 else None)
            net_arch = kwargs.get("net_arch", args[2] if len(args) > 2 else None)
            action_dim = int(np.prod(self.action_space.shape))
            self.q_networks = []
            for idx in range(self.n_critics):
                q_net = nn.Sequential(
                    *create_mlp(features_dim + action_dim, n_heads, net_arch, activation_fn)
                )
                self.add_module(f"qf{idx}", q_net)  # replaces the single-output network
                self.q_networks.append(q_net)
        if ensemble:
            self.ensemble = EnsembleMLP.from_sequentials(self.q_networks, activation_fn)
            for idx in range(self.n_critics):
                delattr(self, f"qf{idx}")
            self.q_networks = []

    def _q_input(self, obs, actions, grad: bool) -> th.Tensor:
        with th.set_grad_enabled(grad):
            features = self.extract_features(obs, self.features_extractor)
        return th.cat([features, actions], dim=1)

    def forward_all(self, obs, actions: th.Tensor) -> th.Tensor:
        """Q values of every critic network: (n_critics, batch, n_heads)."""
        x = self._q_input(obs, actions, not self.share_features_extractor)
        if self.ensemble is not None:
            return self.ensemble(x)
        return th.stack([q_net(x) for q_net in self.q_networks])

    def forward(self, obs, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        if self.ensemble is None:
            return super().forward(obs, actions)
        return tuple(self.forward_all(obs, actions))

    def q1_forward(self, obs, actions: th.Tensor) -> th.Tensor:
        """The first network's Q values, (batch, n_heads) (TD3's actor loss)."""
        if self.ensemble is None:
            return super().q1_forward(obs, actions)
        return self.ensemble(self._q_input(obs, actions, False), slice(0, 1))[0]


class HRAMultiInputPolicy(MultiInputPolicy):
    """TD3 policy for Dict observations with a :class:`MultiHeadCritic` of ``n_heads`` heads.

    ``ensemble_critic``: the critic networks as one :class:`EnsembleMLP` (models saved before
    it existed load with the default, separate networks)."""

    def __init__(self, *args, n_heads: int = 1, ensemble_critic: bool = False, **kwargs):
        self.n_heads = n_heads
        self.ensemble_critic = ensemble_critic
        super().__init__(*args, **kwargs)

    def make_critic(self, features_extractor=None) -> MultiHeadCritic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return MultiHeadCritic(
            **critic_kwargs, n_heads=self.n_heads, ensemble=self.ensemble_critic
        ).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["n_heads"] = self.n_heads
        data["ensemble_critic"] = self.ensemble_critic
        return data


class HRA(TD3):
    """TD3 / DDPG with a k-headed critic trained on reward components (HRA-HER).

    Use with :class:`cara.training.buffers.ComponentHerReplayBuffer`, whose samples carry
    ``rewards`` of shape (batch, k). ``policy_kwargs["n_heads"]`` must equal k.

    lagrangian : None, or ``{cost_limit, lr, init, max}`` (``agent.lagrangian``): the last of
    the k heads is then the cost critic (the buffer made with ``cost=True``) and
    ``self.lagrangian`` the :class:`LagrangeMultiplier`.
    """

    lagrangian: LagrangeMultiplier | None = None

    def __init__(self, *args, lagrangian: dict | None = None, **kwargs):
        if lagrangian is not None:
            self.lagrangian = LagrangeMultiplier(
                cost_limit=float(lagrangian["cost_limit"]),
                lr=float(lagrangian.get("lr", 0.05)),
                value=float(lagrangian.get("init", 0.0)),
                max_value=float(lagrangian.get("max", 100.0)),
            )
        super().__init__(*args, **kwargs)

    def _store_transition(self, replay_buffer, buffer_action, new_obs, reward, dones, infos):
        if self.lagrangian is not None:
            self.lagrangian.observe([float(info["cost"]) for info in infos], dones)
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)

    def actor_objective(self, q: th.Tensor) -> th.Tensor:
        """(batch,) objective the actor maximises from the critic's (batch, k) values: the sum
        of the reward heads, minus λ times the cost head with a Lagrangian."""
        if self.lagrangian is None:
            return q.sum(dim=1)
        return q[:, :-1].sum(dim=1) - self.lagrangian.value * q[:, -1]

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """SB3's TD3 update with k heads, and fewer operations per update (same maths):

        - all critic networks in one call (:meth:`MultiHeadCritic.forward_all`: one batched
          network with ``ensemble_critic``), one loss ``n_critics * mse(all, target)`` (= SB3's
          sum of per-network losses);
        - the actor loss back-propagates into the actions only: the critic's weight gradients
          that SB3 computes there are discarded by the next ``zero_grad`` anyway;
        - Polyak averaging with one ``torch._foreach_lerp_`` per network.
        """
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        actor_losses, critic_losses = [], []
        n_heads = self.critic.n_heads
        n_critics = self.critic.n_critics
        critic_params = list(self.critic.parameters())
        lag = self.lagrangian
        if lag is not None:
            jc = lag.update(self.num_timesteps)
            if jc is not None:
                self.logger.record("train/episode_cost", jc)
            self.logger.record("train/lagrange_multiplier", lag.value)
        pairs = [
            (list(self.critic.parameters()), list(self.critic_target.parameters())),
            (list(self.actor.parameters()), list(self.actor_target.parameters())),
        ]
        for _ in range(gradient_steps):
            self._n_updates += 1
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            rewards = data.rewards
            if rewards.shape[1] != n_heads:
                raise ValueError(
                    f"replay samples have {rewards.shape[1]} reward components, critic has "
                    f"{n_heads} heads"
                )
            discounts = data.discounts if data.discounts is not None else self.gamma
            with th.no_grad():
                noise = data.actions.clone().data.normal_(0, self.target_policy_noise)
                noise = noise.clamp(-self.target_noise_clip, self.target_noise_clip)
                next_actions = (self.actor_target(data.next_observations) + noise).clamp(-1, 1)
                next_q = self.critic_target.forward_all(data.next_observations, next_actions)
                if lag is None:
                    next_q = next_q.min(dim=0).values  # (batch, k): per-head clipped double-Q
                else:  # reward heads: min over networks; cost head: max (pessimistic)
                    next_q = th.cat(
                        [next_q[..., :-1].min(dim=0).values, next_q[..., -1:].max(dim=0).values],
                        dim=1,
                    )
                target = rewards + (1 - data.dones) * discounts * next_q
            current = self.critic.forward_all(data.observations, data.actions)
            critic_loss = n_critics * F.mse_loss(current, target.expand_as(current))
            critic_losses.append(float(critic_loss.item()))
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            if self._n_updates % self.policy_delay == 0:
                for p in critic_params:
                    p.requires_grad_(False)
                q = self.critic.q1_forward(data.observations, self.actor(data.observations))
                actor_loss = -self.actor_objective(q).mean()
                actor_losses.append(float(actor_loss.item()))
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                for p in critic_params:
                    p.requires_grad_(True)
                self.actor.optimizer.step()
                with th.no_grad():
                    for params, targets in pairs:
                        th._foreach_lerp_(targets, params, self.tau)
                polyak_update(
                    self.critic_batch_norm_stats, self.critic_batch_norm_stats_target, 1.0
                )
                polyak_update(self.actor_batch_norm_stats, self.actor_batch_norm_stats_target, 1.0)

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if actor_losses:
            self.logger.record("train/actor_loss", float(np.mean(actor_losses)))
        self.logger.record("train/critic_loss", float(np.mean(critic_losses)))
