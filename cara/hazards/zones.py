"""Hazard zones: where a robot's reach meets the human-accessible volume, typed and split into
connected parts.

- ``impact``: reach ∩ access (transient contact in free space).
- ``crushing``: the part of reach ∩ access where the robot can come closer to a fixed object
  than the ISO 13854 minimum gap of a body region present there (quasi-static clamping).
  Another robot's reach counts as such an object (clamping object ``robot:<id>``): where two
  robots' reaches overlap or come within a gap, a person can be clamped between them.

Each set is split into 26-connected components (``scipy.ndimage.label``); zone ids are
``<robot>-<type>-<n>``, n = 1, 2, ... by volume, largest first (ties: lowest voxel index first).
Distances are lower bounds (centre-to-centre distance minus the voxel diagonal), so a zone never
claims more clearance than there is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from cara.access.anthropometry import Anthropometry, load_anthropometry
from cara.access.geodesic import bounding_slices, euclidean_distance, euclidean_slabs
from cara.access.occupancy import fixed_objects_grid
from cara.access.volume import AccessVolume
from cara.body import BODY_REGIONS
from cara.errors import GeometryError
from cara.geometry.grid import GridSpec, VoxelGrid

__all__ = ["HazardZone", "hazard_zones", "HAZARD_TYPES"]

HAZARD_TYPES = ("impact", "crushing")
_CONN26 = np.ones((3, 3, 3), dtype=bool)


@dataclass(frozen=True, eq=False)
class HazardZone:
    """One connected hazard zone of one robot.

    id : ``<robot>-<type>-<n>`` (a valid zones.npz key).
    type : ``impact`` | ``crushing``.
    body_regions : ISO/TS 15066 region ids possible in the zone (for crushing: only those whose
        ISO 13854 gap exceeds the robot-object distance somewhere in the zone), in
        ``BODY_REGIONS`` order.
    areas : access-area ids whose accessible volume meets the zone.
    grid : VoxelGrid of the zone; volume_m3 ; bounds ``[[x, y, z] min, [x, y, z] max]`` (m).
    clamping_objects : object ids the robot can clamp against (crushing; () for impact).
    min_gap_m : lower bound of the robot-to-clamping-object distance in the zone (crushing;
        None for impact).
    nearest_approach_m : lower bound of the distance between the robot's reach and the
        standing volume of the zone's areas (0 when they overlap).
    height_range_m : (zmin, zmax) of the zone, metres.
    """

    id: str
    robot: str
    type: str
    body_regions: tuple[str, ...]
    areas: tuple[str, ...]
    grid: VoxelGrid
    volume_m3: float
    bounds: list[list[float]]
    clamping_objects: tuple[str, ...]
    min_gap_m: float | None
    nearest_approach_m: float
    height_range_m: tuple[float, float]

    def as_dict(self) -> dict:
        """JSON-able record (without the grid) for ``assessment.json``."""
        return {
            "id": self.id,
            "robot": self.robot,
            "type": self.type,
            "body_regions": list(self.body_regions),
            "areas": list(self.areas),
            "volume_m3": self.volume_m3,
            "bounds": self.bounds,
            "clamping_objects": list(self.clamping_objects),
            "min_gap_m": self.min_gap_m,
            "nearest_approach_m": self.nearest_approach_m,
            "height_range_m": list(self.height_range_m),
        }


def _components(mask: np.ndarray) -> list[np.ndarray]:
    """26-connected components of ``mask``, largest first, ties by lowest voxel index. Labelled
    on the mask's bounding box (a translation: same components, same C order of voxels)."""
    sl = bounding_slices(mask)
    if sl is None:
        return []
    labels, n = ndimage.label(mask[sl], structure=_CONN26)
    if n == 0:
        return []
    flat = labels.ravel()
    counts = np.bincount(flat, minlength=n + 1)[1:]
    first = np.zeros(n, dtype=np.int64)
    if len(np.unique(counts)) < n:  # ties: order them by their lowest voxel index
        nz = np.flatnonzero(flat)
        lab, at = np.unique(flat[nz], return_index=True)
        first[lab - 1] = nz[at]
    order = sorted(range(n), key=lambda i: (-counts[i], first[i]))
    out = []
    for i in order:
        comp = np.zeros(mask.shape, dtype=bool)
        comp[sl] = labels == (i + 1)
        out.append(comp)
    return out


