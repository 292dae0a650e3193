"""Sampled checks of a reach grid against real configurations (benchmarks, slow tests).

A reach grid must over-approximate: every point of every link's collision geometry at every
admissible configuration lies in an occupied voxel. :func:`check_cover` samples
configurations, keeps the collision-free ones (:func:`free_configurations`) and counts fresh
random surface points outside the grid. :func:`occupancy` is the Monte Carlo occupancy of
sampled (collision-free) configurations, the baseline of the tightness figure.

*Collision-free* is decided on samples: a configuration is called free when no vertex and
no dense surface sample of a moving link lies inside a solid eroded by the contact
tolerance. A sample point inside proves penetration (it is a point of the link), so the test
only errs towards calling a grazing configuration free; such a configuration only adds points
to check, and a point outside the grid that lies in an eroded solid belongs to a
configuration in collision (counted apart, never a counterexample).
A bounding-sphere prefilter skips the point test of a link whose sphere (centre and radius of
its collision mesh, link frame) does not meet an eroded solid: no point of it can.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import trimesh

from cara.geometry.grid import GridSpec, VoxelGrid

__all__ = [
    "CoverCheck",
    "aligned_configurations",
    "check_cover",
    "configurations",
    "free_configurations",
    "occupancy",
    "placed",
]


def configurations(robot, n: int, rng: np.random.Generator, every: int = 10) -> np.ndarray:
    """(n, nq): uniform in the effective limits, ``n // every`` at limit corners and as many
    stretched (every joint after the first at 0, clipped into its limits)."""
    lo, hi = robot.lower, robot.upper
    Q = rng.uniform(lo, hi, size=(n, robot.nq))
    k = n // every
    Q[:k] = np.where(rng.random((k, robot.nq)) < 0.5, lo, hi)
    Q[k : 2 * k, 1:] = np.clip(0.0, lo[1:], hi[1:])
    return Q


def aligned_configurations(robot, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, nq) configurations concentrated where the reach boundary is (a denser Monte Carlo
    baseline for the same limit): each joint after the first, independently with
    probability 1/2, is drawn near a multiple of 90 degrees (normal, sigma 0.02, 0.1 or
    0.3 rad, clipped into its limits), otherwise uniformly in its limits; the first joint
    uniformly or (1/5) at a limit. Every configuration can be drawn (full support), so
    the occupancy converges to that of the uniform sampler, faster at the stretched arms
    that sweep the outer shell."""
    lo, hi = robot.lower, robot.upper
    Q = rng.uniform(lo, hi, size=(n, robot.nq))
    near = rng.random((n, robot.nq)) < 0.5
    near[:, 0] = False
    centre = (np.pi / 2) * rng.integers(-2, 3, size=(n, robot.nq))
    sigma = rng.choice([0.02, 0.1, 0.3], size=(n, robot.nq))
    Q = np.where(near, np.clip(centre + sigma * rng.standard_normal((n, robot.nq)), lo, hi), Q)
    edge = rng.random(n) < 0.2
    Q[edge, 0] = np.where(rng.random(int(edge.sum())) < 0.5, lo[0], hi[0])
    return Q


def placed(F: np.ndarray, pts: dict, link_index: dict) -> np.ndarray:
    """(m, total points, 3) cell-frame points: ``pts`` {link: (n_k, 3) link frame} placed by
    ``F`` (m, n_links, 4, 4) link poses, links in ``pts`` order."""
    out = []
    for k, p in pts.items():
        T = F[:, link_index[k]]
        out.append(np.matmul(T[:, :3, :3], p.T).transpose(0, 2, 1) + T[:, None, :3, 3])
    return np.concatenate(out, axis=1)


def _moving(robot) -> set[str]:
    from cara.geometry.configspace import moving_links

    return moving_links(robot)


def free_configurations(
    robot,
    solids,
    n: int,
    rng: np.random.Generator,
    classify_points: int = 200,
    chunk: int = 4000,
    sampler=configurations,
) -> Iterator[tuple[np.ndarray, np.ndarray, int]]:
    """Yield ``(Q (m, nq), F (m, n_links, 4, 4), sampled)`` per chunk: the configurations
    called collision-free among ``sampled`` drawn by ``sampler(robot, k, rng)`` (``n`` in
    all). ``solids`` None: every configuration is free."""
    meshes = robot.collision_meshes()
    moving = _moving(robot)
    li = {k: i for i, k in enumerate(robot.link_names)}
    dense, spheres = {}, {}
    for k, m in meshes.items():
        if k not in moving:
            continue
        p = np.vstack([trimesh.sample.sample_surface(m, classify_points, seed=1)[0], m.vertices])
        c = (p.min(axis=0) + p.max(axis=0)) / 2
        dense[k] = p
        spheres[k] = (c, float(np.linalg.norm(p - c, axis=1).max()) + 1e-9)
    for s in range(0, n, chunk):
        Q = sampler(robot, min(chunk, n - s), rng)
        F = robot.fk_batch(Q)
        ok = np.ones(len(Q), dtype=bool)
        if solids is not None:
            for k, p in dense.items():
                c, r = spheres[k]
                T = F[:, li[k]]
                near = solids.distance_to_eroded(T[:, :3, :3] @ c + T[:, :3, 3]) < r
                near &= ok
                if not near.any():
                    continue
                P = placed(F[near], {k: p}, li)
                d = solids.distance_to_eroded(P.reshape(-1, 3)).reshape(len(P), -1)
                ok[np.flatnonzero(near)[~np.all(d > 0, axis=1)]] = False
        yield Q[ok], F[ok], len(Q)


