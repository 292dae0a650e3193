"""Full reachable volume of a robot: a conservative voxel over-approximation.

``reach_volume(robot, spec)`` marks every voxel of ``spec`` that some point of some link's
collision geometry (tool and payload included) can occupy for some joint vector within the
robot's effective limits (hardware intersected with software limits). The method and the
theorem it rests on are in ``docs/reach.md``; in short, working from the flange to the base:

1. every link's collision surface is sampled with a proven covering radius
   (:mod:`cara.geometry.surface`);
2. each revolute joint's sweep of everything distal to it is computed *exactly in angle* on a
   cylindrical profile (:class:`cara.geometry.profile.Profile`), keeping only the boundary cells
   and re-emitting them as points with a new proven covering radius; prismatic joints are
   sampled with a step bound;
3. the first revolute joint from the fixed base is rasterised straight from its profile into
   the cell-frame voxels (a voxel is marked when its (radius, height, angle) ranges meet a
   marked profile cell); fixed geometry is marked with a distance stencil;
4. the enclosed cavities are filled (6-connected background), which is conservative because
   the marks contain the boundary of every link solid at every configuration.
"""

from __future__ import annotations

import time
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from cara.errors import GeometryError
from cara.geometry.grid import GridSpec, VoxelGrid
from cara.geometry.profile import Profile
from cara.geometry.surface import solid_mesh, surface_samples

__all__ = ["ReachOptions", "ReachVolume", "reach_volume", "reach_bounds", "cell_grid_spec"]

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class ReachOptions:
    """Resolution of the intermediate steps, as fractions of the voxel edge ``h``.

    surface_edge : longest triangle edge of the surface sampling (covering radius 2/3 of it).
    profile_cell : edge of the cylindrical profile cells of each joint sweep.
    arc_step : largest arc (metres, fraction of h) between re-emitted points of a sweep.
    prismatic_step : largest half-step of a prismatic joint's sampling.
    angle_bins : angle bins over a full turn for joints with a limited range.
    max_points : refuse (GeometryError) beyond this many points at one step (memory guard).
    """

    surface_edge: float = 0.15
    profile_cell: float = 0.1
    arc_step: float = 0.05
    prismatic_step: float = 0.05
    angle_bins: int = 90
    max_points: int = 30_000_000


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


def cell_grid_spec(floor_polygon_xy, robots, voxel_size: float, z_max: float = 2.7) -> GridSpec:
    """GridSpec (cell frame) covering the floor polygon (n, 2) from z = 0 to ``z_max`` and
    every robot's :func:`reach_bounds`."""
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
    for rb in robots:
        a, b = reach_bounds(rb)
        lo, hi = np.minimum(lo, a), np.maximum(hi, b)
    return GridSpec.covering(lo, hi, voxel_size)


