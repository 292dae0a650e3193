"""Vectorised TCP kinematics of an environment's MuJoCo model (many configurations at once).

:class:`BatchKinematics` reads the kinematic chain from the world to the TCP site out of the
compiled ``MjModel`` (body offsets, joint axes and anchors, ``qpos0``) and evaluates, for B arm
configurations at once, what ``mj_kinematics`` + ``mj_jacSite`` give for one: the site position
(B, 3) and orientation (B, 3, 3) in the cell frame, and its world-aligned Jacobian (B, 6, n)
(linear rows first) with respect to the arm joints. Joints of the chain that are not arm joints
(Fetch's base slides and torso) keep their ``Scene.base_qpos`` values. Hinge and slide joints
only (a ball or free joint on the chain is a :class:`cara.errors.ConfigError`). It follows the
formulas of MuJoCo's ``mj_kinematics`` (body pose = parent pose composed with the body offset;
a slide adds ``axis * (q - qpos0)``, a hinge turns about its anchor by ``q - qpos0``) and is
tested against MuJoCo itself on UR5, Panda and Fetch.

:func:`batch_ik` is the environment's damped-least-squares IK (:class:`cara.envs.ik.IKSolver`:
the same error, damping, orientation weight, step clip and joint-limit clip) on B targets at once.
"""

from __future__ import annotations

import numpy as np

from cara.errors import ConfigError

__all__ = ["BatchKinematics", "batch_ik", "batch_orientation_error"]


def _quat_mat(q: np.ndarray) -> np.ndarray:
    """(3, 3) rotation of a MuJoCo quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _skew(axis: np.ndarray) -> np.ndarray:
    """(3, 3) cross-product matrix of ``axis`` (3,)."""
    return np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])


def _axis_rotations(k: np.ndarray, k2: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(B, 3, 3) rotations by ``angle`` (B,) rad about a unit axis given by its cross-product
    matrix ``k`` and ``k2 = k @ k`` (Rodrigues: I + sin a K + (1 - cos a) K^2)."""
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * k2


