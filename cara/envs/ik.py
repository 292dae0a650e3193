"""Damped-least-squares inverse kinematics on MuJoCo site Jacobians (position + fixed orientation):
the solver's options and its orientation error (pure numpy; the iterations, which call MuJoCo,
are :func:`cara.envs.sim.solve_ik`).

Each iteration runs ``mj_kinematics`` and ``mj_comPos``, takes the site Jacobian of the TCP
(``mj_jacSite``, world-aligned, linear rows first), and solves
``dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with ``e = [p* - p, w · θ]`` where ``θ`` is the rotation-vector
error to the fixed orientation (world frame) and ``w`` (metres per radian) its weight. Steps are
clipped to the joint limits after every iteration; unlimited joints are free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["IKSolver", "orientation_error"]


def orientation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Rotation error (3,), rad, world frame, turning ``current`` (3, 3) into ``target`` (3, 3).

    The vee of the skew part of ``R = target @ current.T``: axis * sin(angle) (equal to
    ``0.5 Σ c_i × t_i`` over the columns), exact in direction, |e| = angle for small angles.
    """
    r = target @ current.T
    return 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])


@dataclass(frozen=True)
class IKSolver:
    """Options of the DLS IK for the arm joints of a :class:`cara.envs.scene.Scene`
    (:func:`cara.envs.sim.solve_ik` runs it).

    iterations : int; damping : λ, metres; orientation_weight : w, metres per radian;
    tolerance : metres -- stop early once the position error is below it (and the orientation
    error times ``w`` too); max_step : rad, largest joint change per iteration.
    """

    iterations: int = 6
    damping: float = 0.02
    orientation_weight: float = 0.2
    tolerance: float = 1e-4
    max_step: float = 0.4
