"""What the scenario generator needs from an assessment, as plain arrays.

Everything is in the cell frame (metres). :func:`context_from_layout` builds a
:class:`ScenarioContext` from a loaded layout (duck-typed on ``cara.layout``'s model: it reads
``layout.tasks``, ``layout.robots``, ``layout.objects``, ``layout.human_access`` and
``layout.cell``), the robot's reach grid and the hazard zones.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from cara.errors import ScenarioError
from cara.geometry.grid import VoxelGrid
from cara.layout.schema import rpy_matrix
from cara.layout.select import select_task

__all__ = [
    "ScenarioContext",
    "ZoneInfo",
    "context_from_layout",
    "DEFAULT_BASE_KEEPOUT_M",
    "DEFAULT_STATURE_RANGE",
]

#: Radius (metres) of the fallback start keep-out sphere around the robot base (cara default),
#: used by :func:`context_from_layout` only when no ``keepout=`` is given. It does not cover the
#: arm (about 10 % of static3 validation starts of the bundled UR5 and Fetch layouts touch the
#: arm with it alone), so ``cara scenarios`` passes the home-pose capsules of the layout env
#: instead (``SafeReachEnv.from_layout(...).home_keepout()``); do the same for files an env uses.
DEFAULT_BASE_KEEPOUT_M = 0.30

#: Statures (metres, shoes included) when the layout gives no population: P5 female 1.505 m
#: and P95 male 1.855 m (Pheasant, British adults 19-65) plus 0.025 m for shoes.
DEFAULT_STATURE_RANGE = (1.530, 1.880)


@dataclass(frozen=True)
class ZoneInfo:
    """A hazard zone as the generator uses it.

    id : str; type : str (``impact`` | ``crushing`` ...); body_regions : tuple of str.
    lower, upper : (3,) float, metres, cell frame -- bounds of the zone.
    points : (n, 3) float, metres -- voxel centres of the zone (n >= 1).
    """

    id: str
    type: str
    body_regions: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    points: np.ndarray


@dataclass(frozen=True)
class ScenarioContext:
    """The inputs of scenario generation for one robot and one task (cell frame, metres).

    robot_id, task_id : str; layout_sha256 : str (hex, '' if unknown).
    robot_base : (3,) float -- the robot base origin.
    reach : VoxelGrid -- where the robot can be (conservative reach volume).
    task_lower, task_upper : (3,) float -- the task region box (axis-aligned).
    table_center, table_half_size : (3,) float -- the work table's axis-aligned box (a rotated
        table is replaced by its bounding box: over-approximated).
    areas : tuple of (m, 2) float arrays -- floor polygons where people stand or walk.
    area_ids : tuple of str.
    zones : tuple of :class:`ZoneInfo`.
    keepout_segments : (J, 2, 3) float, keepout_radii : (J,) float -- capsules (a sphere is a
        capsule with equal ends) around the robot's start configuration that obstacles must not
        touch.
    stature_range : (2,) float, metres -- smallest and tallest person (shoes included), from
        the layout's population (default P5 female 1.505 m to P95 male 1.855 m, + 0.025 shoes).
    winnability : None, or ``check(goals (B, 3), centers (B, K, 3), halves (B, K, 3), static
        (B, K) bool) -> (B,) bool`` (with a ``description`` str attribute): whether a
        contact-free arm configuration with the TCP at the goal exists among the static boxes.
        The env gives it (:meth:`cara.envs.SafeReachEnv.winnability_check`); with it,
        :func:`cara.scenarios.generate` redraws every scenario that fails (counts in the
        set's ``winnability``). None: not checked (the header says so).
    """

    robot_id: str
    task_id: str
    layout_sha256: str
    robot_base: np.ndarray
    reach: VoxelGrid
    task_lower: np.ndarray
    task_upper: np.ndarray
    table_center: np.ndarray
    table_half_size: np.ndarray
    areas: tuple[np.ndarray, ...]
    area_ids: tuple[str, ...]
    zones: tuple[ZoneInfo, ...]
    keepout_segments: np.ndarray
    keepout_radii: np.ndarray
    stature_range: np.ndarray | tuple[float, float] = DEFAULT_STATURE_RANGE
    winnability: Callable | None = None

    def __post_init__(self) -> None:
        for name in (
            "robot_base",
            "task_lower",
            "task_upper",
            "table_center",
            "table_half_size",
            "keepout_segments",
            "keepout_radii",
            "stature_range",
        ):
            a = np.array(getattr(self, name), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, name, a)
        if self.keepout_segments.shape != (len(self.keepout_radii), 2, 3):
            raise ValueError("keepout_segments must be (J, 2, 3) with J = len(keepout_radii)")
        if np.any(self.task_upper <= self.task_lower):
            raise ScenarioError(
                "task region box is empty",
                key_path=f"tasks[{self.task_id}].region.box",
                found=f"lower {self.task_lower.tolist()}, upper {self.task_upper.tolist()}",
                expected="positive size",
            )

    @property
    def table_top(self) -> float:
        """Height of the table top, metres."""
        return float(self.table_center[2] + self.table_half_size[2])


def _box_aabb(box) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half size of the axis-aligned bounding box of a layout ``box`` block."""
    size = np.asarray(box.size, dtype=float)
    center = np.asarray(box.xyz, dtype=float)
    rpy = getattr(box, "rpy", None)
    half = size / 2
    if rpy is not None and np.any(np.asarray(rpy, dtype=float) != 0):
        half = np.abs(rpy_matrix(rpy)) @ half
    return center, half


def _zone_info(zone) -> ZoneInfo:
    grid = getattr(zone, "grid", None)
    if grid is not None and grid.count > 0:
        points = grid.spec.centers(grid.occupancy)
        lo = points.min(axis=0) - grid.spec.voxel_size / 2
        hi = points.max(axis=0) + grid.spec.voxel_size / 2
    else:
        bounds = np.asarray(zone.bounds, dtype=float)
        lo, hi = bounds[0], bounds[1]
        points = ((lo + hi) / 2)[None]
    return ZoneInfo(
        id=str(zone.id),
        type=str(getattr(zone, "type", "impact")),
        body_regions=tuple(getattr(zone, "body_regions", ()) or ()),
        lower=np.asarray(lo, dtype=float),
        upper=np.asarray(hi, dtype=float),
        points=np.asarray(points, dtype=float),
    )


def context_from_layout(
    loaded_layout,
    reach_grid: VoxelGrid,
    zones: Sequence = (),
    *,
    robot: str | None = None,
    task: str | None = None,
    keepout: tuple[np.ndarray, np.ndarray] | None = None,
) -> ScenarioContext:
    """Build the context for one task of a loaded layout.

    loaded_layout : ``cara.layout.LoadedLayout`` (or anything with ``.layout`` and ``.sha256``;
        a bare layout model works too).
    reach_grid : VoxelGrid -- the robot's reach (``ReachVolume.grid``).
    zones : hazard zones (``cara.hazards.HazardZone``-like: ``id``, ``type``, ``body_regions``,
        ``bounds``, ``grid``) of this robot.
    robot, task : ids, chosen by :func:`cara.layout.select.select_task`: ``task`` defaults to
        the only task (of ``robot`` when given; LayoutError if several), ``robot`` to the task's
        robot.
    keepout : ``(segments (J, 2, 3), radii (J,))``, cell frame, metres -- capsules around the
        robot's start configuration that no obstacle may touch. ``cara scenarios`` passes the
        layout env's :meth:`cara.envs.SafeReachEnv.home_keepout` (one capsule per robot and
        tool collision geom in the home pose, grown by ``KEEPOUT_MARGIN_M``). Default (None): a
        sphere of :data:`DEFAULT_BASE_KEEPOUT_M` at the robot base only -- obstacles may then
        start on the arm.
    """
    layout = getattr(loaded_layout, "layout", loaded_layout)
    file = getattr(loaded_layout, "path", None)
    sha = str(getattr(loaded_layout, "sha256", "") or "")
    ti, task_obj, _ri, robot_obj = select_task(loaded_layout, robot, task, file)
    robot_id = str(robot_obj.id)
    base = np.asarray(robot_obj.base.xyz, dtype=float)
    region = getattr(task_obj, "region", None)
    box = getattr(region, "box", None)
    if box is None:
        raise ScenarioError(
            "the task has no region box",
            file=file,
            key_path=f"tasks[{ti}].region",
            found="no box",
            expected="region: {box: {size, xyz}}",
        )
    t_center, t_half = _box_aabb(box)

    tables = [o for o in (getattr(layout, "objects", None) or []) if o.kind == "table" and o.box]
    if not tables:
        raise ScenarioError(
            "no table: obstacles are placed on a table",
            file=file,
            key_path="objects",
            found="no object of kind table with a box",
            expected="a table under the task region",
        )
    boxes = [_box_aabb(o.box) for o in tables]
    # The table under the task region's centre, else the nearest one (in x, y).
    gaps = [np.linalg.norm(np.maximum(np.abs(t_center[:2] - c[:2]) - h[:2], 0)) for c, h in boxes]
    table_center, table_half = boxes[int(np.argmin(gaps))]

    areas, area_ids = _areas(layout)
    if keepout is None:
        seg = np.repeat(base[None, None], 2, axis=1)
        rad = np.array([DEFAULT_BASE_KEEPOUT_M])
    else:
        seg = np.asarray(keepout[0], dtype=float).reshape(-1, 2, 3)
        rad = np.asarray(keepout[1], dtype=float).reshape(-1)
    if reach_grid.count == 0:
        raise ScenarioError(
            "the reach grid is empty",
            file=file,
            key_path=f"robots[{robot_id}]",
            found="0 voxels",
            expected="a non-empty reach volume",
        )
    stature = DEFAULT_STATURE_RANGE
    pop = getattr(getattr(layout, "human_access", None), "population", None)
    if pop is not None:
        extra = float(getattr(pop, "shoes", 0.0) or 0.0) + float(getattr(pop, "helmet", 0.0) or 0.0)
        stature = np.asarray(pop.stature, dtype=float) + extra
    return ScenarioContext(
        robot_id=robot_id,
        task_id=str(task_obj.id),
        layout_sha256=sha,
        robot_base=base,
        reach=reach_grid,
        task_lower=t_center - t_half,
        task_upper=t_center + t_half,
        table_center=table_center,
        table_half_size=table_half,
        areas=areas,
        area_ids=area_ids,
        zones=tuple(_zone_info(z) for z in zones),
        keepout_segments=seg,
        keepout_radii=rad,
        stature_range=stature,
    )


def _areas(layout) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    access = getattr(layout, "human_access", None)
    areas = list(getattr(access, "areas", None) or []) if access is not None else []
    if areas:
        return (
            tuple(np.asarray(a.polygon, dtype=float) for a in areas),
            tuple(str(a.id) for a in areas),
        )
    # No areas: the cell floor minus the footprints of objects (as the layout format says).
    import shapely

    floor = shapely.Polygon(np.asarray(layout.cell.floor, dtype=float))
    for obj in getattr(layout, "objects", None) or []:
        if getattr(obj, "box", None) is None:
            continue
        c, h = _box_aabb(obj.box)
        floor = floor.difference(shapely.box(c[0] - h[0], c[1] - h[1], c[0] + h[0], c[1] + h[1]))
    polys = [floor] if floor.geom_type == "Polygon" else list(getattr(floor, "geoms", []))
    polys = [p for p in polys if p.area > 0]
    return (
        tuple(np.asarray(p.exterior.coords, dtype=float)[:-1] for p in polys),
        tuple(f"floor_{i}" for i in range(len(polys))),
    )
