"""HER replay buffer that keeps the collision information of every stored transition.

stable-baselines3's :class:`~stable_baselines3.HerReplayBuffer` recomputes the reward of a
relabelled transition with ``env.compute_reward(achieved, new_goal, infos)``, but by default
passes empty infos, so a collision penalty that lives in ``info`` is silently lost when the
goal is swapped. :class:`ComponentHerReplayBuffer` stores each transition's per-obstacle contact
forces (``info["obstacle_forces"]``, (n,) newtons) in an array and recomputes the reward
*components* with ``env.compute_reward_components(next_achieved, goal, {"obstacle_forces": F})``
for both real and relabelled samples. Only the goal term changes under relabelling; the
collision terms are those the environment measured.

``rewards`` in the samples have shape (batch, k): k = 1 for the plain sparse reward (HER) and
k = 2 or 1 + n for HRA-2 / HRA-n. Options: ``shaping`` (:mod:`cara.training.shaping`: the
potential-based distance term of each transition, computed when it is stored from
``info["prev_min_obstacle_distance_m"]`` and ``info["min_obstacle_distance_m"]``, added to the
collision components); ``cost=True`` appends the step's ``info["cost"]`` as a last column,
(batch, k + 1), for the cost critic of :class:`cara.training.hra.HRA` with a Lagrangian. Both are
properties of the stored step, unchanged by relabelling.

Speed: SB3's ``sample`` scans the whole (buffer_size, n_envs) episode-length array with
``np.flatnonzero`` on every gradient step (1,000,000 rows by default) although only the filled
rows can hold complete episodes; :meth:`ComponentHerReplayBuffer.sample` scans only the filled
rows ``[0, pos)`` until the buffer wraps, which gives the same distribution (unfilled rows have
``ep_length == 0``) for a cost proportional to the data; and it builds the real and relabelled
parts of a batch in one vectorised pass (one gather per array, one reward call, one tensor per
key) instead of two passes and a concatenation, calling the env's ``compute_reward_components``
directly when the env is in-process (``DummyVecEnv``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.vec_env import DummyVecEnv

__all__ = ["ComponentHerReplayBuffer", "FORCES_KEY"]

FORCES_KEY = "obstacle_forces"


class ComponentHerReplayBuffer(HerReplayBuffer):
    """HER buffer returning reward-component vectors; collision terms survive relabelling.

    The environment must put ``info["obstacle_forces"]`` ((n,) newtons, one per obstacle slot)
    in every step's info and offer ``compute_reward_components(achieved, desired, info)``.
    """

    #: Defaults for buffers pickled before these options existed.
    shaping: dict | None = None
    cost: bool = False

    def __init__(self, *args, shaping: dict | None = None, cost: bool = False, **kwargs):
        """shaping : None or ``{weight, distance_m, gamma, heads}`` (``heads``: (k,) share of
        the term per reward component, :func:`cara.training.shaping.head_weights`);
        cost : append ``info["cost"]`` to the sampled rewards."""
        super().__init__(*args, **kwargs)
        # Sized at the first add(): (buffer_size, n_envs, n_force_slots) float32, newtons.
        self.forces: np.ndarray | None = None
        self.shaping = dict(shaping) if shaping else None
        self.cost = bool(cost)
        self.extra = np.zeros((self.buffer_size, self.n_envs, 2), dtype=np.float32)  # F, cost

    def __setstate__(self, state: dict) -> None:
        """Load a pickled buffer; one saved before the shaping/cost columns existed gets zero
        columns (a checkpoint of an earlier version resumes)."""
        super().__setstate__(state)
        if "extra" not in state:
            self.extra = np.zeros((self.buffer_size, self.n_envs, 2), dtype=np.float32)

    def add(self, obs, next_obs, action, reward, done, infos: list[dict[str, Any]]) -> None:  # type: ignore[override]
        rows = [np.asarray(info[FORCES_KEY], dtype=np.float32).reshape(-1) for info in infos]
        if self.forces is None:
            self.forces = np.zeros((self.buffer_size, self.n_envs, len(rows[0])), dtype=np.float32)
        for env_idx, f in enumerate(rows):
            if f.shape[0] != self.forces.shape[2]:
                raise ValueError(
                    f"info[{FORCES_KEY!r}] has {f.shape[0]} entries, earlier transitions had "
                    f"{self.forces.shape[2]}"
                )
            self.forces[self.pos, env_idx] = f
        if self.cost:
            self.extra[self.pos, :, 1] = [float(info["cost"]) for info in infos]
        if self.shaping is not None:
            from cara.training.shaping import shaping_term

            sh = self.shaping
            terminal = [
                bool(dn) and not info.get("TimeLimit.truncated", False)
                for dn, info in zip(np.asarray(done).reshape(-1), infos, strict=True)
            ]
            self.extra[self.pos, :, 0] = shaping_term(
                [info["prev_min_obstacle_distance_m"] for info in infos],
                [info["min_obstacle_distance_m"] for info in infos],
                terminal,
                sh["gamma"],
                sh["weight"],
                sh["distance_m"],
            )
        super().add(obs, next_obs, action, reward, done, infos)

    def sample(self, batch_size: int, env=None) -> DictReplayBufferSamples:  # type: ignore[override]
        """``batch_size`` transitions, the last ``her_ratio`` of them relabelled; rewards (batch, k).

        One gather per array, one reward-components call and one tensor per key for the whole
        batch (real rows first, then the relabelled rows, as SB3's ``HerReplayBuffer``).
        """
        rows = self.buffer_size if self.full else self.pos
        is_valid = self.ep_length[:rows] > 0
        valid = np.flatnonzero(is_valid)
        if valid.size == 0:
            raise RuntimeError(
                "unable to sample before the end of the first episode: set learning_starts "
                "above the episode length (100 steps)"
            )
        picked = valid[np.random.randint(valid.size, size=batch_size)]
        batch_indices, env_indices = np.unravel_index(picked, is_valid.shape)
        nb_virtual = int(self.her_ratio * batch_size)
        order = np.r_[nb_virtual:batch_size, 0:nb_virtual]  # real rows first
        return self._samples(batch_indices[order], env_indices[order], env, nb_virtual)

    def _components(
        self, achieved: np.ndarray, goals: np.ndarray, forces: np.ndarray
    ) -> np.ndarray:
        info = {FORCES_KEY: forces}
        if isinstance(self.env, DummyVecEnv):  # in-process: no env_method round trip
            comps = self.env.envs[0].unwrapped.compute_reward_components(achieved, goals, info)
        else:
            comps = self.env.env_method(
                "compute_reward_components", achieved, goals, info, indices=[0]
            )[0]
        return np.asarray(comps, dtype=np.float32).reshape(len(achieved), -1)

    def _samples(self, batch_indices, env_indices, env, n_relabel: int) -> DictReplayBufferSamples:
        """Samples at (batch_indices, env_indices); the last ``n_relabel`` get HER goals."""
        obs = {k: o[batch_indices, env_indices, :] for k, o in self.observations.items()}
        next_obs = {k: o[batch_indices, env_indices, :] for k, o in self.next_observations.items()}
        if n_relabel:
            cut = len(batch_indices) - n_relabel
            goals = self._sample_goals(batch_indices[cut:], env_indices[cut:])
            obs["desired_goal"][cut:] = goals  # fancy indexing made copies: the buffer is intact
            next_obs["desired_goal"][cut:] = goals
        forces = self.forces[batch_indices, env_indices]
        rewards = self._components(next_obs["achieved_goal"], obs["desired_goal"], forces)
        extra = self.extra[batch_indices, env_indices]
        if self.shaping is not None:
            rewards = rewards + extra[:, :1] * np.asarray(self.shaping["heads"], np.float32)
        if self.cost:
            rewards = np.concatenate([rewards, extra[:, 1:]], axis=1)
        obs = self._normalize_obs(obs, env)
        next_obs = self._normalize_obs(next_obs, env)
        dones = self.dones[batch_indices, env_indices] * (
            1 - self.timeouts[batch_indices, env_indices]
        )
        return DictReplayBufferSamples(
            observations={k: self.to_torch(v) for k, v in obs.items()},
            actions=self.to_torch(self.actions[batch_indices, env_indices]),
            next_observations={k: self.to_torch(v) for k, v in next_obs.items()},
            dones=self.to_torch(dones).reshape(-1, 1),
            rewards=self.to_torch(rewards),
        )

    def _get_real_samples(self, batch_indices, env_indices, env=None):  # type: ignore[override]
        return self._samples(batch_indices, env_indices, env, 0)

    def _get_virtual_samples(self, batch_indices, env_indices, env=None):  # type: ignore[override]
        return self._samples(batch_indices, env_indices, env, len(batch_indices))
