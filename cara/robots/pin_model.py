"""The pinocchio seam: the only module of cara that imports pinocchio.

It loads URDF / MJCF files into a pinocchio model, extracts the kinematic tree as cara's
engine-neutral records (:class:`~cara.robots.chain.JointInfo`), the collision geometry as
plain descriptions, and evaluates the mass matrix and the TCP Jacobian.

Frames: every pose this module returns is in the robot's *mount* frame (the frame of the
pinocchio ``universe``, i.e. the URDF/MJCF world); :class:`~cara.robots.model.RobotModel`
puts the layout's base transform in front.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from cara.errors import ModelLoadError
from cara.robots.chain import MOUNT_LINK, JointInfo

__all__ = ["PinBackend", "GeometryDescription"]

#: Joint ranges wider than this (rad) count as unbounded.
_UNBOUNDED = 1e6


@dataclass(frozen=True)
class GeometryDescription:
    """One collision geometry, engine-neutral.

    link : str -- cara link whose frame ``placement`` is expressed in.
    kind : 'mesh' | 'box' | 'sphere' | 'cylinder' | 'capsule'.
    placement : (4, 4) float -- geometry frame in the link frame (metres).
    params : dict -- mesh: ``path`` (str), ``scale`` (3,); box: ``half_extents`` (3,);
        sphere: ``radius``; cylinder / capsule: ``radius``, ``half_length`` (along local z).
    name : str -- the geometry object's name in the model file.
    """

    link: str
    kind: str
    placement: np.ndarray
    params: dict
    name: str


#: Parsed models: (kind, path, package dirs, size, mtime) -> (pin.Model, pin.GeometryModel).
_PARSED: dict[tuple, tuple] = {}


def _parsed(kind: str, path: Path, dirs: tuple[str, ...]) -> PinBackend:
    """A backend of the model file ``path`` with copies of the pinocchio model and geometry
    parsed at its first use: one assessment loads each robot several times (limit probe,
    rated payload, axis-limit re-runs) and the file is read once while its size and
    modification time are unchanged. Files that cannot be read are parsed (and fail) as
    before."""
    try:
        st = Path(path).stat()
        key = (kind, str(Path(path).resolve()), dirs, st.st_size, st.st_mtime_ns)
    except OSError:
        key = None
    hit = _PARSED.get(key) if key is not None else None
    if hit is None:
        parsed = (
            PinBackend._parse_urdf(path, list(dirs))
            if kind == "urdf"
            else PinBackend._parse_mjcf(path)
        )
        hit = (parsed._model, parsed._geom)
        if key is not None:
            _PARSED[key] = hit
    return PinBackend(hit[0].copy(), hit[1].copy(), str(path))


def _parse_error(message: str, path, exc: Exception, expected: str) -> ModelLoadError:
    """The error for a model file that pinocchio cannot read: its own words (cut to 300
    characters) as what was found."""
    return ModelLoadError(message, file=path, found=str(exc).strip()[:300], expected=expected)


def _se3(T: np.ndarray) -> pin.SE3:
    T = np.asarray(T, dtype=float)
    return pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())


class PinBackend:
    """A pinocchio model plus the maps between cara's joint vector and pinocchio's.

    cara's joint vector ``q`` has one entry per moving joint (rad or m), in the order of
    :attr:`joint_names`; continuous joints (pinocchio nq = 2) are given as an angle.
    Not part of the public API: use :class:`~cara.robots.model.RobotModel`.
    """

    def __init__(self, model: pin.Model, geom: pin.GeometryModel, source: str) -> None:
        self._model = model
        self._geom = geom
        self._source = source
        self._data = model.createData()
        self._geom_data = pin.GeometryData(geom)
        self._check_joints()
        self._tcp_frame: int | None = None

    def _error(self, message: str, **fields) -> ModelLoadError:
        """A :class:`ModelLoadError` about this backend's model file (``fields``: key_path,
        found, expected)."""
        return ModelLoadError(message, file=self._source, **fields)

    # ---------------------------------------------------------------- loading
    @staticmethod
    def from_urdf(path: Path, package_dirs: tuple[Path, ...] = ()) -> PinBackend:
        """Load a URDF; ``package://`` URIs resolve against ``package_dirs`` (parsed once per
        process while the file is unchanged, see :func:`_parsed`)."""
        return _parsed("urdf", path, tuple(str(p) for p in package_dirs))

    @staticmethod
    def _parse_urdf(path: Path, dirs: list[str]) -> PinBackend:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except Exception as exc:  # pinocchio raises plain RuntimeError / ValueError
            raise _parse_error(
                "cannot parse the URDF file", path, exc, "a valid URDF robot description"
            ) from exc
        try:
            geom = pin.buildGeomFromUrdf(
                model, str(path), pin.GeometryType.COLLISION, package_dirs=dirs
            )
        except Exception as exc:
            raise _parse_error(
                "cannot load the collision geometry of the URDF",
                path,
                exc,
                f"mesh files resolvable through package_dirs {dirs or '[]'}",
            ) from exc
        return PinBackend(model, geom, str(path))

    @staticmethod
    def from_mjcf(path: Path) -> PinBackend:
        """Load an MJCF file with pinocchio's MJCF parser (collision geometry included; parsed
        once per process while the file is unchanged, see :func:`_parsed`)."""
        return _parsed("mjcf", path, ())

    @staticmethod
    def _parse_mjcf(path: Path) -> PinBackend:
        try:
            model = pin.buildModelFromMJCF(str(path))
            geom = pin.buildGeomFromMJCF(model, str(path), pin.GeometryType.COLLISION)
        except Exception as exc:
            raise _parse_error(
                "cannot parse the MJCF file",
                path,
                exc,
                "a valid MJCF model (pinocchio's MJCF parser)",
            ) from exc
        return PinBackend(model, geom, str(path))

    def locked(self, values: dict[str, float]) -> PinBackend:
        """A reduced copy with the named joints fixed at the given positions (rad or m)."""
        if not values:
            return self
        ids = []
        q_ref = pin.neutral(self._model)
        for name, value in values.items():
            if not self._model.existJointName(name):
                raise self._error(
                    "cannot lock an unknown joint",
                    found=repr(name),
                    expected=f"one of {list(self._model.names)[1:]}",
                )
            j = self._model.getJointId(name)
            ids.append(j)
            q_ref[self._model.idx_qs[j]] = value
        model, geom = pin.buildReducedModel(self._model, self._geom, ids, q_ref)
        # pinocchio 4.1 leaves the frame of a locked joint as its own parentFrame: repair
        # the tree from the full model (frame names are kept by the reduction).
        orig = self._model.frames
        for i in range(1, model.nframes):
            f = model.frames[i]
            if f.parentFrame == i:
                parent_name = orig[orig[self._model.getFrameId(f.name)].parentFrame].name
                f.parentFrame = model.getFrameId(parent_name)
                model.frames[i] = f
        return PinBackend(model, geom, self._source)

    def _check_joints(self) -> None:
        m = self._model
        for j in range(1, m.njoints):
            if m.nvs[j] != 1:
                raise self._error(
                    "unsupported joint type",
                    key_path=f"joint {m.names[j]}",
                    found=f"{m.joints[j].shortname()} with {m.nvs[j]} degrees of freedom",
                    expected="1-DOF joints only (revolute, continuous, prismatic)",
                )

    # ---------------------------------------------------------------- structure
    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self._model.names[1:])

    @property
    def nq(self) -> int:
        return self._model.nv

    def _is_continuous(self, j: int) -> bool:
        return self._model.nqs[j] == 2

    def hardware_limits(self) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        """(lower, upper, kinds): (nq,) limits in rad or m; continuous joints get [-pi, pi]."""
        m = self._model
        lo, hi, kinds = [], [], []
        axes = self._local_motion_axes()
        for j in range(1, m.njoints):
            iq = m.idx_qs[j]
            if self._is_continuous(j):
                lo.append(-np.pi)
                hi.append(np.pi)
                kinds.append("continuous")
                continue
            a, b = float(m.lowerPositionLimit[iq]), float(m.upperPositionLimit[iq])
            prismatic = axes[j][0] == "prismatic"
            if not prismatic and (b - a > _UNBOUNDED or not np.isfinite(b - a)):
                lo.append(-np.pi)
                hi.append(np.pi)
                kinds.append("continuous")
                continue
            if not (np.isfinite(a) and np.isfinite(b)) or a > b:
                raise self._error(
                    "joint has no usable position limits",
                    key_path=f"joint {m.names[j]}",
                    found=f"[{a}, {b}]",
                    expected="finite lower <= upper (give limits in the model file)",
                )
            lo.append(a)
            hi.append(b)
            kinds.append(axes[j][0])
        return np.array(lo), np.array(hi), tuple(kinds)

    def _local_motion_axes(self) -> dict[int, tuple[str, np.ndarray]]:
        """joint id -> (kind 'revolute'|'prismatic', unit axis (3,) in the joint frame)."""
        m, d = self._model, self._data
        q0 = pin.neutral(m)
        pin.computeJointJacobians(m, d, q0)
        out = {}
        for j in range(1, m.njoints):
            J = pin.getJointJacobian(m, d, j, pin.ReferenceFrame.LOCAL)[:, m.idx_vs[j]]
            lin, ang = J[:3], J[3:]
            if np.linalg.norm(ang) > 0.5 and np.linalg.norm(lin) < 1e-9:
                out[j] = ("revolute", ang / np.linalg.norm(ang))
            elif np.linalg.norm(lin) > 0.5 and np.linalg.norm(ang) < 1e-9:
                out[j] = ("prismatic", lin / np.linalg.norm(lin))
            else:
                raise self._error(
                    "unsupported joint motion",
                    key_path=f"joint {m.names[j]}",
                    found=f"motion subspace {J.round(6)}",
                    expected="a pure rotation or translation along a fixed axis",
                )
        return out

    def chain(self) -> tuple[tuple[str, ...], tuple[JointInfo, ...]]:
        """(link_names, chain) of the tree, parents before children.

        The root of every chain is the pseudo-link :data:`MOUNT_LINK` (the model file's
        world). Each link frame is the pinocchio BODY frame of the same name.
        """
        m = self._model
        frames = m.frames
        lo, hi, kinds = self.hardware_limits()
        axes = self._local_motion_axes()
        body = pin.FrameType.BODY
        links: list[str] = [MOUNT_LINK]
        chain: list[JointInfo] = []
        frame_to_link: dict[int, str] = {}
        for b, fb in enumerate(frames):
            if fb.type != body or b == 0:
                continue
            if fb.name == MOUNT_LINK or fb.name in frame_to_link.values():
                raise self._error(
                    "duplicate or reserved link name",
                    found=repr(fb.name),
                    expected=f"unique link names other than {MOUNT_LINK!r}",
                )
            p = fb.parentFrame
            joint_frame = None
            while p != 0 and frames[p].type != body:
                if frames[p].type in (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT):
                    joint_frame = p
                if frames[p].parentFrame >= p:
                    raise self._error(
                        "frame tree is not ordered parents first",
                        key_path=f"frame {frames[p].name}",
                        found="a cycle",
                        expected="a tree",
                    )
                p = frames[p].parentFrame
            jb = fb.parentJoint
            pl_b = fb.placement.homogeneous
            if p == 0 and frames[0].type != body:
                parent, pl_p, jp = MOUNT_LINK, np.eye(4), 0
            else:
                parent, pl_p, jp = (
                    frame_to_link[p],
                    frames[p].placement.homogeneous,
                    frames[p].parentJoint,
                )
            inv_p = np.linalg.inv(pl_p)
            if jb == jp:
                name = frames[joint_frame].name if joint_frame is not None else f"{fb.name}_fixed"
                chain.append(
                    JointInfo(
                        name=f"{parent}->{fb.name}" if name == fb.name else name,
                        kind="fixed",
                        parent=parent,
                        child=fb.name,
                        origin=inv_p @ pl_b,
                        axis=np.zeros(3),
                        lower=0.0,
                        upper=0.0,
                        index=-1,
                    )
                )
            else:
                if m.parents[jb] != jp:
                    raise self._error(
                        "several moving joints between two links",
                        key_path=f"link {fb.name}",
                        found=f"joint {m.names[jb]}",
                        expected="one joint per link (tree of 1-DOF joints)",
                    )
                if np.linalg.norm(pl_b[:3, 3]) > 1e-12:
                    raise self._error(
                        "joint axis does not pass through its child link's origin",
                        key_path=f"joint {m.names[jb]}",
                        found=f"offset {pl_b[:3, 3]}",
                        expected="joint pos 0 in its body",
                    )
                R = pl_b[:3, :3]
                kind_axis, axis = axes[jb]
                idx = jb - 1
                chain.append(
                    JointInfo(
                        name=m.names[jb],
                        kind=kinds[idx],
                        parent=parent,
                        child=fb.name,
                        origin=inv_p @ m.jointPlacements[jb].homogeneous @ _hom(R),
                        axis=R.T @ axis,
                        lower=float(lo[idx]),
                        upper=float(hi[idx]),
                        index=idx,
                    )
                )
            frame_to_link[b] = fb.name
            links.append(fb.name)
        self._frame_to_link = frame_to_link
        return tuple(links), tuple(chain)

    def geometries(self) -> tuple[GeometryDescription, ...]:
        """Collision geometry in cara link frames (see :meth:`chain`)."""
        if not hasattr(self, "_frame_to_link"):
            self.chain()
        frames = self._model.frames
        out = []
        for obj in self._geom.geometryObjects:
            f = obj.parentFrame
            while f != 0 and f not in self._frame_to_link:
                f = frames[f].parentFrame
            if f == 0:
                link, pl_link = MOUNT_LINK, np.eye(4)
                if obj.parentJoint != 0:
                    continue
            else:
                link, pl_link = self._frame_to_link[f], frames[f].placement.homogeneous
                if frames[f].parentJoint != obj.parentJoint:
                    continue
            placement = np.linalg.inv(pl_link) @ obj.placement.homogeneous
            g = obj.geometry
            cls = type(g).__name__
            if cls.startswith("BVHModel") or cls == "Convex" or cls.startswith("Convex"):
                if not obj.meshPath or not Path(obj.meshPath).is_file():
                    raise self._error(
                        "collision mesh file not found",
                        key_path=f"geometry {obj.name}",
                        found=repr(obj.meshPath),
                        expected="an existing mesh file",
                    )
                kind = "mesh"
                params = {"path": obj.meshPath, "scale": np.array(obj.meshScale, dtype=float)}
            elif cls == "Box":
                kind, params = "box", {"half_extents": np.array(g.halfSide, dtype=float)}
            elif cls == "Sphere":
                kind, params = "sphere", {"radius": float(g.radius)}
            elif cls == "Cylinder":
                kind = "cylinder"
                params = {"radius": float(g.radius), "half_length": float(g.halfLength)}
            elif cls == "Capsule":
                kind = "capsule"
                params = {"radius": float(g.radius), "half_length": float(g.halfLength)}
            else:
                raise self._error(
                    "unsupported collision geometry",
                    key_path=f"geometry {obj.name}",
                    found=cls,
                    expected="mesh, box, sphere, cylinder or capsule",
                )
            out.append(GeometryDescription(link, kind, placement, params, obj.name))
        return tuple(out)

    # ---------------------------------------------------------------- tool / payload
    def with_tcp(
        self, flange_link: str, tcp_in_flange: np.ndarray, point_mass: float
    ) -> PinBackend:
        """A copy with a TCP frame at ``tcp_in_flange`` (4, 4) and a point mass (kg) there."""
        model = self._model.copy()
        fid = model.getFrameId(flange_link, pin.FrameType.BODY)
        if fid >= model.nframes:
            raise self._error(
                "unknown flange link",
                found=repr(flange_link),
                expected=f"one of {[f.name for f in model.frames if f.type == pin.FrameType.BODY]}",
            )
        fl = model.frames[fid]
        placement = fl.placement * _se3(tcp_in_flange)
        j = fl.parentJoint
        if point_mass > 0:
            model.inertias[j] = model.inertias[j] + pin.Inertia(
                float(point_mass), placement.translation.copy(), np.zeros((3, 3))
            )
        tcp = model.addFrame(pin.Frame("cara_tcp", j, fid, placement, pin.FrameType.OP_FRAME))
        out = PinBackend(model, self._geom, self._source)
        out._tcp_frame = tcp
        return out

    # ---------------------------------------------------------------- evaluation
    def pin_q(self, q: np.ndarray) -> np.ndarray:
        """cara joint vector (nq,) -> pinocchio configuration (model.nq,)."""
        m = self._model
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape[0] != m.nv:
            raise ValueError(f"q must have {m.nv} entries, got {q.shape[0]}")
        out = np.empty(m.nq)
        for j in range(1, m.njoints):
            iq, iv = m.idx_qs[j], m.idx_vs[j]
            if m.nqs[j] == 2:
                out[iq], out[iq + 1] = np.cos(q[iv]), np.sin(q[iv])
            else:
                out[iq] = q[iv]
        return out

    def frame_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """{BODY frame name: (4, 4)} in the mount frame, by pinocchio."""
        m, d = self._model, self._data
        pin.framesForwardKinematics(m, d, self.pin_q(q))
        return {
            f.name: d.oMf[i].homogeneous.copy()
            for i, f in enumerate(m.frames)
            if f.type == pin.FrameType.BODY
        }

    def geometry_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """{geometry object name: (4, 4)} in the mount frame, by pinocchio."""
        m, d = self._model, self._data
        pin.forwardKinematics(m, d, self.pin_q(q))
        pin.updateGeometryPlacements(m, d, self._geom, self._geom_data)
        return {
            o.name: self._geom_data.oMg[i].homogeneous.copy()
            for i, o in enumerate(self._geom.geometryObjects)
        }

    def tcp_pose(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) TCP pose in the mount frame."""
        m, d = self._model, self._data
        pin.framesForwardKinematics(m, d, self.pin_q(q))
        return d.oMf[self._tcp_frame].homogeneous.copy()

    def tcp_jacobian(self, q: np.ndarray) -> np.ndarray:
        """(6, nq) TCP Jacobian, mount-frame aligned, linear rows first (m/rad, 1)."""
        m, d = self._model, self._data
        qp = self.pin_q(q)
        pin.computeJointJacobians(m, d, qp)
        pin.updateFramePlacements(m, d)
        return pin.getFrameJacobian(
            m, d, self._tcp_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        ).copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """(nq, nq) joint-space inertia matrix (kg m^2 / kg), symmetric."""
        m, d = self._model, self._data
        M = pin.crba(m, d, self.pin_q(q)).copy()
        return np.triu(M) + np.triu(M, 1).T

    def velocity_limits(self) -> np.ndarray:
        """(nq,) joint speed limits from the model file (rad/s or m/s); 0 where absent."""
        m = self._model
        return np.array([float(m.velocityLimit[m.idx_vs[j]]) for j in range(1, m.njoints)])

    def moving_mass(self) -> float:
        """Total mass (kg) of the bodies moved by at least one joint (tool/payload included)."""
        return float(sum(self._model.inertias[j].mass for j in range(1, self._model.njoints)))


def _hom(R: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    return T
