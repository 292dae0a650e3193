"""Vectorised forward kinematics over a :class:`~cara.robots.chain.JointInfo` chain (numpy)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cara.robots.chain import JointInfo

__all__ = ["fk_batch", "joint_motion"]


def joint_motion(kind: str, axis: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Homogeneous motion of a joint for many values.

    kind : JointInfo kind; axis : (3,) unit axis; q : (m,) rad or m.
    Returns (m, 4, 4): Rodrigues rotation about ``axis`` or translation along it.
    """
    q = np.asarray(q, dtype=float)
    m = q.shape[0]
    T = np.zeros((m, 4, 4))
    T[:, 3, 3] = 1.0
    if kind == "prismatic":
        T[:, 0, 0] = T[:, 1, 1] = T[:, 2, 2] = 1.0
        T[:, :3, 3] = q[:, None] * axis[None, :]
        return T
    if kind == "fixed":
        T[:, 0, 0] = T[:, 1, 1] = T[:, 2, 2] = 1.0
        return T
    x, y, z = axis
    c, s = np.cos(q), np.sin(q)
    v = 1.0 - c
    T[:, 0, 0] = c + x * x * v
    T[:, 0, 1] = x * y * v - z * s
    T[:, 0, 2] = x * z * v + y * s
    T[:, 1, 0] = y * x * v + z * s
    T[:, 1, 1] = c + y * y * v
    T[:, 1, 2] = y * z * v - x * s
    T[:, 2, 0] = z * x * v - y * s
    T[:, 2, 1] = z * y * v + x * s
    T[:, 2, 2] = c + z * z * v
    return T


def fk_batch(
    chain: Sequence[JointInfo], link_names: Sequence[str], base: np.ndarray, Q: np.ndarray
) -> np.ndarray:
    """Poses of every link for many configurations.

    chain : JointInfo edges, parents before children; link_names : (n_links,) names, the
    first being the root (mount) link; base : (4, 4) root pose in the cell frame;
    Q : (m, nq) joint values (rad or m).
    Returns (m, n_links, 4, 4) float: link frames in the cell frame, in ``link_names`` order.
    """
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    m = Q.shape[0]
    index = {name: i for i, name in enumerate(link_names)}
    out = np.empty((m, len(link_names), 4, 4))
    out[:, 0] = np.asarray(base, dtype=float)
    for j in chain:
        parent = out[:, index[j.parent]]
        fixed = parent @ j.origin
        if j.index < 0:
            out[:, index[j.child]] = fixed
        else:
            out[:, index[j.child]] = fixed @ joint_motion(j.kind, j.axis, Q[:, j.index])
    return out
