"""Full reachable volume of a robot: a conservative voxel over-approximation.

``reach_volume(robot, spec)`` marks every voxel of ``spec`` that some point of some link's
collision geometry (tool and payload included) can occupy for some joint vector within the
robot's effective limits (hardware intersected with software limits). The method and the
theorem it rests on are in ``docs/reach.md``; in short, working from the flange to the base:

1. every link's collision surface is sampled with a proven covering radius
   (:mod:`cara.geometry.surface`);
2. each revolute joint's sweep of everything distal to it is computed *exactly in angle* on a
   cylindrical profile (:class:`cara.geometry.profile.Profile`: (rho, h) cells with a bit set
   of angle bins each), cavities enclosed by full rings are filled, and only the boundary
   faces are re-emitted as points with a new proven covering radius; prismatic joints are
   sampled with a step bound;
3. the first revolute joint from the fixed base is rasterised straight from its profile into
   the cell-frame voxels (a voxel is marked when its exact (radius, height, angle) ranges meet
   a marked profile cell); fixed geometry is marked with a distance stencil;
4. the enclosed cavities are filled (6-connected background), which is conservative because
   the marks contain the boundary of every link solid at every configuration.
"""

from __future__ import annotations

import hashlib
import time
from collections import OrderedDict, defaultdict
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from cara.errors import GeometryError
from cara.geometry.configspace import CollisionOptions, classify_cells, split_plan
from cara.geometry.grid import GridSpec, VoxelGrid
from cara.geometry.profile import Profile, interval_bits, perpendicular_basis, rotate_bits
from cara.geometry.solids import CellSolids
from cara.geometry.surface import solid_mesh, surface_samples

__all__ = [
    "ReachCache",
    "ReachOptions",
    "ReachVolume",
    "reach_volume",
    "reach_bounds",
    "cell_grid_spec",
]

_TWO_PI = 2.0 * np.pi
_EYE = np.eye(4)
_EYE.setflags(write=False)


def _double(a: np.ndarray, axis: int, step: int) -> None:
    """``a[i] |= a[i + step]`` along ``axis`` (0 or 1) in place: windows of ``w`` cells become
    windows of ``2 w`` when ``step = w`` (windows cut at the array end; queries use only
    full windows)."""
    if axis == 0:
        a[:-step] |= a[step:].copy()
    else:
        a[:, :-step] |= a[:, step:].copy()


#: Points per chunk of a profile's marking (bounds the per-point temporaries).
_CHUNK = 1 << 20
#: Largest piece whose profile-frame coordinates are kept between the two passes of
#: :meth:`_Ctx.profile` (larger ones are computed again, chunk by chunk).
_KEEP = 1 << 21
#: Voxels per block edge of the rasterisation's pre-pass (:meth:`_World.rasterise`).
_BLOCK = 8


def _summed(mask: np.ndarray) -> np.ndarray:
    """(n + 1, m + 1) int64 summed-area table of a (n, m) bool array."""
    out = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=np.int64)
    out[1:, 1:] = mask.cumsum(0).cumsum(1)
    return out


def _box_sum(sat: np.ndarray, i0, i1, j0, j1) -> np.ndarray:
    """Count of True cells in rows [i0, i1) x columns [j0, j1) (index arrays) by ``sat``."""
    return sat[i1, j1] - sat[i0, j1] - sat[i1, j0] + sat[i0, j0]


