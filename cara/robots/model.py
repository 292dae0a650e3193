"""RobotModel: kinematics, limits, collision meshes and effective mass of one robot in a cell."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from cara.robots.builtin import Datasheet
from cara.robots.chain import TOOL_LINK, JointInfo
from cara.robots.kinematics import fk_batch
from cara.robots.limits import apply_limits
from cara.robots.meshes import description_mesh

__all__ = ["RobotModel", "RobotSource", "ToolGeometry"]


@dataclass(frozen=True)
class RobotSource:
    """Where a model came from: ``kind`` 'builtin' | 'urdf' | 'mjcf', the description file
    ``path`` (absolute), ``package_dirs`` for package:// URIs, and the built-in ``model`` id."""

    kind: str
    path: Path
    package_dirs: tuple[Path, ...] = ()
    model: str | None = None


@dataclass(frozen=True, eq=False)
class ToolGeometry:
    """The layout tool in the flange frame (z out of the flange), metres / kg.

    kind : 'capsule' | 'box' | 'sphere' | 'mesh'; mesh : its collision mesh in the flange
    frame; tip : (3,) TCP position in the flange frame; mass : kg; edges : 'blunt' | ...
    """

    kind: str
    mesh: trimesh.Trimesh
    tip: np.ndarray
    mass: float = 0.0
    edges: str | None = None


def _read_only(attr: str, doc: str) -> property:
    """A read-only attribute of :class:`RobotModel` that returns ``self.<attr>`` (set once,
    frozen arrays or tuples)."""
    return property(lambda self: getattr(self, attr), doc=doc)


