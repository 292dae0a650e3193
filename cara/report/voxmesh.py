"""Display geometry from voxel grids: boundary quads for the 3D view, footprints for the plan.

Only faces between an occupied and an empty voxel are emitted, and coplanar neighbouring
faces are merged greedily into rectangles, so a layer's size grows with its surface, not its
volume. This is drawing, not assessment: the shapes shown are exactly the voxels of the grid
(or, when :func:`coarsen` is used to keep a report small, a superset of them).
"""

from __future__ import annotations

import base64
from dataclasses import dataclass

import numpy as np

__all__ = [
    "QuadMesh",
    "Footprint",
    "boundary_quads",
    "coarsen",
    "footprint",
    "encode_quads",
]

# (u, v) axes of the face rectangle for each normal axis a.
_UV = {0: (1, 2), 1: (0, 2), 2: (0, 1)}


@dataclass(frozen=True)
class QuadMesh:
    """Axis-aligned boundary rectangles of a voxel grid.

    quads : (n, 6) uint16 -- ``[code, p, u0, v0, du, dv]`` in voxel-corner indices, where
        ``code = 2 * axis + (1 if the outward normal points to +axis else 0)``, ``p`` is the
        corner index of the face plane along ``axis``, and the rectangle spans
        ``[u0, u0 + du] × [v0, v0 + dv]`` along the other two axes in increasing order
        (x, y, z minus ``axis``).
    step : float, metres -- voxel edge of the grid the quads index (after coarsening).
    factor : int -- coarsening factor applied (1 = the assessment grid itself).
    """

    quads: np.ndarray
    step: float
    factor: int

    @property
    def count(self) -> int:
        return int(len(self.quads))

    @property
    def triangles(self) -> int:
        return 2 * self.count


@dataclass(frozen=True)
class Footprint:
    """Floor projection of a grid: where any voxel of the column (over z) is occupied.

    rects : (n, 4) int -- ``[i0, j0, di, dj]`` filled rectangles in voxel indices (x, y).
    edges : (m, 4) int -- outline segments ``[i0, j0, i1, j1]`` in voxel-corner indices.
    """

    rects: np.ndarray
    edges: np.ndarray


def _merge_runs(m: np.ndarray) -> tuple[np.ndarray, ...]:
    """Greedy rectangles of a stack of 2D masks ``m`` (P, U, V) bool.

    Returns (p, u0, v0, du, dv) int64 arrays: runs along V, then identical runs in
    consecutive U rows merged.
    """
    P, U, V = m.shape
    if m.size == 0 or not m.any():
        e = np.zeros(0, dtype=np.int64)
        return e, e, e, e, e
    flat = m.reshape(P * U, V)
    padded = np.zeros((P * U, V + 2), dtype=np.int8)
    padded[:, 1:-1] = flat
    d = np.diff(padded, axis=1)
    rows, cols = np.nonzero(d)
    rising = d[rows, cols] == 1
    rs, v0, v1 = rows[rising], cols[rising], cols[~rising]
    p, u = np.divmod(rs, U)
    order = np.lexsort((u, v1, v0, p))
    p, u, v0, v1 = p[order], u[order], v0[order], v1[order]
    new = np.ones(len(p), dtype=bool)
    new[1:] = (p[1:] != p[:-1]) | (v0[1:] != v0[:-1]) | (v1[1:] != v1[:-1]) | (u[1:] != u[:-1] + 1)
    starts = np.flatnonzero(new)
    lengths = np.diff(np.append(starts, len(p)))
    return p[starts], u[starts], v0[starts], lengths, (v1 - v0)[starts]


