"""Obstacle-avoiding (geodesic) distances on a voxel grid, with conservative bounds.

Distances are lengths of 26-connected voxel paths through free voxels (scikit-image's
``MCP_Geometric``: steps of 1, √2 and √3 voxels). Such a path is never shorter than the true
shortest path, and at most :data:`CHAMFER_STRETCH` times longer than a straight segment, so a
set "discrete distance ≤ CHAMFER_STRETCH · (budget + margin)" contains every voxel whose true
obstacle-avoiding distance is at most ``budget`` (for the margin see :func:`within`).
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


def geodesic_distance(
    sources: np.ndarray, free: np.ndarray, voxel_size: float, limit: float
) -> np.ndarray:
    """Discrete obstacle-avoiding distance (metres) from ``sources`` through ``free`` voxels.

    sources, free : (nx, ny, nz) bool; sources outside ``free`` are ignored.
    limit : metres; the computation is cropped to the sources' bounds grown by ``limit``, and
        voxels beyond the crop get ``inf``.
    Returns (nx, ny, nz) float, ``inf`` where unreachable.
    """
    from skimage.graph import MCP_Geometric

    out = np.full(free.shape, np.inf)
    src = sources & free
    if not src.any():
        return out
    # paths leave the source set through its surface: start only there (MCP loops over starts)
    surface = src & ~ndimage.binary_erosion(src, structure=np.ones((3, 3, 3), bool), border_value=1)
    idx = np.argwhere(surface)
    pad = int(np.ceil(limit / voxel_size)) + 1
    lo = np.maximum(idx.min(axis=0) - pad, 0)
    hi = np.minimum(idx.max(axis=0) + pad + 1, free.shape)
    sl = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
    cost = np.where(free[sl], 1.0, np.inf)
    mcp = MCP_Geometric(cost, fully_connected=True)
    costs, _ = mcp.find_costs(idx - lo)
    out[sl] = costs * voxel_size
    out[src] = 0.0
    return out


def euclidean_distance(sources: np.ndarray, voxel_size: float) -> np.ndarray:
    """Straight distance (metres) between voxel centres to the nearest source voxel; (nx, ny, nz)
    float, ``inf`` everywhere if there is no source."""
    if not sources.any():
        return np.full(sources.shape, np.inf)
    return ndimage.distance_transform_edt(~sources, sampling=voxel_size)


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