# --------------------------------------------------------------------------- sweeps
class _Ctx:
    def __init__(self, robot, h: float, opt: ReachOptions):
        self.robot, self.h, self.opt = robot, h, opt
        self.children = _children(robot)
        self.meshes = robot.collision_meshes()
        self.replaced: list[str] = []
        self.samples = 0
        self.max_rho = 0.0
        self._own: dict[str, tuple[np.ndarray, float]] = {}
        known = set(robot.link_names)
        for name in self.meshes:
            if name not in known:
                raise GeometryError(
                    "collision mesh on an unknown link",
                    key_path=f"link {name}",
                    found=repr(name),
                    expected=f"one of {sorted(known)}",
                )

    def own(self, link: str) -> list[tuple[np.ndarray, float]]:
        if link not in self.meshes:
            return []
        if link not in self._own:
            mesh, rep = solid_mesh(self.meshes[link], link)
            if rep:
                self.replaced.append(link)
            self._own[link] = surface_samples(mesh, self.opt.surface_edge * self.h)
        pts, r = self._own[link]
        self.samples += len(pts)
        return [(pts, r)]

    def cover(self, link: str) -> list[tuple[np.ndarray, float]]:
        """Pieces (points (n, 3) in ``link``'s frame, radius) whose radius-balls contain the
        boundary of a set containing the subtree's solids at every configuration."""
        pieces = self.own(link)
        for j in self.children.get(link, ()):
            sub = self.cover(j.child)
            if j.kind == "fixed":
                swept = sub
            elif j.kind == "prismatic":
                swept = self._prismatic(sub, j)
            else:
                swept = self._revolve(sub, j)
            pieces += [(_tf(j.origin, p), r) for p, r in swept]
        self._check(pieces)
        return pieces

    def _check(self, pieces) -> None:
        n = sum(len(p) for p, _ in pieces)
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
        for p, r in sub:
            moved = np.concatenate([p + q * j.axis for q in qs])
            out.append((moved, r + step / 2))
        return out

    def profile(self, sub, j) -> Profile:
        lo, hi = _limits(self.robot, j)
        u = np.asarray(j.axis, dtype=float)
        rho_max, h_lo, h_hi = 0.0, np.inf, -np.inf
        big_r = 0.0
        for p, r in sub:
            if len(p) == 0:
                continue
            hh = p @ u
            rr = np.linalg.norm(p - hh[:, None] * u, axis=1)
            rho_max = max(rho_max, float(rr.max()) + r)
            h_lo, h_hi = min(h_lo, float(hh.min()) - r), max(h_hi, float(hh.max()) + r)
            big_r = max(big_r, r)
        self.max_rho = max(self.max_rho, big_r)
        prof = Profile(
            u, lo, hi, self.opt.profile_cell * self.h, self.opt.angle_bins, rho_max, h_lo, h_hi
        )
        for p, r in sub:
            prof.add(p, r)
        return prof

    def _revolve(self, sub, j):
        prof = self.profile(sub, j)
        pts, r = prof.emit(self.opt.arc_step * self.h)
        return [(pts, r)]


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

    def centers(self) -> np.ndarray:
        s = self.spec.voxel_size
        ax = [self.origin[a] + s * (np.arange(self.shape[a]) + 0.5) for a in range(3)]
        return ax

    def mark_points(self, pts: np.ndarray, radius: float) -> None:
        s = self.spec.voxel_size
        idx = np.floor((pts - self.origin) / s).astype(np.int64)
        raw = np.zeros(self.shape, dtype=bool)
        raw[idx[:, 0], idx[:, 1], idx[:, 2]] = True
        k = int(np.ceil(radius / s)) + 1
        o = np.arange(-k, k + 1)
        g = np.maximum(np.abs(o) - 1, 0) * s
        st = (g[:, None, None] ** 2 + g[None, :, None] ** 2 + g[None, None, :] ** 2) <= radius**2
        self.occ |= ndimage.binary_dilation(raw, structure=st)

    def rasterise(self, prof: Profile, T: np.ndarray) -> None:
        """Mark voxels whose (rho, h, psi) ranges about the joint (frame T (4, 4), cell frame,
        at q = 0) meet a marked cell of ``prof`` (already swept over the joint range)."""
        s = self.spec.voxel_size
        R, t = T[:3, :3], T[:3, 3]
        u_w = R @ prof.u
        e1_w, e2_w = R @ prof.e1, R @ prof.e2
        signs = np.array([[a, b, 1.0] for a in (-1, 1) for b in (-1, 1)])
        r_perp = 0.5 * s * np.sqrt(3.0 - np.min((signs @ u_w) ** 2))
        h_half = 0.5 * s * np.abs(u_w).sum()
        # summed-area table over (rho, h, psi) with the psi axis tiled for wrap-around
        m = prof.mask.astype(np.int32)
        K = prof.bins
        sat = np.zeros((m.shape[0] + 1, m.shape[1] + 1, 2 * K + 1), dtype=np.int32)
        sat[1:, 1:, 1:] = np.tile(m, (1, 1, 2)).cumsum(0).cumsum(1).cumsum(2)
        ax = self.centers()
        c = prof.cell
        w = _TWO_PI / K
        for ix in range(self.shape[0]):
            X = np.stack(np.meshgrid([ax[0][ix]], ax[1], ax[2], indexing="ij"), -1).reshape(-1, 3)
            d = X - t
            hh = d @ u_w
            px, py = d @ e1_w, d @ e2_w
            rho = np.hypot(px, py)
            r0 = np.clip(np.floor((rho - r_perp) / c), 0, prof.nr).astype(np.int64)
            r1 = np.clip(np.floor((rho + r_perp) / c) + 1, 0, prof.nr).astype(np.int64)
            h0 = np.clip(np.floor((hh - h_half - prof.h0) / c), 0, prof.nh).astype(np.int64)
            h1 = np.clip(np.floor((hh + h_half - prof.h0) / c) + 1, 0, prof.nh).astype(np.int64)
            ok = (r1 > r0) & (h1 > h0)
            if K == 1:
                k0 = np.zeros_like(r0)
                k1 = np.ones_like(r0)
            else:
                psi = np.mod(np.arctan2(py, px), _TWO_PI)
                with np.errstate(divide="ignore", invalid="ignore"):
                    alpha = np.where(r_perp < rho, np.arcsin(np.minimum(r_perp / rho, 1.0)), np.pi)
                raw0 = np.floor((psi - alpha) / w).astype(np.int64)
                span = np.floor((psi + alpha) / w).astype(np.int64) + 1 - raw0
                wide = span >= K
                k0 = np.where(wide, 0, np.mod(raw0, K))
                k1 = np.where(wide, K, k0 + span)
            tot = (
                sat[r1, h1, k1]
                - sat[r0, h1, k1]
                - sat[r1, h0, k1]
                - sat[r1, h1, k0]
                + sat[r0, h0, k1]
                + sat[r0, h1, k0]
                + sat[r1, h0, k0]
                - sat[r0, h0, k0]
            )
            self.occ[ix] |= (ok & (tot > 0)).reshape(self.shape[1], self.shape[2])

    def fill(self) -> None:
        lab, _ = ndimage.label(~self.occ)  # 6-connected background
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
        outside = np.isin(lab, border[border > 0])
        self.occ = ~outside

    def into(self, spec: GridSpec) -> tuple[np.ndarray, bool]:
        out = spec.empty()
        a = np.maximum(self.i0, 0)
        b = np.minimum(self.i0 + np.asarray(self.shape), np.asarray(spec.shape))
        if np.any(b <= a):
            return out, bool(self.occ.any())
        src = tuple(slice(int(a[d] - self.i0[d]), int(b[d] - self.i0[d])) for d in range(3))
        dst = tuple(slice(int(a[d]), int(b[d])) for d in range(3))
        out[dst] = self.occ[src]
        clipped = int(out.sum()) != int(self.occ.sum())
        return out, clipped


