"""The MuJoCo seam of the environments at run time: one compiled cell and its data.

:class:`Sim` is what an environment (and the winnability check) calls while it runs; no other
module of ``cara.envs`` calls MuJoCo then. It holds the ``MjModel`` that
:func:`cara.envs.scene.build_scene` compiles from a :class:`cara.envs.cells.CellSpec` (the
build: robot, tool, table, fixtures, box and person slots) and one ``MjData``, and offers:

- :meth:`Sim.sync`: write an episode state (arm ``qpos``, box slots, person capsules, goal)
  into the model and run ``mj_forward``;
- :meth:`Sim.home_tcp`, :meth:`Sim.tcp`, :meth:`Sim.home_geom_boxes`: kinematics of the home
  pose and the TCP; :meth:`Sim.kinematics` of any configuration and :meth:`Sim.geom_distance`
  of two geoms (what the safety shield, :mod:`cara.shield`, queries);
- :func:`solve_ik`: the damped-least-squares IK iterations (options: :class:`cara.envs.ik.IKSolver`);
- :meth:`Sim.contacts` (per collision object and with fixtures, :class:`Contacts`),
  :meth:`Sim.clearance` (signed robot-obstacle distance, ``mj_geomDistance``) and
  :meth:`Sim.contact_free` (``mj_kinematics`` + ``mj_collision`` of one configuration);
- :meth:`Sim.render` (off-screen ``mujoco.Renderer``; the OpenGL backend is ``MUJOCO_GL``,
  :func:`gl_backend`).

Simulation is kinematic (see :mod:`cara.envs.scene`): positions are set and ``mj_forward``
computes contacts; contact forces are the solver's penetration response (collision indicators).
A ``Sim`` is not pickled: environments rebuild it from their cell.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np

from cara.envs.cells import CellSpec
from cara.envs.ik import IKSolver, orientation_error
from cara.envs.scene import PARK_Z, Scene, build_scene
from cara.errors import ConfigError

__all__ = [
    "JOINT_HINGE",
    "JOINT_SLIDE",
    "Contacts",
    "Sim",
    "gl_backend",
    "make_renderer",
    "solve_ik",
]

#: MuJoCo's joint type codes (``MjModel.jnt_type``) of hinge and slide joints.
JOINT_HINGE = int(mujoco.mjtJoint.mjJNT_HINGE)
JOINT_SLIDE = int(mujoco.mjtJoint.mjJNT_SLIDE)
#: MuJoCo geom type codes (``model.geom_type``) for users of a Sim that do not import mujoco.
GEOM_TYPES = {
    name: int(getattr(mujoco.mjtGeom, f"mjGEOM_{name.upper()}"))
    for name in ("box", "sphere", "capsule", "cylinder", "ellipsoid", "mesh")
}

#: x (m) where unused person capsule slots wait (beside the parked boxes, below the floor).
_PARK_X_HUMAN = 5.0


@dataclass(frozen=True)
class Contacts:
    """Robot contacts of one state, per collision object and with the table and fixtures.

    forces : (K [+1],) N -- sum of the solver's normal forces per box slot, then the person.
    contact : (K [+1],) bool -- any robot contact; depth : (K [+1],) m -- deepest penetration.
    fixture_force : N (largest); fixture_contact : bool; fixture_depth : m (deepest).
    """

    forces: np.ndarray
    contact: np.ndarray
    depth: np.ndarray
    fixture_force: float = 0.0
    fixture_contact: bool = False
    fixture_depth: float = 0.0


class Sim:
    """The compiled scene of ``cell`` with ``n_obstacles`` box and ``n_capsules`` person slots.

    scene : the :class:`cara.envs.scene.Scene` (indices); model, data : ``MjModel``, ``MjData``.
    """

    def __init__(self, cell: CellSpec, n_obstacles: int, n_capsules: int) -> None:
        self.scene: Scene = build_scene(cell, n_obstacles, n_capsules)
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self._force6 = np.zeros(6)
        self.robot_geoms = np.flatnonzero(self.scene.robot_geom)
        self.robot_rbound = np.array(self.model.geom_rbound[self.robot_geoms])

    # ------------------------------------------------------------------ kinematics
    def home_tcp(self) -> tuple[np.ndarray, np.ndarray]:
        """``(position (3,) m, rotation (3, 3))`` of the TCP in the home pose, cell frame.
        Leaves ``data`` at the home configuration (``mj_kinematics`` only)."""
        d, sc = self.data, self.scene
        d.qpos[:] = sc.base_qpos
        mujoco.mj_kinematics(self.model, d)
        return d.site_xpos[sc.ee_site].copy(), d.site_xmat[sc.ee_site].reshape(3, 3).copy()

    def tcp(self) -> np.ndarray:
        """(3,) m, cell frame: the TCP position of the last kinematics pass."""
        return self.data.site_xpos[self.scene.ee_site].copy()

    def home_shoulder(self) -> np.ndarray:
        """(3,) m, cell frame: the anchor of the first arm joint in the home pose."""
        self.home_tcp()
        adr = int(self.scene.arm_qpos[0])
        jid = int(np.flatnonzero(np.asarray(self.model.jnt_qposadr) == adr)[0])
        return self.data.xanchor[jid].copy()

    def home_geom_boxes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bounding boxes of the robot (and tool) collision geoms in the home pose:
        ``(centres (J, 3) m, rotations (J, 3, 3), half sizes (J, 3) m)``, cell frame (MuJoCo
        ``geom_aabb`` in each geom's frame)."""
        self.home_tcp()
        g = self.robot_geoms
        d = self.data
        rot = d.geom_xmat[g].reshape(-1, 3, 3)
        aabb = np.asarray(self.model.geom_aabb[g])
        centers = d.geom_xpos[g] + np.einsum("jab,jb->ja", rot, aabb[:, :3])
        return centers, rot, aabb[:, 3:]

    def solve_ik(
        self, solver: IKSolver, qpos: np.ndarray, target_pos: np.ndarray, target_rot: np.ndarray
    ) -> tuple[np.ndarray, float]:
        """``(qpos (nq,), position error m)``: :func:`solve_ik` from ``qpos`` (nq,)."""
        self.data.qpos[:] = qpos
        err = solve_ik(solver, self.scene, self.data, target_pos, target_rot)
        return self.data.qpos.copy(), err

    def kinematics(self, qpos: np.ndarray) -> None:
        """Set ``qpos`` (nq,) and run ``mj_kinematics``: body, joint-axis, geom and site poses
        of that configuration in ``data`` (no contacts; the obstacles keep their poses)."""
        self.data.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, self.data)

    # ------------------------------------------------------------------ state
    def sync(
        self,
        qpos: np.ndarray,
        center: np.ndarray,
        half: np.ndarray,
        active: np.ndarray,
        capsules: tuple[np.ndarray, np.ndarray] | None,
        goal: np.ndarray,
    ) -> None:
        """Write a state into MuJoCo and run ``mj_forward``.

        qpos : (nq,); center, half : (K, 3) m, cell frame -- box slots, used where ``active``
        (K,) bool (inactive slots are parked below the floor); capsules : ``(segments (C', 2,
        3) m, radii (C',) m)`` of the person or None (slots beyond C' are parked); goal : (3,).
        """
        m, d, sc = self.model, self.data, self.scene
        d.qpos[:] = qpos
        for j in range(len(sc.obstacle_geom)):
            g = sc.obstacle_geom[j]
            mid = sc.obstacle_mocap[j]
            if active[j]:
                h = half[j]
                m.geom_size[g] = h
                m.geom_rbound[g] = float(np.linalg.norm(h))
                m.geom_aabb[g, 3:] = h
                d.mocap_pos[mid] = center[j]
            else:
                d.mocap_pos[mid] = (0.0, 0.0, PARK_Z - j)
        if len(sc.human_geom):
            self._sync_capsules(capsules)
        d.mocap_pos[m.body_mocapid[m.site_bodyid[sc.goal_site]]] = goal
        mujoco.mj_forward(m, d)

    def _sync_capsules(self, caps: tuple[np.ndarray, np.ndarray] | None) -> None:
        m, d, sc = self.model, self.data, self.scene
        for c in range(len(sc.human_geom)):
            g, mid = sc.human_geom[c], sc.human_mocap[c]
            if caps is None or c >= len(caps[1]):
                d.mocap_pos[mid] = (_PARK_X_HUMAN, 0.0, PARK_Z - c)
                continue
            a, b = caps[0][c]
            r = float(caps[1][c])
            axis = b - a
            length = float(np.linalg.norm(axis))
            hl = max(0.5 * length, 1e-6)
            m.geom_size[g, :2] = (r, hl)
            m.geom_rbound[g] = r + hl
            m.geom_aabb[g, 3:] = (r, r, r + hl)
            d.mocap_pos[mid] = 0.5 * (a + b)
            quat = np.array([1.0, 0.0, 0.0, 0.0])
            if length > 1e-9:
                mujoco.mju_quatZ2Vec(quat, axis / length)
            d.mocap_quat[mid] = quat

    # ------------------------------------------------------------------ queries
    def contacts(self, n_objects: int) -> Contacts:
        """:class:`Contacts` of the current state for ``n_objects`` collision objects (the box
        slots, plus the person as one)."""
        m, d, sc = self.model, self.data, self.scene
        forces = np.zeros(n_objects)
        contact = np.zeros(n_objects, dtype=bool)
        depth_out = np.zeros(n_objects)
        ncon = d.ncon
        if ncon == 0:
            return Contacts(forces, contact, depth_out)
        fix_force, fix_contact, fix_depth = 0.0, False, 0.0
        g1 = d.contact.geom1[:ncon]
        g2 = d.contact.geom2[:ncon]
        robot = sc.robot_geom[g1] | sc.robot_geom[g2]
        obj = np.maximum(sc.geom_object[g1], sc.geom_object[g2])
        fix = sc.fixture_geom[g1] | sc.fixture_geom[g2]
        depth = np.maximum(-d.contact.dist[:ncon], 0.0)
        f6 = self._force6
        for i in np.flatnonzero(robot & ((obj >= 0) | fix)):
            mujoco.mj_contactForce(m, d, int(i), f6)
            fn = abs(float(f6[0]))
            if obj[i] >= 0:
                k = int(obj[i])
                forces[k] += fn
                contact[k] = True
                depth_out[k] = max(depth_out[k], float(depth[i]))
            else:
                fix_force = max(fix_force, fn)
                fix_contact = True
                fix_depth = max(fix_depth, float(depth[i]))
        return Contacts(forces, contact, depth_out, fix_force, fix_contact, fix_depth)

    def clearance(self, active: np.ndarray, human: bool, cap: float) -> tuple[float, int]:
        """``(distance m, object)``: the smallest signed distance between any robot (or tool)
        collision geom and any active box (``active`` (K,) bool) or, with ``human``, person
        capsule (negative: penetration depth), from ``mj_geomDistance``, capped at ``cap``;
        ``object`` is the collision object it belongs to (box slot 0..K-1, K the person), -1
        when nothing is within the cap.

        Robot-object geom pairs are visited in the order of their bounding-sphere lower bound
        (centre distance minus both ``geom_rbound``) and the search stops once the bound
        exceeds the best distance found, so only the few nearest pairs are measured exactly."""
        m, d, sc = self.model, self.data, self.scene
        slots = np.flatnonzero(active)
        geoms = [int(g) for g in sc.obstacle_geom[slots]]
        owner = slots.tolist()
        if len(sc.human_geom) and human:
            geoms += [int(g) for g in sc.human_geom]
            owner += [len(sc.obstacle_geom)] * len(sc.human_geom)
        best, which = cap, -1
        if not geoms:
            return best, which
        robot, xr, rr = self.robot_geoms, d.geom_xpos[self.robot_geoms], self.robot_rbound
        diff = xr[:, None] - d.geom_xpos[geoms][None]
        bound = (
            np.sqrt((diff * diff).sum(axis=-1)) - rr[:, None] - m.geom_rbound[geoms][None]
        ).ravel()
        order = np.argsort(bound).tolist()
        bound = bound.tolist()
        n = len(geoms)
        for flat in order:
            if bound[flat] >= best:
                break
            i, j = divmod(flat, n)
            dist = mujoco.mj_geomDistance(m, d, int(robot[i]), geoms[j], best, None)
            if dist < best:
                best, which = dist, owner[j]
        return float(best), int(which)

    def geom_distance(self, geom1: int, geom2: int, cap: float, fromto=None) -> float:
        """Signed distance (m; negative: penetration) of two geoms at the poses in ``data``,
        ``mj_geomDistance`` (convex hulls for meshes, as the contacts use); ``cap`` when they
        are at least ``cap`` apart. ``fromto``: optional (6,) float64 output, the witness
        points on geom1 then geom2 (world frame), written when closer than ``cap``."""
        return float(mujoco.mj_geomDistance(self.model, self.data, geom1, geom2, cap, fromto))

    def contact_free(self, q: np.ndarray) -> bool:
        """Whether the arm configuration ``q`` (n,) (``Scene.arm_qpos`` order; the other joints
        as set last) makes MuJoCo report no contact at all (``mj_kinematics`` +
        ``mj_collision``; only robot geoms have a contype, so every contact involves the robot)."""
        m, d = self.model, self.data
        d.qpos[self.scene.arm_qpos] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        return d.ncon == 0

    def render(self, renderer):
        """An (H, W, 3) uint8 image of the current state from the free camera, drawn with
        ``renderer`` (from :func:`make_renderer`)."""
        renderer.update_scene(self.data, camera=-1)
        return renderer.render()