def _mm(rot: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``rot @ m`` for a stack ``rot`` (B, 3, 3) and one (3, 3) matrix: a single GEMM."""
    return (rot.reshape(-1, 3) @ m).reshape(rot.shape)


def _mv(rot: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``rot @ v`` for a stack ``rot`` (B, 3, 3) and one vector (3,): (B, 3)."""
    return (rot.reshape(-1, 3) @ v).reshape(-1, 3)


def _is_identity(rot: np.ndarray, pos: np.ndarray) -> bool:
    return bool(np.array_equal(rot, np.eye(3)) and not np.any(pos))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (B, 3) arrays (``numpy.cross`` without its axis handling)."""
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def batch_orientation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(B, 3) rotation errors, rad, world frame, turning ``current`` (B, 3, 3) into ``target``
    (3, 3): :func:`cara.envs.ik.orientation_error` row by row."""
    # r = target @ current^T, i.e. the transpose of current @ target^T (one GEMM).
    rt = _mm(current, np.ascontiguousarray(target.T))
    return 0.5 * np.stack(
        [rt[:, 1, 2] - rt[:, 2, 1], rt[:, 2, 0] - rt[:, 0, 2], rt[:, 0, 1] - rt[:, 1, 0]], axis=1
    )


class BatchKinematics:
    """TCP pose and Jacobian of a :class:`cara.envs.scene.Scene` for many configurations.

    scene : the compiled scene (``model``, ``arm_qpos``, ``base_qpos``, ``ee_site``).
    """

    def __init__(self, scene) -> None:
        from cara.envs.sim import JOINT_HINGE, JOINT_SLIDE

        m = scene.model
        self.n = len(scene.arm_qpos)
        arm_index = {int(a): i for i, a in enumerate(scene.arm_qpos)}
        chain = []
        b = int(m.site_bodyid[scene.ee_site])
        while b > 0:
            chain.append(b)
            b = int(m.body_parentid[b])
        chain.reverse()
        # The chain as a sequence of operations: ("const", R, p) -- a fixed transform (body
        # offsets, joints that are not arm joints, at their base_qpos values), consecutive ones
        # merged -- and ("joint", hinge, axis, (K, K^2), anchor, column, qpos0) for arm joints.
        ops: list = []
        rot_c, pos_c = np.eye(3), np.zeros(3)

        def const(r, p):
            nonlocal rot_c, pos_c
            pos_c = pos_c + rot_c @ p
            rot_c = rot_c @ r

        for body in chain:
            const(_quat_mat(m.body_quat[body]), np.array(m.body_pos[body], dtype=float))
            for j in range(
                int(m.body_jntadr[body]), int(m.body_jntadr[body] + m.body_jntnum[body])
            ):
                jtype = int(m.jnt_type[j])
                if jtype not in (JOINT_HINGE, JOINT_SLIDE):
                    raise ConfigError(
                        "batched kinematics supports hinge and slide joints only",
                        key_path="robot",
                        found=f"joint {m.joint(j).name!r} of type {jtype} on the TCP chain",
                        expected="hinge or slide joints between the world and the TCP",
                    )
                adr = int(m.jnt_qposadr[j])
                hinge = jtype == JOINT_HINGE
                axis = np.array(m.jnt_axis[j], dtype=float)
                axis /= np.linalg.norm(axis)
                k = _skew(axis)
                jpos = np.array(m.jnt_pos[j], dtype=float)
                col = arm_index.get(adr, -1)
                if col < 0:  # held at its base_qpos value: a fixed transform
                    angle = float(scene.base_qpos[adr] - m.qpos0[adr])
                    if hinge:
                        r = _axis_rotations(k, k @ k, np.array([angle]))[0]
                        const(r, jpos - r @ jpos)
                    else:
                        const(np.eye(3), axis * angle)
                    continue
                ops.append(("const", rot_c, pos_c))
                rot_c, pos_c = np.eye(3), np.zeros(3)
                ops.append(("joint", hinge, axis, (k, k @ k), jpos, col, float(m.qpos0[adr])))
        site_rot = _quat_mat(m.site_quat[scene.ee_site])
        const(site_rot, np.array(m.site_pos[scene.ee_site], dtype=float))
        ops.append(("const", rot_c, pos_c))
        self._ops = [op for op in ops if op[0] == "joint" or not _is_identity(op[1], op[2])]

    def forward(self, q: np.ndarray, jacobian: bool = False):
        """TCP pose of the arm configurations ``q`` (B, n) rad or m.

        Returns ``(position (B, 3), rotation (B, 3, 3))``, cell frame, and with
        ``jacobian=True`` also the world-aligned site Jacobian (B, 6, n): rows 0-2 linear
        (m per rad or m), rows 3-5 angular (rad per rad; zero for slides).
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        bsz = len(q)
        pos = np.zeros((bsz, 3))
        rot = np.broadcast_to(np.eye(3), (bsz, 3, 3)).copy()
        axes, anchors, cols, hinges = [], [], [], []
        for op in self._ops:
            if op[0] == "const":
                pos = pos + _mv(rot, op[2])
                rot = _mm(rot, op[1])
                continue
            _, hinge, axis, (k, k2), jpos, idx, qpos0 = op
            angle = q[:, idx] - qpos0
            anchor = pos + _mv(rot, jpos)
            if jacobian:
                axes.append(_mv(rot, axis))
                anchors.append(anchor)
                cols.append(idx)
                hinges.append(hinge)
            if hinge:
                # rot @ (I + sin K + (1 - cos) K^2), as two GEMMs with constant matrices.
                s_, c_ = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
                rot = rot + s_ * _mm(rot, k) + (1.0 - c_) * _mm(rot, k2)
                pos = anchor - _mv(rot, jpos)
            else:
                pos = pos + _mv(rot, axis) * angle[:, None]
        site, site_rot = pos, rot
        if not jacobian:
            return site, site_rot
        jac = np.zeros((bsz, 6, self.n))
        for axis_w, anchor, col, hinge in zip(axes, anchors, cols, hinges, strict=True):
            if hinge:
                jac[:, :3, col] += _cross(axis_w, site - anchor)
                jac[:, 3:, col] += axis_w
            else:
                jac[:, :3, col] += axis_w
        return site, site_rot, jac


def batch_ik(
    kin: BatchKinematics,
    q0: np.ndarray,
    target_pos: np.ndarray,
    target_rot: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    iterations: int = 60,
    damping: float = 0.02,
    orientation_weight: float = 0.2,
    max_step: float = 0.4,
    tolerance: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Damped-least-squares IK (the rule of :class:`cara.envs.ik.IKSolver`) for B targets.

    q0 : (B, n) start configurations; target_pos : (B, 3) m, cell frame; target_rot : (3, 3)
    the fixed TCP orientation; lower, upper : (n,) joint limits. A row stops once its position
    error and its weighted orientation error are both below ``tolerance`` (m). Returns ``(q (B,
    n), position_error (B,) m, orientation_error (B,) rad)`` after at most ``iterations`` steps.
    """
    q = np.array(q0, dtype=float)
    target_pos = np.asarray(target_pos, dtype=float)
    w = float(orientation_weight)
    eye = np.eye(6) * float(damping) ** 2
    todo = np.arange(len(q))
    for _ in range(iterations):
        if len(todo) == 0:
            break
        pos, rot, jac = kin.forward(q[todo], jacobian=True)
        e_p = target_pos[todo] - pos
        e_r = w * batch_orientation_error(rot, target_rot)
        moving = (np.linalg.norm(e_p, axis=1) >= tolerance) | (
            np.linalg.norm(e_r, axis=1) >= tolerance
        )
        todo, e_p, e_r, jac = todo[moving], e_p[moving], e_r[moving], jac[moving]
        e = np.concatenate([e_p, e_r], axis=1)
        jac[:, 3:] *= w
        jt = np.swapaxes(jac, 1, 2)
        dq = (jt @ np.linalg.solve(jac @ jt + eye, e[..., None]))[..., 0]
        big = np.max(np.abs(dq), axis=1, keepdims=True) if len(todo) else dq[:, :1]
        dq *= np.where(big > max_step, max_step / np.maximum(big, 1e-300), 1.0)
        q[todo] = np.clip(q[todo] + dq, lower, upper)
    pos, rot = kin.forward(q)
    err_p = np.linalg.norm(target_pos - pos, axis=1)
    err_r = np.linalg.norm(batch_orientation_error(rot, target_rot), axis=1)
    return q, err_p, err_r
