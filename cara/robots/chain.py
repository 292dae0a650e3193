"""Engine-neutral description of a robot's kinematic tree."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["JointInfo", "MOUNT_LINK", "TOOL_LINK", "JOINT_KINDS"]

#: Pseudo-link at the root of every chain: the model file's world, placed at the layout base.
MOUNT_LINK = "mount"
#: Pseudo-link of the layout tool, fixed at the flange.
TOOL_LINK = "tool"
#: Kinds of :class:`JointInfo`; 'fixed' entries carry no joint variable (``index == -1``).
JOINT_KINDS = ("revolute", "continuous", "prismatic", "fixed")


@dataclass(frozen=True, eq=False)
class JointInfo:
    """One edge of the kinematic tree: ``T_child = T_parent @ origin @ motion(axis, q[index])``.

    name : str -- joint name in the model file (fixed edges: the fixed joint's name).
    kind : 'revolute' | 'continuous' | 'prismatic' | 'fixed'.
    parent, child : str -- link names; the parent precedes the child in ``RobotModel.chain``.
    origin : (4, 4) float -- child frame at q = 0 in the parent link frame (metres).
    axis : (3,) float -- unit joint axis in the child (= joint) frame; zeros for 'fixed'.
    lower, upper : float -- hardware limits (rad or m); 0 for 'fixed'. Continuous joints
        report [-pi, pi] (a full turn).
    index : int -- position of this joint's variable in q; -1 for 'fixed'.
    """

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    index: int = -1

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise ValueError(f"kind must be one of {JOINT_KINDS}, got {self.kind!r}")
        o = np.array(self.origin, dtype=float)
        a = np.array(self.axis, dtype=float)
        o.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, "origin", o)
        object.__setattr__(self, "axis", a)
