"""Damped-least-squares inverse kinematics on MuJoCo site Jacobians (position + fixed orientation).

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
    """DLS IK for the arm joints of a :class:`cara.envs.scene.Scene`.

    iterations : int; damping : λ, metres; orientation_weight : w, metres per radian;
    tolerance : metres -- stop early once the position error is below it (and the orientation
    error times ``w`` too); max_step : rad, largest joint change per iteration.
    """

    iterations: int = 6
    damping: float = 0.02
    orientation_weight: float = 0.2
    tolerance: float = 1e-4
    max_step: float = 0.4

    def solve(self, scene, data, target_pos: np.ndarray, target_rot: np.ndarray) -> float:
        """Move ``data.qpos`` (arm joints only) towards the target; returns the position error (m).

        target_pos : (3,) metres, cell frame; target_rot : (3, 3) TCP orientation, cell frame.
        Leaves ``data`` with up-to-date kinematics of the returned configuration.
        """
        import mujoco

        model = scene.model
        site = scene.ee_site
        qadr = scene.arm_qpos
        dof = scene.arm_dof
        n = len(qadr)
        jacp = np.zeros((3, model.nv))
        jacr = np.zeros((3, model.nv))
        w = self.orientation_weight
        lam2 = self.damping**2
        use_rot = w > 0
        m = 6 if use_rot else 3
        eye = np.eye(m) * lam2
        err_pos = 0.0
        for _ in range(self.iterations):
            mujoco.mj_kinematics(model, data)
            pos = data.site_xpos[site]
            e_p = target_pos - pos
            err_pos = float(np.sqrt(e_p @ e_p))
            if use_rot:
                rot = data.site_xmat[site].reshape(3, 3)
                e_r = w * orientation_error(rot, target_rot)
                if err_pos < self.tolerance and float(np.sqrt(e_r @ e_r)) < self.tolerance:
                    break
                e = np.concatenate([e_p, e_r])
            else:
                if err_pos < self.tolerance:
                    break
                e = e_p
            mujoco.mj_comPos(model, data)
            mujoco.mj_jacSite(model, data, jacp, jacr if use_rot else None, site)
            if use_rot:
                jac = np.vstack([jacp[:, dof], w * jacr[:, dof]])
            else:
                jac = jacp[:, dof]
            dq = jac.T @ np.linalg.solve(jac @ jac.T + eye, e)
            big = np.max(np.abs(dq)) if n else 0.0
            if big > self.max_step:
                dq *= self.max_step / big
            q = data.qpos[qadr] + dq
            data.qpos[qadr] = np.clip(q, scene.lower, scene.upper)
        else:
            mujoco.mj_kinematics(model, data)
            err_pos = float(np.linalg.norm(target_pos - data.site_xpos[site]))
        return err_pos
