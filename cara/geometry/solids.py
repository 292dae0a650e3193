"""Fixed solids of a cell for the collision-aware reach (cell frame, metres).

A :class:`Solid` is a closed box (half extents ``half`` (3,), pose ``T`` (4, 4): centre and
rotation) that the robot cannot penetrate: a table, pedestal, fixture, machine, wall or fence
without openings, and the floor (``floor_solid``: the slab ``z <= 0`` under the grid). With a
contact tolerance ``tol`` (metres) a robot point *penetrates* a solid when it lies deeper than
``tol`` inside it, i.e. in the open box shrunk by ``tol`` on every side (the *eroded* box); a
point at depth ``<= tol`` is contact (the base standing on its table, a link resting on it).

:class:`CellSolids` holds the solids and the tolerance; ``distance_to_eroded(points)`` is the
exact Euclidean distance of each point to the union of the eroded boxes (0 inside), and
``deep_voxels(spec)`` marks the voxels whose every point penetrates some solid. Mesh objects
are not solids here (they are never used to exclude anything; see docs/reach.md).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from cara.errors import GeometryError
from cara.geometry.grid import GridSpec

__all__ = ["Solid", "CellSolids", "floor_solid", "solids_from_obstacles", "CONTACT_TOLERANCE"]

#: Default contact tolerance (m): depth below a surface that still counts as contact.
CONTACT_TOLERANCE = 0.005


@dataclass(frozen=True, eq=False)
class Solid:
    """A closed box: ``id``, ``half`` (3,) half extents (m), ``T`` (4, 4) pose (cell frame)."""

    id: str
    half: np.ndarray
    T: np.ndarray

    def __post_init__(self) -> None:
        half = np.asarray(self.half, dtype=float).reshape(3)
        T = np.asarray(self.T, dtype=float).reshape(4, 4)
        R = T[:3, :3]
        if not (np.all(np.isfinite(half)) and np.all(half > 0)):
            raise GeometryError(
                "bad solid", key_path=f"{self.id}.half", found=repr(half), expected="> 0"
            )
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-6):
            raise GeometryError(
                "bad solid pose", key_path=f"{self.id}.T", found=repr(R), expected="a rotation"
            )
        for name, v in (("half", half), ("T", T)):
            v.setflags(write=False)
            object.__setattr__(self, name, v)


def floor_solid(lo_xy, hi_xy, depth: float = 1.0) -> Solid:
    """The floor under the rectangle ``lo_xy .. hi_xy`` (m): the slab ``-depth <= z <= 0``."""
    lo, hi = np.asarray(lo_xy, dtype=float), np.asarray(hi_xy, dtype=float)
    T = np.eye(4)
    T[:3, 3] = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, -depth / 2]
    return Solid("floor", [(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, depth / 2], T)


@dataclass(frozen=True, eq=False)
class CellSolids:
    """The solids of a cell and the contact tolerance ``tol`` (m, >= 0)."""

    solids: tuple[Solid, ...]
    tol: float = CONTACT_TOLERANCE

    def __post_init__(self) -> None:
        if not (np.isfinite(self.tol) and self.tol >= 0):
            raise GeometryError(
                "bad contact tolerance",
                key_path="contact_tolerance",
                found=repr(self.tol),
                expected="metres >= 0",
            )
        object.__setattr__(self, "solids", tuple(self.solids))

    def key(self) -> bytes:
        """SHA-1 of the solids and the tolerance (for caches)."""
        d = hashlib.sha1(np.float64(self.tol).tobytes())
        for s in self.solids:
            d.update(s.id.encode())
            d.update(s.half.tobytes())
            d.update(s.T.tobytes())
        return d.digest()

    def _eroded(self):
        for s in self.solids:
            e = s.half - self.tol
            if np.all(e > 0):
                yield s, e

    def distance_to_eroded(self, points: np.ndarray) -> np.ndarray:
        """(n,) Euclidean distance (m) of ``points`` (n, 3) to the nearest eroded box
        (0 inside or on it; inf without solids)."""
        return np.sqrt(self._sq_distance(points, eroded=True))

    def distance_to_solids(self, points: np.ndarray) -> np.ndarray:
        """(n,) Euclidean distance (m) of ``points`` (n, 3) to the nearest (closed) solid."""
        return np.sqrt(self._sq_distance(points, eroded=False))

    def _sq_distance(self, points: np.ndarray, eroded: bool) -> np.ndarray:
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.full(len(P), np.inf)
        pairs = self._eroded() if eroded else ((s, s.half) for s in self.solids)
        for s, e in pairs:
            R, t = s.T[:3, :3], s.T[:3, 3]
            aligned = np.allclose(R, np.eye(3), atol=0.0)
            acc = np.zeros(len(P))
            for a in range(3):  # explicit per-axis arithmetic: no BLAS threads, no temporaries
                if aligned:
                    x = P[:, a] - t[a]
                else:
                    x = (P[:, 0] - t[0]) * R[0, a] + (P[:, 1] - t[1]) * R[1, a]
                    x += (P[:, 2] - t[2]) * R[2, a]
                g = np.abs(x)
                g -= e[a]
                np.maximum(g, 0.0, out=g)
                acc += g * g
            np.minimum(out, acc, out=out)
        return out

    def deep_voxels(self, spec: GridSpec) -> np.ndarray:
        """bool ``spec.shape``: voxels (closed cubes) whose every point lies strictly inside
        some eroded box, i.e. penetrates a solid by more than ``tol``. A box is convex, so a
        cube lies in the open eroded box when its 8 corners do (1 nm margin); for a box
        aligned with the grid axes that is an index range per axis."""
        out = spec.empty()
        s = spec.voxel_size
        o = spec.origin_array
        shape = np.asarray(spec.shape)
        for sol, e in self._eroded():
            R, t = sol.T[:3, :3], sol.T[:3, 3]
            if np.array_equal(R, np.eye(3)):
                # voxel i = [o + i s, o + (i + 1) s] inside (t - e, t + e) per axis
                i0 = np.floor((t - e + 1e-9 - o) / s).astype(int) + 1
                i1 = np.ceil((t + e - 1e-9 - o) / s).astype(int) - 1
                i0, i1 = np.clip(i0, 0, shape), np.clip(i1, 0, shape)
                if np.all(i1 > i0):
                    out[i0[0] : i1[0], i0[1] : i1[1], i0[2] : i1[2]] = True
                continue
            corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
            ext = np.abs(R) @ e  # half extents of the box's axis-aligned bound
            i0 = np.clip(np.floor((t - ext - o) / s).astype(int), 0, spec.shape)
            i1 = np.clip(np.ceil((t + ext - o) / s).astype(int), 0, spec.shape)
            if np.any(i1 <= i0):
                continue
            ax = [o[a] + s * np.arange(i0[a], i1[a]) for a in range(3)]  # voxel low corners
            X, Y, Z = np.meshgrid(*ax, indexing="ij")
            low = np.stack([X, Y, Z], -1).reshape(-1, 3)
            ok = np.ones(len(low), dtype=bool)
            for c in corners:
                local = (low + s * (c + 1) / 2 - t) @ R
                ok &= np.all(np.abs(local) < e - 1e-9, axis=1)
            sub = ok.reshape(X.shape)
            out[i0[0] : i1[0], i0[1] : i1[1], i0[2] : i1[2]] |= sub
        return out


def solids_from_obstacles(obstacles, lo_xy, hi_xy, tol: float = CONTACT_TOLERANCE) -> CellSolids:
    """CellSolids of a cell's fixed objects (read duck-typed: ``id``, ``box`` = (size (3,),
    pose (4, 4)) or None, ``arm_passes``, ``body_passes``, ``reach_through``) plus the floor
    under ``lo_xy .. hi_xy``. Only closed boxes are solids: objects with openings (a robot
    link might pass where a hand can), doors (``body_passes``) and meshes are left out, which
    can only keep more of the reach."""
    out = [floor_solid(lo_xy, hi_xy)]
    for o in obstacles:
        box = getattr(o, "box", None)
        if box is None or getattr(o, "arm_passes", False) or getattr(o, "body_passes", False):
            continue
        if float(getattr(o, "reach_through", 0.0) or 0.0) > 0:
            continue
        size, T = box
        out.append(Solid(str(o.id), np.asarray(size, dtype=float) / 2, np.asarray(T, float)))
    return CellSolids(tuple(out), tol)