def boundary_quads(occupancy: np.ndarray, step: float, factor: int = 1) -> QuadMesh:
    """Merged boundary rectangles of ``occupancy`` (nx, ny, nz) bool (see :class:`QuadMesh`)."""
    occ = np.asarray(occupancy, dtype=bool)
    if occ.ndim != 3:
        raise ValueError(f"occupancy must be 3-D, got shape {occ.shape}")
    if max(occ.shape) >= 65535:
        raise ValueError(f"grid too large to index with uint16: {occ.shape}")
    idx = [np.flatnonzero(occ.any(axis=tuple(b for b in range(3) if b != a))) for a in range(3)]
    if any(len(i) == 0 for i in idx):
        return QuadMesh(np.zeros((0, 6), np.uint16), float(step), int(factor))
    lo_i = np.array([i[0] for i in idx])
    occ = occ[idx[0][0] : idx[0][-1] + 1, idx[1][0] : idx[1][-1] + 1, idx[2][0] : idx[2][-1] + 1]
    pad = np.pad(occ, 1)
    parts = []
    for a in range(3):
        n = occ.shape[a]
        lo = np.take(pad, np.arange(0, n + 1), axis=a)
        hi = np.take(pad, np.arange(1, n + 2), axis=a)
        inner = [slice(1, -1)] * 3
        inner[a] = slice(None)
        lo, hi = lo[tuple(inner)], hi[tuple(inner)]
        u_ax, v_ax = _UV[a]
        for positive, mask in ((1, lo & ~hi), (0, hi & ~lo)):
            m = np.transpose(mask, (a, u_ax, v_ax))
            p, u0, v0, du, dv = _merge_runs(m)
            code = np.full(len(p), 2 * a + positive)
            parts.append(
                np.stack([code, p + lo_i[a], u0 + lo_i[u_ax], v0 + lo_i[v_ax], du, dv], axis=1)
            )
    quads = (
        np.concatenate(parts, axis=0).astype(np.uint16) if parts else np.zeros((0, 6), np.uint16)
    )
    return QuadMesh(quads, float(step), int(factor))


def coarsen(occupancy: np.ndarray, factor: int) -> np.ndarray:
    """Block-OR downsampling by ``factor``: a coarse voxel is set if any fine voxel in it is.

    The result over-approximates the input (it never loses an occupied voxel); the coarse grid
    has the same origin and edge ``factor * voxel_size``.
    """
    occ = np.asarray(occupancy, dtype=bool)
    if factor == 1:
        return occ
    shape = [-(-n // factor) * factor for n in occ.shape]
    padded = np.zeros(shape, dtype=bool)
    padded[: occ.shape[0], : occ.shape[1], : occ.shape[2]] = occ
    nx, ny, nz = (s // factor for s in shape)
    return padded.reshape(nx, factor, ny, factor, nz, factor).any(axis=(1, 3, 5))


def footprint(occupancy: np.ndarray) -> Footprint:
    """Floor projection of ``occupancy`` (nx, ny, nz) bool, or of a 2-D (nx, ny) mask."""
    occ = np.asarray(occupancy, dtype=bool)
    mask = occ.any(axis=2) if occ.ndim == 3 else occ
    p, u0, v0, du, dv = _merge_runs(mask[None])
    rects = np.stack([u0, v0, du, dv], axis=1) if len(p) else np.zeros((0, 4), np.int64)
    pad = np.pad(mask, 1)
    edges = []
    # vertical segments (constant x = i): between columns i-1 and i
    vx = pad[:-1, 1:-1] != pad[1:, 1:-1]  # (nx+1, ny)
    p, _, v0, _, dv = _merge_runs(vx[:, None, :])
    edges.append(np.stack([p, v0, p, v0 + dv], axis=1))
    vy = pad[1:-1, :-1] != pad[1:-1, 1:]  # (nx, ny+1)
    p, _, v0, _, dv = _merge_runs(vy.T[:, None, :])
    edges.append(np.stack([v0, p, v0 + dv, p], axis=1))
    return Footprint(rects.astype(np.int64), np.concatenate(edges).astype(np.int64))


def encode_quads(mesh: QuadMesh) -> str:
    """Base64 of the quads as little-endian uint16, row-major (6 values per quad)."""
    return base64.b64encode(np.ascontiguousarray(mesh.quads, dtype="<u2").tobytes()).decode("ascii")
