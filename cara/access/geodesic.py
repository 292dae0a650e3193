"""Obstacle-avoiding (geodesic) distances on a voxel grid, with conservative bounds.

Distances are lengths of shortest 26-connected voxel paths through free voxels (steps of 1, √2
and √3 voxels, the metric of scikit-image's ``MCP_Geometric`` that cara used before), rounded
down by a proven float32 error bound (relative 2ρ ≈ 3e-5, see :func:`geodesic_distance`), so
every threshold set contains the exact one. Such a path is never shorter than the true
shortest path, and at most
:data:`CHAMFER_STRETCH` times longer than a straight segment, so a set "discrete distance ≤
CHAMFER_STRETCH · (budget + margin)" contains every voxel whose true obstacle-avoiding distance
is at most ``budget`` (for the margin see :func:`within`).

The shortest paths are found by Gauss-Seidel sweeps (Bellman-Ford relaxation of every edge of
the 26-neighbour graph, slice by slice along ±x, ±y and ±z, vectorised over each slice),
repeated until one full round changes nothing: then every edge satisfies
``d[v] ≤ d[u] + |u − v|`` with ``d = 0`` on the sources, which makes ``d`` the shortest path
length (exactly in real arithmetic; for float32 see :func:`geodesic_distance` and
docs/access-and-hazards.md).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

__all__ = [
    "CHAMFER_STRETCH",
    "LOWER_BOUND_SLACK",
    "bounding_slices",
    "geodesic_budget",
    "path_domain_radius",
    "geodesic_distance",
    "euclidean_distance",
    "euclidean_slabs",
    "euclidean_within",
    "geodesic_within",
    "reach_limit",
    "within",
]

#: Largest ratio of the 26-neighbour path length to the straight distance (direction ~(2,1,1)
#: gives (√3+1)/√6 ≈ 1.1154; sampled over all directions 1.1281). Rounded up.
CHAMFER_STRETCH = 1.13

# float32 sweeps (twice as fast as float64); the rounding is bounded in geodesic_distance
_R2, _R3 = np.float32(np.sqrt(2.0)), np.float32(np.sqrt(3.0))
_ONE = np.float32(1.0)
#: unit roundoff of float32
_U32 = 2.0**-24


def bounding_slices(mask: np.ndarray, pad: int = 0) -> tuple[slice, ...] | None:
    """Index slices of the bounding box of the True voxels of ``mask`` grown by ``pad`` voxels
    on every side (clipped to the array); None if ``mask`` has no True voxel."""
    out = []
    for a in range(mask.ndim):
        hit = np.flatnonzero(mask.any(axis=tuple(b for b in range(mask.ndim) if b != a)))
        if not len(hit):
            return None
        out.append(slice(max(int(hit[0]) - pad, 0), min(int(hit[-1]) + pad + 1, mask.shape[a])))
    return tuple(out)


def _slice_boxes(free: np.ndarray, ax: int) -> np.ndarray:
    """(n, 4) int: per slice k along ``ax``, the bounding rectangle [r0, r1) x [c0, c1) of its
    free voxels in the slice's two other axes (in order); r0 = r1 = 0 for a slice with none."""
    fv = np.moveaxis(free, ax, 0)
    rows, cols = fv.any(axis=2), fv.any(axis=1)  # (n, m), (n, w)
    has = rows.any(axis=1)
    m, w = rows.shape[1], cols.shape[1]
    r0 = np.argmax(rows, axis=1)
    r1 = m - np.argmax(rows[:, ::-1], axis=1)
    c0 = np.argmax(cols, axis=1)
    c1 = w - np.argmax(cols[:, ::-1], axis=1)
    box = np.stack([r0, r1, c0, c1], axis=1)
    box[~has] = 0
    return box


