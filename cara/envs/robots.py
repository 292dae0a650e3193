"""Robot sources for the environments and their MuJoCo specs (the robot alone, untagged world).

Built-in robots read the files shipped by example-robot-data (UR3/UR5/UR10, Panda URDFs) and
gymnasium-robotics (Fetch MJCF). URDF visual meshes are dropped (MuJoCo reads STL/OBJ, not the
.dae visuals); collision meshes are used as MuJoCo convex hulls, which over-approximate the
links (a contact is reported no later than with the exact meshes).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from cara.errors import ModelLoadError

__all__ = ["BUILTIN_ROBOTS", "RobotSource", "builtin_robot", "robot_spec"]


@dataclass(frozen=True)
class RobotSource:
    """Where a robot comes from and how the environment drives it.

    name : short id (``ur5``...).
    path : URDF or MJCF file (``kind`` says which).
    arm_joints : names of the joints the IK moves (other joints stay at ``fixed_qpos``).
    ee : name of the end-effector body (URDF) or site (MJCF) whose origin is the TCP.
    home : (len(arm_joints),) rad -- start configuration; its TCP orientation is the fixed
        orientation the IK keeps.
    fixed_qpos : ((joint, value), ...) for joints outside the arm (rad or m).
    package_root : folder that ``package://`` URIs resolve against (URDF).
    delete_bodies : bodies of an MJCF scene to remove (its own targets, tables, mocaps).
    """

    name: str
    kind: str
    path: Path
    arm_joints: tuple[str, ...]
    ee: str
    home: tuple[float, ...]
    fixed_qpos: tuple[tuple[str, float], ...] = ()
    package_root: Path | None = None
    delete_bodies: tuple[str, ...] = ()


def _erd_share() -> Path:
    """The ``share`` folder of the example-robot-data wheel (a data-only distribution)."""
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as exc:
        raise ModelLoadError(
            "example-robot-data is not installed", expected="pip install example-robot-data"
        ) from exc
    share = Path(dist.locate_file("cmeel.prefix/share"))
    if not (share / "example-robot-data").is_dir():
        raise ModelLoadError(
            "example-robot-data files not found",
            file=str(share),
            expected="cmeel.prefix/share/example-robot-data in the wheel",
        )
    return share


def _fetch_xml() -> Path:
    import gymnasium_robotics

    return Path(gymnasium_robotics.__file__).parent / "envs" / "assets" / "fetch" / "reach.xml"


_UR_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
# Tool pointing down (-z), elbow up.
_UR_HOME = (0.0, -1.9, 1.9, -1.5708, -1.5708, 0.0)


def _ur(name: str) -> RobotSource:
    share = _erd_share()
    return RobotSource(
        name=name,
        kind="urdf",
        path=share / f"example-robot-data/robots/ur_description/urdf/{name}_robot.urdf",
        arm_joints=_UR_JOINTS,
        ee="tool0",
        home=_UR_HOME,
        package_root=share,
    )


def _panda() -> RobotSource:
    share = _erd_share()
    return RobotSource(
        name="panda",
        kind="urdf",
        path=share / "example-robot-data/robots/panda_description/urdf/panda.urdf",
        arm_joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
        ee="panda_hand_tcp",
        home=(0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785),
        fixed_qpos=(("panda_finger_joint1", 0.02), ("panda_finger_joint2", 0.02)),
        package_root=share,
    )


def _fetch() -> RobotSource:
    arm = (
        "robot0:shoulder_pan_joint",
        "robot0:shoulder_lift_joint",
        "robot0:upperarm_roll_joint",
        "robot0:elbow_flex_joint",
        "robot0:forearm_roll_joint",
        "robot0:wrist_flex_joint",
        "robot0:wrist_roll_joint",
    )
    return RobotSource(
        name="fetch",
        kind="mjcf",
        path=_fetch_xml(),
        arm_joints=arm,
        ee="robot0:grip",
        home=FETCH_HOME,
        # FetchReach's initial base placement (gymnasium-robotics fetch/reach.py).
        fixed_qpos=(
            ("robot0:slide0", 0.4049),
            ("robot0:slide1", 0.48),
            ("robot0:slide2", 0.0),
            ("robot0:torso_lift_joint", 0.0386),
        ),
        delete_bodies=("floor0", "table0", "robot0:mocap"),
    )


#: Fetch arm start: gripper pointing down above the FetchReach table (found by this package's
#: IK from the zero pose towards (1.34, 0.75, 0.60), gripper x axis along -z).
FETCH_HOME: tuple[float, ...] = (0.0106, -0.875, -0.0019, 1.4317, 0.0015, 1.014, 0.0083)

#: Built-in robot ids.
BUILTIN_ROBOTS: tuple[str, ...] = ("ur3", "ur5", "ur10", "panda", "fetch")


def builtin_robot(name: str) -> RobotSource:
    """The :class:`RobotSource` of a built-in robot (one of :data:`BUILTIN_ROBOTS`)."""
    key = str(name).lower()
    if key in ("ur3", "ur5", "ur10"):
        return _ur(key)
    if key == "panda":
        return _panda()
    if key == "fetch":
        return _fetch()
    raise ModelLoadError(
        "unknown built-in robot",
        key_path="robot",
        found=repr(name),
        expected=" | ".join(BUILTIN_ROBOTS),
    )


_MUJOCO_URDF_EXT = (
    '<mujoco><compiler strippath="false" discardvisual="true" fusestatic="false" '
    'balanceinertia="true"/></mujoco>'
)


def _urdf_text(source: RobotSource) -> str:
    try:
        text = Path(source.path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ModelLoadError(
            "cannot read the URDF",
            file=str(source.path),
            found=str(exc),
            expected="a readable file",
        ) from exc
    text = re.sub(r"<visual\b.*?</visual>", "", text, flags=re.S)
    root = Path(source.package_root) if source.package_root else Path(source.path).parent
    text = text.replace("package://", str(root) + "/")
    # Relative mesh paths resolve against the URDF's folder.
    folder = str(Path(source.path).resolve().parent)
    text = re.sub(r'filename="(?!/)([^"]+)"', lambda m: f'filename="{folder}/{m.group(1)}"', text)
    text, n = re.subn(r"(<robot\b[^>]*>)", r"\1" + _MUJOCO_URDF_EXT, text, count=1)
    if n != 1:
        raise ModelLoadError(
            "not a URDF", file=str(source.path), found="no <robot> element", expected="<robot>"
        )
    return text


def robot_spec(source: RobotSource):
    """A ``mujoco.MjSpec`` holding only the robot (robot geoms on non-world bodies).

    For an MJCF scene, ``delete_bodies`` and all equality constraints (e.g. a mocap weld) are
    removed. Raises ModelLoadError naming the file if MuJoCo cannot parse it.
    """
    import mujoco

    try:
        if source.kind == "urdf":
            spec = mujoco.MjSpec.from_string(_urdf_text(source))
        elif source.kind == "mjcf":
            spec = mujoco.MjSpec.from_file(str(source.path))
            for name in source.delete_bodies:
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
