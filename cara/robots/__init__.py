"""cara.robots: built-in robot registry, URDF/MJCF loading, kinematics, collision meshes,
effective mass; the one reader of a layout's robot entry.

Only :mod:`cara.robots.pin_model` imports pinocchio. Radians (revolute) and metres
(prismatic) throughout; poses are (4, 4) homogeneous transforms in the cell frame.

The registry (:data:`BUILTIN_MODELS`, :data:`BUILTIN_MODEL_IDS`) is imported eagerly and is
light (YAML data only: ``cara.layout`` validates model ids against it); everything else is
imported on first use (trimesh, scipy, pinocchio).
"""

from __future__ import annotations

import importlib

from cara.robots.builtin import BUILTIN_MODEL_IDS, BUILTIN_MODELS, BuiltinModel, Datasheet, Figure

_LAZY = {
    "MOUNT_LINK": "cara.robots.chain",
    "TOOL_LINK": "cara.robots.chain",
    "JointInfo": "cara.robots.chain",
    "fk_batch": "cara.robots.kinematics",
    "load_builtin": "cara.robots.loading",
    "load_robot_entry": "cara.robots.loading",
    "load_mjcf": "cara.robots.loading",
    "load_robot": "cara.robots.loading",
    "load_urdf": "cara.robots.loading",
    "tool_from_spec": "cara.robots.loading",
    "RobotModel": "cara.robots.model",
    "RobotSource": "cara.robots.model",
    "ToolGeometry": "cara.robots.model",
}

__all__ = [
    "BUILTIN_MODELS",
    "BUILTIN_MODEL_IDS",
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
    "load_robot_entry",
    "load_mjcf",
    "load_robot",
    "load_urdf",
    "tool_from_spec",
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'cara.robots' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
