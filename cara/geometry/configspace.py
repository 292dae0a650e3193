"""Joint-space cells that certainly put the robot into a fixed solid (collision-aware reach).

The first ``k`` revolute joints from the base along the main chain (mount to flange; the
*split joints*) are divided into cells of ``cell_bins`` angle bins each (cell ``c`` of joint
``s``: ``[lo_s + c W, min(lo_s + (c + 1) W, hi_s)]``, ``W = cell_bins * 2 pi / angle_bins``;
a joint with a range of a full turn or more is divided over one turn ``[lo_s, lo_s + 2 pi]``,
which is exact because its geometry repeats every turn). The other joints keep their whole
range. :func:`classify_cells` marks a cell (a box of the split joints) *dropped* only when
every configuration in it makes some link penetrate a solid (:mod:`cara.geometry.solids`):

* **Certificate of penetration.** Every link whose pose depends only on split joints (and
  fixed joints) carries *core balls* ``B(p, r)`` inside its solid (centres on a grid in the
  link frame, ``r`` = the exact distance to the mesh surface, trimesh signed distance; a
  non-watertight mesh is replaced by its convex hull, as in the reach). For a box with centre
  ``q_m`` and half widths ``w_s``, a point ``p`` of the link moves by at most
  ``delta = sum_s R_s w_s`` (``R_s`` = sum of the joint offsets from joint ``s`` to the link
  plus ``|p|``, an upper bound of its distance from joint ``s``'s axis in every
  configuration; a rotation by ``t`` moves a point at distance ``R`` from the axis by at most
  ``R t``). If ``dist(p(q_m), E) + delta < r`` for the eroded solid ``E``, then for every
  ``q`` in the box the ball ``B(p(q), r)``, which lies in the link, meets the interior of
  ``E``: the link penetrates the solid deeper than the contact tolerance. The box is in
  collision.
* **Witness of freedom.** A box whose centre configuration (other joints at the middle of
  their range) has every ball of a cover of every moving link's solid (lattice balls,
  :func:`covering_balls`) clear of every eroded solid holds a collision-free configuration:
  its cell is kept (the witness only keeps cells, so a wrong "free" is on the safe side).
* Otherwise the box is halved along the joint with the largest ``max R_s w_s`` and both halves
  are examined, down to ``max_depth`` halvings; a cell is dropped when all its boxes carry a
  certificate and kept as soon as one box has a witness or stays undecided at the depth bound.

So every collision-free configuration lies in a kept cell (its box was never certified).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cara.geometry.solids import CellSolids
from cara.geometry.surface import solid_mesh

__all__ = ["SplitPlan", "CollisionOptions", "split_plan", "classify_cells", "moving_links"]

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class CollisionOptions:
    """split_joints : how many revolute joints from the base are divided into cells.
    cell_bins : angle bins per cell (the bins of ``ReachOptions.angle_bins``).
    max_depth : halvings of a cell's box before an undecided box keeps the cell.
    witness_edge : lattice spacing (m) of the balls covering each link for the freedom witness.
    core_grid : candidate core-ball centres per axis of a link's bounding box."""

    split_joints: int = 3
    cell_bins: int = 8
    max_depth: int = 4
    witness_edge: float = 0.05
    core_grid: int = 9


@dataclass(frozen=True)
class SplitPlan:
    """The split joints and their cells.

    joints : JointInfo of the split joints, base first; lo, width : (k,) rad, start of cell 0
    and the cell width; hi : (k,) rad, end of the last cell; n : (k,) cells per joint.
    """

    joints: tuple
    lo: np.ndarray
    hi: np.ndarray
    width: float
    n: tuple[int, ...]

    def cell_range(self, s: int, c: int) -> tuple[float, float]:
        a = float(self.lo[s] + c * self.width)
        return a, float(min(a + self.width, self.hi[s]))

    def is_regular(self, s: int, c: int) -> bool:
        """Whether cell ``c`` of joint ``s`` has the full width (it is cell 0 rotated)."""
        a, b = self.cell_range(s, c)
        return b - a >= self.width - 1e-12


def _main_chain(robot) -> list:
    by_child = {j.child: j for j in robot.chain}
    path, link = [], robot.flange_link
    while link in by_child:
        path.append(by_child[link])
        link = by_child[link].parent
    return path[::-1]


