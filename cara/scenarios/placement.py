"""Vectorised geometric sampling for scenarios: goals, obstacle placement, floor areas.

All positions are cell frame, metres. Every function takes an explicit
``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cara.errors import ScenarioError
from cara.scenarios.context import ScenarioContext

__all__ = [
    "GoalCells",
    "goal_cells",
    "sample_goals",
    "goal_grid",
    "uniform_sphere",
    "box_point_distance",
    "segment_point_distance",
    "outside_capsules",
    "capsules_enclosing_boxes",
    "AreaSampler",
]


@dataclass(frozen=True)
class GoalCells:
    """The reachable part of the task region as boxes: (reach voxel ∩ task box).

    lower, upper : (N, 3) float, metres; weight : (N,) float -- volume of each box (m³).
    """

    lower: np.ndarray
    upper: np.ndarray
    weight: np.ndarray


def goal_cells(ctx: ScenarioContext) -> GoalCells:
    """The occupied reach voxels that meet the task box, clipped to it."""
    spec = ctx.reach.spec
    s = spec.voxel_size
    lo_i = np.clip(np.floor((ctx.task_lower - spec.origin_array) / s).astype(int), 0, spec.shape)
    hi_i = np.clip(np.ceil((ctx.task_upper - spec.origin_array) / s).astype(int), 0, spec.shape)
    sub = ctx.reach.occupancy[lo_i[0] : hi_i[0], lo_i[1] : hi_i[1], lo_i[2] : hi_i[2]]
    idx = np.argwhere(sub) + lo_i
    v_lo = spec.origin_array + s * idx
    lower = np.maximum(v_lo, ctx.task_lower)
    upper = np.minimum(v_lo + s, ctx.task_upper)
    weight = np.prod(np.maximum(upper - lower, 0.0), axis=1)
    keep = weight > 0
    if not keep.any():
        raise ScenarioError(
            "the task region lies outside the robot's reach",
            key_path=f"tasks[{ctx.task_id}].region.box",
            found=f"box {ctx.task_lower.tolist()} .. {ctx.task_upper.tolist()}",
            expected=f"a box that meets the reach of robot {ctx.robot_id!r}",
        )
    return GoalCells(lower[keep], upper[keep], weight[keep])


def sample_goals(rng: np.random.Generator, cells: GoalCells, n: int) -> np.ndarray:
    """(n, 3) goals uniform over the union of ``cells`` (each inside its reach voxel)."""
    i = rng.choice(len(cells.weight), size=n, p=cells.weight / cells.weight.sum())
    lo, hi = cells.lower[i], cells.upper[i]
    # Stay strictly inside the voxel so that floor((p - origin) / s) finds it.
    eps = 1e-9
    return lo + eps + rng.random((n, 3)) * np.maximum(hi - lo - 2 * eps, 0.0)


def goal_grid(ctx: ScenarioContext, spacing: float) -> np.ndarray:
    """(G, 3) goals on a grid of pitch ``spacing`` (metres) over the task box, inside the reach.

    The grid is centred in the task box: along each axis ``n = floor(size / spacing) + 1``
    points, symmetric about the box centre. Points are in C order (x slowest).
    """
    size = ctx.task_upper - ctx.task_lower
    center = (ctx.task_upper + ctx.task_lower) / 2
    counts = np.floor(size / spacing + 1e-9).astype(int) + 1
    axes = [center[a] + spacing * (np.arange(counts[a]) - (counts[a] - 1) / 2) for a in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    # Points on the box faces: keep them inside despite rounding (moves them by < 1e-15 m).
    pts = np.clip(pts, ctx.task_lower, ctx.task_upper)
    pts = pts[ctx.reach.contains_points(pts)]
    if len(pts) == 0:
        raise ScenarioError(
            "no validation goal: the task grid misses the robot's reach",
            key_path=f"tasks[{ctx.task_id}].region.box",
            found=f"{int(np.prod(counts))} grid points, none reachable",
            expected=f"a task box that meets the reach of robot {ctx.robot_id!r}",
        )
    return pts


def uniform_sphere(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Unit vectors uniform on the sphere, ``shape + (3,)``."""
    v = rng.standard_normal(shape + (3,))
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def box_point_distance(center: np.ndarray, half: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Euclidean distance from ``point`` to axis-aligned boxes (0 inside); broadcasts on (..., 3)."""
    d = np.maximum(np.abs(point - center) - half, 0.0)
    return np.linalg.norm(d, axis=-1)


def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` (..., 3) to segments a-b (3,); a == b is a point."""
    ab = b - a
    denom = float(ab @ ab)
    if denom <= 0:
        return np.linalg.norm(p - a, axis=-1)
    t = np.clip(((p - a) @ ab) / denom, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def outside_capsules(
    points: np.ndarray, radius: np.ndarray, segments: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """Whether spheres (centres ``points`` (..., 3), radii ``radius`` (...)) clear every capsule
    (``segments`` (J, 2, 3), ``radii`` (J,)): (...) bool, all capsules at once (metres)."""
    seg = np.asarray(segments, dtype=float).reshape(-1, 2, 3)
    a, ab = seg[:, 0], seg[:, 1] - seg[:, 0]  # (J, 3)
    denom = (ab * ab).sum(axis=-1)  # (J,)
    rel = np.asarray(points, dtype=float)[..., None, :] - a  # (..., J, 3)
    t = np.clip((rel * ab).sum(axis=-1) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    t = np.where(denom > 0, t, 0.0)
    gap = np.linalg.norm(rel - t[..., None] * ab, axis=-1)  # (..., J)
    return np.all(gap > np.asarray(radii, dtype=float) + np.asarray(radius)[..., None], axis=-1)


def capsules_enclosing_boxes(
    centers: np.ndarray, rotations: np.ndarray, halves: np.ndarray, margin: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Capsules that each enclose one oriented box, grown by ``margin`` (metres).

    centers : (J, 3) box centres; rotations : (J, 3, 3) box axes as columns; halves : (J, 3)
    half sizes along those axes. The capsule's segment runs along the box's longest axis
    through its centre (length 2 x that half size) and its radius is the half diagonal of the
    cross-section, so every point of the box lies within the capsule (a conservative keep-out).
    Returns ``(segments (J, 2, 3), radii (J,))``.
    """
    c = np.asarray(centers, dtype=float).reshape(-1, 3)
    r = np.asarray(rotations, dtype=float).reshape(-1, 3, 3)
    h = np.abs(np.asarray(halves, dtype=float).reshape(-1, 3))
    j = np.arange(len(c))
    axis = np.argmax(h, axis=1)
    along = r[j, :, axis] * h[j, axis][:, None]
    hh = h.copy()
    hh[j, axis] = 0.0
    radii = np.linalg.norm(hh, axis=1) + float(margin)
    return np.stack([c - along, c + along], axis=1), radii


class AreaSampler:
    """Uniform points in, and nearest points of, the union of floor polygons (metres).

    Built once per generation from the context's access areas (shapely constrained Delaunay
    triangulation; exact uniform sampling by triangle area).
    """

    def __init__(self, polygons: tuple[np.ndarray, ...]) -> None:
        import shapely

        if not polygons:
            raise ScenarioError(
                "no access area for the person",
                key_path="human_access.areas",
                found="none",
                expected="at least one floor polygon",
            )
        geoms = [shapely.Polygon(p) for p in polygons]
        self._union = shapely.make_valid(shapely.union_all(geoms))
        tris = shapely.get_parts(shapely.constrained_delaunay_triangles(self._union))
        coords = np.array([np.asarray(t.exterior.coords)[:3] for t in tris], dtype=float)
        e1, e2 = coords[:, 1] - coords[:, 0], coords[:, 2] - coords[:, 0]
        area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        keep = area > 0
        if not keep.any():
            raise ScenarioError(
                "the access areas have no area",
                key_path="human_access.areas",
                found="degenerate polygons",
                expected="polygons with positive area",
            )
        self._tris, self._p = coords[keep], area[keep] / area[keep].sum()

    def sample(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        """Uniform points in the areas, ``shape + (2,)``."""
        n = int(np.prod(shape))
        t = self._tris[rng.choice(len(self._p), size=n, p=self._p)]
        u = rng.random((n, 2))
        flip = u.sum(axis=1) > 1
        u[flip] = 1 - u[flip]
        pts = t[:, 0] + u[:, :1] * (t[:, 1] - t[:, 0]) + u[:, 1:] * (t[:, 2] - t[:, 0])
        return pts.reshape(shape + (2,))

    def nearest(self, xy: np.ndarray) -> np.ndarray:
        """(n, 2) the nearest point of the areas to each of ``xy`` (n, 2) (itself if inside)."""
        import shapely

        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if len(xy) == 0:
            return xy.copy()
        lines = shapely.shortest_line(self._union, shapely.points(xy))
        coords = shapely.get_coordinates(lines).reshape(-1, 2, 2)
        return coords[:, 0]