@dataclass(frozen=True)
class _CropDistance:
    """A distance grid of ``shape`` stored on its crop: ``values`` on the index box ``box``,
    ``inf`` elsewhere (``box`` None: ``inf`` everywhere). Saves a full float64 grid per
    clamping object."""

    shape: tuple[int, ...]
    box: tuple[slice, ...] | None
    values: np.ndarray | None

    def full(self) -> np.ndarray:
        out = np.full(self.shape, np.inf)
        if self.box is not None:
            out[self.box] = self.values
        return out

    def below(self, mask: np.ndarray, t: float) -> np.ndarray:
        """Flat indices (C order, full grid) of the ``mask`` voxels with a value below ``t``."""
        small = np.int32 if np.prod(self.shape) < 2**31 else np.int64  # (half the memory)
        if self.box is None:
            return np.zeros(0, dtype=small)
        local = np.nonzero(mask[self.box] & (self.values < t))
        idx = tuple(a + b.start for a, b in zip(local, self.box, strict=True))
        return np.ravel_multi_index(idx, self.shape).astype(small)

    def at(self, flat: np.ndarray) -> np.ndarray:
        """Values at flat indices of the full grid (all inside the box: from :meth:`below`)."""
        idx = np.unravel_index(flat, self.shape)
        return self.values[tuple(a - b.start for a, b in zip(idx, self.box, strict=True))]

    def min_in(self, mask: np.ndarray) -> float:
        """Smallest value over the ``mask`` voxels (those outside the box are ``inf``)."""
        inner = self.values[mask[self.box]] if self.box is not None else np.zeros(0)
        return float(inner.min()) if len(inner) else np.inf


def _distance_lower_bound(
    target: np.ndarray, s: float, limit: float | None = None, where: np.ndarray | None = None
) -> np.ndarray:
    """(nx, ny, nz) float: lower bound of the distance from any point of each voxel to any point
    of the ``target`` voxels (centre distance − voxel diagonal, at least 0); inf if no target.

    limit : metres; when given, the transform is cropped to the targets' bounds grown by
        ``limit`` + one voxel diagonal (and to the bounds of ``where`` grown by as much, if
        given): bounds below ``limit`` are exact (at the ``where`` voxels), voxels outside the
        crop get ``inf``. A target within that distance of a ``where`` voxel lies in both grown
        boxes, so the crop holds it.
    """
    return _crop_lower_bound(target, s, limit, where).full()


def _crop_lower_bound(
    target: np.ndarray, s: float, limit: float | None = None, where: np.ndarray | None = None
) -> _CropDistance:
    """:func:`_distance_lower_bound` kept on its crop (the same values)."""
    diag = np.sqrt(3.0) * s
    if limit is None:
        box = tuple(slice(0, n) for n in target.shape)
        return _CropDistance(
            target.shape, box, np.maximum(euclidean_distance(target, s) - diag, 0.0)
        )
    pad = int(np.ceil((limit + diag) / s)) + 1
    box = bounding_slices(target, pad)
    if where is not None and box is not None:
        other = bounding_slices(where, pad)
        box = (
            None
            if other is None
            else tuple(
                slice(max(a.start, b.start), min(a.stop, b.stop))
                for a, b in zip(box, other, strict=True)
            )
        )
    if box is None or any(b.stop <= b.start for b in box) or not target[box].any():
        return _CropDistance(target.shape, None, None)
    values = np.maximum(euclidean_distance(np.ascontiguousarray(target[box]), s) - diag, 0.0)
    return _CropDistance(target.shape, box, values)


def _nearest_approach(standing: np.ndarray, reach: np.ndarray, s: float) -> float:
    """Lower bound (m) of the distance between the ``reach`` and ``standing`` voxels (0 when
    they overlap, inf when either is empty). Exact for the lower bound of
    :func:`_distance_lower_bound`: the transform is cropped to the bounds of both sets, which
    hold every target."""
    if not reach.any() or not standing.any():
        return float("inf")
    if (reach & standing).any():
        return 0.0
    sl = bounding_slices(reach | standing)
    # the same transform values, slab by slab: only the minimum over the reach is kept
    r = reach[sl]
    d = min(
        float(v[r[xs]].min()) if r[xs].any() else np.inf
        for xs, v in euclidean_slabs(np.ascontiguousarray(standing[sl]), s)
    )
    return float(max(d - np.sqrt(3.0) * s, 0.0))


def _check_grid(name: str, grid: VoxelGrid, spec: GridSpec) -> None:
    if grid.spec != spec:
        raise GeometryError(
            "grid does not match the assessment grid",
            key_path=name,
            found=str(grid.spec),
            expected=str(spec),
        )