def _relax_sweep(dv, fv, boxes, ax: int, step: int, ver, seen) -> bool:
    """Relax, slice after slice along the first axis in direction ``step`` (±1), every edge
    whose step along it is ``step`` (9 per voxel). The first axis is the grid's axis ``ax``
    (views or copies of the grid with that axis first; for the last grid axis a C-contiguous
    copy, since its slices would otherwise be strided).
    ``dv`` : (n+2, m+2, w+2) voxel-unit distances with an ``inf`` border; ``fv`` : (n, m, w)
    bool free voxels; ``boxes`` : :func:`_slice_boxes` along ``ax`` (only free voxels are
    updated, so only their rectangle is computed). ``ver[a][k]`` counts the changes of slice k
    along grid axis a; ``seen[(ax, step)][k]`` is the count when slice k last relaxed its edges
    in this direction (unchanged slices are skipped). Returns whether any distance decreased."""
    n = fv.shape[0]
    o1, o2 = (a for a in range(3) if a != ax)
    vk, sk = ver[ax], seen[(ax, step)]
    changed = False
    for k in range(1, n) if step > 0 else range(n - 2, -1, -1):
        j = k - step  # the slice the edges come from
        if vk[j] == sk[j]:
            continue
        sk[j] = vk[j]
        r0, r1, c0, c1 = (int(v) for v in boxes[k])
        if r1 == r0:
            continue
        # padded coordinates: core rows r0..r1-1 are d rows r0+1..r1; neighbours r0..r1+1
        prev = dv[j + 1, r0 : r1 + 2, c0 : c1 + 2]
        side = np.minimum(prev[:-2, :], prev[2:, :])  # one step along o1
        cand = np.minimum(prev[1:-1, :-2], prev[1:-1, 2:])  # one step along o2
        np.minimum(side[:, 1:-1], cand, out=cand)
        cand += _R2
        tmp = np.minimum(side[:, :-2], side[:, 2:])  # one step along o1 and o2
        tmp += _R3
        np.minimum(cand, tmp, out=cand)
        np.add(prev[1:-1, 1:-1], _ONE, out=tmp)
        np.minimum(cand, tmp, out=cand)
        cur = dv[k + 1, r0 + 1 : r1 + 1, c0 + 1 : c1 + 1]
        better = cand < cur
        better &= fv[k, r0:r1, c0:c1]
        if better.any():
            changed = True
            np.copyto(cur, cand, where=better)
            vk[k] += 1
            ver[o1][r0:r1][better.any(axis=1)] += 1
            ver[o2][c0:c1][better.any(axis=0)] += 1
    return changed


def _path_lengths(sources: np.ndarray, free: np.ndarray, padded: bool = False) -> np.ndarray:
    """(n, m, w) float32: shortest 26-neighbour path length (voxel units) from ``sources``
    through ``free`` voxels (both (n, m, w) bool; sources outside ``free`` ignored); ``inf``
    where no path exists. ``padded``: return the (n+2, m+2, w+2) working array itself (an
    ``inf`` border around the same values; no copy). Computed in float32: at the fixed point d[v] <= fl(d[u] + fl(w)) on
    every edge, so d <= D (1 + 2^-24)^(k+1) for a voxel whose exact shortest path has length D
    and k <= D steps (see :func:`geodesic_distance`)."""
    shape = free.shape
    d = np.full(tuple(n + 2 for n in shape), np.inf, dtype=np.float32)
    src = sources & free
    d[1:-1, 1:-1, 1:-1][src] = 0.0
    boxes = [_slice_boxes(free, a) for a in range(3)]
    free_t = [np.moveaxis(free, 0, 0), np.moveaxis(free, 1, 0)]
    free_t.append(np.ascontiguousarray(np.moveaxis(free, 2, 0)))
    ver = [src.any(axis=tuple(b for b in range(3) if b != a)).astype(np.int64) for a in range(3)]
    seen = {(a, st): np.zeros(shape[a], np.int64) for a in range(3) for st in (1, -1)}
    # slices across the last axis are strided: z is swept in a z-first copy (one buffer)
    zfirst = np.empty((d.shape[2], d.shape[0], d.shape[1]), dtype=d.dtype)
    # Bellman-Ford: after r rounds every voxel whose shortest path has at most r edges is exact
    for _ in range(int(free.sum()) + 1):
        changed = False
        for ax in (2, 0, 1):
            if ax == 2:
                np.copyto(zfirst, np.moveaxis(d, 2, 0))
            dt = zfirst if ax == 2 else np.moveaxis(d, ax, 0)
            for st in (1, -1):
                changed |= _relax_sweep(dt, free_t[ax], boxes[ax], ax, st, ver, seen)
            if ax == 2:
                np.copyto(d, np.moveaxis(zfirst, 0, 2))
        if not changed:
            del zfirst, free_t
            return d if padded else np.array(d[1:-1, 1:-1, 1:-1])
    raise RuntimeError("geodesic sweeps did not converge")  # pragma: no cover (Bellman-Ford)


