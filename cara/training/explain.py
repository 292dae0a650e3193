"""The HRA explainer: per-step critic head values of an HRA model along an episode.

An HRA critic (``agent.algo: hra``) has one head per reward component: the goal term and, for
``hran``, one per obstacle slot (then the person), for ``hra2`` one for all collisions
(:func:`cara.envs.task.reward_components`). Each head ``Q_c(s, a)`` is that component's expected
discounted return of taking ``a`` in ``s``; the actor maximises their sum. Printing them step by
step shows *why* the policy moved as it did: which obstacle's head pulls the action value down
as the arm comes near it, and how that trades against the goal head.

:func:`explain_episode` rolls one episode out (deterministic actions, on the env as given: with
a shield installed the arm executes the shield's motion and ``scale`` records it) and returns an
:class:`Explanation`; :func:`plot_explanation` renders it as a PNG; :func:`head_names` names the
heads. Values come from the critic's first network (the one TD3's actor loss follows).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np

__all__ = ["Explanation", "explain_episode", "head_names", "head_values", "plot_explanation"]


def head_names(env, model=None) -> tuple[str, ...]:
    """Names of the reward components of ``env`` in head order (``goal``, ``box 0``, ...);
    with a Lagrangian ``model`` (:mod:`cara.training.lagrangian`) its last head, ``cost``."""
    names = _component_names(env)
    if model is not None and getattr(model, "lagrangian", None) is not None:
        names = (*names, "cost")
    return names


def _component_names(env) -> tuple[str, ...]:
    cfg = env.config
    mode = cfg.reward.mode
    if mode == "sparse":
        return ("total",)
    if mode == "hra2":
        return ("goal", "collision")
    names = ["goal", *(f"box {k}" for k in range(cfg.n_obstacles))]
    if cfg.human:
        names.append("person")
    return tuple(names)


def head_values(model, obs: dict, actions: np.ndarray) -> np.ndarray:
    """(B, k) critic head values of an HRA ``model`` (a loaded :class:`cara.training.hra.HRA`)
    for a batch of Dict observations and actions (B, 3) in the env's action space."""
    import torch as th

    critic = getattr(model, "critic", None)
    if getattr(critic, "n_heads", None) is None:
        from cara.errors import ConfigError

        raise ConfigError(
            "the explainer needs an HRA model",
            key_path="--policy",
            found=type(model).__name__,
            expected="a model trained with agent.algo: hra (a multi-head critic)",
        )
    obs_t, _ = model.policy.obs_to_tensor(obs)
    act = th.as_tensor(np.asarray(actions, dtype=np.float32).reshape(-1, 3), device=model.device)
    with th.no_grad():
        q = critic.q1_forward(obs_t, act)
    return q.cpu().numpy().astype(float)


@dataclass(frozen=True)
class Explanation:
    """One explained episode.

    heads : (k,) head names; values : (T, k) head values of the action taken at each step;
    actions : (T, 3) the policy's actions; distance : (T,) m, TCP to goal after the step;
    clearance : (T,) m, ``info["min_obstacle_distance_m"]`` after the step; nearest : (T,) int,
    ``info["nearest_obstacle"]``; contact : (T,) bool, ``info["collided"]``; scale : (T,) the
    shield's share of the motion (1.0 without a shield).
    """

    heads: tuple[str, ...]
    values: np.ndarray
    actions: np.ndarray
    distance: np.ndarray
    clearance: np.ndarray
    nearest: np.ndarray
    contact: np.ndarray
    scale: np.ndarray

    def to_dict(self) -> dict:
        return {
            "heads": list(self.heads),
            "values": np.round(self.values, 5).tolist(),
            "actions": np.round(self.actions, 5).tolist(),
            "distance_m": np.round(self.distance, 5).tolist(),
            "clearance_m": np.round(self.clearance, 5).tolist(),
            "nearest_obstacle": self.nearest.tolist(),
            "contact": self.contact.tolist(),
            "shield_scale": np.round(self.scale, 5).tolist(),
        }

    def table(self, every: int = 10) -> str:
        """A fixed-width table of every ``every``-th step (and the last)."""
        cols = ["step", "dist m", "clear m", "shield", *self.heads]
        rows = [" ".join(f"{c:>9s}" for c in cols)]
        n = len(self.values)
        for t in sorted({*range(0, n, max(1, every)), n - 1}):
            cells = [f"{t:9d}", f"{self.distance[t]:9.3f}", f"{self.clearance[t]:9.3f}"]
            cells.append(f"{self.scale[t]:9.2f}")
            cells += [f"{v:9.3f}" for v in self.values[t]]
            rows.append(" ".join(cells) + ("  contact" if self.contact[t] else ""))
        return "\n".join(rows)


def explain_episode(model, env, scenario) -> Explanation:
    """Roll ``model`` (HRA) out on ``scenario`` in ``env`` (a SafeReachEnv) and record its head
    values at every step (see :class:`Explanation`)."""
    obs, _ = env.reset(options={"scenario": scenario})
    shield = env.motion_filter
    rows, acts, dist, clear, near, contact, scale = [], [], [], [], [], [], []
    while True:
        batch = {k: v[None] for k, v in obs.items()}
        action, _ = model.predict(batch, deterministic=True)
        rows.append(head_values(model, batch, action)[0])
        acts.append(np.asarray(action, float).reshape(3))
        obs, _, terminated, truncated, info = env.step(action[0])
        dist.append(info["distance"])
        clear.append(info["min_obstacle_distance_m"])
        near.append(info["nearest_obstacle"])
        contact.append(bool(info["collided"]))
        scale.append(float(getattr(shield, "last_scale", 1.0)) if shield is not None else 1.0)
        if terminated or truncated:
            break
    return Explanation(
        heads=head_names(env, model),
        values=np.array(rows),
        actions=np.array(acts),
        distance=np.array(dist),
        clearance=np.array(clear),
        nearest=np.array(near, dtype=int),
        contact=np.array(contact, dtype=bool),
        scale=np.array(scale),
    )


def plot_explanation(expl: Explanation, title: str = "") -> bytes:
    """PNG bytes: the head values per step (one line per head), the goal distance and the
    clearance on a second axis, contacts marked, the shield's interventions shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = np.arange(len(expl.values))
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k, name in enumerate(expl.heads):
        ax.plot(steps, expl.values[:, k], label=f"Q {name}")
    ax.set_xlabel("step")
    ax.set_ylabel("critic head value")
    cut = np.flatnonzero(expl.scale < 1.0)
    for t in cut:
        ax.axvspan(t - 0.5, t + 0.5, color="0.85", lw=0)
    hit = np.flatnonzero(expl.contact)
    if len(hit):
        ax.plot(hit, expl.values[hit].sum(axis=1) * 0 + ax.get_ylim()[0], "rx", label="contact")
    ax2 = ax.twinx()
    ax2.plot(steps, expl.distance, "k--", lw=1, label="goal distance (m)")
    ax2.plot(steps, expl.clearance, "k:", lw=1, label="clearance (m)")
    ax2.set_ylabel("m")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="best", fontsize=7)
    ax.set_title(title or "HRA head values" + (" (grey: shield intervened)" if len(cut) else ""))
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()