def hazard_zones(
    layout,
    robot_ids,
    reaches: dict[str, VoxelGrid],
    access: AccessVolume,
    spec: GridSpec,
    fixed: dict[str, VoxelGrid] | None = None,
    *,
    anthropometry: Anthropometry | None = None,
) -> tuple[HazardZone, ...]:
    """Typed, connected hazard zones of every robot.

    layout : the layout (Layout, LoadedLayout or access Scene); used for the fixed objects when
        ``fixed`` is None.
    robot_ids : robot ids, in the order zones are listed.
    reaches : {robot id: VoxelGrid} conservative reach of each robot, on ``spec``.
    access : from :func:`cara.access.accessible_volume` on ``spec``.
    fixed : {object id: VoxelGrid} conservative object occupancy (default: voxelised from the
        layout by :func:`cara.access.fixed_objects_grid`).
    Returns the zones: per robot, impact zones then crushing zones, each by volume descending.
    """
    anthro = anthropometry or load_anthropometry()
    _check_grid("access.grid", access.grid, spec)
    if fixed is None:
        fixed = fixed_objects_grid(layout, spec)
    for oid, g in fixed.items():
        _check_grid(f"fixed[{oid}]", g, spec)
    s = spec.voxel_size
    gaps = anthro.min_gaps
    # only bounds below the largest gap matter (crushing tests d < gap; min_gap_m is taken over
    # zones where some d < gap): the transforms are cropped to that distance
    g_max = max(gaps.values())
    # ... and only at voxels of reach ∩ access (crushing ⊂ impact): crop to their bounds too
    where = np.zeros(spec.shape, dtype=bool)
    for g in reaches.values():
        if g.spec == spec:
            where |= g.occupancy
    where &= access.grid.occupancy
    obj_dist = {oid: _crop_lower_bound(g.occupancy, s, g_max, where) for oid, g in fixed.items()}
    del fixed  # (a full grid per object; the crops hold all that is used)
    # robot against robot: every other robot may be anywhere in its reach, so its reach is a
    # clamping object for this one (id ``robot:<other>``)
    robot_dist = {
        f"robot:{o}": _crop_lower_bound(reaches[o].occupancy, s, g_max, where)
        for o in robot_ids
        if len(robot_ids) > 1 and o in reaches and reaches[o].spec == spec
    }
    region_flat = {region: access.regions[region].occupancy.ravel() for region in BODY_REGIONS}
    z_lo = spec.origin[2] + s * np.arange(spec.shape[2])

    zones: list[HazardZone] = []
    for rid in robot_ids:
        if rid not in reaches:
            raise GeometryError(
                "no reach volume for robot",
                key_path=f"reaches[{rid}]",
                found="nothing",
                expected="one of " + ", ".join(sorted(reaches)),
            )
        reach = reaches[rid]
        _check_grid(f"reaches[{rid}]", reach, spec)
        r = reach.occupancy
        impact = r & access.grid.occupancy
        # crushing: per (object, region), voxels of reach where that region can be and the
        # object is nearer than the region's gap
        # (flat voxel indices, evaluated only where the object is nearer than the largest gap)
        crush_parts: dict[tuple[str, str], np.ndarray] = {}
        objects = obj_dist | {o: d for o, d in robot_dist.items() if o != f"robot:{rid}"}
        for oid, d in objects.items():
            near = d.below(impact, g_max)
            if not len(near):
                continue
            d_near = d.at(near)
            for region in BODY_REGIONS:
                m = near[region_flat[region][near] & (d_near < gaps[region])]
                if len(m):
                    crush_parts[(oid, region)] = m
        crushing = np.zeros(spec.shape, dtype=bool)
        for m in crush_parts.values():
            crushing.ravel()[m] = True
        approach = {aid: _nearest_approach(g.occupancy, r, s) for aid, g in access.standing.items()}
        for kind, mask in (("impact", impact), ("crushing", crushing)):
            for n, comp in enumerate(_components(mask), start=1):
                zones.append(
                    _zone(rid, kind, n, comp, spec, access, crush_parts, objects, approach, z_lo)
                )
    return tuple(zones)


def _zone(rid, kind, n, comp, spec, access, crush_parts, obj_dist, approach, z_lo) -> HazardZone:
    grid = VoxelGrid(spec, comp)
    areas = tuple(a for a, g in access.areas.items() if (g.occupancy & comp).any())
    if kind == "impact":
        regions = tuple(r for r in BODY_REGIONS if (access.regions[r].occupancy & comp).any())
        clamping: tuple[str, ...] = ()
        min_gap = None
    else:
        flat = comp.ravel()
        hit = [(o, r) for (o, r), m in crush_parts.items() if flat[m].any()]
        regions = tuple(r for r in BODY_REGIONS if any(r == h[1] for h in hit))
        clamping = tuple(sorted({o for o, _ in hit}))
        min_gap = float(min(obj_dist[o].min_in(comp) for o in clamping))
    ks = np.nonzero(comp.any(axis=(0, 1)))[0]
    near = min((approach[a] for a in areas), default=float("inf"))
    return HazardZone(
        id=f"{rid}-{kind}-{n}",
        robot=rid,
        type=kind,
        body_regions=regions,
        areas=areas,
        grid=grid,
        volume_m3=grid.volume_m3,
        bounds=grid.bounds(),
        clamping_objects=clamping,
        min_gap_m=min_gap,
        nearest_approach_m=near,
        height_range_m=(float(z_lo[ks[0]]), float(z_lo[ks[-1]] + spec.voxel_size)),
    )
