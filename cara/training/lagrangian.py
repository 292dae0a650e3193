"""The Lagrange multiplier of the cost-constrained agents (``agent.lagrangian``).

The constrained problem is ``max_pi J_r(pi)`` subject to ``J_c(pi) <= d``, with ``J_c`` the
expected *episode cost* (the sum of the per-step ``info["cost"]`` over an episode; 1 per step
with a collision, so ``J_c`` counts colliding steps) and ``d`` = ``cost_limit``. Its Lagrangian
``J_r - lambda (J_c - d)`` is maximised by the actor (through the critics: ``Q_r - lambda Q_c``,
:class:`cara.training.hra.HRA`) and minimised over ``lambda >= 0`` by projected dual ascent on
the *measured* episode costs:

    lambda <- clip(lambda + lr (mean episode cost - d), 0, max)

once per update round in which episodes ended (the mean over the episodes that ended since the
previous step). The multiplier rises while the policy's measured cost exceeds the limit and falls
(to 0 at most) while it is below. With the paper's sparse reward (which already subtracts
``alpha_collision`` per colliding step) this acts as a learned extra punish weight.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LagrangeMultiplier"]


@dataclass
class LagrangeMultiplier:
    """Projected dual ascent of ``lambda`` (see the module docstring).

    cost_limit : d, episode cost units (>= 0); lr : step per unit of cost excess; value : the
    current lambda; max_value : its upper bound. ``history`` holds one ``(steps, mean episode
    cost, lambda after)`` row per update (plain floats, saved with the model).
    """

    cost_limit: float
    lr: float = 0.05
    value: float = 0.0
    max_value: float = 100.0

    def __post_init__(self) -> None:
        if not (self.cost_limit >= 0 and self.lr > 0 and 0 <= self.value <= self.max_value):
            raise ValueError(
                f"need cost_limit >= 0, lr > 0, 0 <= value <= max_value; got {self.cost_limit}, "
                f"{self.lr}, {self.value}, {self.max_value}"
            )
        self.history: list[tuple[int, float, float]] = []
        self._pending: list[float] = []
        self._running: np.ndarray | None = None

    def observe(self, costs: np.ndarray, dones: np.ndarray) -> None:
        """Accumulate one vectorised step: ``costs`` (n_envs,) per-step costs, ``dones``
        (n_envs,) bool; an ended episode's total joins the pending measurements."""
        costs = np.asarray(costs, dtype=float).reshape(-1)
        dones = np.asarray(dones, dtype=bool).reshape(-1)
        if self._running is None or self._running.shape != costs.shape:
            self._running = np.zeros_like(costs)
        self._running += costs
        for i in np.flatnonzero(dones):
            self._pending.append(float(self._running[i]))
            self._running[i] = 0.0

    def update(self, steps: int) -> float | None:
        """One dual-ascent step on the episodes ended since the last one; returns their mean
        cost (None, and no change, if none ended)."""
        if not self._pending:
            return None
        jc = float(np.mean(self._pending))
        self._pending = []
        self.value = float(
            np.clip(self.value + self.lr * (jc - self.cost_limit), 0.0, self.max_value)
        )
        self.history.append((int(steps), jc, self.value))
        return jc