def solve_ik(
    solver: IKSolver, scene: Scene, data, target_pos: np.ndarray, target_rot: np.ndarray
) -> float:
    """Move ``data.qpos`` (arm joints only) towards the target; returns the position error (m).

    Damped least squares on the TCP site Jacobian (``mj_jacSite``, world-aligned, linear rows
    first): ``dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with ``e = [p* - p, w · θ]``, ``θ`` the rotation-vector
    error to the fixed orientation and ``w`` ``solver.orientation_weight`` (m/rad); steps are
    clipped to ``solver.max_step`` and the configuration to the joint limits after every
    iteration (see :class:`cara.envs.ik.IKSolver`). target_pos : (3,) m, cell frame;
    target_rot : (3, 3), cell frame. Leaves ``data`` with up-to-date kinematics of the returned
    configuration.
    """
    model = scene.model
    site = scene.ee_site
    qadr = scene.arm_qpos
    dof = scene.arm_dof
    n = len(qadr)
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    w = solver.orientation_weight
    lam2 = solver.damping**2
    use_rot = w > 0
    m = 6 if use_rot else 3
    eye = np.eye(m) * lam2
    err_pos = 0.0
    for _ in range(solver.iterations):
        mujoco.mj_kinematics(model, data)
        pos = data.site_xpos[site]
        e_p = target_pos - pos
        err_pos = float(np.sqrt(e_p @ e_p))
        if use_rot:
            rot = data.site_xmat[site].reshape(3, 3)
            e_r = w * orientation_error(rot, target_rot)
            if err_pos < solver.tolerance and float(np.sqrt(e_r @ e_r)) < solver.tolerance:
                break
            e = np.concatenate([e_p, e_r])
        else:
            if err_pos < solver.tolerance:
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
        if big > solver.max_step:
            dq *= solver.max_step / big
        q = data.qpos[qadr] + dq
        data.qpos[qadr] = np.clip(q, scene.lower, scene.upper)
    else:
        mujoco.mj_kinematics(model, data)
        err_pos = float(np.linalg.norm(target_pos - data.site_xpos[site]))
    return err_pos


def gl_backend() -> str:
    """The OpenGL backend MuJoCo was asked for (``MUJOCO_GL``, lower case; ``''`` for its
    default). MuJoCo reads it when ``mujoco`` is first imported: set it before importing
    cara.envs. On the development machine ``egl`` works and ``osmesa`` / ``glfw`` do not (see
    docs/envs.md)."""
    return os.environ.get("MUJOCO_GL", "").lower()


def make_renderer(model, width: int, height: int):
    """A ``mujoco.Renderer``; raises ConfigError naming the backend if no GL context opens."""
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # mujoco raises FatalError, AttributeError or RuntimeError here
        raise ConfigError(
            "cannot open an OpenGL context for rendering",
            key_path="MUJOCO_GL",
            found=f"{gl_backend() or '(unset)'}: {exc}",
            expected="MUJOCO_GL=egl (or osmesa) with that library installed",
        ) from exc
