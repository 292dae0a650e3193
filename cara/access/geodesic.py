"""Obstacle-avoiding (geodesic) distances on a voxel grid, with conservative bounds.

Distances are lengths of shortest 26-connected voxel paths through free voxels (steps of 1, √2
and √3 voxels, the metric of scikit-image's ``MCP_Geometric`` that cara used before: the values
are the same). Such a path is never shorter than the true shortest path, and at most
:data:`CHAMFER_STRETCH` times longer than a straight segment, so a set "discrete distance ≤
CHAMFER_STRETCH · (budget + margin)" contains every voxel whose true obstacle-avoiding distance
is at most ``budget`` (for the margin see :func:`within`).

The shortest paths are found by Gauss-Seidel sweeps (Bellman-Ford relaxation of every edge of
the 26-neighbour graph, slice by slice along ±x, ±y and ±z, vectorised over each slice),
repeated until one full round changes nothing: then every edge satisfies
``d[v] ≤ d[u] + |u − v|`` with ``d = 0`` on the sources, which makes ``d`` the exact shortest
path length (see docs/access-and-hazards.md).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

__all__ = [
    "CHAMFER_STRETCH",
    "geodesic_budget",
    "geodesic_distance",
    "euclidean_distance",
    "within",
]

#: Largest ratio of the 26-neighbour path length to the straight distance (direction ~(2,1,1)
#: gives (√3+1)/√6 ≈ 1.1154; sampled over all directions 1.1281). Rounded up.
CHAMFER_STRETCH = 1.13

_R2, _R3 = float(np.sqrt(2.0)), float(np.sqrt(3.0))


def _relax_sweep(d: np.ndarray, block: np.ndarray, ax: int, step: int, ver, seen) -> bool:
    """Relax, slice after slice along axis ``ax`` in direction ``step`` (±1), every edge whose
    step along ``ax`` is ``step`` (9 per voxel). ``d`` : (n+2, m+2, l+2) voxel-unit distances
    with an ``inf`` border; ``block`` : (n, m, w), 0 on free voxels and ``inf`` on blocked ones.
    ``ver[a][k]`` counts the changes of slice k along axis a; ``seen[(ax, step)][k]`` is the
    count when slice k last relaxed its edges in this direction (unchanged slices are skipped).
    Returns whether any distance decreased."""
    dv = np.moveaxis(d, ax, 0)
    bv = np.moveaxis(block, ax, 0)
    n, m, w = bv.shape
    o1, o2 = (a for a in range(3) if a != ax)
    side = np.empty((m, w + 2))
    cand = np.empty((m, w))
    tmp = np.empty((m, w))
    vk, sk = ver[ax], seen[(ax, step)]
    changed = False
    for k in range(1, n) if step > 0 else range(n - 2, -1, -1):
        j = k - step  # the slice the edges come from
        if vk[j] == sk[j]:
            continue
        prev = dv[j + 1]
        np.minimum(prev[:-2, :], prev[2:, :], out=side)  # one step along o1
        np.minimum(prev[1:-1, :-2], prev[1:-1, 2:], out=cand)  # one step along o2
        np.minimum(side[:, 1:-1], cand, out=cand)
        cand += _R2
        np.minimum(side[:, :-2], side[:, 2:], out=tmp)  # one step along o1 and o2
        tmp += _R3
        np.minimum(cand, tmp, out=cand)
        np.add(prev[1:-1, 1:-1], 1.0, out=tmp)
        np.minimum(cand, tmp, out=cand)
        cand += bv[k]
        cur = dv[k + 1, 1:-1, 1:-1]
        better = cand < cur
        if better.any():
            changed = True
            np.copyto(cur, cand, where=better)
            vk[k] += 1
            ver[o1][better.any(axis=1)] += 1
            ver[o2][better.any(axis=0)] += 1
        sk[j] = vk[j]
    return changed


def _path_lengths(sources: np.ndarray, free: np.ndarray) -> np.ndarray:
    """(n, m, l) float: shortest 26-neighbour path length (voxel units) from ``sources`` through
    ``free`` voxels (both (n, m, l) bool; sources outside ``free`` ignored); ``inf`` where no
    path exists."""
    shape = free.shape
    d = np.full(tuple(n + 2 for n in shape), np.inf)
    core = d[1:-1, 1:-1, 1:-1]
    src = sources & free
    core[src] = 0.0
    block = np.where(free, 0.0, np.inf)
    ver = [src.any(axis=tuple(b for b in range(3) if b != a)).astype(np.int64) for a in range(3)]
    seen = {(a, st): np.zeros(shape[a], np.int64) for a in range(3) for st in (1, -1)}
    # Bellman-Ford: after r rounds every voxel whose shortest path has at most r edges is exact
    for _ in range(int(free.sum()) + 1):
        changed = False
        for ax in (2, 0, 1):
            for st in (1, -1):
                changed |= _relax_sweep(d, block, ax, st, ver, seen)
        if not changed:
            return core.copy()
    raise RuntimeError("geodesic sweeps did not converge")  # pragma: no cover (Bellman-Ford)


def geodesic_distance(
    sources: np.ndarray, free: np.ndarray, voxel_size: float, limit: float
) -> np.ndarray:
    """Discrete obstacle-avoiding distance (metres) from ``sources`` through ``free`` voxels.

    sources, free : (nx, ny, nz) bool; sources outside ``free`` are ignored.
    limit : metres; the computation is cropped to the sources' bounds grown by ``limit``, and
        voxels beyond the crop get ``inf``. Values up to ``limit`` are exact shortest 26-neighbour
        path lengths (a path leaving the crop is longer than ``limit``).
    Returns (nx, ny, nz) float, ``inf`` where unreachable.
    """
    out = np.full(free.shape, np.inf)
    src = sources & free
    if not src.any():
        return out
    idx = np.argwhere(src)
    pad = int(np.ceil(limit / voxel_size)) + 1
    lo = np.maximum(idx.min(axis=0) - pad, 0)
    hi = np.minimum(idx.max(axis=0) + pad + 1, free.shape)
    sl = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
    out[sl] = _path_lengths(src[sl], free[sl]) * voxel_size
    out[src] = 0.0
    return out


def _edt(sources: np.ndarray, voxel_size: float) -> np.ndarray:
    """Euclidean distance transform (metres) to the nearest ``sources`` voxel: the same values,
    bit for bit, as ``ndimage.distance_transform_edt(~sources, sampling=voxel_size)`` (same
    feature transform, same float operations in the same order), without its full index grid.
    """
    ft = ndimage.distance_transform_edt(
        ~sources, sampling=voxel_size, return_distances=False, return_indices=True
    )
    out = None
    for a in range(sources.ndim):
        shape = [1] * sources.ndim
        shape[a] = sources.shape[a]
        t = (ft[a] - np.arange(sources.shape[a], dtype=ft.dtype).reshape(shape)).astype(float)
        t *= voxel_size
        np.multiply(t, t, out=t)
        out = t if out is None else np.add(out, t, out=out)
    return np.sqrt(out, out=out)


def euclidean_distance(
    sources: np.ndarray, voxel_size: float, limit: float | None = None
) -> np.ndarray:
    """Straight distance (metres) between voxel centres to the nearest source voxel; (nx, ny, nz)
    float, ``inf`` everywhere if there is no source.

    limit : metres; when given, the transform is cropped to the sources' bounds grown by
        ``limit``: values up to ``limit`` are exact, voxels beyond the crop (farther than
        ``limit`` from every source) get ``inf``.
    """
    if not sources.any():
        return np.full(sources.shape, np.inf)
    if limit is None:
        return _edt(sources, voxel_size)
    idx = np.argwhere(sources)
    pad = int(np.ceil(limit / voxel_size)) + 1
    lo = np.maximum(idx.min(axis=0) - pad, 0)
    hi = np.minimum(idx.max(axis=0) + pad + 1, sources.shape)
    sl = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
    out = np.full(sources.shape, np.inf)
    out[sl] = _edt(np.ascontiguousarray(sources[sl]), voxel_size)
    return out


def geodesic_budget(reach: float, voxel_size: float) -> float:
    """Largest discrete path length (metres) that :func:`within` accepts for ``reach``."""
    return CHAMFER_STRETCH * (reach + 3.0 * np.sqrt(3.0) * voxel_size) + 1e-9


def within(geodesic: np.ndarray, euclid: np.ndarray, reach: float, voxel_size: float) -> np.ndarray:
    """(nx, ny, nz) bool: voxels some point of which may lie within ``reach`` (metres) of some
    point of a source voxel along a path that avoids the (conservatively voxelised) obstacles.

    Tests: straight distance between centres ≤ reach + √3·s (the two voxels' half-diagonals),
    and discrete geodesic ≤ CHAMFER_STRETCH · (reach + 3√3·s): √3·s for the two half-diagonals
    and 2√3·s for the detour around one edge of an obstacle that the conservative voxelisation
    inflated by up to one voxel diagonal (reaching over one fence or table edge). Several bends in sequence may need more: that case is not proven
    conservative (recorded in the assumptions).
    """
    diag = np.sqrt(3.0) * voxel_size
    return (euclid <= reach + diag + 1e-9) & (geodesic <= geodesic_budget(reach, voxel_size))