class RobotModel:
    """One robot placed in the cell. Read-only: every public attribute is a copy or frozen.

    Attributes (rad for revolute, m for prismatic joints; poses (4, 4) in the cell frame):
        name, source (:class:`RobotSource`), joint_names (nq,), nq, lower/upper (effective
        limits = hardware ∩ software), hardware_lower/upper, base (mount pose), chain
        (tuple of :class:`~cara.robots.chain.JointInfo`, parents first, fixed edges
        included), link_names (root 'mount' first), flange_link, tool
        (:class:`ToolGeometry` or None), payload (kg), datasheet (or None), warnings,
        approximations (tuple of str: where results approximate, all on the safe side),
        sim (:class:`~cara.robots.sim.SimRobot`: what a simulator needs to drive it -- arm
        joints, home pose, end effector, MuJoCo-ready model file).
    """

    def __init__(
        self,
        *,
        name: str,
        backend,
        source: RobotSource,
        base: np.ndarray,
        links: tuple[str, ...],
        chain: tuple[JointInfo, ...],
        geometries: tuple,
        hardware_lower: np.ndarray,
        hardware_upper: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        flange_link: str,
        flange_offset: np.ndarray,
        tool: ToolGeometry | None,
        payload: float,
        datasheet: Datasheet | None,
        warnings: tuple[str, ...] = (),
        approximations: tuple[str, ...] = (),
    ) -> None:
        self._backend = backend
        self.name = name
        self.source = source
        self._base = _ro(base)
        self._chain = chain
        self._links = links
        self._geometries = geometries
        self._hw_lo, self._hw_hi = _ro(hardware_lower), _ro(hardware_upper)
        self._lo, self._hi = _ro(lower), _ro(upper)
        self.flange_link = flange_link
        self._flange_offset = _ro(flange_offset)
        self.tool = tool
        self.payload = float(payload)
        self.datasheet = datasheet
        self.warnings = tuple(warnings)
        self.approximations = tuple(approximations)
        tip = tool.tip if tool is not None else np.zeros(3)
        tcp = self._flange_offset.copy()
        tcp[:3, 3] = tcp[:3, :3] @ tip + tcp[:3, 3]
        self._tcp_in_flange_link = _ro(tcp)
        self._mesh_cache: dict[str, trimesh.Trimesh] | None = None
        movers = [j for j in chain if j.index >= 0]
        self._joint_names = tuple(j.name for j in sorted(movers, key=lambda j: j.index))

    # ------------------------------------------------------------ plain attributes
    @property
    def sim(self):
        """:class:`~cara.robots.sim.SimRobot` of this model (``cara.envs`` builds its MuJoCo
        cell from it): arm joints, home, end effector, the simulated file."""
        from cara.robots.sim import sim_robot

        return sim_robot(self)

    joint_names = _read_only("_joint_names", "(nq,) names of the moving joints, in q's order.")

    @property
    def nq(self) -> int:
        return len(self._joint_names)

    lower = _read_only("_lo", "(nq,) effective lower limits (hardware ∩ software), rad or m.")
    upper = _read_only("_hi", "(nq,) effective upper limits (hardware ∩ software), rad or m.")
    hardware_lower = _read_only("_hw_lo", "(nq,) lower limits of the model file, rad or m.")
    hardware_upper = _read_only("_hw_hi", "(nq,) upper limits of the model file, rad or m.")
    base = _read_only("_base", "(4, 4) pose of the mount (model-file world) in the cell frame.")
    chain = _read_only("_chain", "Tuple of :class:`JointInfo`, parents first, fixed edges too.")
    link_names = _read_only("_links", "Link names, the root pseudo-link 'mount' first.")
    tcp_in_flange_link = _read_only(
        "_tcp_in_flange_link",
        "(4, 4) TCP frame in the flange link's frame (tool tip when a tool is given).",
    )

    @property
    def moving_mass(self) -> float:
        """Total mass (kg) of the links moved by a joint, tool and payload included."""
        return self._backend.moving_mass()

    def tcp_speed_bound(self) -> float | None:
        """Upper bound (m/s) on the TCP speed from the model's joint speed limits, or None.

        Σ_i v_i · ρ_i over the joints between the mount and the flange, with v_i the joint
        speed limit and ρ_i = the sum of the link offsets from joint i to the TCP (≥ the
        distance from joint i's axis to the TCP in any configuration; 1 for prismatic
        joints). A proven but loose bound; None when the model gives no speed limits.
        """
        v = self._backend.velocity_limits()
        by_child = {j.child: j for j in self._chain}
        lever = float(np.linalg.norm(self._tcp_in_flange_link[:3, 3]))
        total, link = 0.0, self.flange_link
        while link in by_child:
            j = by_child[link]
            if j.index >= 0:
                vi = v[j.index]
                if not (np.isfinite(vi) and vi > 0):
                    return None
                total += vi * (1.0 if j.kind == "prismatic" else lever)
            lever += float(np.linalg.norm(j.origin[:3, 3]))
            link = j.parent
        return total

    def kinematic_kinds(self) -> tuple[str, ...]:
        """(nq,) kind of each joint: 'revolute' | 'continuous' | 'prismatic'."""
        kinds = {j.index: j.kind for j in self._chain if j.index >= 0}
        return tuple(kinds[i] for i in range(self.nq))

    def with_limits(self, limits: Mapping[str, tuple[float, float]]) -> RobotModel:
        """This robot with the software limits ``{joint: (lo, hi)}`` (rad, m for prismatic
        joints) in place of its own for the named joints (intersected with the hardware
        limits, as when loading); every other joint keeps its effective limits. The model,
        meshes and tool are shared, not reloaded. Raises :class:`cara.errors.ModelLoadError`
        for an unknown joint, lo > hi or a range outside the hardware."""
        lo, hi, _ = apply_limits(
            self._joint_names, self._hw_lo, self._hw_hi, self.kinematic_kinds(), limits, None
        )
        named = np.array([n in limits for n in self._joint_names], dtype=bool)
        out = copy.copy(self)
        out._lo = _ro(np.where(named, lo, self._lo))
        out._hi = _ro(np.where(named, hi, self._hi))
        return out

    def worst_effective_mass(self, seed: int = 0, n: int = 64):
        """The worst effective mass at the TCP over ``n`` seeded configurations within the
        limits (:func:`cara.robots.effective_mass.worst_effective_mass`)."""
        from cara.robots.effective_mass import worst_effective_mass

        return worst_effective_mass(self, seed=seed, n=n)

    def within_limits(self, q, tol: float = 1e-9) -> bool:
        q = self._q(q)
        return bool(np.all(q >= self._lo - tol) and np.all(q <= self._hi + tol))

    def _q(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.nq,):
            raise ValueError(f"q must have shape ({self.nq},), got {q.shape}")
        return q

    # ------------------------------------------------------------ kinematics
    def fk_batch(self, Q) -> np.ndarray:
        """(m, n_links, 4, 4) link poses (cell frame) for Q (m, nq); order ``link_names``."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if Q.shape[1] != self.nq:
            raise ValueError(f"Q must have shape (m, {self.nq}), got {Q.shape}")
        return fk_batch(self._chain, self._links, self._base, Q)

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """{link: (4, 4)} in the cell frame at q (nq,)."""
        T = self.fk_batch(self._q(q)[None, :])[0]
        return {name: T[i] for i, name in enumerate(self._links)}

    def tcp_pose(self, q) -> np.ndarray:
        """(4, 4) TCP pose in the cell frame."""
        return self._base @ self._backend.tcp_pose(self._q(q))

    def tcp_poses(self, Q) -> np.ndarray:
        """(m, 4, 4) TCP poses in the cell frame for Q (m, nq), vectorised."""
        i = self._links.index(self.flange_link)
        return self.fk_batch(Q)[:, i] @ self._tcp_in_flange_link

    def jacobian(self, q) -> np.ndarray:
        """(6, nq) TCP Jacobian: rows vx, vy, vz, wx, wy, wz in cell-frame axes."""
        J = self._backend.tcp_jacobian(self._q(q))
        R = self._base[:3, :3]
        return np.vstack([R @ J[:3], R @ J[3:]])

    def mass_matrix(self, q) -> np.ndarray:
        """(nq, nq) joint-space inertia with tool and payload as a point mass at the TCP."""
        return self._backend.mass_matrix(self._q(q))

    def effective_mass(self, q, direction) -> float:
        """Effective mass (kg) at the TCP along ``direction`` (3,), cell frame.

        m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u), u = direction / |direction|. Tool mass and payload are
        included as a point mass at the TCP. Returns ``inf`` where the TCP cannot move along u
        (singular direction).
        """
        u = np.asarray(direction, dtype=float).reshape(3)
        n = np.linalg.norm(u)
        if not n > 0:
            raise ValueError(f"direction must be a non-zero 3-vector, got {direction!r}")
        u = u / n
        q = self._q(q)
        Jv = self.jacobian(q)[:3]
        M = self._backend.mass_matrix(q)
        a = u @ Jv
        inv = float(a @ np.linalg.solve(M, a))
        return float("inf") if inv <= 1e-12 else 1.0 / inv

    def ik(
        self,
        position,
        q0,
        orientation=None,
        tol: float = 1e-6,
        max_iter: int = 1000,
        damping: float = 1e-3,
    ) -> tuple[np.ndarray, bool]:
        """Damped least-squares IK of the TCP within the effective limits.

        position : (3,) metres, cell frame; orientation : optional (3, 3) rotation, cell frame;
        q0 : (nq,) start. Returns (q (nq,), converged): converged when the position error is
        below ``tol`` metres (and the orientation error below ``tol`` rad when given).
        Each step is clipped into [lower, upper], so q always respects the limits.
        """
        target = np.asarray(position, dtype=float).reshape(3)
        R_t = None if orientation is None else np.asarray(orientation, dtype=float).reshape(3, 3)
        q = np.clip(self._q(q0), self._lo, self._hi)
        for _ in range(max_iter):
            T = self.tcp_pose(q)
            e = target - T[:3, 3]
            J = self.jacobian(q)
            if R_t is not None:
                e = np.concatenate([e, Rotation.from_matrix(R_t @ T[:3, :3].T).as_rotvec()])
            else:
                J = J[:3]
            err = np.abs(e).max()
            if err < tol:
                return q, True
            lam2 = damping**2 * (1.0 + 100.0 * min(err, 1.0))
            dq = J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(J.shape[0]), e)
            step = np.abs(dq).max()
            if step > 0.3:
                dq *= 0.3 / step
            q = np.clip(q + dq, self._lo, self._hi)
        T = self.tcp_pose(q)
        e = target - T[:3, 3]
        ok = np.abs(e).max() < tol
        if R_t is not None:
            ok = ok and np.abs(Rotation.from_matrix(R_t @ T[:3, :3].T).as_rotvec()).max() < tol
        return q, bool(ok)

    # ------------------------------------------------------------ geometry
    def collision_meshes(self) -> dict[str, trimesh.Trimesh]:
        """{link: mesh} in each link's own frame; the layout tool is the link ``"tool"``.

        Links without collision geometry are absent. Returns copies (safe to modify).
        """
        if self._mesh_cache is None:
            parts: dict[str, list[trimesh.Trimesh]] = {}
            for d in self._geometries:
                parts.setdefault(d.link, []).append(description_mesh(d))
            cache = {
                k: v[0] if len(v) == 1 else trimesh.util.concatenate(v) for k, v in parts.items()
            }
            if self.tool is not None:
                cache[TOOL_LINK] = self.tool.mesh.copy()
            self._mesh_cache = cache
        return {k: m.copy() for k, m in self._mesh_cache.items()}

    def collision_meshes_at(self, q) -> dict[str, trimesh.Trimesh]:
        """{link: mesh} placed in the cell frame at q (nq,)."""
        poses = self.link_poses(q)
        out = self.collision_meshes()
        for link, mesh in out.items():
            mesh.apply_transform(poses[link])
        return out

    def __repr__(self) -> str:
        return f"RobotModel({self.name!r}, nq={self.nq}, source={self.source.kind})"


def _ro(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
