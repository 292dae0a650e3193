"""Scripted reference policies for verification: what a learned policy must beat.

:class:`StraightLinePolicy` moves the TCP at full speed along the straight line to the goal and
ignores every obstacle. Its safe success on a validation set is the share of episodes whose
obstacles never meet that line (nor the arm following it): a learned policy shows obstacle
avoidance only where it beats this baseline, i.e. on the episodes the straight line loses.
"""

from __future__ import annotations

import numpy as np

__all__ = ["StraightLinePolicy"]


class StraightLinePolicy:
    """Full speed towards the goal, obstacles ignored.

    step_size : metres of TCP displacement per unit action (the env's
        ``config.step_size``). ``predict`` takes one Dict observation or a batch (leading axis)
        in any observation frame (the action is expressed in the same frame as the goal
        difference) and returns ``(actions float32 (..., 3) in [-1, 1], None)``.
    """

    def __init__(self, step_size: float) -> None:
        if not step_size > 0:
            raise ValueError(f"step_size must be > 0 m; got {step_size!r}")
        self.step_size = float(step_size)

    def predict(self, obs, deterministic: bool = True):
        delta = np.asarray(obs["desired_goal"], float) - np.asarray(obs["achieved_goal"], float)
        return np.clip(delta / self.step_size, -1.0, 1.0).astype(np.float32), None