@dataclass(frozen=True)
class ReachOptions:
    """Resolution of the intermediate steps, as fractions of the voxel edge ``h``.

    surface_edge : longest triangle edge of the surface sampling (covering radius 2/3 of it).
    profile_cell : edge of the cylindrical profile cells of each joint sweep.
    arc_step : largest arc (metres, fraction of h) between re-emitted points of a sweep.
    prismatic_step : largest half-step of a prismatic joint's sampling.
    angle_bins : angle bins over a full turn (a multiple of 64; 128 = 2.8125 degrees).
    max_points : refuse (GeometryError) beyond this many points at one step (memory guard).
    """

    surface_edge: float = 0.15
    profile_cell: float = 0.1
    arc_step: float = 0.07
    prismatic_step: float = 0.05
    angle_bins: int = 128
    max_points: int = 30_000_000

    def __post_init__(self) -> None:
        for name in ("surface_edge", "profile_cell", "arc_step", "prismatic_step"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise GeometryError(
                    "bad reach option", key_path=name, found=repr(v), expected="a number > 0"
                )
        b = self.angle_bins
        if not (isinstance(b, int) and b > 0 and b % 64 == 0):
            raise GeometryError(
                "bad reach option",
                key_path="angle_bins",
                found=repr(b),
                expected="a positive multiple of 64 (64, 128, 192, ...)",
            )


@dataclass(frozen=True)
class ReachVolume:
    """Result of :func:`reach_volume`.

    grid : VoxelGrid on the requested spec (cell frame).
    dilation_m : largest covering radius used when marking (metres): every point of the true
        swept boundary lies within this distance of a marked sample, and every voxel within it
        of a sample is marked (see docs/reach.md, theorem 1).
    method : short description of the method and its approximations.
    stats : samples, time_s, clipped (reach beyond the spec), mesh_replaced (links whose
        non-watertight mesh was replaced by its convex hull).
    """

    grid: VoxelGrid
    dilation_m: float
    method: str
    stats: dict = field(default_factory=dict)


class ReachCache:
    """Explicit memo of joint sweeps between :func:`reach_volume` calls.

    Pass the same object to several calls (e.g. the axis-limit re-runs that narrow only the
    base joint): the sweep of a joint and everything distal to it is reused when the joint,
    its subtree (joint kinds, origins, axes, effective limits, collision meshes), the voxel
    size and the options are all equal (keyed by a SHA-1 of them). Holds at most
    ``max_entries`` sweeps (least recently used dropped); the cached arrays are read-only.
    A revolution is kept as its filled profile and emitted again on a hit (the same points).
    ``outermost_only``: store only the sweeps that hang directly below the first moving
    joint from the base (all that re-runs narrowing only that joint can reuse; the deeper
    sweeps are about 40 % of the memory).
    """

    def __init__(self, max_entries: int = 64, outermost_only: bool = False):
        self.max_entries = int(max_entries)
        self.outermost_only = bool(outermost_only)
        self._d: OrderedDict = OrderedDict()
        self.hits = 0

    def get(self, key):
        if key in self._d:
            self._d.move_to_end(key)
            self.hits += 1
            return self._d[key]
        return None

    def put(self, key, value) -> None:
        self._d[key] = value
        self._d.move_to_end(key)
        while len(self._d) > self.max_entries:
            self._d.popitem(last=False)


# --------------------------------------------------------------------------- robot access
def _limits(robot, j) -> tuple[float, float]:
    return float(robot.lower[j.index]), float(robot.upper[j.index])


def _children(robot) -> dict[str, list]:
    out: dict[str, list] = defaultdict(list)
    for j in robot.chain:
        if j.kind not in ("fixed", "revolute", "continuous", "prismatic"):
            raise GeometryError(
                "unsupported joint kind",
                key_path=f"joint {j.name}",
                found=repr(j.kind),
                expected="revolute, continuous, prismatic or fixed",
            )
        out[j.parent].append(j)
    return out


def _root(robot) -> str:
    return robot.link_names[0]


def _rot(axis: np.ndarray, q: float) -> np.ndarray:
    x, y, z = axis
    c, s = np.cos(q), np.sin(q)
    v = 1 - c
    return np.array(
        [
            [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
        ]
    )


def _tf(T: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ T[:3, :3].T + T[:3, 3]


# --------------------------------------------------------------------------- bounds
def _subtree_radius(robot, children, meshes, link: str, memo: dict) -> float:
    """Upper bound (metres) of the distance from ``link``'s origin to any point of the
    subtree's geometry, over all configurations (rotations keep distances to the joint
    origin; prismatic joints add their largest travel)."""
    if link in memo:
        return memo[link]
    r = float(np.linalg.norm(meshes[link].vertices, axis=1).max()) if link in meshes else 0.0
    for j in children.get(link, ()):
        d = float(np.linalg.norm(j.origin[:3, 3]))
        if j.kind == "prismatic":
            lo, hi = _limits(robot, j)
            d += max(abs(lo), abs(hi))
        r = max(r, d + _subtree_radius(robot, children, meshes, j.child, memo))
    memo[link] = r
    return r


def reach_bounds(robot) -> tuple[np.ndarray, np.ndarray]:
    """Cheap conservative box ``(lo (3,), hi (3,))`` (metres, cell frame) of everything the
    robot can reach: the ball around the base origin bounding the whole tree."""
    children = _children(robot)
    meshes = robot.collision_meshes()
    r = _subtree_radius(robot, children, meshes, _root(robot), {})
    c = np.asarray(robot.base, dtype=float)[:3, 3]
    return c - r, c + r


def cell_grid_spec(
    floor_polygon_xy, robots, voxel_size: float, z_max: float = 2.7, *, bounds=None
) -> GridSpec:
    """GridSpec (cell frame) covering the floor polygon (n, 2) from z = 0 to ``z_max`` and
    every robot's :func:`reach_bounds` (``bounds``: those boxes already computed, one
    ``(lo, hi)`` per robot, so the meshes are not read twice)."""
    poly = np.asarray(floor_polygon_xy, dtype=float)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
        raise GeometryError(
            "floor polygon must be (n >= 3, 2) points",
            key_path="cell.floor",
            found=f"shape {poly.shape}",
            expected="[[x, y], ...] with 3+ points",
        )
    lo = np.array([poly[:, 0].min(), poly[:, 1].min(), 0.0])
    hi = np.array([poly[:, 0].max(), poly[:, 1].max(), float(z_max)])
    for a, b in bounds if bounds is not None else (reach_bounds(rb) for rb in robots):
        lo, hi = np.minimum(lo, a), np.maximum(hi, b)
    return GridSpec.covering(lo, hi, voxel_size)


# --------------------------------------------------------------------------- sweeps
class _Ctx:
    """One computation: the robot's tree, meshes and the per-link surface samples.

    A *piece* is ``(points (n, 3), radius (m), T (4, 4))``: the points are given in their
    own frame and ``T`` maps them into the frame of the link being processed (so point sets
    are never copied just to change frames)."""

    def __init__(self, robot, h: float, opt: ReachOptions, cache: ReachCache | None = None):
        self.robot, self.h, self.opt, self.cache = robot, h, opt, cache
        self.plan = None  # SplitPlan of the collision-aware reach, if any
        self.collision = None
        self._split: dict = {}
        self._sig: dict[str, bytes] = {}
        self.children = _children(robot)
        self.meshes = robot.collision_meshes()
        self.replaced: list[str] = []
        self.samples = 0
        self.max_rho = 0.0
        self.levels: list[dict] = []
        self._own: dict[str, tuple[np.ndarray, float]] = {}
        self._depth = 0  # sweeps being computed around the current one
        known = set(robot.link_names)
        for name in self.meshes:
            if name not in known:
                raise GeometryError(
                    "collision mesh on an unknown link",
                    key_path=f"link {name}",
                    found=repr(name),
                    expected=f"one of {sorted(known)}",
                )

    def own(self, link: str) -> list[tuple[np.ndarray, float, np.ndarray]]:
        if link not in self.meshes:
            return []
        if link not in self._own:
            mesh, rep = solid_mesh(self.meshes[link], link)
            if rep:
                self.replaced.append(link)
            self._own[link] = surface_samples(mesh, self.opt.surface_edge * self.h)
        pts, r = self._own[link]
        self.samples += len(pts)
        return [(pts, r, _EYE)]

    def signature(self, link: str) -> bytes:
        """SHA-1 of the subtree below ``link``: meshes, joints (kind, origin, axis, limits)."""
        if link not in self._sig:
            d = hashlib.sha1(link.encode())
            if link in self.meshes:
                m = self.meshes[link]
                d.update(np.ascontiguousarray(m.vertices, dtype=float).tobytes())
                d.update(np.ascontiguousarray(m.faces, dtype=np.int64).tobytes())
            for j in self.children.get(link, ()):
                d.update(self._joint_key(j))
            self._sig[link] = d.digest()
        return self._sig[link]

    def _joint_key(self, j) -> bytes:
        d = hashlib.sha1(f"{j.name}|{j.kind}".encode())
        d.update(np.asarray(j.origin, dtype=float).tobytes())
        d.update(np.asarray(j.axis, dtype=float).tobytes())
        if j.kind != "fixed":
            d.update(np.asarray(_limits(self.robot, j), dtype=float).tobytes())
        d.update(self.signature(j.child))
        return d.digest()

    def swept(self, j):
        """The sweep of joint ``j`` (revolute or prismatic) and its subtree: pieces in the
        child frame (from the cache when an equal sweep was computed before)."""
        key = None
        if self.cache is not None:
            key = (self._joint_key(j), self.h, self.opt)
            hit = self.cache.get(key)
            if hit is not None:
                stored, r_max = hit
                self.max_rho = max(self.max_rho, r_max)
                self.levels.append({"joint": j.name, "cached": True})
                # a revolution is stored as its filled profile (a fraction of the memory of
                # its emitted points) and emitted again: the same points, bit for bit
                return self._emitted(stored) if isinstance(stored, Profile) else stored
        before, self.max_rho = self.max_rho, 0.0
        self._depth += 1
        try:
            sub = self.cover(j.child)
            if j.kind == "prismatic":
                stored = pieces = self._prismatic(sub, j)
            else:
                stored = self.profile(sub, j)
                filled = stored.fill()
                pieces = self._emitted(stored)
                self.levels[-1].update(filled_cells=filled, points_out=len(pieces[0][0]))
        finally:
            self._depth -= 1
        inner, self.max_rho = self.max_rho, max(before, self.max_rho)
        if key is not None and not (self.cache.outermost_only and self._depth > 0):
            if isinstance(stored, Profile):
                stored.bits.setflags(write=False)
            else:
                for p, _, _ in stored:
                    p.setflags(write=False)
            self.cache.put(key, (stored, inner))
        return pieces

    def cover(self, link: str, split=None) -> list[tuple[np.ndarray, float, np.ndarray]]:
        """Pieces whose radius-balls contain the boundary of a set containing the subtree's
        solids at every configuration, mapped into ``link``'s frame. ``split = (s, kept)``:
        split joint ``s`` (and those after it) only over the kept cells ``kept``."""
        pieces = self.own(link)
        for j in self.children.get(link, ()):
            if split is not None and j is self.plan.joints[split[0]]:
                swept = self.split_swept(*split)
            elif j.kind == "fixed":
                swept = self.cover(j.child, split)
            else:
                swept = self.swept(j)
            pieces += [(p, r, j.origin @ T) for p, r, T in swept]
        self._check(pieces)
        return pieces

    # ------------------------------------------------------------ split joints
    def split_content(self, s: int, kept) -> list:
        """Cover (pieces in split joint ``s``'s child frame) of its subtree with the later
        split joints over ``kept`` (bool array over their cells; a 0-d True at the last)."""
        j = self.plan.joints[s]
        if s + 1 == len(self.plan.joints):
            return self.cover(j.child)
        return self.cover(j.child, (s + 1, kept))

    def split_bounds(self, s: int) -> tuple[float, float, float]:
        """Fixed (rho_max, h_lo, h_hi) of split joint ``s``'s profiles: the subtree radius
        plus 2 voxels (covers and cell rounding add well under one voxel per level)."""
        j = self.plan.joints[s]
        r = _subtree_radius(self.robot, self.children, self.meshes, j.child, {}) + 2 * self.h
        return (r, -r, r)

    def split_base(self, s: int, c: int, kept) -> Profile:
        """Profile of split joint ``s`` over cell ``c`` (cell 0 stands for every full-width
        cell: the others are its bit rotation) of the content ``kept``."""
        plan = self.plan
        cc = 0 if plan.is_regular(s, c) else c
        key = ("base", s, cc, np.asarray(kept).tobytes())
        hit = self._split.get(key)
        if hit is None:
            content = self.split_content(s, kept)
            hit = self.profile(
                content, plan.joints[s], plan.cell_range(s, cc), self.split_bounds(s)
            )
            self._split[key] = hit
        return hit

    def split_profile(self, s: int, kept: np.ndarray) -> Profile:
        """Union over the kept cells of split joint ``s`` (``kept`` bool (n_s, ...)) of the
        sweeps of their contents: one Profile (not full-turn, not filled)."""
        plan = self.plan
        out = None
        K = self.opt.angle_bins
        for c in range(plan.n[s]):
            sub = kept[c]
            if not np.any(sub):
                continue
            base = self.split_base(s, c, sub)
            bits = base.bits
            if plan.is_regular(s, c) and c > 0:
                bits = rotate_bits(bits, c * self.collision.cell_bins, K)
            if out is None:
                out = Profile(base.u, plan.lo[s], plan.hi[s], base.cell, K, *self.split_bounds(s))
                out.h0, out.nr, out.nh = base.h0, base.nr, base.nh
                out.bits = bits.copy()
                out.full = False
            else:
                out.bits |= bits
        return out

    def split_swept(self, s: int, kept: np.ndarray):
        """Emitted cover of split joint ``s`` over its kept cells (pieces, child frame)."""
        key = ("swept", s, kept.tobytes())
        hit = self._split.get(key)
        if hit is None:
            prof = self.split_profile(s, kept)
            if prof is None:
                hit = []
            else:
                prof.fill()
                hit = self._emitted(prof)
                self.max_rho = max(self.max_rho, hit[0][1])
            self._split[key] = hit
        return hit

    def _check(self, pieces) -> None:
        n = sum(len(p) for p, _, _ in pieces)
        if n > self.opt.max_points:
            raise GeometryError(
                "reach computation needs too many points",
                found=f"{n} points",
                expected=f"<= {self.opt.max_points} (coarser voxel_size)",
            )

    def _prismatic(self, sub, j):
        lo, hi = _limits(self.robot, j)
        half = self.opt.prismatic_step * self.h
        n = max(1, int(np.ceil((hi - lo) / (2 * half))))
        step = (hi - lo) / n
        qs = lo + (np.arange(n) + 0.5) * step
        out = []
        for p, r, T in sub:
            w = _tf(T, p)
            moved = np.concatenate([w + q * np.asarray(j.axis, dtype=float) for q in qs])
            out.append((moved, r + step / 2, _EYE))
        return out

    def profile(self, sub, j, rng=None, bounds=None) -> Profile:
        """Profile of joint ``j`` swept over ``rng`` (default its limits) of the pieces
        ``sub``; ``bounds`` (rho_max, h_lo, h_hi) fixes the array shape (points outside
        raise: profiles of one joint are then OR-able)."""
        lo, hi = _limits(self.robot, j) if rng is None else rng
        u = np.asarray(j.axis, dtype=float)
        e1, e2 = perpendicular_basis(u / np.linalg.norm(u))
        F = np.column_stack([e1, e2, u / np.linalg.norm(u)])
        def chunks(p, T):
            """(x, y, h, rho) of the points of ``p`` in the profile frame, in chunks."""
            A = F.T @ T[:3, :3]
            b = F.T @ T[:3, 3]
            for i in range(0, len(p), _CHUNK):
                q = p[i : i + _CHUNK]
                # explicit multiply-adds: predictable on a shared machine (no BLAS threads)
                xyz = [
                    q[:, 0] * A[a, 0] + q[:, 1] * A[a, 1] + q[:, 2] * A[a, 2] + b[a]
                    for a in range(3)
                ]
                yield (*xyz, np.hypot(xyz[0], xyz[1]))

        # pass 1: bounds; the coordinates are kept for small pieces and computed again,
        # chunk by chunk, for large ones (the same operations: the same values)
        kept, n_in = [], 0
        rho_max, h_lo, h_hi, big_r = 0.0, np.inf, -np.inf, 0.0
        for p, r, T in sub:
            if len(p) == 0:
                continue
            keep = len(p) <= _KEEP
            span = [np.inf, 0.0, np.inf, -np.inf]  # rho min, max, h min, max
            held = []
            for x, y, hh, rho in chunks(p, T):
                span = [
                    min(span[0], float(rho.min())),
                    max(span[1], float(rho.max())),
                    min(span[2], float(hh.min())),
                    max(span[3], float(hh.max())),
                ]
                if keep:
                    held.append((x, y, hh, rho))
            rho_max = max(rho_max, span[1] + r)
            h_lo = min(h_lo, span[2] - r)
            h_hi = max(h_hi, span[3] + r)
            big_r = max(big_r, r)
            kept.append((p, r, T, held if keep else None, span))
            n_in += len(p)
        self.max_rho = max(self.max_rho, big_r)
        if not kept:
            h_lo = h_hi = 0.0
        if bounds is not None:
            if rho_max > bounds[0] or h_lo < bounds[1] or h_hi > bounds[2]:
                raise GeometryError(
                    "internal: sweep points outside the profile bounds",
                    key_path=f"joint {j.name}",
                    found=f"rho <= {rho_max:.4f}, h in [{h_lo:.4f}, {h_hi:.4f}]",
                    expected=f"within {bounds}",
                )
            rho_max, h_lo, h_hi = bounds
        prof = Profile(
            u, lo, hi, self.opt.profile_cell * self.h, self.opt.angle_bins, rho_max, h_lo, h_hi
        )
        # pass 2: mark
        for p, r, T, held, span in kept:
            prof.add_chunks(held if held is not None else chunks(p, T), r, span)
        self.levels.append({"joint": j.name, "points_in": n_in})
        return prof

    def _emitted(self, prof: Profile) -> list[tuple[np.ndarray, float, np.ndarray]]:
        """The boundary cover of a filled profile as one piece (points in the profile frame)."""
        pts, r = prof.emit(self.opt.arc_step * self.h)
        frame = np.eye(4)
        frame[:3, :3] = prof.frame()  # emitted points are in the profile frame
        return [(pts, r, frame)]


# --------------------------------------------------------------------------- world marking
class _World:
    """Local occupancy on the spec's lattice covering the robot's reach bounds (+1 voxel)."""

    def __init__(self, spec: GridSpec, lo, hi):
        s = spec.voxel_size
        o = spec.origin_array
        self.i0 = np.floor((lo - o) / s).astype(np.int64) - 2
        i1 = np.ceil((hi - o) / s).astype(np.int64) + 2
        self.shape = tuple(int(v) for v in (i1 - self.i0))
        self.spec = spec
        self.occ = np.zeros(self.shape, dtype=bool)
        self.origin = o + s * self.i0

    def centers(self) -> list[np.ndarray]:
        s = self.spec.voxel_size
        return [self.origin[a] + s * (np.arange(self.shape[a]) + 0.5) for a in range(3)]

    def mark_points(self, pts: np.ndarray, radius: float, out: np.ndarray | None = None) -> None:
        """Mark (in ``out``, default the occupancy) every voxel within ``radius`` (m) of one
        of ``pts`` (n, 3), cell frame."""
        target = self.occ if out is None else out
        if len(pts) == 0:
            return
        radius = float(radius) + 1e-9  # guard against floating-point rounding
        s = self.spec.voxel_size
        idx = np.floor((pts - self.origin) / s).astype(np.int64)
        k = int(np.ceil(radius / s)) + 1
        a = np.maximum(idx.min(axis=0) - k, 0)
        b = np.minimum(idx.max(axis=0) + k + 1, self.shape)
        box = tuple(slice(int(a[d]), int(b[d])) for d in range(3))
        raw = np.zeros(tuple(int(v) for v in b - a), dtype=bool)
        idx = idx - a
        raw[idx[:, 0], idx[:, 1], idx[:, 2]] = True
        o = np.arange(-k, k + 1)
        g = np.maximum(np.abs(o) - 1, 0) * s
        st = (g[:, None, None] ** 2 + g[None, :, None] ** 2 + g[None, None, :] ** 2) <= radius**2
        target[box] |= ndimage.binary_dilation(raw, structure=st)

    def sweep(self, occ: np.ndarray, axis: int, sign: int, n: int) -> None:
        """OR into the occupancy the voxel set ``occ`` shifted by 0..n voxels along grid
        ``axis`` in direction ``sign`` (+1 / -1) (shifts past the local grid are dropped: the
        grid covers the reach bounds)."""

        def shift(x: np.ndarray, d: int) -> np.ndarray:
            y = np.zeros_like(x)
            m = x.shape[axis]
            if d >= m:
                return y
            src, dst = [slice(None)] * 3, [slice(None)] * 3
            src[axis], dst[axis] = (
                (slice(0, m - d), slice(d, m)) if sign > 0 else (slice(d, m), slice(0, m - d))
            )
            y[tuple(dst)] = x[tuple(src)]
            return y

        acc, cur, width = occ, 1, int(n) + 1
        while cur * 2 <= width:
            acc = acc | shift(acc, cur)
            cur *= 2
        if cur < width:
            acc = acc | shift(acc, width - cur)
        self.occ |= acc

    def rasterise(self, prof: Profile, T: np.ndarray) -> None:
        """Mark voxels whose exact (rho, h, psi) ranges about the joint (frame T (4, 4), cell
        frame, at q = 0) meet a marked cell of ``prof`` (already swept over the joint range).

        The ranges are those of the voxel cube itself: rho from the distance of the axis to
        the cube's projection (a zonotope, the same for every voxel) to its farthest corner,
        h from the corners, psi from the corners' angles (the projection is convex and does
        not contain the axis; a full turn when it does).

        Blocks of ``_BLOCK``³ voxels are tested first with (rho, h) ranges that contain
        those of every voxel centre in them (1-Lipschitz: within the half diagonal of the
        block's centres, plus a cell of margin): a block that meets no marked cell holds no
        candidate and is skipped; a block whose centre ranges lie in fully marked cells is
        marked whole (each of its voxels is a hit by the centre-cell test below). The
        voxels of the other blocks get exactly the per-voxel tests."""
        from scipy.spatial import ConvexHull

        s = self.spec.voxel_size
        R, t = T[:3, :3], T[:3, 3]
        F = R @ prof.frame()  # columns e1, e2, u in the cell frame
        signs = np.array([[a, b, cc] for a in (-1, 1) for b in (-1, 1) for cc in (-1, 1)])
        D = 0.5 * s * signs.astype(float) @ F  # (8, 3) corner offsets in (e1, e2, u)
        hull = D[ConvexHull(D[:, :2]).vertices, :2]  # (m, 2) counter-clockwise
        edge = np.roll(hull, -1, axis=0) - hull
        h_half = float(np.abs(D[:, 2]).max())
        c, K, H0 = prof.cell, prof.bins, prof.h0
        w = _TWO_PI / K
        tiny = 1e-9
        ranges = interval_bits(K)
        any_partial = not prof.full
        ax = self.centers()
        reach_rho = prof.nr * c + np.sqrt(3.0) * s
        r_perp = 0.5 * s * np.sqrt(3.0 - np.min((signs @ F[:, 2]) ** 2))
        any2d = np.any(prof.bits != 0, axis=-1)
        full2d = np.all(prof.bits == np.uint64(0xFFFFFFFFFFFFFFFF), axis=-1)
        sat = _summed(any2d)

        def local(x0, x1, x2):
            """(rho, h, L) of points given by their cell-frame offsets from the joint."""
            L = [x0 * F[0, i] + x1 * F[1, i] + x2 * F[2, i] for i in range(3)]
            return np.hypot(L[0], L[1]), L[2], L

        # ---- block pre-pass
        B = _BLOCK
        nb = [-(-n // B) for n in self.shape]
        bc = [self.origin[a] + s * (B * np.arange(nb[a]) + 0.5 * B) - t[a] for a in range(3)]
        rb, hb, _ = local(bc[0][:, None, None], bc[1][None, :, None], bc[2][None, None, :])
        dd = 0.5 * (B - 1) * s * np.sqrt(3.0)  # voxel centre to block centre, at most
        i0 = np.clip(np.floor((rb - dd - r_perp) / c) - 1, 0, prof.nr).astype(np.int64)
        i1 = np.clip(np.floor((rb + dd + r_perp) / c) + 2, 0, prof.nr).astype(np.int64)
        j0 = np.clip(np.floor((hb - dd - h_half - H0) / c) - 2, 0, prof.nh).astype(np.int64)
        j1 = np.clip(np.floor((hb + dd + h_half - H0) / c) + 3, 0, prof.nh).astype(np.int64)
        active = _box_sum(sat, i0, i1, j0, j1) > 0
        # centre cells of every voxel of the block: rows [f0, f1), columns [g0, g1)
        f0 = np.maximum(np.floor((rb - dd) / c) - 1, 0)
        f1 = np.floor((rb + dd) / c) + 2
        g0 = np.floor((hb - dd - H0) / c) - 1
        g1 = np.floor((hb + dd - H0) / c) + 2
        sure_b = active & (f1 <= prof.nr) & (g0 >= 0) & (g1 <= prof.nh)
        if sure_b.any():
            sat_full = _summed(full2d)
            a0 = np.minimum(f0, prof.nr).astype(np.int64)
            a1 = np.clip(f1, 0, prof.nr).astype(np.int64)
            b0 = np.clip(g0, 0, prof.nh).astype(np.int64)
            b1 = np.clip(g1, 0, prof.nh).astype(np.int64)
            sure_b &= _box_sum(sat_full, a0, a1, b0, b1) == (a1 - a0) * (b1 - b0)
        crop = tuple(slice(0, n) for n in self.shape)
        up = lambda m: m.repeat(B, 0).repeat(B, 1).repeat(B, 2)[crop]  # noqa: E731
        self.occ |= up(sure_b)
        idx = np.flatnonzero(up(active & ~sure_b))
        del active, sure_b, rb, hb, i0, i1, j0, j1, f0, f1, g0, g1

        # ---- per-voxel tests of the remaining blocks
        occ = self.occ.reshape(-1)
        ny, nz = self.shape[1], self.shape[2]
        todo = []  # (voxel, r0, h0, r1, h1, k0, span) of the voxels that need the bit sets
        small = np.int32 if occ.size < 2**31 else np.int64  # (half the memory)
        per = 200_000
        for st in range(0, len(idx), per):
            vox = idx[st : st + per]
            ix, rest = np.divmod(vox, ny * nz)
            iy, iz = np.divmod(rest, nz)
            rho_c, hh, L = local(ax[0][ix] - t[0], ax[1][iy] - t[1], ax[2][iz] - t[2])
            # cheap pre-test with the bounding ranges rho +- r_perp (a superset of the exact
            # ranges); voxels whose centre lies in a fully marked cell are hits
            ok = rho_c <= reach_rho
            lr0 = np.clip(np.floor((rho_c - r_perp) / c), 0, prof.nr).astype(np.int64)
            lr1 = np.clip(np.floor((rho_c + r_perp) / c) + 1, 0, prof.nr).astype(np.int64)
            lh0 = np.clip(np.floor((hh - h_half - H0) / c) - 1, 0, prof.nh).astype(np.int64)
            lh1 = np.clip(np.floor((hh + h_half - H0) / c) + 2, 0, prof.nh).astype(np.int64)
            cand = ok & (_box_sum(sat, lr0, lr1, lh0, lh1) > 0)
            ci = np.clip(np.floor(rho_c / c), 0, prof.nr - 1).astype(np.int64)
            cj = np.clip(np.floor((hh - H0) / c), 0, prof.nh - 1).astype(np.int64)
            sure = cand & full2d[ci, cj]
            occ[vox[sure]] = True
            keep = np.flatnonzero(cand & ~sure)
            if len(keep) == 0:
                continue
            P = np.column_stack([L[0][keep], L[1][keep]])
            hk = hh[keep]
            corners = P[:, None, :] + D[None, :, :2]  # (n, 8, 2)
            rho_max = np.hypot(corners[..., 0], corners[..., 1]).max(axis=1)
            # distance from the axis (origin) to the projected cube P + hull
            q = -P[:, None, :] - hull[None]  # origin relative to each hull vertex
            cross = edge[None, :, 0] * q[:, :, 1] - edge[None, :, 1] * q[:, :, 0]
            inside = np.all(cross >= 0, axis=1)
            e2 = edge[:, 0] ** 2 + edge[:, 1] ** 2
            dot = q[..., 0] * edge[None, :, 0] + q[..., 1] * edge[None, :, 1]
            tpar = np.clip(dot / e2[None], 0.0, 1.0)
            dseg = np.hypot(
                q[..., 0] - tpar * edge[None, :, 0], q[..., 1] - tpar * edge[None, :, 1]
            ).min(axis=1)
            rho_min = np.where(inside, 0.0, dseg)
            r0 = np.clip(np.floor((rho_min - tiny) / c), 0, prof.nr).astype(np.int64)
            r1 = np.clip(np.floor((rho_max + tiny) / c) + 1, 0, prof.nr).astype(np.int64)
            h0 = np.floor((hk - h_half - H0 - tiny) / c)
            h1 = np.floor((hk + h_half - H0 + tiny) / c) + 1
            h0 = np.clip(h0, 0, prof.nh).astype(np.int64)
            h1 = np.clip(h1, 0, prof.nh).astype(np.int64)
            ok = (r1 > r0) & (h1 > h0)
            if any_partial:
                phi = np.arctan2(P[:, 1], P[:, 0])
                dphi = np.arctan2(corners[..., 1], corners[..., 0]) - phi[:, None]
                dphi = np.mod(dphi + np.pi, _TWO_PI) - np.pi
                k0 = np.floor((phi + dphi.min(axis=1) - tiny) / w).astype(np.int64)
                k1 = np.floor((phi + dphi.max(axis=1) + tiny) / w).astype(np.int64)
                span = np.where(inside | (rho_min <= tiny), K, np.minimum(k1 - k0 + 1, K))
                k0 = np.mod(k0, K)
            else:
                k0 = span = np.zeros(len(keep), dtype=np.int64)
            sel = np.flatnonzero(ok)
            todo.append(
                np.stack(
                    [vox[keep[sel]], r0[sel], h0[sel], r1[sel], h1[sel], k0[sel], span[sel]]
                ).astype(small)
            )
        if not todo:
            return
        vox, r0, h0, r1, h1, k0, span = np.concatenate(todo, axis=1)
        del todo
        # OR of the bit sets over each voxel's cell rectangle: 2-D sparse tables (windows of
        # 2**a x 2**b cells), four overlapping windows per rectangle; the tables are built
        # in order of (a, b), each from the last by doubling (two arrays alive at a time)
        lr = np.floor(np.log2(r1 - r0)).astype(np.int64)
        lh = np.floor(np.log2(h1 - h0)).astype(np.int64)
        key = lr * 64 + lh
        rows, n_rows, tab, n_cols = None, -1, None, 0
        for kk in np.unique(key).tolist():
            a_, b_ = divmod(kk, 64)
            if a_ != n_rows:
                if rows is None:
                    rows, n_rows = prof.bits.copy(), 0
                for _ in range(a_ - n_rows):
                    _double(rows, 0, 1 << n_rows)
                    n_rows += 1
                tab, n_cols = rows.copy(), 0
            for _ in range(b_ - n_cols):
                _double(tab, 1, 1 << n_cols)
                n_cols += 1
            g = np.flatnonzero(key == kk)
            i0, j0 = r0[g], h0[g]
            i1, j1 = r1[g] - (1 << a_), h1[g] - (1 << b_)
            bits = tab[i0, j0] | tab[i1, j0] | tab[i0, j1] | tab[i1, j1]
            if any_partial:
                bits &= ranges[k0[g], span[g]]
            occ[vox[g[np.any(bits != 0, axis=-1)]]] = True

    def fill(self) -> None:
        lab, n_lab = ndimage.label(~self.occ)  # 6-connected background
        border = np.unique(
            np.concatenate(
                [
                    lab[0].ravel(),
                    lab[-1].ravel(),
                    lab[:, 0].ravel(),
                    lab[:, -1].ravel(),
                    lab[:, :, 0].ravel(),
                    lab[:, :, -1].ravel(),
                ]
            )
        )
        # a lookup table instead of np.isin (which sorts a copy of the labels)
        outside = np.zeros(n_lab + 1, dtype=bool)
        outside[border[border > 0]] = True
        self.occ = ~outside[lab]

    def into(self, spec: GridSpec) -> tuple[np.ndarray, bool]:
        return self.into_grid(self.occ, spec)

    def into_grid(self, occ: np.ndarray, spec: GridSpec) -> tuple[np.ndarray, bool]:
        """``occ`` (local grid) copied into a ``spec`` grid, and whether any was clipped."""
        out = spec.empty()
        a = np.maximum(self.i0, 0)
        b = np.minimum(self.i0 + np.asarray(self.shape), np.asarray(spec.shape))
        if np.any(b <= a):
            return out, bool(occ.any())
        src = tuple(slice(int(a[d] - self.i0[d]), int(b[d] - self.i0[d])) for d in range(3))
        dst = tuple(slice(int(a[d]), int(b[d])) for d in range(3))
        out[dst] = occ[src]
        clipped = int(out.sum()) != int(occ.sum())
        return out, clipped


def reach_volume(
    robot,
    spec: GridSpec,
    *,
    options: ReachOptions = ReachOptions(),
    within: VoxelGrid | None = None,
    cache: ReachCache | None = None,
    solids: CellSolids | None = None,
    joint_cells: CollisionOptions | None = None,
) -> ReachVolume:
    """Conservative full reachable volume of ``robot`` (a :class:`cara.robots.RobotModel`)
    on ``spec`` (cell frame): every point of every link's collision geometry (tool and payload
    geometry included), for every joint vector within the effective limits, lies in an
    occupied voxel (closed voxels; see docs/reach.md for the theorem and its bound).

    within : optional VoxelGrid on ``spec``, the reach volume of the same robot with wider
        limits (e.g. without its software limits); the result is intersected with it, so that
        narrowing limits never adds a voxel. Both are conservative, hence so is the
        intersection.
    cache : optional :class:`ReachCache` shared between calls (same results, less work).
    solids : optional :class:`cara.geometry.solids.CellSolids`: voxels lying wholly deeper
        than the contact tolerance inside a solid are removed (no collision-free configuration
        puts a moving link there; the fixed part is kept). None: the free-space reach.
    joint_cells : with ``solids``, also drop the joint-space cells in which every
        configuration penetrates a solid (:mod:`cara.geometry.configspace`, these options);
        the geometry of every collision-free configuration stays covered."""
    if within is not None and within.spec != spec:
        raise GeometryError(
            "within grid is on another grid",
            key_path="within.spec",
            found=repr(within.spec),
            expected=repr(spec),
        )
    t0 = time.perf_counter()
    h = spec.voxel_size
    ctx = _Ctx(robot, h, options, cache)
    lo, hi = reach_bounds(robot)
    world = _World(spec, lo, hi)
    base = np.asarray(robot.base, dtype=float)
    parts = []
    collision_stats = None
    kept = None
    if solids is not None and joint_cells is not None:
        ctx.plan = split_plan(robot, options.angle_bins, joint_cells)
        ctx.collision = joint_cells
        if ctx.plan is not None:
            cls = classify_cells(robot, ctx.plan, solids, joint_cells)
            kept = cls.kept
            collision_stats = dict(cls.stats)
    fixed_occ = np.zeros(world.shape, dtype=bool) if solids is not None else None

    def static(link: str, T: np.ndarray) -> None:
        for p, r, _ in ctx.own(link):
            world.mark_points(_tf(T, p), r)
            if fixed_occ is not None:
                world.mark_points(_tf(T, p), r, out=fixed_occ)
            ctx.max_rho = max(ctx.max_rho, r)
        for j in ctx.children.get(link, ()):
            Tj = T @ j.origin
            if j.kind == "fixed":
                static(j.child, Tj)
            elif j.kind == "prismatic":
                prismatic(j, Tj)
            elif kept is not None and j is ctx.plan.joints[0]:
                prof = ctx.split_profile(0, kept)
                if prof is not None:
                    prof.fill()
                    world.rasterise(prof, Tj)
                parts.append(
                    f"revolution about {j.name} over the joint-space cells of "
                    f"{', '.join(x.name for x in ctx.plan.joints)} not certainly in collision"
                )
            else:
                prof = ctx.profile(ctx.cover(j.child), j)
                prof.fill()
                world.rasterise(prof, Tj)
                parts.append(
                    f"revolution about {j.name}"
                    + ("" if prof.full else f" ({prof.bins} angle bins)")
                )

    def prismatic(j, Tj: np.ndarray) -> None:
        """A prismatic joint on the fixed part: sweep the subtree's marks along the axis."""
        lo, hi = _limits(robot, j)
        ax = np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis)
        a_w = Tj[:3, :3] @ ax
        d = int(np.argmax(np.abs(a_w)))
        # off-axis drift over the travel, added to the radius (0 for a grid-aligned axis)
        drift = (hi - lo) * float(np.sqrt(max(0.0, 1.0 - a_w[d] ** 2)))
        sub = ctx.cover(j.child)
        if drift <= 0.05 * h:
            T0 = Tj.copy()
            T0[:3, 3] += lo * a_w  # the joint at q = lo
            tmp = np.zeros(world.shape, dtype=bool)
            for p, r, Tp in sub:
                world.mark_points(_tf(T0 @ Tp, p), r + drift, out=tmp)
                ctx.max_rho = max(ctx.max_rho, r + drift)
            n = int(np.ceil((hi - lo) / h - 1e-12))
            world.sweep(tmp, d, 1 if a_w[d] > 0 else -1, n)
            parts.append(f"prismatic {j.name} swept along grid axis {'xyz'[d]}")
            return
        half = options.prismatic_step * h
        n = max(1, int(np.ceil((hi - lo) / (2 * half))))
        step = (hi - lo) / n
        for q in lo + (np.arange(n) + 0.5) * step:
            Tq = Tj.copy()
            Tq[:3, 3] += q * a_w
            for p, r, Tp in sub:
                world.mark_points(_tf(Tq @ Tp, p), r + step / 2)
                ctx.max_rho = max(ctx.max_rho, r + step / 2)
        parts.append(f"prismatic {j.name} sampled")

    static(_root(robot), base)
    world.fill()
    occ, clipped = world.into(spec)
    if solids is not None:
        deep = solids.deep_voxels(spec)
        removed = occ & deep
        occ &= ~deep
        fixed_spec, _ = world.into_grid(fixed_occ, spec)
        occ |= fixed_spec & removed  # the fixed part is never excluded
        collision_stats = dict(collision_stats or {})
        collision_stats["voxels_in_solids_removed"] = int((removed & ~fixed_spec).sum())
    if within is not None:
        occ &= within.occupancy
    dt = time.perf_counter() - t0
    method = (
        "boundary sweep: surface samples (covering radius 2/3 edge), exact-angle "
        "revolution profiles per revolute joint, "
        + ", ".join(parts)
        + "; cavities filled (6-connected)"
    )
    if solids is not None:
        method += (
            f"; collision-aware: voxels wholly deeper than {solids.tol * 1000:.1f} mm inside "
            "fixed solids removed"
            + (
                ", joint-space cells in which every configuration penetrates a solid dropped"
                if kept is not None
                else ""
            )
        )
    if within is not None:
        method += "; intersected with the wider-limit reach volume"
    if ctx.replaced:
        method += f"; convex hull used for non-watertight meshes {ctx.replaced}"
    stats = {
        "samples": int(ctx.samples),
        "time_s": dt,
        "clipped": clipped,
        "mesh_replaced": tuple(ctx.replaced),
        "levels": tuple(ctx.levels),
        "within": within is not None,
        "collision": collision_stats,
    }
    return ReachVolume(VoxelGrid(spec, occ), float(ctx.max_rho), method, stats)
