"""The robot alone as a MuJoCo spec (untagged world), from a ``cara.robots`` :class:`SimRobot`.

The robot description comes from ``cara.robots`` (``RobotModel.sim``): built-in models from
the registry (example-robot-data URDFs, gymnasium-robotics' FetchReach scene), layout URDF and
MJCF files as loaded there. URDF visual meshes are dropped (MuJoCo reads STL/OBJ, not the .dae
visuals); collision meshes are used as MuJoCo convex hulls, which over-approximate the links (a
contact is reported no later than with the exact meshes).
"""

from __future__ import annotations

from cara.errors import ModelLoadError

__all__ = ["robot_spec"]


def robot_spec(source):
    """A ``mujoco.MjSpec`` holding only the robot of ``source`` (a ``cara.robots.SimRobot``;
    robot geoms on non-world bodies).

    For an MJCF scene, ``remove_bodies`` and all equality constraints (e.g. a mocap weld) and
    actuators are removed. Raises ModelLoadError naming the file if MuJoCo cannot parse it.
    """
    import mujoco

    try:
        if source.kind == "urdf":
            spec = mujoco.MjSpec.from_string(source.urdf_text())
        elif source.kind == "mjcf":
            spec = mujoco.MjSpec.from_file(str(source.path))
            for name in source.remove_bodies:
                body = spec.body(name)
                if body is not None:
                    spec.delete(body)
            for eq in list(spec.equalities):
                spec.delete(eq)
            for act in list(spec.actuators):
                spec.delete(act)
        else:
            raise ModelLoadError(
                "unknown robot file kind",
                key_path="robot.kind",
                found=repr(source.kind),
                expected="urdf | mjcf",
            )
    except ValueError as exc:
        raise ModelLoadError(
            "MuJoCo cannot load the robot",
            file=str(source.path),
            found=str(exc),
            expected="a valid model",
        ) from exc
    if len(source.home) != len(source.arm_joints):
        raise ModelLoadError(
            "home configuration does not match the arm joints",
            file=str(source.path),
            key_path="robot.home",
            found=f"{len(source.home)} values",
            expected=f"{len(source.arm_joints)} (one per arm joint)",
        )
    return spec
