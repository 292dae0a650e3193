"""Reach volumes: conservative against real FK of real models, limits, base pose, tool."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from cara.errors import GeometryError
from cara.geometry import GridSpec, VoxelGrid
from cara.geometry.profile import Profile
from cara.geometry.reach import (
    ReachCache,
    ReachOptions,
    ReachVolume,
    cell_grid_spec,
    reach_bounds,
    reach_volume,
)
from cara.geometry.reach_check import configurations
from cara.geometry.surface import surface_samples
from cara.robots import load_builtin, load_urdf

H = 0.05


def _volume(robot, h=H) -> ReachVolume:
    return reach_volume(robot, GridSpec.covering(*reach_bounds(robot), h))


def _configs(robot, n: int, seed: int) -> np.ndarray:
    """Seeded configurations: uniform, at the limits (corners), and stretched (q2.. = 0)."""
    return configurations(robot, n, np.random.default_rng(seed), every=5)


def _misses(robot, rv: ReachVolume, n: int, seed: int) -> tuple[int, int]:
    meshes = robot.collision_meshes()
    F = robot.fk_batch(_configs(robot, n, seed))
    li = {name: i for i, name in enumerate(robot.link_names)}
    miss = total = 0
    for link, mesh in meshes.items():
        pts = np.vstack([trimesh.sample.sample_surface(mesh, 200, seed=seed)[0], mesh.vertices])
        T = F[:, li[link]]
        w = np.einsum("mij,nj->mni", T[:, :3, :3], pts) + T[:, None, :3, 3]
        inside = rv.grid.contains_points(w.reshape(-1, 3))
        miss += int((~inside).sum())
        total += inside.size
    return miss, total


@pytest.fixture(scope="module")
def ur5():
    return load_builtin("ur5")


@pytest.fixture(scope="module")
def ur5_reach(ur5):
    return _volume(ur5)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_every_fk_surface_point_is_inside(name, ur5, ur5_reach):
    robot = ur5 if name == "ur5" else load_builtin(name)
    rv = ur5_reach if name == "ur5" else _volume(robot)
    miss, total = _misses(robot, rv, 2000, seed=7)
    assert total > 1_000_000
    assert miss == 0
    assert rv.dilation_m > 0 and "revolution" in rv.method
    assert rv.stats["samples"] > 0 and rv.stats["time_s"] > 0 and not rv.stats["clipped"]


def test_ur5_at_2cm_is_conservative_and_finer(ur5, ur5_reach):
    rv = _volume(ur5, 0.02)
    miss, _ = _misses(ur5, rv, 1500, seed=3)
    assert miss == 0
    assert rv.grid.volume_m3 < ur5_reach.grid.volume_m3


def test_software_limits_shrink_the_volume(ur5, ur5_reach):
    limited = load_builtin(
        "ur5",
        joint_limits={
            "shoulder_pan_joint": np.deg2rad([-45, 45]),
            "shoulder_lift_joint": np.deg2rad([-90, 0]),
        },
    )
    spec = ur5_reach.grid.spec
    full = ur5_reach.grid.occupancy
    alone = reach_volume(limited, spec)
    # on its own: a subset up to discretisation (lattice-aligned profiles, see docs/reach.md)
    assert np.count_nonzero(alone.grid.occupancy & ~full) <= 0.01 * np.count_nonzero(full)
    rv = reach_volume(limited, spec, within=ur5_reach.grid)
    assert not np.any(rv.grid.occupancy & ~full)  # strict subset
    # exactly the narrowed sweep cut to the wider reach: nothing else removed or added
    assert np.array_equal(rv.grid.occupancy, alone.grid.occupancy & full)
    # against a `within` grid that surely misses part of the narrowed sweep (the lower half of
    # the wider reach), the cut must show: every voxel of that part goes, the rest stays
    low = full & (spec.centers()[:, 2].reshape(full.shape) < 0.8)
    cut = reach_volume(limited, spec, within=VoxelGrid(spec, low))
    assert np.count_nonzero(alone.grid.occupancy & ~low) > 0
    assert np.array_equal(cut.grid.occupancy, alone.grid.occupancy & low)
    assert rv.grid.volume_m3 < 0.9 * ur5_reach.grid.volume_m3
    assert rv.stats["within"] and "intersected" in rv.method
    assert _misses(limited, rv, 1000, seed=11)[0] == 0
    with pytest.raises(GeometryError, match="another grid"):
        reach_volume(limited, GridSpec.covering(*reach_bounds(ur5), 0.1), within=ur5_reach.grid)


def test_panda_at_2cm_is_conservative():
    panda = load_builtin("panda")
    rv = _volume(panda, 0.02)
    assert _misses(panda, rv, 600, seed=13)[0] == 0
    assert "128 angle bins" in rv.method  # limited joints: bit-set profiles


def test_fetch_prismatic_torso_is_swept():
    fetch = load_builtin("fetch")
    rv = _volume(fetch)
    assert "prismatic torso_lift_joint swept along grid axis z" in rv.method
    assert _misses(fetch, rv, 800, seed=17)[0] == 0
    # the torso travel lifts the top of the reach by the travel (within a voxel)
    j = next(j for j in fetch.chain if j.kind == "prismatic")
    travel = float(fetch.upper[j.index] - fetch.lower[j.index])
    z = rv.grid.spec.centers(rv.grid.occupancy)[:, 2]
    assert z.max() - z.min() > travel


def test_cache_reuses_distal_sweeps_and_changes_nothing(ur5, ur5_reach):
    cache = ReachCache()
    spec = ur5_reach.grid.spec
    first = reach_volume(ur5, spec, cache=cache)
    assert np.array_equal(first.grid.occupancy, ur5_reach.grid.occupancy)
    assert cache.hits == 0
    limited = load_builtin("ur5", joint_limits={"shoulder_pan_joint": np.deg2rad([-60, 90])})
    cached = reach_volume(limited, spec, cache=cache)
    assert cache.hits == 1  # everything below the base joint came from the cache
    assert any(lv.get("cached") for lv in cached.stats["levels"])
    fresh = reach_volume(limited, spec)
    assert np.array_equal(cached.grid.occupancy, fresh.grid.occupancy)
    assert cached.dilation_m == fresh.dilation_m
    # another limit further out invalidates the sweeps that contain it
    elbow = load_builtin("ur5", joint_limits={"elbow_joint": np.deg2rad([-90, 90])})
    hits = cache.hits
    got = reach_volume(elbow, spec, cache=cache)
    assert cache.hits == hits + 1  # only the wrist sweep below the elbow is reused
    assert np.array_equal(got.grid.occupancy, reach_volume(elbow, spec).grid.occupancy)
    # keeping only the outermost sweep: the base-joint re-run still hits, the elbow one not
    outer = ReachCache(outermost_only=True)
    assert np.array_equal(
        reach_volume(ur5, spec, cache=outer).grid.occupancy, ur5_reach.grid.occupancy
    )
    assert len(outer._d) == 1
    again = reach_volume(limited, spec, cache=outer)
    assert outer.hits == 1 and np.array_equal(again.grid.occupancy, fresh.grid.occupancy)
    reach_volume(elbow, spec, cache=outer)
    assert outer.hits == 1


def test_base_pose_moves_the_volume(ur5, ur5_reach):
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # yaw 90 degrees
    T[:3, 3] = [1.0, -0.5, 0.8]
    moved = load_builtin("ur5", base=T)
    rv = _volume(moved)
    b0, b1 = np.array(ur5_reach.grid.bounds()), np.array(rv.grid.bounds())
    np.testing.assert_allclose(b1, b0 + T[:3, 3], atol=H + 1e-9)
    assert abs(rv.grid.volume_m3 - ur5_reach.grid.volume_m3) < 0.05 * ur5_reach.grid.volume_m3
    assert _misses(moved, rv, 500, seed=5)[0] == 0


def test_tool_geometry_enlarges_the_volume(ur5_reach):
    tooled = load_builtin("ur5", tool={"capsule": {"length": 0.3, "radius": 0.04}})
    rv = reach_volume(tooled, ur5_reach.grid.spec)
    assert not np.any(ur5_reach.grid.occupancy & ~rv.grid.occupancy)
    assert rv.grid.volume_m3 > 1.1 * ur5_reach.grid.volume_m3
    assert _misses(tooled, rv, 500, seed=9)[0] == 0


PLANAR = """<robot name="planar">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="{l2} 0 0"/><geometry><sphere radius="{r}"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="{l1} 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3.1416" upper="3.1416" effort="1" velocity="1"/></joint>
</robot>"""


def test_planar_two_link_matches_the_analytic_annulus(tmp_path):
    L1, L2, r, h = 0.3, 0.2, 0.05, 0.02
    path = tmp_path / "planar.urdf"
    path.write_text(PLANAR.format(l1=L1, l2=L2, r=r, lo=-3.1416, hi=3.1416))
    robot = load_urdf(path)
    rv = _volume(robot, h)

    def dist(p):  # distance to the annulus |L1 - L2| <= rho <= L1 + L2 in the plane z = 0
        rho = np.hypot(p[:, 0], p[:, 1])
        d = np.maximum.reduce([np.zeros(len(p)), rho - (L1 + L2), abs(L1 - L2) - rho])
        return np.hypot(d, p[:, 2])

    rng = np.random.default_rng(0)
    p = rng.uniform(-0.6, 0.6, size=(400_000, 3)) * [1, 1, 0.1]
    inside = dist(p) <= r
    assert rv.grid.contains_points(p[inside]).all()
    c = rv.grid.spec.centers(rv.grid.occupancy)
    assert dist(c).max() <= r + 1.5 * h  # within tolerance of the exact set
    true_volume = inside.mean() * 1.2 * 1.2 * 0.12
    assert true_volume < rv.grid.volume_m3 < 1.5 * true_volume
    # tight: barely more voxels than those whose centre is within half a diagonal of the set
    # (a superset of the voxels that meet it, the best any conservative grid can do)
    near = np.count_nonzero(dist(rv.grid.spec.centers()) <= r + h * np.sqrt(3) / 2)
    assert rv.grid.count <= 1.06 * near


def test_planar_limited_base_joint_is_a_sector(tmp_path):
    L1, L2, r, h = 0.3, 0.2, 0.05, 0.02
    path = tmp_path / "planar.urdf"
    path.write_text(PLANAR.format(l1=L1, l2=L2, r=r, lo=0.0, hi=np.pi / 2))
    robot = load_urdf(path)
    rv = _volume(robot, h)
    assert _misses(robot, rv, 3000, seed=1)[0] == 0
    c = rv.grid.spec.centers(rv.grid.occupancy)
    # the second link reaches back across the axis (L2 < L1 only by 0.1 m): the far
    # quadrant x < -0.2, y < -0.2 is out of reach
    assert not np.any((c[:, 0] < -0.2) & (c[:, 1] < -0.2))


def test_surface_samples_cover_the_surface():
    mesh = trimesh.creation.box(extents=[0.3, 0.1, 0.05])
    pts, radius = surface_samples(mesh, 0.01)
    probe = trimesh.sample.sample_surface(mesh, 20_000, seed=2)[0]
    probe = np.vstack([probe, mesh.triangles.mean(axis=1)])  # face centroids
    d, _ = cKDTree(pts).query(probe)
    assert d.max() <= radius
    assert d.max() > 0.3 * radius  # the bound is not loose by a large factor
    assert radius == pytest.approx(0.01 * 2 / 3)


def test_cell_grid_spec_covers_floor_and_reach(ur5):
    spec = cell_grid_spec([[-1, -1], [3, -1], [3, 1], [-1, 1]], [ur5], 0.05)
    lo, hi = reach_bounds(ur5)
    assert np.all(spec.origin_array <= np.minimum(lo, [-1, -1, 0]) + 1e-9)
    assert np.all(spec.upper >= np.maximum(hi, [3, 1, 2.7]) - 1e-9)
    with pytest.raises(GeometryError, match="floor polygon"):
        cell_grid_spec([[0, 0], [1, 1]], [ur5], 0.05)


def _rot_z(q):
    c, s = np.cos(q), np.sin(q)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


@pytest.mark.parametrize("lo, hi", [(-0.7, 1.9), (-np.pi, np.pi)])
def test_profile_marks_every_rotated_ball_point_and_emits_a_cover(lo, hi):
    rng = np.random.default_rng(4)
    pts = rng.normal(size=(300, 3)) * [0.12, 0.05, 0.08] + [0.15, 0.0, 0.02]
    pts[:20] *= [0.05, 0.05, 1.0]  # some points close to the axis
    r, cell = 0.013, 0.01
    rho = np.hypot(pts[:, 0], pts[:, 1])
    prof = Profile(
        [0, 0, 1], lo, hi, cell, 128, rho.max() + r, pts[:, 2].min() - r, pts[:, 2].max() + r
    )
    prof.add(pts[:, 0], pts[:, 1], pts[:, 2], r)
    # every point of every ball, rotated by every q in [lo, hi], lies in a marked cell
    d = rng.normal(size=(300 * 40, 3))
    d *= (r * rng.random(len(d)) ** (1 / 3) / np.linalg.norm(d, axis=1))[:, None]
    ball = np.repeat(pts, 40, axis=0) + d
    ball[-1000:] = np.repeat(pts[:25], 40, axis=0) + d[-1000:] / np.linalg.norm(d[-1000:], axis=1)[
        :, None
    ] * r * (1 - 1e-9)  # on the sphere
    q = rng.uniform(lo, hi, len(ball))
    q[:500], q[500:1000] = lo, hi
    x = np.einsum("nij,nj->ni", np.stack([_rot_z(a) for a in q]), ball)
    ir = np.floor(np.hypot(x[:, 0], x[:, 1]) / cell).astype(int)
    ih = np.floor((x[:, 2] - prof.h0) / cell).astype(int)
    k = (np.mod(np.arctan2(x[:, 1], x[:, 0]), 2 * np.pi) / (2 * np.pi / 128)).astype(int)
    k = np.minimum(k, 127)
    bits = prof.bits[ir, ih, k // 64] >> (k % 64).astype(np.uint64) & np.uint64(1)
    assert np.all(bits == 1)
    assert prof.full == (hi - lo >= 2 * np.pi - 1e-12)
    # the emitted points cover the boundary faces of the marked set within their radius
    prof.fill()
    emitted, radius = prof.emit(0.004)
    assert radius == pytest.approx(np.sqrt(cell**2 / 2 + 0.004**2))
    rings, cells, faces = prof.faces()
    ring_cells = np.column_stack(
        [np.repeat(rings, 128, axis=0), np.tile(np.arange(128), len(rings))]
    )
    cells = np.vstack([cells, ring_cells])
    pick = cells[rng.integers(0, len(cells), 3000)]
    u = rng.random((3000, 3))
    rr = (pick[:, 0] + u[:, 0]) * cell
    hh = prof.h0 + (pick[:, 1] + u[:, 1]) * cell
    aa = (pick[:, 2] + u[:, 2]) * 2 * np.pi / 128
    probe = np.column_stack([rr * np.cos(aa), rr * np.sin(aa), hh])  # profile frame
    if len(faces):
        pf = faces[rng.integers(0, len(faces), 1000)]
        v = rng.random((1000, 2))
        rr = (pf[:, 0] + v[:, 0]) * cell
        hh = prof.h0 + (pf[:, 1] + v[:, 1]) * cell
        aa = pf[:, 2] * 2 * np.pi / 128
        side = np.column_stack([rr * np.cos(aa), rr * np.sin(aa), hh])
        probe = np.vstack([probe, side])
    dist, _ = cKDTree(emitted).query(probe)
    assert dist.max() <= radius + 1e-12
    assert dist.max() > 0.5 * radius  # the bound is not loose by a large factor


def test_reach_options_are_checked():
    with pytest.raises(GeometryError, match="angle_bins"):
        ReachOptions(angle_bins=90)
    with pytest.raises(GeometryError, match="profile_cell"):
        ReachOptions(profile_cell=0.0)
