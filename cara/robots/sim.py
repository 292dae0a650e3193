"""What a simulator needs to drive a :class:`~cara.robots.RobotModel` (plain data, no engine).

:func:`sim_robot` derives a :class:`SimRobot` from a loaded model: for a built-in model from
the ``sim`` block of the registry (``cara/data/robots/datasheets.yaml``; also without loading
the model: :func:`builtin_sim_robot`, for the built-in env cells); for a layout URDF or
MJCF from the model itself: the IK moves the movable joints on the chain from the mount to the
flange link of ``cara.robots`` (the same flange the assessment's TCP sits on), the TCP without
a tool is that link's origin and the home is q = 0 (clipped to the limits by the simulator).
``cara.envs`` builds its MuJoCo cell from it; :meth:`SimRobot.urdf_text` is the MuJoCo-ready
URDF text (:func:`cara.robots.mujoco_urdf.urdf_for_mujoco`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = ["SimRobot", "builtin_sim_robot", "flange_chain", "sim_robot"]


@dataclass(frozen=True)
class SimRobot:
    """Where a simulated robot comes from and how the simulation drives it.

    name : the built-in model id, or the layout robot id.
    kind : 'urdf' | 'mjcf' -- the kind of ``path``.
    path : the simulated file (absolute).
    package_dirs : roots of ``package://`` URIs (URDF).
    arm_joints : names of the joints the IK moves (other joints stay at ``held`` / 0).
    ee : end-effector body (``ee_site``: site) whose origin is the TCP without a tool.
    home : (len(arm_joints),) rad or m -- start configuration; its TCP orientation is the
        fixed orientation the IK keeps.
    held : ((joint, value), ...) joints outside the arm held fixed (rad or m).
    remove_bodies : bodies of an MJCF scene that are not the robot (its own table, mocaps).
    prefix : what the simulated file puts before the RobotModel's joint and link names.
    Names are those of the simulated file.
    """

    name: str
    kind: str
    path: Path
    arm_joints: tuple[str, ...]
    ee: str
    home: tuple[float, ...]
    ee_site: bool = False
    held: tuple[tuple[str, float], ...] = ()
    package_dirs: tuple[Path, ...] = ()
    remove_bodies: tuple[str, ...] = ()
    prefix: str = ""

    def sim_name(self, model_name: str) -> str:
        """The simulated file's name of a RobotModel joint or link."""
        return self.prefix + model_name

    def urdf_text(self) -> str:
        """MuJoCo-loadable URDF text of ``path`` (visuals dropped, mesh paths absolute, fixed
        links kept as bodies). Raises ModelLoadError naming the file."""
        from cara.robots.mujoco_urdf import urdf_for_mujoco

        return urdf_for_mujoco(self.path, self.package_dirs)


def flange_chain(model) -> tuple[str, ...]:
    """Names of the movable joints from the mount to ``model.flange_link``, root first."""
    by_child = {j.child: j for j in model.chain}
    names, link = [], model.flange_link
    while link in by_child:
        joint = by_child[link]
        if joint.index >= 0:
            names.append(joint.name)
        link = joint.parent
    return tuple(reversed(names))


def builtin_sim_robot(name: str) -> SimRobot:
    """The :class:`SimRobot` of a built-in model, from the registry alone (no model loaded:
    a built-in env cell needs no pinocchio). ModelLoadError for an unknown id.

    Where the simulated file is the description (UR, Panda), ``held`` starts with the
    registry's ``locked_joints`` (the values the assessment locks them at, e.g. the Panda's
    fingers at 0.04 m), then the ``sim`` block's own ``held``. Fetch simulates another file
    (FetchReach): its ``held`` is the ``sim`` block's alone (see ``docs/envs.md``)."""
    from cara.robots.builtin import builtin_entry, fetch_assets_dir

    entry = builtin_entry(name)
    sim = entry.sim
    held = sim.held
    if sim.file is not None:
        kind, path, dirs = str(sim.kind or entry.kind), fetch_assets_dir() / sim.file, ()
    else:
        kind, path, dirs = entry.kind, entry.description_path(), entry.package_dirs()
        # the description itself is simulated: the joints the assessment locks are held at
        # the same values (one number per joint: the registry's ``locked_joints``)
        held = tuple(entry.locked_joints.items()) + held
    return SimRobot(
        name=entry.id,
        kind=kind,
        path=path,
        arm_joints=sim.arm_joints,
        ee=sim.ee,
        home=sim.home,
        ee_site=sim.ee_site,
        held=held,
        package_dirs=tuple(dirs),
        remove_bodies=sim.remove_bodies,
        prefix=sim.prefix,
    )


def sim_robot(model) -> SimRobot:
    """The :class:`SimRobot` of a loaded :class:`~cara.robots.RobotModel` (see the module)."""
    src = model.source
    if src.kind == "builtin":
        return builtin_sim_robot(src.model)
    arm = flange_chain(model)
    return SimRobot(
        name=model.name,
        kind=src.kind,
        path=Path(src.path),
        arm_joints=arm,
        ee=model.flange_link,
        home=(0.0,) * len(arm),
        package_dirs=tuple(src.package_dirs),
    )
