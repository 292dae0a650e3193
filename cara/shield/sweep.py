"""How far each robot collision geom can travel in one step: a Lipschitz bound in joint space.

A hinge j turning at rate w moves a point p at speed ``|w| * dist(p, axis_j)``; a slide moves
it at ``|w|``. Along a joint path from q to q + dq on which every joint moves monotonically,
each point of geom g therefore travels at most

    delta_g = sum_j |dq_j| * ell_gj,   ell_gj >= max over the path of max_{p in g} dist(p, axis_j)

(:meth:`SweepBound.travel`; docs/shield.md, "The swept-motion bound"). Two bounds on ``ell``:

- configuration-free, ``R[g, j]``: the chain from j's anchor through the anchors of the arm
  joints between j and g to g's frame has constant link lengths (an anchor is fixed in its
  parent body; non-arm joints do not move during an episode), so
  ``|p - o_j| <= sum_l |o_{l+1} - o_l| + |x_g - o_last| + rbound_g`` (``x_g`` the geom frame's
  origin, ``rbound_g`` MuJoCo's bounding-sphere radius about it; a slide inside the chain adds
  its range);
- at the step's start (used by :meth:`travel`): ``dist(x_g, axis_j) + rbound_g`` at q, plus the
  most that the joints between j and g can move g relative to j's body during the step,
  ``sum_{l below j} R[g, l] |dq_l|`` (the axis is fixed in j's body, so the distance to it
  changes only through those joints).

Built once per MuJoCo model from the anchors at the data's current configuration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.envs.sim import JOINT_HINGE as _HINGE
from cara.envs.sim import JOINT_SLIDE as _SLIDE
from cara.errors import ConfigError

__all__ = ["SweepBound"]


@dataclass(frozen=True)
class SweepBound:
    """Per-geom travel bound of the arm's joint motion.

    geoms : (G,) int -- every robot collision geom (the tool included); ``moved`` (G,) bool
        marks those an arm joint moves (rows of ``lever`` are zero for the others).
    lever : (G, n) float, m per rad (hinge) or m per m (slide) -- ``R`` above; zero where joint
        j does not move geom g. n = number of arm joints, in ``Scene.arm_qpos`` order.
    below : (G, n, n) float -- ``below[g, j, l] = R[g, l]`` where arm joint l lies between
        joint j and geom g, else 0 (``below @ |dq|``: the drift of g relative to j's body).
    joints : (n,) int -- MuJoCo joint ids of the arm joints; hinge : (n,) bool.
    arm_qpos : (n,) int -- qpos addresses of the arm joints.
    rbound : (G,) m -- the geoms' bounding-sphere radii.
    """

    geoms: np.ndarray
    lever: np.ndarray
    below: np.ndarray
    joints: np.ndarray
    hinge: np.ndarray
    arm_qpos: np.ndarray
    rbound: np.ndarray

    @property
    def moved(self) -> np.ndarray:
        return self.lever.max(axis=1, initial=0.0) > 0

    @classmethod
    def from_sim(cls, sim) -> SweepBound:
        """The bound for the env's :class:`cara.envs.sim.Sim`; its ``data`` must hold
        up-to-date kinematics (any configuration)."""
        model, data, scene = sim.model, sim.data, sim.scene
        arm_qpos = np.asarray(scene.arm_qpos, dtype=int)
        adr = np.asarray(model.jnt_qposadr)
        joints = [int(np.flatnonzero(adr == a)[0]) for a in arm_qpos]
        col = {j: i for i, j in enumerate(joints)}
        for j in joints:
            if int(model.jnt_type[j]) not in (_HINGE, _SLIDE):
                raise ConfigError(
                    "the shield bounds hinge and slide arm joints only",
                    key_path="robot.arm_joints",
                    found=f"joint {model.joint(j).name!r} of MuJoCo type {int(model.jnt_type[j])}",
                    expected="hinge (revolute) or slide (prismatic) joints",
                )
        n = len(joints)
        rows, levers, belows = [], [], []
        for g in np.flatnonzero(scene.robot_geom):
            chain = []  # arm joints moving g, leaf first
            body = int(model.geom_bodyid[g])
            while body > 0:
                start, num = int(model.body_jntadr[body]), int(model.body_jntnum[body])
                chain.extend(j for j in range(start + num - 1, start - 1, -1) if j in col)
                body = int(model.body_parentid[body])
            row = np.zeros(n)
            below = np.zeros((n, n), dtype=bool)
            if chain:
                reach = float(np.linalg.norm(data.geom_xpos[g] - data.xanchor[chain[0]]))
                reach += float(model.geom_rbound[g])
                prev = chain[0]
                for k, j in enumerate(chain):
                    reach += float(np.linalg.norm(data.xanchor[prev] - data.xanchor[j]))
                    below[col[j], [col[x] for x in chain[:k]]] = True
                    if int(model.jnt_type[j]) == _SLIDE:
                        row[col[j]] = 1.0
                        reach += _slide_range(model, j)  # its anchor moves in its parent
                    else:
                        row[col[j]] = reach
                    prev = j
            rows.append(int(g))
            levers.append(row)
            belows.append(below)
        hinge = np.array([int(model.jnt_type[j]) == _HINGE for j in joints])
        lever = np.array(levers).reshape(len(rows), n)
        below = np.array(belows).reshape(len(rows), n, n) * lever[:, None, :]
        return cls(
            geoms=np.array(rows, dtype=int),
            lever=lever,
            below=below,
            joints=np.array(joints, dtype=int),
            hinge=hinge,
            arm_qpos=arm_qpos,
            rbound=np.array(model.geom_rbound[rows], dtype=float),
        )

    def travel(self, data, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        """(G,) metres: the most any point of each geom moves from ``q_from`` to ``q_to``
        (full qpos vectors, (nq,)) along a path with monotone joint motion. ``data`` (the env's
        ``MjData``) must hold the kinematics of ``q_from``."""
        dq = np.abs(q_to[self.arm_qpos] - q_from[self.arm_qpos])
        axis = data.xaxis[self.joints]  # (n, 3)
        rel = data.geom_xpos[self.geoms][:, None, :] - data.xanchor[self.joints][None]
        along = np.einsum("gnk,nk->gn", rel, axis)
        off2 = np.einsum("gnk,gnk->gn", rel, rel) - along * along
        ell = np.sqrt(np.maximum(off2, 0.0)) + self.rbound[:, None]
        ell += self.below @ dq  # drift of the geom relative to each joint's body
        np.minimum(ell, self.lever, out=ell)  # zero where the joint does not move the geom
        if not self.hinge.all():
            ell[:, ~self.hinge] = self.lever[:, ~self.hinge]
        return ell @ dq

    def velocity(self, data, q_from: np.ndarray, q_to: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(v, omega)``, each (G, 3): the velocity of each geom frame's origin and the geom's
        angular velocity at the start of the straight joint path ``q_from -> q_to`` (full qpos
        (nq,)), per unit of the path parameter t in [0, 1] (so in m and rad per step);
        ``data`` must hold the kinematics of ``q_from``. Rows of unmoved geoms are zero."""
        dq = q_to[self.arm_qpos] - q_from[self.arm_qpos]
        axis = data.xaxis[self.joints]  # (n, 3)
        rate = np.where(self.lever > 0, dq[None, :], 0.0)  # (G, n)
        if self.hinge.all():
            # sum_j rate_j a_j x (x_g - o_j) = omega x x_g - sum_j rate_j (a_j x o_j)
            omega = rate @ axis
            v = _cross(omega, data.geom_xpos[self.geoms]) - rate @ _cross(
                axis, data.xanchor[self.joints]
            )
        else:
            hinge = np.where(self.hinge[:, None], axis, 0.0)
            omega = rate @ hinge
            v = _cross(omega, data.geom_xpos[self.geoms]) - rate @ _cross(
                hinge, data.xanchor[self.joints]
            )
            v += rate @ np.where(self.hinge[:, None], 0.0, axis)
        return v, omega

    def curvature(self, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        """(G,) metres: ``a_g = 1.5 W_g L_g`` with ``W_g`` the summed ``|dq_j|`` of the hinges
        moving geom g and ``L_g = sum_j |dq_j| R[g, j]``; half the bound ``3 W_g L_g`` on the
        second derivative ``|p''(t)|`` of every point p of g along the straight joint path
        (docs/shield.md, "The directional bound"), so ``p(t) = p(0) + t p'(0) + r`` with
        ``|r| <= a_g t^2``. For hinge arms only (:attr:`directional`)."""
        dq = np.abs(q_to[self.arm_qpos] - q_from[self.arm_qpos])
        w = (self.lever > 0) @ dq
        return 1.5 * w * (self.lever @ dq)

    @property
    def directional(self) -> bool:
        """Whether :meth:`curvature` applies (every arm joint a hinge)."""
        return bool(self.hinge.all())


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis (length 3), broadcast (numpy's ``cross`` is slow on the
    small arrays of one step)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _slide_range(model, j: int) -> float:
    lo, hi = (float(x) for x in model.jnt_range[j])
    if not model.jnt_limited[j] or not np.isfinite(hi - lo):
        raise ConfigError(
            "the shield needs a limited range for a slide arm joint below another arm joint",
            key_path="robot.arm_joints",
            found=f"joint {model.joint(j).name!r} unlimited",
            expected="a slide joint with a finite range",
        )
    return hi - lo