def split_plan(robot, angle_bins: int, opt: CollisionOptions) -> SplitPlan | None:
    """The split joints of ``robot`` (None when its first moving joint on the main chain is
    not revolute: nothing is split)."""
    joints = []
    for j in _main_chain(robot):
        if j.kind == "fixed":
            continue
        if j.kind not in ("revolute", "continuous") or len(joints) >= opt.split_joints:
            break
        joints.append(j)
    if not joints:
        return None
    w = opt.cell_bins * _TWO_PI / angle_bins
    lo = np.array([float(robot.lower[j.index]) for j in joints])
    hi = np.array([float(robot.upper[j.index]) for j in joints])
    hi = np.minimum(hi, lo + _TWO_PI)  # one turn holds every geometry of a longer range
    n = tuple(max(1, int(np.ceil((b - a) / w - 1e-9))) for a, b in zip(lo, hi, strict=True))
    return SplitPlan(tuple(joints), lo, hi, w, n)


def _depends(robot, plan: SplitPlan) -> dict[str, int]:
    """{link: number of split joints on its root path} for links moved only by split joints
    (and moved at all)."""
    split = {j.name: s for s, j in enumerate(plan.joints)}
    out: dict[str, int] = {}
    bad: set[str] = set()
    for j in robot.chain:  # parents first
        if j.parent in bad or (j.index >= 0 and j.name not in split):
            bad.add(j.child)
            continue
        depth = out.get(j.parent, 0)
        out[j.child] = split[j.name] + 1 if j.name in split else depth
    return {k: v for k, v in out.items() if v > 0}


def _levers(robot, plan: SplitPlan, link: str) -> np.ndarray:
    """(k,) sum of joint offsets from each split joint's child frame to ``link``."""
    by_child = {j.child: j for j in robot.chain}
    split = {j.name: s for s, j in enumerate(plan.joints)}
    out = np.zeros(len(plan.joints))
    acc, cur = 0.0, link
    while cur in by_child:
        j = by_child[cur]
        if j.name in split:
            out[split[j.name]] = acc
        acc += float(np.linalg.norm(j.origin[:3, 3]))
        cur = j.parent
    return out


