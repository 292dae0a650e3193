"""Deterministic rollouts of a policy on validation episodes (batched over several envs).

:func:`rollout_episodes` is the one rollout loop of :mod:`cara.verify`: it returns an
:class:`EpisodeRecord` per episode, from which :func:`evaluate` (:class:`RolloutStats`) and
:func:`cara.verify.measured_risk.verification_rollouts` (per-slot and per-zone counts) make
their totals.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["EpisodeRecord", "RolloutStats", "evaluate", "rollout_episodes"]


@dataclass(frozen=True)
class EpisodeRecord:
    """One deterministic rollout of :func:`rollout_episodes`.

    success : the goal reached at the last step (``info["is_success"]``).
    collided : any contact in the episode (``info["collided"]`` at any step).
    max_contact_force : highest ``info["max_contact_force"]`` over the steps, N (a simulation
        indicator, see :mod:`cara.envs.safe_reach`); 0.0 without contact.
    object_forces : (K [+1],) highest ``info["obstacle_forces"]`` per obstacle slot (then the
        person, when the env has one) over the steps, N.
    episode_return : undiscounted return.
    steps : env steps taken (>= 1).
    first_success_step, first_contact_step : 0-based index of the first step with
        ``info["is_success"]`` / ``info["collided"]``; -1 if there was none.
    """

    success: bool
    collided: bool
    max_contact_force: float
    object_forces: tuple[float, ...]
    episode_return: float
    steps: int
    first_success_step: int = -1
    first_contact_step: int = -1

    @property
    def safe_success(self) -> bool:
        """The goal reached with no contact in the whole episode."""
        return self.success and not self.collided

    @property
    def reached_before_contact(self) -> bool:
        """The goal reached at some step before the first contact (or with none): the safe
        success the episode would have if it ended when the goal is first reached."""
        reached = self.first_success_step >= 0
        return reached and not (0 <= self.first_contact_step <= self.first_success_step)


@dataclass(frozen=True)
class RolloutStats:
    """Outcome of ``episodes`` validation rollouts.

    safe_success : share of episodes ending at the goal with no contact in the whole episode.
    success : share ending at the goal (``info["is_success"]`` at the last step).
    collision : share with any contact (``info["collided"]`` at any step).
    max_contact_force : highest contact force seen, newtons.
    mean_return : mean undiscounted return.
    reached_before_contact : share of episodes that reached the goal at some step before their
        first contact (:attr:`EpisodeRecord.reached_before_contact`): the safe success of the
        same policy if episodes ended at the first success. cara's ``safe_success`` asks more:
        at the goal at the end and no contact during the whole episode.
    """

    episodes: int
    safe_success: float
    success: float
    collision: float
    max_contact_force: float
    mean_return: float
    reached_before_contact: float = float("nan")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_episodes(cls, records: Sequence[EpisodeRecord]) -> RolloutStats:
        """Totals of :func:`rollout_episodes` records; ValueError if there are none."""
        n = len(records)
        if n == 0:
            raise ValueError("evaluate() needs at least one episode; got 0 seeds / scenarios")
        return cls(
            episodes=n,
            safe_success=sum(r.safe_success for r in records) / n,
            success=sum(r.success for r in records) / n,
            collision=sum(r.collided for r in records) / n,
            max_contact_force=max([0.0, *(r.max_contact_force for r in records)]),
            mean_return=float(np.mean([r.episode_return for r in records])),
            reached_before_contact=sum(r.reached_before_contact for r in records) / n,
        )


def _stack(obs_list: list[dict]) -> dict:
    return {k: np.stack([o[k] for o in obs_list]) for k in obs_list[0]}


def _static(env) -> bool:
    """Whether the env's current episode has no moving box and no person."""
    sc = getattr(env, "scenario", None)
    if sc is None:
        return False
    return sc.human is None and not any(o.dynamic for o in sc.obstacles)


def _qpos(env):
    st = getattr(env, "state", None)  # SafeReachEnv.state: the episode's EpisodeState
    return None if st is None else np.array(st.qpos, copy=True)


def _same(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in a)