def geodesic_distance(
    sources: np.ndarray, free: np.ndarray, voxel_size: float, limit: float
) -> np.ndarray:
    """Discrete obstacle-avoiding distance (metres) from ``sources`` through ``free`` voxels.

    sources, free : (nx, ny, nz) bool; sources outside ``free`` are ignored.
    limit : metres; the computation is cropped to the sources' bounds grown by ``limit``, and
        voxels beyond the crop get ``inf`` (a path leaving the crop is longer than ``limit``).
    Returns (nx, ny, nz) float32, ``inf`` where unreachable. Where the exact shortest
    26-neighbour path length D is at most ``limit`` the value lies in [D (1 − 2ρ), D]: the
    float32 sweeps give at most D (1 + 2^-24)^(k+1) (k <= D/s steps), which is divided by 1 + ρ
    (in float32: two more roundings, well inside the margin),
    ρ = exp((2 (limit/s + 1) + 3) 2^-23) − 1 (1.3e-5 at limit/s = 54). So a threshold test
    ``value <= t`` keeps every voxel with D <= t: the same set as the exact distance, plus at
    most the voxels with t < D <= t (1 + 2ρ) (within 30 µm of a 1 m budget).
    """
    out = np.full(free.shape, np.inf, dtype=np.float32)
    src = sources & free
    if not src.any():
        return out
    sl = bounding_slices(src, int(np.ceil(limit / voxel_size)) + 1)
    # float32 product: two more roundings (of the factor and of the product), inside ρ's margin
    np.multiply(_path_lengths(src[sl], free[sl]), _geodesic_scale(voxel_size, limit), out=out[sl])
    out[src] = 0.0
    return out


def _geodesic_scale(voxel_size: float, limit: float) -> np.float32:
    """float32 factor turning the sweeps' voxel-unit lengths into the rounded-down metres of
    :func:`geodesic_distance` (its ρ)."""
    rho = float(np.expm1((2.0 * (limit / voxel_size + 1.0) + 3.0) * 2.0 * _U32))
    return np.float32(voxel_size / (1.0 + rho))


def geodesic_within(
    sources: np.ndarray, free: np.ndarray, voxel_size: float, limit: float, thresholds
) -> list[np.ndarray]:
    """``[geodesic_distance(sources, free, voxel_size, limit) <= t for t in thresholds]``:
    (nx, ny, nz) bool each, the same sets, without a full-grid float array (the distances
    exist on the crop only, in the sweeps' own working array)."""
    masks = [np.zeros(free.shape, dtype=bool) for _ in thresholds]
    src = sources & free
    if not src.any():
        return masks
    sl = bounding_slices(src, int(np.ceil(limit / voxel_size)) + 1)
    d = _path_lengths(src[sl], free[sl], padded=True)
    g = d[1:-1, 1:-1, 1:-1]
    np.multiply(g, _geodesic_scale(voxel_size, limit), out=g)
    g[src[sl]] = 0.0
    for m, t in zip(masks, thresholds, strict=True):
        np.less_equal(g, t, out=m[sl])
    return masks


#: Voxels per x-slab of the distance transforms' float work (16 MiB of float64).
_SLAB_VOXELS = 1 << 21


