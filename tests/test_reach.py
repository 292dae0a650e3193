"""Reach volumes: conservative against real FK of real models, limits, base pose, tool."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cara.errors import GeometryError
from cara.geometry import GridSpec
from cara.geometry.reach import ReachVolume, cell_grid_spec, reach_bounds, reach_volume
from cara.geometry.surface import surface_samples
from cara.robots import load_builtin, load_urdf

H = 0.05


def _volume(robot, h=H) -> ReachVolume:
    return reach_volume(robot, GridSpec.covering(*reach_bounds(robot), h))


def _configs(robot, n: int, seed: int) -> np.ndarray:
    """Seeded configurations: uniform, at the limits (corners), and stretched (q2.. = 0)."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    Q = rng.uniform(lo, hi, size=(n, robot.nq))
    k = n // 5
    Q[:k] = np.where(rng.random((k, robot.nq)) < 0.5, lo, hi)
    Q[k : 2 * k, 1:] = np.clip(0.0, lo[1:], hi[1:])
    return Q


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
    miss, _ = _misses(ur5, rv, 300, seed=3)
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
    rv = reach_volume(limited, spec)
    full = ur5_reach.grid.occupancy
    # subset up to discretisation: the two runs round angles differently (see docs/reach.md)
    assert np.count_nonzero(rv.grid.occupancy & ~full) <= 0.01 * np.count_nonzero(full)
    assert rv.grid.volume_m3 < 0.9 * ur5_reach.grid.volume_m3
    assert _misses(limited, rv, 1000, seed=11)[0] == 0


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
    assert dist(c).max() <= r + 2.5 * h  # within tolerance of the exact set
    true_volume = inside.mean() * 1.2 * 1.2 * 0.12
    assert true_volume < rv.grid.volume_m3 < 2.2 * true_volume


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
    d = np.min(np.linalg.norm(probe[:, None] - pts[None], axis=2), axis=1)
    assert d.max() <= radius
    assert radius == pytest.approx(0.01 * 2 / 3)


def test_cell_grid_spec_covers_floor_and_reach(ur5):
    spec = cell_grid_spec([[-1, -1], [3, -1], [3, 1], [-1, 1]], [ur5], 0.05)
    lo, hi = reach_bounds(ur5)
    assert np.all(spec.origin_array <= np.minimum(lo, [-1, -1, 0]) + 1e-9)
    assert np.all(spec.upper >= np.maximum(hi, [3, 1, 2.7]) - 1e-9)
    with pytest.raises(GeometryError, match="floor polygon"):
        cell_grid_spec([[0, 0], [1, 1]], [ur5], 0.05)