@dataclass(frozen=True)
class CoverCheck:
    """Result of :func:`check_cover`: configurations sampled and called free, surface points
    checked, ``misses`` (points of free configurations outside the grid, target 0),
    ``below_floor`` (outside, z < grid bottom and not in a solid: the grid starts at the
    floor), ``in_solid`` (outside, inside an eroded solid: configurations in collision that
    the sampled classification called free) and up to 20 ``miss_points`` (k, 3)."""

    sampled: int
    free: int
    points: int
    misses: int
    below_floor: int
    in_solid: int
    miss_points: np.ndarray = field(repr=False)


def check_cover(
    robot,
    grid: VoxelGrid,
    solids,
    n: int,
    rng: np.random.Generator,
    *,
    points_per_link: int = 32,
    classify_points: int = 200,
    chunk: int = 4000,
    progress=None,
) -> CoverCheck:
    """Check ``grid`` against ``n`` sampled configurations (:func:`configurations`): fresh
    random surface points (``points_per_link`` per link per chunk) of every link of every
    collision-free one. ``progress(sampled, free, misses)`` is called after every chunk."""
    meshes = robot.collision_meshes()
    li = {k: i for i, k in enumerate(robot.link_names)}
    z0 = grid.spec.origin_array[2]
    sampled = free = total = miss = below = deep = 0
    bad_pts: list[np.ndarray] = []
    for Q, F, m in free_configurations(robot, solids, n, rng, classify_points, chunk):
        pts = {
            k: trimesh.sample.sample_surface(mesh, points_per_link, seed=int(rng.integers(2**31)))[
                0
            ]
            for k, mesh in meshes.items()
        }
        P = placed(F, pts, li).reshape(-1, 3)
        inside = grid.contains_points(P)
        out = P[~inside]
        pen = (
            solids.distance_to_eroded(out) <= 0
            if solids is not None
            else np.zeros(len(out), dtype=bool)
        )
        low = ~pen & (out[:, 2] < z0)
        bad = out[~pen & ~low]
        sampled += m
        free += len(Q)
        total += inside.size
        miss += len(bad)
        below += int(low.sum())
        deep += int(pen.sum())
        if len(bad) and sum(map(len, bad_pts)) < 20:
            bad_pts.append(bad[:20])
        if progress is not None:
            progress(sampled, free, miss)
    mp = np.concatenate(bad_pts)[:20] if bad_pts else np.zeros((0, 3))
    return CoverCheck(sampled, free, total, miss, below, deep, mp)


def occupancy(
    robot,
    spec: GridSpec,
    solids,
    n: int,
    rng: np.random.Generator,
    *,
    points_per_link: int = 400,
    classify_points: int = 200,
    out: np.ndarray | None = None,
    sampler=configurations,
    chunk: int = 4000,
) -> tuple[np.ndarray, int]:
    """(bool ``spec.shape`` occupancy, configurations kept): the voxels holding fixed surface
    points (``points_per_link`` per link, plus the vertices) of ``n`` sampled configurations
    called collision-free (all of them with ``solids`` None); marks into ``out`` if given."""
    meshes = robot.collision_meshes()
    li = {k: i for i, k in enumerate(robot.link_names)}
    pts = {
        k: np.vstack([trimesh.sample.sample_surface(m, points_per_link, seed=0)[0], m.vertices])
        for k, m in meshes.items()
    }
    occ = spec.empty() if out is None else out
    kept = 0
    for _, F, _m in free_configurations(robot, solids, n, rng, classify_points, chunk, sampler):
        for sub in range(0, len(F), 500):
            idx = spec.index_of(placed(F[sub : sub + 500], pts, li).reshape(-1, 3))
            i = idx[spec.inside(idx)]
            occ[i[:, 0], i[:, 1], i[:, 2]] = True
        kept += len(F)
    return occ, kept
