"""The human-accessible volume of a cell and the ISO/TS 15066 body regions possible in it.

Model (cara access model 1; every figure comes from ``anthropometry.yaml``). The areas are the
declared ones plus the undeclared accessible floor (:func:`cara.access.floor.accessible_floor`:
every floor people can walk onto is accessible); each gets:

1. **Standing volume** of an area: its floor columns from z = 0 up to the tallest person's
   stature plus shoes (default 1.855 + 0.025 m). The body of a person at the edge protrudes
   past it by up to ``body_overhang`` (0.2 m): the standing height bands extend that far.
2. **Leaning volume**: bending over a low object (top below the lowest head height of a standing
   person) brings head, neck and shoulders down to the object's top + ``bend_clearance``
   (0.3 m), up to ``torso_lean`` (0.5 m) horizontally past the area's edge; these voxels must
   be reachable from the standing volume by an obstacle-avoiding path of that length.
3. **Upper-limb volume**: points within ``upper_limb_from_shoulder`` (0.85 m) of a shoulder by an
   obstacle-avoiding path. Shoulders can be anywhere in the standing volume up to
   ``upward_high_risk − upper_limb`` (so the upward reach is 2.7 m, ISO 13857 high risk;
   crouching shoulders reach under tables) and in the leaning volume. Nothing above 2.7 m is
   reachable, so a fence at least 2.7 m high cannot be reached over. Lower structures are
   reached over by the path around their top edge; over fences and walls the hand envelope
   also contains the ISO 13855:2010 Table 1 (C_RO) distances (:mod:`cara.access.reach_over`).
4. **Body regions**: hands/fingers and lower arms anywhere in the accessible volume; upper arms
   in their standing band and within ``upper_arm_length`` of a shoulder; head, face, neck,
   back/shoulders and chest in their standing band and in the leaning volume; every other region
   only in its standing band over the standing floor and the overhang.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import shapely
from scipy import ndimage

from cara.access.anthropometry import Anthropometry, Population, load_anthropometry
from cara.access.floor import BODY_GAP_M, FloorAccess, accessible_floor, polygon_columns
from cara.access.geodesic import (
    euclidean_within,
    geodesic_budget,
    geodesic_within,
    path_domain_radius,
    reach_limit,
)
from cara.access.occupancy import obstacles_grid
from cara.access.reach_over import CRoTable, load_c_ro, reach_over_mask
from cara.access.scene import BARRIER_KINDS, Scene, StandingArea, scene_from_layout
from cara.body import BODY_REGIONS
from cara.errors import GeometryError
from cara.geometry.grid import GridSpec, VoxelGrid

__all__ = ["AccessVolume", "accessible_volume", "LEANING_REGIONS", "DERIVED_AREA_ID"]

#: Regions that come down with the torso when a person bends over a table.
LEANING_REGIONS = frozenset({"skull_forehead", "face", "neck", "back_shoulders", "chest"})
#: Id of the area standing for the accessible floor outside the declared areas.
DERIVED_AREA_ID = "floor"


@dataclass(frozen=True, eq=False)
class AccessVolume:
    """Where people can be, on one :class:`GridSpec`.

    grid : any body part can be there (union over areas).
    regions : {ISO/TS 15066 region id: VoxelGrid} (every id of ``cara.body.BODY_REGIONS``).
    areas : {area id: VoxelGrid} reachable by a person standing in that area.
    standing : {area id: VoxelGrid} the standing volume of the area (floor to stature).
    assumptions : tuple of str, the modelling choices and figures used (shown in the report).
    population : :class:`Population` used; ``bands`` {region: (low, high) m} standing bands.
    floor : :class:`~cara.access.floor.FloorAccess`, the floor people can walk onto.
    undeclared : id of the area standing for the accessible floor outside the declared areas
        (a key of ``areas`` and ``standing``), None when the declared areas cover it.
    """

    grid: VoxelGrid
    regions: MappingProxyType
    areas: MappingProxyType
    standing: MappingProxyType
    assumptions: tuple[str, ...]
    population: Population
    bands: MappingProxyType
    floor: FloorAccess | None = None
    undeclared: str | None = None


def _z_band(spec: GridSpec, lo: float, hi: float) -> np.ndarray:
    """(nz,) bool: voxel layers whose z-interval overlaps (lo, hi)."""
    z0 = spec.origin[2] + spec.voxel_size * np.arange(spec.shape[2])
    return (z0 < hi - 1e-9) & (z0 + spec.voxel_size > lo + 1e-9)


def _lean_floor(low: np.ndarray, spec: GridSpec, reach_vox: float) -> np.ndarray:
    """(nx, ny) float: lowest height a leaning torso can come down to over each column
    (the top of the low objects ``low`` there or, where there is none, the highest low object
    within ``reach_vox`` columns); ``inf`` where nothing is leaned over. Heights are the lower
    face of the object's top voxel (never above the real top)."""
    z0 = spec.origin[2] + spec.voxel_size * np.arange(spec.shape[2])
    has = low.any(axis=2)
    top_k = spec.shape[2] - 1 - np.argmax(low[:, :, ::-1], axis=2)
    top = np.where(has, z0[top_k], -np.inf)
    # the maximum of ``top`` over the disc x² + y² <= reach_vox² (+1e-9) of column offsets
    # around each column (a maximum filter with that footprint), one exact integer distance
    # test per distinct object top: near >= t where a column with top >= t lies in the disc
    near = np.full(top.shape, -np.inf)
    lim = reach_vox * reach_vox + 1e-9
    idx = np.indices(top.shape)
    for t in np.unique(top[has]):
        ft = ndimage.distance_transform_edt(top < t, return_distances=False, return_indices=True)
        d2 = (ft[0] - idx[0]) ** 2 + (ft[1] - idx[1]) ** 2
        near[d2 <= lim] = t
    out = np.where(has, top, near)
    return np.where(np.isfinite(out), out, np.inf)