def core_balls(mesh, link: str, grid: int, most: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Balls inside the solid of ``mesh`` (link frame): centres (b, 3), radii (b,) (m): the
    largest of a ``grid``^3 lattice in the bounding box, greedily, centres at least half a
    radius apart, at most ``most``."""
    import trimesh

    solid, _ = solid_mesh(mesh, link)
    lo, hi = solid.bounds
    ax = [np.linspace(lo[a], hi[a], grid + 2)[1:-1] for a in range(3)]
    cand = np.stack(np.meshgrid(*ax, indexing="ij"), -1).reshape(-1, 3)
    sd = trimesh.proximity.signed_distance(solid, cand)  # > 0 inside
    order = np.argsort(-sd)
    pick: list[int] = []
    for i in order:
        if sd[i] <= 0 or len(pick) >= most:
            break
        if all(np.linalg.norm(cand[i] - cand[k]) >= 0.5 * sd[i] for k in pick):
            pick.append(int(i))
    return cand[pick], 0.999 * sd[pick]


def covering_balls(mesh, link: str, spacing: float) -> tuple[np.ndarray, float]:
    """Centres (b, 3) (link frame) of balls of the returned radius ``spacing * sqrt(3) / 2``
    whose union contains the solid of ``mesh``: the points of a lattice of ``spacing`` whose
    ball meets the solid (every point of the solid lies in some lattice cube, within the
    half diagonal of its centre)."""
    import trimesh

    solid, _ = solid_mesh(mesh, link)
    lo, hi = solid.bounds
    r = spacing * np.sqrt(3.0) / 2
    ax = [
        lo[a] + spacing * (np.arange(max(1, int(np.ceil((hi[a] - lo[a]) / spacing)))) + 0.5)
        for a in range(3)
    ]
    cand = np.stack(np.meshgrid(*ax, indexing="ij"), -1).reshape(-1, 3)
    sd = trimesh.proximity.signed_distance(solid, cand)  # > 0 inside, < 0 outside
    return cand[sd > -r - 1e-9], float(r)


@dataclass(frozen=True)
class _Bodies:
    cores: tuple  # (link index, centres (b, 3), radii (b,), levers (b, k))
    samples: tuple  # (link index, points (n, 3))
    radius: float


def _bodies(robot, plan: SplitPlan, opt: CollisionOptions) -> _Bodies:
    meshes = robot.collision_meshes()
    li = {k: i for i, k in enumerate(robot.link_names)}
    dep = _depends(robot, plan)
    moving = moving_links(robot)
    cores, samples = [], []
    r_w = 0.0
    for link, mesh in meshes.items():
        if link in dep:
            c, r = core_balls(mesh, link, opt.core_grid)
            if len(c):
                lev = _levers(robot, plan, link)[None, :] + np.linalg.norm(c, axis=1)[:, None]
                lev[:, dep[link] :] = 0.0
                cores.append((li[link], c, r, lev))
        if link in moving:
            pts, r_w = covering_balls(mesh, link, opt.witness_edge)
            samples.append((li[link], pts))
    return _Bodies(tuple(cores), tuple(samples), r_w)


def _placed(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(m * b, 3): points ``p`` (b, 3) placed by each pose ``T`` (m, 4, 4), pose-major."""
    out = np.matmul(T[:, :3, :3], p.T) + T[:, :3, 3:4]  # (m, 3, b)
    return out.transpose(0, 2, 1).reshape(-1, 3)


def moving_links(robot) -> set[str]:
    """Links moved by some joint (the others are the fixed part, never tested)."""
    out: set[str] = set()
    for j in robot.chain:
        if j.index >= 0 or j.parent in out:
            out.add(j.child)
    return out


@dataclass(frozen=True)
class CellClass:
    """Result of :func:`classify_cells`: ``kept`` bool (n_0, ..., n_{k-1}); stats."""

    kept: np.ndarray
    stats: dict = field(default_factory=dict)


def classify_cells(robot, plan: SplitPlan, solids: CellSolids, opt: CollisionOptions) -> CellClass:
    """Keep every cell that may hold a collision-free configuration (module docstring)."""
    k = len(plan.joints)
    bodies = _bodies(robot, plan, opt)
    idx = np.array([j.index for j in plan.joints])
    grids = np.meshgrid(*[np.arange(n) for n in plan.n], indexing="ij")
    cell = np.stack([g.ravel() for g in grids], 1)  # (C, k)
    ncell = len(cell)
    lo = plan.lo[None, :] + cell * plan.width
    hi = np.minimum(lo + plan.width, plan.hi[None, :])
    owner = np.arange(ncell)
    state = np.zeros(ncell, dtype=np.int8)  # 0 undecided, 1 kept, -1 dropped
    q_lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    q_hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    rest = [(q_lo + q_hi) / 2]
    boxes = 0
    for depth in range(opt.max_depth + 1):
        live = state[owner] == 0
        lo, hi, owner = lo[live], hi[live], owner[live]
        if len(owner) == 0:
            break
        boxes += len(owner)
        mid, hw = (lo + hi) / 2, (hi - lo) / 2
        coll = np.zeros(len(owner), dtype=bool)
        reach = np.zeros((len(owner), k))
        witness = np.zeros(len(owner), dtype=bool)
        for r_q in rest:
            Q = np.repeat(r_q[None, :], len(owner), axis=0)
            Q[:, idx] = mid
            F = robot.fk_batch(Q)
            if r_q is rest[0]:
                for li, c, r, lev in bodies.cores:
                    d = solids.distance_to_eroded(_placed(F[:, li], c)).reshape(len(owner), -1)
                    delta = hw @ lev.T  # (m, b)
                    coll |= np.any(d + delta < r[None, :], axis=1)
                    reach = np.maximum(reach, hw * lev.max(axis=0)[None, :])
            free = ~coll
            for li, p in bodies.samples:
                sel = np.flatnonzero(free)
                if len(sel) == 0:
                    break
                d = solids.distance_to_eroded(_placed(F[sel, li], p)).reshape(len(sel), -1)
                free[sel] = np.all(d > bodies.radius, axis=1)
            witness |= free
        # a cell is kept by a witness, dropped when all its boxes are certified
        state[np.unique(owner[witness])] = 1
        open_ = ~coll & ~witness
        if depth == opt.max_depth:
            state[np.unique(owner[open_])] = 1
            break
        alive_cells = np.zeros(ncell, dtype=bool)
        alive_cells[owner[open_]] = True
        done = (state == 0) & ~alive_cells & np.isin(np.arange(ncell), owner)
        state[done] = -1
        keep = open_ & (state[owner] == 0)
        lo, hi, owner, reach = lo[keep], hi[keep], owner[keep], reach[keep]
        axis = np.argmax(np.where(reach > 0, reach, hi - lo), axis=1)
        m = np.arange(len(owner))
        cut = (lo[m, axis] + hi[m, axis]) / 2
        lo2, hi2 = lo.copy(), hi.copy()
        hi[m, axis] = cut
        lo2[m, axis] = cut
        lo, hi, owner = np.concatenate([lo, lo2]), np.concatenate([hi, hi2]), np.tile(owner, 2)
    state[state == 0] = -1  # every box of these cells was certified
    kept = (state == 1).reshape(plan.n)
    stats = {
        "cells": int(ncell),
        "cells_dropped": int(ncell - kept.sum()),
        "boxes_examined": int(boxes),
        "core_links": len(bodies.cores),
    }
    return CellClass(kept, stats)
