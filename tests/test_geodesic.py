"""The vectorised geodesic sweeps of cara.access.geodesic against scikit-image's Dijkstra
(MCP_Geometric, the implementation cara used before: a float64 Dijkstra), and the cropped distance transforms of
cara.access / cara.hazards against uncropped ones."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from skimage.graph import MCP_Geometric

from cara.access.geodesic import euclidean_distance, geodesic_distance
from cara.hazards.zones import _distance_lower_bound, _nearest_approach


def _scene(seed: int, shape=(34, 27, 22)):
    """Random boxes, a wall with a small hole and an enclosed pocket; a blob of sources."""
    rng = np.random.default_rng(seed)
    free = np.ones(shape, dtype=bool)
    for _ in range(12):
        lo = rng.integers(0, np.array(shape) - 3)
        hi = lo + rng.integers(1, 8, size=3)
        free[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] = False
    free[20, :, :] = False  # a wall across x ...
    free[20, 5:7, 3:5] = True  # ... with one small hole
    free[26:31, 2:7, 2:7] = False  # a closed box with an unreachable free pocket inside
    free[27:30, 3:6, 3:6] = True
    src = np.zeros(shape, dtype=bool)
    c = rng.integers(2, 10, size=3)
    src[c[0] : c[0] + 4, c[1] : c[1] + 3, c[2] : c[2] + 5] = True
    src[1, 20, 15] = True
    return src, free


def _mcp(src: np.ndarray, free: np.ndarray, s: float) -> np.ndarray:
    mcp = MCP_Geometric(np.where(free, 1.0, np.inf), fully_connected=True)
    costs, _ = mcp.find_costs(np.argwhere(src & free))
    out = costs * s
    out[~free] = np.inf
    return out


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_sweeps_equal_scikit_image_dijkstra(seed):
    src, free = _scene(seed)
    s = 0.02
    ref = _mcp(src, free, s)
    got = geodesic_distance(src, free, s, limit=10.0)  # crop covers the whole grid
    reach = np.isfinite(ref)
    assert reach.sum() > 0.5 * free.sum()
    assert not reach[27:30, 3:6, 3:6].any()  # the pocket: unreachable in both
    np.testing.assert_array_equal(np.isfinite(got), reach)
    # float32 sweeps rounded down by their error bound: never above the exact length, and
    # within the documented relative 2·rho of it (rho = 1.2e-4 for limit/s = 500)
    rho = float(np.expm1((2.0 * (10.0 / s + 1.0) + 3.0) * 2.0**-23))
    assert (got[reach] <= ref[reach] + 1e-12).all()
    assert (got[reach] >= ref[reach] * (1.0 - 2.0 * rho)).all()
    assert (got[reach] < ref[reach]).mean() > 0.9  # the downward shift is real, not skipped
    # the wall forces detours through its hole: some distances exceed the straight ones a lot
    e = ndimage.distance_transform_edt(~(src & free), sampling=s)
    assert (got[reach] > 1.5 * e[reach] + 2 * s).any()


def test_crop_keeps_every_distance_up_to_the_limit():
    src, free = _scene(5, shape=(60, 40, 30))
    s, limit = 0.02, 0.25
    full = geodesic_distance(src, free, s, limit=10.0)
    crop = geodesic_distance(src, free, s, limit=limit)
    # the crop changes nothing up to the limit except the (limit-dependent) rounding margin:
    # every voxel within the limit stays within it
    near = full <= limit * 0.999
    assert (crop[near] <= limit).all()
    np.testing.assert_allclose(crop[near], full[near], rtol=3e-4, atol=0)
    assert np.isinf(crop).sum() > np.isinf(full).sum()  # the crop did cut something off


def test_cropped_euclidean_distance_is_exact_up_to_the_limit():
    src, _ = _scene(6, shape=(60, 40, 30))
    s, limit = 0.02, 0.3
    full = euclidean_distance(src, s)
    # bit for bit scipy's transform (cara computes the distances without the full index grid)
    np.testing.assert_array_equal(full, ndimage.distance_transform_edt(~src, sampling=s))
    crop = euclidean_distance(src, s, limit=limit)
    near = full <= limit
    np.testing.assert_array_equal(crop[near], full[near])
    assert (crop[~near] > limit).all()
    assert np.isinf(crop).any()


def test_cropped_hazard_distance_bounds_are_exact_below_the_limit():
    rng = np.random.default_rng(7)
    target = np.zeros((70, 50, 40), dtype=bool)
    target[30:36, 20:24, 0:15] = True
    target[tuple(rng.integers(0, 40, size=(3, 5)))] = True
    s, limit = 0.02, 0.3
    full = _distance_lower_bound(target, s)
    crop = _distance_lower_bound(target, s, limit)
    near = full < limit
    np.testing.assert_array_equal(crop[near], full[near])
    assert (crop[~near] >= limit).all()
    # cropped to where the values are needed as well: exact there
    where = np.zeros_like(target)
    where[36:50, 10:30, 5:25] = True
    part = _distance_lower_bound(target, s, limit, where)
    need = where & near
    assert need.sum() > 100
    np.testing.assert_array_equal(part[need], full[need])
    assert (part[where & ~near] >= limit).all()
    assert np.isinf(part).sum() > np.isinf(crop).sum()
    # nearest approach of a set to the target: the cropped transform gives the full minimum
    for k in (2, 10, 25):
        reach = np.zeros_like(target)
        reach[60:66, 5 + k : 12 + k, 20:30] = True
        assert _nearest_approach(target, reach, s) == pytest.approx(float(full[reach].min()))
    assert _nearest_approach(target, target, s) == 0.0
    assert _nearest_approach(target, np.zeros_like(target), s) == float("inf")


def test_lean_floor_equals_the_disc_maximum_filter():
    from cara.access.volume import _lean_floor
    from cara.geometry.grid import GridSpec

    rng = np.random.default_rng(11)
    spec = GridSpec((0.0, 0.0, 0.0), 0.02, (60, 45, 40))
    for _ in range(12):
        low = np.zeros(spec.shape, dtype=bool)
        for _ in range(int(rng.integers(1, 6))):
            lo = rng.integers(0, [55, 40, 30])
            hi = lo + rng.integers(1, 12, 3)
            low[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] = True
        r = float(rng.uniform(1.0, 20.0))
        k = int(np.floor(r))
        y, x = np.mgrid[-k : k + 1, -k : k + 1]
        disc = x * x + y * y <= r * r + 1e-9
        z0 = 0.02 * np.arange(spec.shape[2])
        has = low.any(axis=2)
        top = np.where(has, z0[spec.shape[2] - 1 - np.argmax(low[:, :, ::-1], axis=2)], -np.inf)
        near = ndimage.maximum_filter(top, footprint=disc, mode="constant", cval=-np.inf)
        ref = np.where(has, top, near)
        ref = np.where(np.isfinite(ref), ref, np.inf)
        got = _lean_floor(low, spec, r)
        np.testing.assert_array_equal(got, ref)
        assert np.isfinite(got).any() and np.isinf(got).any()


def test_components_on_the_bounding_box_match_full_grid_labelling():
    from cara.hazards.zones import _components

    mask = np.zeros((40, 30, 20), dtype=bool)
    mask[5:8, 5:8, 5:8] = True  # 27 voxels
    mask[20:23, 10:13, 2:5] = True  # 27 voxels: a tie, later in C order
    mask[30:35, 20:25, 10:14] = True  # 100 voxels: the largest
    mask[12, 25, 15] = True
    comps = _components(mask)
    labels, n = ndimage.label(mask, structure=np.ones((3, 3, 3), bool))
    assert n == len(comps) == 4
    assert [int(c.sum()) for c in comps] == [100, 27, 27, 1]
    assert comps[1][5, 5, 5] and comps[2][20, 10, 2]  # tie broken by the lowest voxel index
    np.testing.assert_array_equal(np.sum(comps, axis=0), mask.astype(int))
    for c in comps:
        assert len(np.unique(labels[c])) == 1 and c.shape == mask.shape
    assert _components(np.zeros((4, 4, 4), dtype=bool)) == []


def test_access_volume_contains_the_one_computed_with_scikit_image_dijkstra(monkeypatch):
    """End to end on a cell with a table, a low fence and a tall wall: every voxel that the
    previous implementation (scikit-image's Dijkstra as the geodesic) made accessible, for
    every body region, is accessible now; at most a rounding margin is added."""
    from shapely.geometry import box as sbox

    import cara.access.volume as volume
    from cara.access import Scene, StandingArea, accessible_volume, box_obstacle
    from cara.access import load_anthropometry as anthro
    from cara.geometry.grid import GridSpec

    spec = GridSpec.covering([-1.0, -1.5, 0.0], [3.0, 1.5, 2.8], 0.05)
    obstacles = (
        box_obstacle("bench", "table", [1.0, 0.8, 0.8], [0.5, 0.0, 0.4]),
        box_obstacle("low", "fence", [0.05, 2.0, 1.2], [1.6, 0.0, 0.6]),
        box_obstacle("wall", "wall", [2.0, 0.1, 2.8], [1.0, 1.0, 1.4]),
    )
    area = StandingArea("op", sbox(-0.6, -1.2, 1.2, -0.5))
    sc = Scene(sbox(-1.0, -1.5, 3.0, 1.5), obstacles, (area,), anthro().default_population)
    new = accessible_volume(sc, spec)

    def mcp(sources, free, voxel_size, limit):
        out = np.full(free.shape, np.inf)
        src = sources & free
        if src.any():
            out = _mcp(src, free, voxel_size)
            out[src] = 0.0
        return out

    def mcp_within(sources, free, voxel_size, limit, thresholds):
        g = mcp(sources, free, voxel_size, limit)
        return [g <= t for t in thresholds]

    monkeypatch.setattr(volume, "geodesic_within", mcp_within)
    old = accessible_volume(sc, spec)
    assert old.grid.occupancy.sum() > 10_000
    for name in old.regions:
        o, n = old.regions[name].occupancy, new.regions[name].occupancy
        assert not (o & ~n).any(), name
        assert (n & ~o).sum() <= 1e-3 * o.sum() + 5, name
    assert not (old.grid.occupancy & ~new.grid.occupancy).any()


@pytest.mark.parametrize("seed", [0, 4])
def test_restricting_the_domain_to_the_path_radius_keeps_the_accepted_set(seed):
    from cara.access.geodesic import geodesic_budget, path_domain_radius, within

    src, free = _scene(seed, shape=(60, 44, 36))
    s, reach = 0.02, 0.3
    budget = geodesic_budget(reach, s)
    e = euclidean_distance(src & free, s)
    full = within(geodesic_distance(src, free, s, budget), e, reach, s)
    dom = free & (e <= path_domain_radius(reach, s))
    assert (free & ~dom).sum() > 1000  # the restriction removes voxels ...
    cut = within(geodesic_distance(src, dom, s, budget), e, reach, s)
    assert full.sum() > 1000
    np.testing.assert_array_equal(cut, full)  # ... but no accepted one


def test_column_interval_transform_is_a_tight_lower_bound_of_scipys():
    from cara.access.geodesic import LOWER_BOUND_SLACK, _column_interval_edt

    rng = np.random.default_rng(3)
    shape, s = (50, 40, 30), 0.02
    src = np.zeros(shape, dtype=bool)
    src[5:20, 5:15, 0:18] = True  # standing prism
    src[20:30, 5:15, 9:18] = True  # leaning over a table: a higher start ...
    src[30:34, 30:38, 12:18] = True  # ... another one
    src[rng.integers(0, 50, 30), rng.integers(0, 40, 30), 10] = True  # single voxels
    ref = ndimage.distance_transform_edt(~src, sampling=s)
    got = euclidean_distance(src, s, lower_bound=True)
    assert (got <= ref).all()
    assert (got >= ref * (1.0 - 2.0 * LOWER_BOUND_SLACK)).all()
    # a column with two intervals, or too many distinct intervals: scipy's values, exactly
    two = src.copy()
    two[7, 7, 25:28] = True
    out = np.full(shape, np.inf)
    assert not _column_interval_edt(two, s, out) and np.isinf(out).all()
    got2 = euclidean_distance(two, s, lower_bound=True)
    np.testing.assert_array_equal(got2, ndimage.distance_transform_edt(~two, sampling=s))
    many = np.zeros(shape, dtype=bool)
    for i in range(12):
        many[2 * i, 3, i : i + 5] = True
    assert not _column_interval_edt(many, s, out)
