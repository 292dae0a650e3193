"""Dense distance shaping of the learner's reward (``agent.shaping``), potential-based.

The reward the critics learn becomes ``r + F`` with

    F(s, s') = gamma Phi(s') - Phi(s),     Phi(s) = -weight * max(0, 1 - d(s) / distance_m),

``d(s)`` the signed arm-obstacle distance of the state (``info["min_obstacle_distance_m"]``,
metres, capped at 1 m; negative in contact, where Phi = -weight (1 + |d| / distance_m) keeps
rising with the penetration), ``gamma`` the agent's discount, and ``Phi(s') = 0`` when the
episode terminates (not when it is truncated by the time limit, which the learner bootstraps).

Why this keeps the optimum (Ng, Harada and Russell 1999): along any trajectory the discounted
sum of ``F`` telescopes to ``-Phi(s_0)`` (plus ``gamma^T Phi(s_T)`` at a truncation, which the
bootstrapped value carries on), so every policy's return from ``s_0`` changes by the same
``-Phi(s_0)`` and the ordering of policies -- hence the optimal policy -- is unchanged; the
term only makes the approach of an obstacle visible before the contact. ``Phi`` depends on the
state, not on the goal, so HER's relabelled transitions get the same term (valid for every
goal). Caveats: the policy observes the TCP and the obstacles, not the whole arm configuration
on which ``d`` depends (a partially observed state: the guarantee is for the env's full state);
and the cost critic of ``agent.lagrangian`` is trained on the unshaped cost.

For decomposed rewards the term goes to the collision components: ``sparse`` -- the one
component; ``hra2`` -- the collision component; ``hran`` -- split equally over the K collision
components (each gets the potential ``Phi / K``, so each head's shaping is potential-based too).
"""

from __future__ import annotations

import numpy as np

__all__ = ["potential", "shaping_term", "head_weights"]


def potential(d: np.ndarray, weight: float, distance_m: float) -> np.ndarray:
    """Phi(d) = -weight max(0, 1 - d / distance_m); d (...,) metres -> (...,) reward units."""
    d = np.asarray(d, dtype=float)
    return -weight * np.maximum(0.0, 1.0 - d / distance_m)


def shaping_term(
    d_prev: np.ndarray,
    d_next: np.ndarray,
    terminal: np.ndarray,
    gamma: float,
    weight: float,
    distance_m: float,
) -> np.ndarray:
    """F = gamma (1 - terminal) Phi(d_next) - Phi(d_prev), (...,) for (...,) inputs."""
    keep = 1.0 - np.asarray(terminal, dtype=float)
    return gamma * keep * potential(d_next, weight, distance_m) - potential(
        d_prev, weight, distance_m
    )


def head_weights(mode: str, n_components: int) -> np.ndarray:
    """(n_components,) share of the shaping term per reward component (sums to 1)."""
    w = np.zeros(n_components)
    if mode == "sparse" or n_components == 1:
        w[0] = 1.0
    elif mode == "hra2":
        w[1] = 1.0
    elif mode == "hran":
        w[1:] = 1.0 / (n_components - 1)
    else:
        raise ValueError(f"unknown reward mode {mode!r}; expected sparse | hra2 | hran")
    return w