def rollout_episodes(
    policy,
    env,
    *,
    seeds: Sequence[int] | None = None,
    scenarios: Sequence | None = None,
) -> tuple[EpisodeRecord, ...]:
    """Roll ``policy`` out once per seed (``env.reset(seed=s)``) or per scenario
    (``env.reset(options={"scenario": s})``), deterministically; one record per episode, in
    the order of ``seeds`` / ``scenarios`` (any iterable).

    env : one (non-vectorised) safe-reach env, or a sequence of B such envs (identically
        configured): episodes then run B at a time in lockstep and the policy is queried once
        per step on the (B, ...) stacked observations, which is what makes per-epoch validation
        cheap. The records do not depend on B except through float rounding of the batched
        network evaluation.
    policy : has ``predict(obs, deterministic=True)`` accepting a batch of Dict observations.
        Optional protocol for scripted baselines: ``begin_episode(slot, env)`` is called after
        each reset (``slot``: the env's index in the group), and ``predict`` then gets
        ``slots=`` (the slot of each row); ``stationary = True`` declares that the action
        depends only on the current observation.

    Early end (exact): with a ``stationary`` policy on a scenario without moving boxes or a
    person, an episode whose step left the arm exactly where it was (same joint positions, same
    observation) is at a fixed point: every later step repeats it, so the loop stops there and
    fills in the remaining steps (return, step count) -- the records equal the full rollout's.
    """
    if (seeds is None) == (scenarios is None):
        raise ValueError("give exactly one of seeds or scenarios")
    runs = (
        [dict(seed=int(s)) for s in seeds]
        if seeds is not None
        else [dict(options={"scenario": s}) for s in scenarios]
    )
    envs = list(env) if isinstance(env, (list, tuple)) else [env]
    if not envs:
        raise ValueError("evaluate() needs at least one env; got an empty sequence")
    records: list[EpisodeRecord] = []
    begin = getattr(policy, "begin_episode", None)
    stationary = bool(getattr(policy, "stationary", False))
    for start in range(0, len(runs), len(envs)):
        chunk = runs[start : start + len(envs)]
        group = envs[: len(chunk)]
        obs = [e.reset(**kw)[0] for e, kw in zip(group, chunk, strict=True)]
        if begin is not None:
            for i, e in enumerate(group):
                begin(i, e)
        can_rest = [stationary and _static(e) for e in group]
        qprev = [_qpos(e) for e in group]
        b = len(group)
        collided = np.zeros(b, dtype=bool)
        success = np.zeros(b, dtype=bool)
        ret = np.zeros(b)
        fmax = np.zeros(b)
        steps = np.zeros(b, dtype=int)
        first_success = np.full(b, -1)
        first_contact = np.full(b, -1)
        forces: list[np.ndarray | None] = [None] * b
        active = np.ones(b, dtype=bool)
        while active.any():
            idx = np.flatnonzero(active)
            batch = _stack([obs[i] for i in idx])
            if begin is not None:
                actions, _ = policy.predict(batch, deterministic=True, slots=idx)
            else:
                actions, _ = policy.predict(batch, deterministic=True)
            for j, i in enumerate(idx):
                o, reward, terminated, truncated, info = group[i].step(actions[j])
                rest = can_rest[i] and _same(o, obs[i])
                obs[i] = o
                ret[i] += float(reward)
                steps[i] += 1
                collided[i] |= bool(info["collided"])
                if first_contact[i] < 0 and info["collided"]:
                    first_contact[i] = steps[i] - 1
                if first_success[i] < 0 and info["is_success"]:
                    first_success[i] = steps[i] - 1
                fmax[i] = max(fmax[i], float(info["max_contact_force"]))
                f = np.array(info["obstacle_forces"], dtype=float)
                forces[i] = f if forces[i] is None else np.maximum(forces[i], f)
                if rest:
                    q = _qpos(group[i])
                    rest = q is not None and np.array_equal(q, qprev[i])
                    qprev[i] = q
                elif can_rest[i]:
                    qprev[i] = _qpos(group[i])
                if rest and not (terminated or truncated):
                    left = int(group[i].config.max_steps) - int(steps[i])
                    if left > 0:  # the fixed point repeats until truncation
                        ret[i] += left * float(reward)
                        steps[i] += left
                        truncated = True
                if terminated or truncated:
                    active[i] = False
                    success[i] = bool(info["is_success"])
        records.extend(
            EpisodeRecord(
                success=bool(success[i]),
                collided=bool(collided[i]),
                max_contact_force=float(fmax[i]),
                object_forces=tuple(float(x) for x in forces[i]),
                episode_return=float(ret[i]),
                steps=int(steps[i]),
                first_success_step=int(first_success[i]),
                first_contact_step=int(first_contact[i]),
            )
            for i in range(b)
        )
    return tuple(records)


def evaluate(
    policy,
    env,
    *,
    seeds: Sequence[int] | None = None,
    scenarios: Sequence | None = None,
) -> RolloutStats:
    """Totals (:class:`RolloutStats`) of :func:`rollout_episodes` (same arguments): roll
    ``policy`` out once per seed or scenario, deterministically, on one env or B envs in
    lockstep.
    """
    return RolloutStats.from_episodes(
        rollout_episodes(policy, env, seeds=seeds, scenarios=scenarios)
    )
