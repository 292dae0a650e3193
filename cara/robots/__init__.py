"""cara.robots: built-in robot registry, URDF/MJCF loading, kinematics, collision meshes,
effective mass.

Only :mod:`cara.robots.pin_model` imports pinocchio. Radians (revolute) and metres
(prismatic) throughout; poses are (4, 4) homogeneous transforms in the cell frame.
"""

from cara.robots.builtin import BUILTIN_MODELS, BuiltinModel, Datasheet, Figure
from cara.robots.chain import MOUNT_LINK, TOOL_LINK, JointInfo
from cara.robots.kinematics import fk_batch
from cara.robots.loading import load_builtin, load_mjcf, load_robot, load_urdf, tool_from_spec
from cara.robots.model import RobotModel, RobotSource, ToolGeometry

__all__ = [
    "BUILTIN_MODELS",
    "BuiltinModel",
    "Datasheet",
    "Figure",
    "JointInfo",
    "MOUNT_LINK",
    "TOOL_LINK",
    "RobotModel",
    "RobotSource",
    "ToolGeometry",
    "fk_batch",
    "load_builtin",
    "load_mjcf",
    "load_robot",
    "load_urdf",
    "tool_from_spec",
]