def reach_volume(robot, spec: GridSpec, *, options: ReachOptions = ReachOptions()) -> ReachVolume:
    """Conservative full reachable volume of ``robot`` (a :class:`cara.robots.RobotModel`)
    on ``spec`` (cell frame): every point of every link's collision geometry (tool and payload
    geometry included), for every joint vector within the effective limits, lies in an
    occupied voxel (closed voxels; see docs/reach.md for the theorem and its bound)."""
    t0 = time.perf_counter()
    h = spec.voxel_size
    ctx = _Ctx(robot, h, options)
    lo, hi = reach_bounds(robot)
    world = _World(spec, lo, hi)
    base = np.asarray(robot.base, dtype=float)
    parts = []

    def static(link: str, T: np.ndarray) -> None:
        for p, r in ctx.own(link):
            world.mark_points(_tf(T, p), r)
            ctx.max_rho = max(ctx.max_rho, r)
        for j in ctx.children.get(link, ()):
            Tj = T @ j.origin
            if j.kind == "fixed":
                static(j.child, Tj)
            elif j.kind == "prismatic":
                for p, r in ctx._prismatic(ctx.cover(j.child), j):
                    world.mark_points(_tf(Tj, p), r)
                    ctx.max_rho = max(ctx.max_rho, r)
                parts.append("prismatic sampled")
            else:
                prof = ctx.profile(ctx.cover(j.child), j)
                world.rasterise(prof, Tj)
                parts.append(
                    f"revolution about {j.name}"
                    + ("" if prof.full else f" ({prof.bins} angle bins)")
                )

    static(_root(robot), base)
    world.fill()
    occ, clipped = world.into(spec)
    dt = time.perf_counter() - t0
    method = (
        "boundary sweep: surface samples (covering radius 2/3 edge), exact-angle "
        "revolution profiles per revolute joint, "
        + ", ".join(parts)
        + "; cavities filled (6-connected)"
    )
    if ctx.replaced:
        method += f"; convex hull used for non-watertight meshes {ctx.replaced}"
    stats = {
        "samples": int(ctx.samples),
        "time_s": dt,
        "clipped": clipped,
        "mesh_replaced": tuple(ctx.replaced),
    }
    return ReachVolume(VoxelGrid(spec, occ), float(ctx.max_rho), method, stats)