def _area_access(
    columns: np.ndarray,
    spec: GridSpec,
    occ_low: np.ndarray,
    free: np.ndarray,
    free_body: np.ndarray,
    meshed: list[tuple[np.ndarray, float]],
    barriers: list[tuple[np.ndarray, float]],
    under: list[tuple[np.ndarray, float]],
    c_ro: CRoTable,
    anthro: Anthropometry,
    population: Population,
    bands: dict[str, tuple[float, float]],
    regions: dict[str, np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """``(access, standing)`` (nx, ny, nz) bool of one area; the area's body-region grids are
    OR-ed into ``regions`` {region: (nx, ny, nz) bool}."""
    s = spec.voxel_size
    stature = population.tallest
    h_up = anthro.figure("upward_high_risk").value
    r_arm = anthro.figure("upper_limb_from_shoulder").value
    r_ua = anthro.figure("upper_arm_length").value
    lean = anthro.figure("torso_lean").value
    clearance = anthro.figure("bend_clearance").value
    overhang = anthro.figure("body_overhang").value
    shoulder_top = h_up - r_arm
    z0 = spec.origin[2] + s * np.arange(spec.shape[2])

    standing = columns[:, :, None] & _z_band(spec, 0.0, stature)[None, None, :]

    # leaning volume
    lean_floor = _lean_floor(occ_low, spec, lean / s + 1.0)
    hdist = ndimage.distance_transform_edt(~columns, sampling=s) if columns.any() else np.inf
    lean_cols = (hdist <= lean + s * np.sqrt(2.0)) & np.isfinite(lean_floor)
    leaning = (
        lean_cols[:, :, None]
        & (z0[None, None, :] + s > lean_floor[:, :, None] + clearance + 1e-9)
        & _z_band(spec, 0.0, stature)[None, None, :]
    )
    # obstacle-avoiding distance from the standing volume (for leaning and the body overhang);
    # the distances are only compared with thresholds (geodesic.within), so only the
    # threshold sets are kept (no full-grid float array)
    budget = geodesic_budget(max(lean, overhang), s)
    domain = path_domain_radius(max(lean, overhang), s)  # no accepted path leaves it
    # exact up to there (less 1e-12 relative: threshold tests only gain voxels)
    in_domain, near_lean, near_over = euclidean_within(
        standing & free_body,
        s,
        (domain, reach_limit(lean, s), reach_limit(overhang, s)),
        limit=domain,
        lower_bound=True,
    )
    g_lean, g_over = geodesic_within(
        standing,
        free_body & in_domain,
        s,
        budget,
        (geodesic_budget(lean, s), geodesic_budget(overhang, s)),
    )
    leaning &= near_lean & g_lean
    # the body of a person at the area's edge protrudes past it by up to `overhang`
    body = (
        (hdist <= overhang + s * np.sqrt(2.0))[:, :, None]
        & _z_band(spec, 0.0, stature)[None, None, :]
        & ((near_over & g_over) | standing)
    )
    del in_domain, near_lean, near_over, g_lean, g_over

    # upper-limb volume
    low_enough = _z_band(spec, -1.0, shoulder_top)[None, None, :]
    shoulders = (standing | leaning) & low_enough & free
    budget = geodesic_budget(r_arm, s)
    domain = path_domain_radius(r_arm, s)  # no path accepted for r_arm (or r_ua) leaves it
    in_domain, near_arm, near_ua = euclidean_within(
        shoulders,
        s,
        (domain, reach_limit(r_arm, s), reach_limit(r_ua, s)),
        limit=domain,
        lower_bound=True,
    )  # (as above)
    g_arm, g_ua = geodesic_within(
        shoulders,
        free & in_domain,
        s,
        budget,
        (geodesic_budget(r_arm, s), geodesic_budget(r_ua, s)),
    )
    below_up = ((z0 < h_up - 1e-9) & (z0 + s > 1e-9))[None, None, :]  # above the floor
    limbs = near_arm & g_arm & below_up
    upper_arm = near_ua & g_ua & below_up
    del in_domain, near_arm, near_ua, g_arm, g_ua, shoulders

    access = standing | body | leaning | limbs
    # reaching over fences and walls: at least the ISO 13855 Table 1 (C_RO) envelope
    body_cols = hdist <= overhang + s * np.sqrt(2.0)
    for cols, top in barriers:
        access |= reach_over_mask(spec, cols, top, body_cols, c_ro, float(c_ro.c.max())) & below_up
    # hands and lower arms through the small openings of fences they can reach (ISO 13857 T.4)
    through = np.zeros(spec.shape, dtype=bool)
    grown = (
        ndimage.binary_dilation(access, structure=np.ones((3, 3, 3), dtype=bool))
        if meshed
        else None
    )
    for occ, s_r in meshed:
        touched = occ & grown
        if touched.any():
            r_through = s_r + np.sqrt(3.0) * s
            (near,) = euclidean_within(touched, s, (r_through,), limit=r_through)
            through |= near & below_up
    through &= ~access
    access |= through
    # feet and legs under fences raised at most BODY_GAP_M (a body crawls under higher ones):
    # within the ISO 13857 lower-limb distance of the gap, where the person stands at the fence
    legs = _legs_under(
        spec, under, body_cols, free_body, anthro.figure("lower_limb_through_gap").value
    )
    legs &= _z_band(spec, 0.0, bands["thighs_knees"][1])[None, None, :]
    access |= legs
    for region in BODY_REGIONS:  # OR-ed into the caller's grids one at a time
        lo, hi = bands[region]
        m = regions[region]
        if region in ("hands_fingers", "lower_arms_wrists"):
            m |= access
            continue
        m |= body & _z_band(spec, lo, hi)[None, None, :]
        if region == "upper_arms_elbows":
            m |= upper_arm & access
        elif region in LEANING_REGIONS:
            m |= leaning & _z_band(spec, -1.0, hi)[None, None, :]
        elif region in ("lower_legs", "thighs_knees"):
            m |= legs & _z_band(spec, -1.0, hi)[None, None, :]
    return access, standing


def _legs_under(spec, under, body_cols, free_body, reach: float) -> np.ndarray:
    """(nx, ny, nz) bool: voxels a foot or leg reaches under raised fences. ``under``: (fence
    columns (nx, ny), gap height m) per fence; the gap voxels (wholly below the fence, in its
    columns next to where the body can be) are the sources; reach + one voxel diagonal,
    straight distance, through ``free_body`` voxels."""
    s = spec.voxel_size
    out = spec.empty()
    z0 = spec.origin[2] + s * np.arange(spec.shape[2])
    r = reach + np.sqrt(3.0) * s
    for cols, gap in under:
        at = cols & body_cols
        below = (z0 > -1e-9) & (z0 + s <= gap + 1e-9)
        if not at.any() or not below.any():
            continue  # the gap is narrower than a voxel: closed by the voxelisation
        src = at[:, :, None] & below[None, None, :]
        out |= euclidean_within(src, s, (r,), limit=r)[0]
    return out & free_body


def _assumptions(anthro: Anthropometry, population: Population, bands, s: float) -> list[str]:
    f = anthro.figure
    unv = lambda fig: "" if fig.verified else " [unverified]"  # noqa: E731
    return [
        f"Population: statures {population.shortest:.3f}-{max(p.stature for p in population.persons):.3f} m "
        f"barefoot, +{population.allowance:.3f} m shoes/helmet; standing volume up to "
        f"{population.tallest:.3f} m.",
        f"Upward reach {f('upward_high_risk').value:.2f} m ({f('upward_high_risk').source}); "
        "nothing above it is accessible, so structures at least that high cannot be reached over.",
        f"Upper-limb reach {f('upper_limb_from_shoulder').value:.3f} m from the shoulder along "
        f"obstacle-avoiding paths ({f('upper_limb_from_shoulder').source}); shoulders anywhere in "
        f"the standing volume up to {f('upward_high_risk').value - f('upper_limb_from_shoulder').value:.2f} m "
        "(tiptoe, crouching) and in the leaning volume. Over fences and walls the hand envelope "
        "also contains the ISO 13855:2010 Table 1 (C_RO, reach over a vertical ESPE) distances, "
        "less the person's stand-off from the barrier (one cell, a=1200/b=1300 mm, is "
        "unverified). The full ISO 13857 reach-over tables are not used: verify against the "
        "licensed tables for high-risk fences.",
        f"Bending over objects lower than {min(bands['skull_forehead'][0], bands['neck'][0]):.2f} m "
        f"brings head, neck, shoulders and chest down to the object top + "
        f"{f('bend_clearance').value:.2f} m{unv(f('bend_clearance'))}, up to "
        f"{f('torso_lean').value:.2f} m past the area edge{unv(f('torso_lean'))}.",
        f"Standing height bands extend {f('body_overhang').value:.2f} m past the area edge "
        f"(body protruding past the feet){unv(f('body_overhang'))}.",
        f"Upper arms within {f('upper_arm_length').value:.2f} m of a shoulder"
        f"{unv(f('upper_arm_length'))}; hands, fingers and lower arms anywhere within reach.",
        "Height bands of the other body regions from landmark fractions of stature "
        f"(Drillis & Contini){'' if anthro.landmarks_verified else ' [unverified]'}; feet are "
        "counted with the lower legs (ISO/TS 15066 has no foot region).",
        "Kneeling, crouching with the head low and lying on the floor are not modelled for head, "
        "face, neck and torso.",
        f"Voxels {s * 1000:.0f} mm; obstacles voxelised conservatively; reach distances "
        "widened by the voxel diagonal and the 26-neighbour path stretch (1.13). Reach around "
        "several edges in sequence is not proven conservative.",
        "Fences with openings: hands and lower arms reach through by the ISO 13857 Table 4 "
        "distance (slot length not used: 850 mm for 20-30 mm slots); where that is 850 mm or "
        "the opening exceeds 120 mm the fence is no obstacle to arms, over 180 mm none to the "
        "body.",
        "Gaps under fences and walls: over 180 mm a body crawls under (the fence closes off no "
        "floor); up to 180 mm feet and legs reach "
        f"{f('lower_limb_through_gap').value:.2f} m past the gap ({f('lower_limb_through_gap').source})"
        f"{unv(f('lower_limb_through_gap'))}; arms pass any gap of at least one voxel along "
        "obstacle-avoiding paths.",
    ]


def _free_id(base: str, taken: set[str]) -> str:
    """``base``, or ``base_2``, ``base_3``, ... if taken (ids are one namespace)."""
    if base not in taken:
        return base
    n = 2
    while f"{base}_{n}" in taken:
        n += 1
    return f"{base}_{n}"


def _check_declarations(scene: Scene, areas) -> None:
    """A declared area must not overlap floor declared not accessible (a contradiction)."""
    for c in scene.closed:
        for a in areas:
            overlap = c.polygon.intersection(a.polygon).area
            if overlap > 1e-9:
                raise GeometryError(
                    "floor declared not accessible overlaps a declared access area",
                    file=scene.file,
                    key_path=f"{c.key_path}.polygon",
                    found=f"{overlap:.3f} m² shared with area {a.id!r}",
                    expected="not_accessible polygons outside every human_access.areas polygon",
                )


def _closed_notes(scene: Scene) -> list[str]:
    """One assumption per floor region declared not accessible, with its measure."""
    what = {
        "guard": "a guard",
        "locked_door": "a locked door",
        "organisational": "an organisational measure",
    }
    return [
        f"Floor '{c.id}' ({c.polygon.intersection(scene.floor).area:.2f} m²) is declared not "
        f"accessible, ensured by {what[c.ensured_by]}"
        + (f" ({c.object})" if c.object else "")
        + f": {c.measure}. Nobody is assumed to stand there (reaching into it from the "
        "accessible floor still counts); the assessment is valid only while that measure is "
        "in place (ISO 12100:2010 6.3, 6.4: verify it)."
        for c in scene.closed
    ]


def accessible_volume(
    layout,
    spec: GridSpec,
    *,
    population: Population | None = None,
    anthropometry: Anthropometry | None = None,
) -> AccessVolume:
    """Human-accessible volume of a layout on ``spec``.

    layout : a :class:`cara.layout.Layout`, a ``LoadedLayout`` or a
        :class:`~cara.access.scene.Scene`.
    population : overrides the layout's (default: P5 female to P95 male, with shoes).
    Returns an :class:`AccessVolume` (all grids on ``spec``, metres, cell frame).
    """
    anthro = anthropometry or load_anthropometry()
    scene = layout if isinstance(layout, Scene) else scene_from_layout(layout, anthropometry=anthro)
    pop = population or scene.population
    bands = anthro.height_bands(pop)
    s = spec.voxel_size
    notes = _assumptions(anthro, pop, bands, s)

    occ = obstacles_grid(scene, spec)
    head_low = min(bands["skull_forehead"][0], bands["neck"][0])
    occ_low = np.zeros(spec.shape, dtype=bool)  # objects one can bend over
    occ_arm = np.zeros(spec.shape, dtype=bool)  # objects arms cannot pass
    occ_body = np.zeros(spec.shape, dtype=bool)  # objects a body cannot pass
    c_ro = load_c_ro()
    barriers = [
        (occ[o.id].occupancy.any(axis=2), o.top)
        for o in scene.obstacles
        if o.kind in BARRIER_KINDS and not o.arm_passes
    ]
    meshed = [
        (occ[o.id].occupancy, o.reach_through) for o in scene.obstacles if o.reach_through > 0
    ]
    under = [
        (occ[o.id].occupancy.any(axis=2), o.bottom)
        for o in scene.obstacles
        if o.kind in BARRIER_KINDS and not o.body_passes and 0.0 < o.bottom <= BODY_GAP_M
    ]
    for o in scene.obstacles:
        if o.top < head_low:
            occ_low |= occ[o.id].occupancy
        if not o.arm_passes:
            occ_arm |= occ[o.id].occupancy
        if not o.body_passes:
            occ_body |= occ[o.id].occupancy
    del occ  # (one full grid per object; the meshed ones stay referenced above)
    z0 = spec.origin[2] + s * np.arange(spec.shape[2])
    # people are above the floor (z = 0) and below the upward reach: nothing passes under it
    below_up = ((z0 < anthro.figure("upward_high_risk").value) & (z0 + s > 1e-9))[None, None, :]
    free = ~occ_arm & below_up  # where arms can be
    free_body = ~occ_body & below_up  # where a leaning or protruding body can be

    fl = accessible_floor(scene, pop.tallest)
    areas = list(scene.areas or ())
    _check_declarations(scene, areas)
    notes.extend(fl.notes)
    notes.extend(_closed_notes(scene))
    rest = (
        fl.standing.difference(shapely.union_all([a.polygon for a in areas]))
        if areas
        else fl.standing
    )
    undeclared = None
    if rest.area > 1e-6:
        undeclared = _free_id(DERIVED_AREA_ID, {a.id for a in areas})
        areas.append(StandingArea(undeclared, rest))
        notes.append(
            f"Every floor people can walk onto is accessible: {rest.area:.2f} m² outside the "
            f"declared areas ({'none declared' if not scene.areas else 'declared: ' + ', '.join(a.id for a in scene.areas)}) "
            f"is assessed as area '{undeclared}' (reached from the cell boundary or a declared "
            "area, not inside objects, not behind fences or walls without a passage; floor "
            "declared not accessible excluded)."
        )

    total = np.zeros(spec.shape, dtype=bool)
    regions = {r: np.zeros(spec.shape, dtype=bool) for r in BODY_REGIONS}
    per_area, standing = {}, {}
    for area in areas:
        cols = polygon_columns(area.polygon, spec)
        if not cols.any():
            raise GeometryError(
                "access area lies outside the assessment grid",
                file=scene.file,
                key_path=f"human_access.areas[{area.id}]",
                found=f"polygon bounds {tuple(round(v, 3) for v in area.polygon.bounds)}",
                expected=f"a polygon overlapping the grid {spec.origin} + {spec.upper.tolist()}",
            )
        acc, stand = _area_access(
            cols,
            spec,
            occ_low,
            free,
            free_body,
            meshed,
            barriers,
            under,
            c_ro,
            anthro,
            pop,
            bands,
            regions,
        )
        per_area[area.id] = VoxelGrid(spec, acc)
        standing[area.id] = VoxelGrid(spec, stand)
        total |= acc
    return AccessVolume(
        floor=fl,
        undeclared=undeclared,
        grid=VoxelGrid(spec, total),
        regions=MappingProxyType({r: VoxelGrid(spec, m) for r, m in regions.items()}),
        areas=MappingProxyType(per_area),
        standing=MappingProxyType(standing),
        assumptions=tuple(notes),
        population=pop,
        bands=MappingProxyType(dict(bands)),
    )