def _slabs(shape) -> list[slice]:
    """x-slabs of a grid of ``shape`` holding about :data:`_SLAB_VOXELS` voxels each."""
    step = max(1, _SLAB_VOXELS // max(1, int(np.prod(shape[1:]))))
    return [slice(x, min(x + step, shape[0])) for x in range(0, shape[0], step)]


def _edt_slabs(sources: np.ndarray, voxel_size: float):
    """Yield ``(x-slab, distances)``: the Euclidean distance transform (metres) to the nearest
    ``sources`` voxel, slab by slab, with the same values, bit for bit, as
    ``ndimage.distance_transform_edt(~sources, sampling=voxel_size)`` (same feature
    transform, same float operations in the same order) but only one slab of floats alive."""
    ft = ndimage.distance_transform_edt(
        ~sources, sampling=voxel_size, return_distances=False, return_indices=True
    )
    nd = sources.ndim
    for xs in _slabs(sources.shape):
        shape = (xs.stop - xs.start,) + sources.shape[1:]
        out = np.empty(shape)
        tmp = np.empty(shape)
        for a in range(nd):
            ar = np.arange(sources.shape[a], dtype=ft.dtype)[xs if a == 0 else slice(None)]
            rs = [1] * nd
            rs[a] = len(ar)
            k = np.subtract(ft[a][xs], ar.reshape(rs))
            dst = out if a == 0 else tmp
            np.multiply(k, voxel_size, out=dst)  # exact int -> float, one rounding (as scipy)
            np.multiply(dst, dst, out=dst)
            if a:
                np.add(out, tmp, out=out)
        yield xs, np.sqrt(out, out=out)


def _edt(sources: np.ndarray, voxel_size: float, out: np.ndarray | None = None) -> np.ndarray:
    """Euclidean distance transform (metres) to the nearest ``sources`` voxel: the values of
    :func:`_edt_slabs` (scipy's, bit for bit) in one array. ``out`` : optional float64 array
    (or view) of the same shape to fill."""
    if out is None:
        out = np.empty(sources.shape)
    for xs, v in _edt_slabs(sources, voxel_size):
        out[xs] = v
    return out


#: Relative amount by which ``euclidean_distance(..., lower_bound=True)`` may lie below the
#: exact value (far above the few-ulp differences between ways of summing the squares).
LOWER_BOUND_SLACK = 1e-12
_MAX_COLUMN_GROUPS = 8


def _interval_slabs(sources: np.ndarray, voxel_size: float):
    """Yield ``(x-slab, distances)`` of a lower bound (within :data:`LOWER_BOUND_SLACK`) of the
    distance transform of ``sources`` when every voxel column of ``sources`` is one z-interval
    and the columns take at most a few distinct intervals; None (nothing to iterate) otherwise.

    For a group of columns C sharing the interval [lo, hi] (a prism C × [lo, hi]) the squared
    distance between voxel centres separates: |p − c|² (2-D, exact integers from scipy's
    feature transform of C) + dist(k, [lo, hi])²; the transform is the minimum over groups.
    """
    nz = sources.shape[2]
    has = sources.any(axis=2)
    lo = np.argmax(sources, axis=2)
    hi = nz - 1 - np.argmax(sources[:, :, ::-1], axis=2)
    count = sources.sum(axis=2)
    if not np.array_equal(count[has], (hi - lo + 1)[has]):
        return None  # some column is not one interval
    pairs = np.unique(np.stack([lo[has], hi[has]], axis=1), axis=0)
    if len(pairs) > _MAX_COLUMN_GROUPS:
        return None
    k = np.arange(nz, dtype=np.int32)
    ij = np.indices(has.shape, dtype=np.int32)
    groups = []  # (horizontal squared distances (nx, ny), vertical ones (nz,)), in voxels²
    for a, b in pairs:
        cols = has & (lo == a) & (hi == b)
        ft = ndimage.distance_transform_edt(~cols, return_distances=False, return_indices=True)
        dz = np.maximum(np.maximum(a - k, k - b), 0).astype(np.int32)
        groups.append(((ft[0] - ij[0]) ** 2 + (ft[1] - ij[1]) ** 2, dz * dz))

    def gen():
        for xs in _slabs(sources.shape):
            d2 = g2 = None
            for n, (h2, v2) in enumerate(groups):
                t = np.empty((xs.stop - xs.start,) + sources.shape[1:], dtype=np.int32)
                np.add(h2[xs, :, None], v2[None, None, :], out=t)  # exact
                if n == 0:
                    d2 = t
                else:
                    g2 = t
                    np.minimum(d2, g2, out=d2)
            out = np.sqrt(d2, dtype=float)
            out *= voxel_size * (1.0 - LOWER_BOUND_SLACK)
            yield xs, out

    return gen()


def _column_interval_edt(sources: np.ndarray, voxel_size: float, out: np.ndarray) -> bool:
    """Fill ``out`` with the values of :func:`_interval_slabs` and return True, or return
    False (``out`` untouched) when the sources are not a few column-interval groups."""
    slabs = _interval_slabs(sources, voxel_size)
    if slabs is None:
        return False
    for xs, v in slabs:
        out[xs] = v
    return True


def _distance_slabs(sources: np.ndarray, voxel_size: float, limit, lower_bound: bool):
    """``(crop slices, iterator of (x-slab of the crop, distances))`` of
    :func:`euclidean_distance` (same arguments, same values); None without sources."""
    if not sources.any():
        return None
    sl = (
        tuple(slice(0, n) for n in sources.shape)
        if limit is None
        else bounding_slices(sources, int(np.ceil(limit / voxel_size)) + 1)
    )
    crop = np.ascontiguousarray(sources[sl])
    slabs = _interval_slabs(crop, voxel_size) if lower_bound and crop.ndim == 3 else None
    return sl, (slabs if slabs is not None else _edt_slabs(crop, voxel_size))


def euclidean_distance(
    sources: np.ndarray,
    voxel_size: float,
    limit: float | None = None,
    *,
    lower_bound: bool = False,
) -> np.ndarray:
    """Straight distance (metres) between voxel centres to the nearest source voxel; (nx, ny, nz)
    float, ``inf`` everywhere if there is no source.

    limit : metres; when given, the transform is cropped to the sources' bounds grown by
        ``limit``: values up to ``limit`` are exact, voxels beyond the crop (farther than
        ``limit`` from every source) get ``inf``.
    lower_bound : allow values up to :data:`LOWER_BOUND_SLACK` (relative) below the exact ones,
        so that sources made of vertical intervals (standing and leaning volumes) are
        transformed by 2-D transforms (:func:`_interval_slabs`); a test ``value <= t``
        then keeps every voxel the exact value keeps. Otherwise the values are scipy's, bit
        for bit.
    """
    out = np.full(sources.shape, np.inf)
    got = _distance_slabs(sources, voxel_size, limit, lower_bound)
    if got is not None:
        sl, slabs = got
        view = out[sl]
        for xs, v in slabs:
            view[xs] = v
    return out


def euclidean_within(
    sources: np.ndarray,
    voxel_size: float,
    thresholds,
    limit: float | None = None,
    *,
    lower_bound: bool = False,
) -> list[np.ndarray]:
    """``[euclidean_distance(sources, voxel_size, limit, lower_bound=...) <= t for t in
    thresholds]``: (nx, ny, nz) bool each, the same sets, computed slab by slab (no full-grid
    float array)."""
    masks = [np.zeros(sources.shape, dtype=bool) for _ in thresholds]
    got = _distance_slabs(sources, voxel_size, limit, lower_bound)
    if got is not None:
        sl, slabs = got
        for xs, v in slabs:
            for m, t in zip(masks, thresholds, strict=True):
                np.less_equal(v, t, out=m[sl][xs])
    return masks


def euclidean_slabs(sources: np.ndarray, voxel_size: float):
    """Yield ``(x-slab, distances)``: ``euclidean_distance(sources, voxel_size)`` (scipy's
    values, bit for bit) slab by slab along x, with one slab of floats alive at a time."""
    if not sources.any():
        yield slice(0, sources.shape[0]), np.full(sources.shape, np.inf)
        return
    yield from _edt_slabs(sources, voxel_size)


def reach_limit(reach: float, voxel_size: float) -> float:
    """Largest straight distance (metres) between voxel centres that :func:`within` accepts
    for ``reach``: the reach plus the two voxels' half-diagonals."""
    diag = np.sqrt(3.0) * voxel_size
    return reach + diag + 1e-9


def geodesic_budget(reach: float, voxel_size: float) -> float:
    """Largest discrete path length (metres) that :func:`within` accepts for ``reach``."""
    return CHAMFER_STRETCH * (reach + 3.0 * np.sqrt(3.0) * voxel_size) + 1e-9


def path_domain_radius(reach: float, voxel_size: float) -> float:
    """Straight distance (metres) from the sources beyond which no voxel lies on a path that
    :func:`within` can accept for ``reach`` or less: a path of length ℓ <= B (the budget) from
    a source a through w to v with straight distance e(v) <= R = reach + √3·s has
    ℓ >= |w − a| + |w − v| >= e(w) + (e(w) − e(v)), so e(w) <= (B + R) / 2. The geodesic may
    be computed on the free voxels within this distance only: its values at every voxel that
    :func:`within` accepts are unchanged."""
    return 0.5 * (geodesic_budget(reach, voxel_size) + reach + np.sqrt(3.0) * voxel_size) + 1e-9


def within(geodesic: np.ndarray, euclid: np.ndarray, reach: float, voxel_size: float) -> np.ndarray:
    """(nx, ny, nz) bool: voxels some point of which may lie within ``reach`` (metres) of some
    point of a source voxel along a path that avoids the (conservatively voxelised) obstacles.

    Tests: straight distance between centres ≤ reach + √3·s (the two voxels' half-diagonals),
    and discrete geodesic ≤ CHAMFER_STRETCH · (reach + 3√3·s): √3·s for the two half-diagonals
    and 2√3·s for the detour around one edge of an obstacle that the conservative voxelisation
    inflated by up to one voxel diagonal (reaching over one fence or table edge). Several bends in sequence may need more: that case is not proven
    conservative (recorded in the assumptions).
    """
    return (euclid <= reach_limit(reach, voxel_size)) & (
        geodesic <= geodesic_budget(reach, voxel_size)
    )
