"""Collision-aware reach: a UR5 standing on its table cannot reach through the table."""

from __future__ import annotations

import functools

import fcl
import numpy as np
import pytest
import trimesh

from cara.errors import GeometryError
from cara.geometry import GridSpec, VoxelGrid
from cara.geometry.configspace import CollisionOptions, classify_cells, split_plan
from cara.geometry.reach import cell_grid_spec, reach_volume
from cara.geometry.reach_check import check_cover, free_configurations
from cara.geometry.solids import CellSolids, Solid, floor_solid
from cara.robots import load_builtin

H = 0.05
TABLE_TOP = 0.8


def _ur5():
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, TABLE_TOP]
    return load_builtin("ur5", base=T, joint_limits={"shoulder_pan_joint": [-2.0944, 2.0944]})


def _table_solids(tol=0.005) -> CellSolids:
    T = np.eye(4)
    T[:3, 3] = [0.6, 0.0, TABLE_TOP / 2]
    return CellSolids(
        (Solid("table", [0.6, 0.4, TABLE_TOP / 2], T), floor_solid([-3, -3], [4, 4])), tol
    )


@pytest.fixture(scope="module", params=["solids", "joint_cells"])
def setup(request):
    robot = _ur5()
    floor = np.array([[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]])
    spec = cell_grid_spec(floor, [robot], H)
    solids = _table_solids()
    cells = CollisionOptions() if request.param == "joint_cells" else None
    return robot, spec, solids, reach_volume(robot, spec, solids=solids, joint_cells=cells)


def _points(robot, q, per_link=300, moving=False):
    """(n, 3) surface points (and vertices) of every link (``moving``: of the links the
    joints move, not the base standing on the table) at q, cell frame."""
    out = []
    for link, mesh in robot.collision_meshes_at(q).items():
        if moving and link == "base_link":
            continue
        out.append(trimesh.sample.sample_surface(mesh, per_link, seed=3)[0])
        out.append(mesh.vertices)
    return np.concatenate(out)


def _stretched(lift):
    # pan 0 points the arm over the table (+x); elbow and wrists straight
    return np.array([0.0, lift, 0.0, 0.0, 0.0, 0.0])


def _lowest(robot, q) -> float:
    return float(_points(robot, q, 30, moving=True)[:, 2].min())


@functools.cache
def _lift_with_lowest(z):
    robot = _ur5()
    lifts = np.linspace(-0.6, 0.6, 241)
    lows = np.array([_lowest(robot, _stretched(a)) for a in lifts])
    return float(lifts[np.argmin(np.abs(lows - z))])


def test_a_configuration_through_the_table_is_not_in_the_reach_one_just_above_is(setup):
    robot, spec, solids, rv = setup
    above = _stretched(_lift_with_lowest(TABLE_TOP + 0.02))
    through = _stretched(_lift_with_lowest(TABLE_TOP - 0.25))
    pa, pt = _points(robot, above), _points(robot, through)
    low_a = _points(robot, above, moving=True)[:, 2].min()
    assert TABLE_TOP < low_a < TABLE_TOP + 0.04 and pt[:, 2].min() < TABLE_TOP - 0.2
    assert np.all((pt[:, 0] > -0.1) & (pt[:, 0] < 1.2))  # it really goes through the table top
    assert rv.grid.contains_points(pa).all()
    deep = pt[pt[:, 2] < TABLE_TOP - 0.1]
    assert len(deep) > 0 and not rv.grid.contains_points(deep).any()
    free = reach_volume(robot, spec)  # the free-space reach contains both
    assert free.grid.contains_points(pt).all() and free.grid.contains_points(pa).all()
    assert rv.grid.count < free.grid.count
    if "cells" in rv.stats["collision"]:
        assert rv.stats["collision"]["cells_dropped"] > 0
    assert rv.stats["collision"]["voxels_in_solids_removed"] > 0


def test_collision_free_configurations_stay_covered(setup):
    robot, _, solids, rv = setup
    rng = np.random.default_rng(7)
    Q = rng.uniform(robot.lower, robot.upper, size=(300, robot.nq))
    kept = 0
    for q in Q:
        p = _points(robot, q, 60)
        if np.all(solids.distance_to_eroded(_points(robot, q, 60, moving=True)) > 0):
            kept += 1
            assert rv.grid.contains_points(p).all()
    assert kept > 100


def test_the_sampled_check_calls_through_the_table_in_collision_and_finds_holes():
    robot, solids = _ur5(), _table_solids()
    floor = np.array([[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]])
    spec = cell_grid_spec(floor, [robot], H)
    rv = reach_volume(robot, spec, solids=solids)
    above = _stretched(_lift_with_lowest(TABLE_TOP + 0.02))
    through = _stretched(_lift_with_lowest(TABLE_TOP - 0.25))
    Q, _, m = next(
        free_configurations(
            robot, solids, 2, None, sampler=lambda r, n, g: np.stack([above, through])
        )
    )
    assert m == 2 and np.array_equal(Q, above[None])
    c = check_cover(robot, rv.grid, solids, 2000, np.random.default_rng(3))
    assert c.misses == 0 and c.free > 500
    holed = rv.grid.occupancy.copy()
    holed[:, :, spec.index_of([[0, 0, TABLE_TOP + 0.3]])[0, 2] :] = False  # 0.3 m above the top
    c = check_cover(robot, VoxelGrid(spec, holed), solids, 2000, np.random.default_rng(3))
    assert c.misses > 1000 and np.all(c.miss_points[:, 2] > TABLE_TOP + 0.3 - H)


def test_dropped_cells_are_in_collision_everywhere():
    """Random configurations of every dropped cell make a link overlap the eroded table
    (python-fcl, triangle meshes against the eroded box)."""
    robot = _ur5()
    solids = _table_solids()
    opt = CollisionOptions()
    plan = split_plan(robot, 128, opt)
    assert [j.name for j in plan.joints] == [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
    ]
    kept = classify_cells(robot, plan, solids, opt).kept
    dropped = np.argwhere(~kept)
    assert 0 < len(dropped) < kept.size
    rng = np.random.default_rng(1)
    meshes = robot.collision_meshes()
    bodies = {k: fcl.BVHModel() for k in meshes if k not in ("base_link", "shoulder_link", "mount")}
    for k, b in bodies.items():
        b.beginModel(len(meshes[k].vertices), len(meshes[k].faces))
        b.addSubModel(meshes[k].vertices, meshes[k].faces)
        b.endModel()
    table = [s for s in solids.solids if s.id == "table"][0]
    box = fcl.CollisionObject(
        fcl.Box(*(2 * (table.half - solids.tol))), fcl.Transform(table.T[:3, 3])
    )
    floor = [s for s in solids.solids if s.id == "floor"][0]
    fbox = fcl.CollisionObject(
        fcl.Box(*(2 * (floor.half - solids.tol))), fcl.Transform(floor.T[:3, 3])
    )
    for cell in dropped[rng.choice(len(dropped), size=min(40, len(dropped)), replace=False)]:
        q = rng.uniform(robot.lower, robot.upper)
        for s, c in enumerate(cell):
            a, b = plan.cell_range(s, int(c))
            q[plan.joints[s].index] = rng.uniform(a, b)
        poses = robot.link_poses(q)
        hit = False
        for k, b in bodies.items():
            T = poses[k]
            obj = fcl.CollisionObject(b, fcl.Transform(T[:3, :3], T[:3, 3]))
            for other in (box, fbox):
                hit |= fcl.collide(obj, other, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
        assert hit, f"cell {cell} dropped but q = {q} is collision-free"


def test_deep_voxels_of_a_box_by_hand():
    T = np.eye(4)
    T[:3, 3] = [0.5, 0.5, 0.5]
    solids = CellSolids((Solid("cube", [0.5, 0.5, 0.5], T),), tol=0.05)
    spec = GridSpec((0.0, 0.0, 0.0), 0.1, (12, 12, 12))
    deep = solids.deep_voxels(spec)
    # voxel k spans [0.1 k, 0.1 (k + 1)], strictly inside (0.05, 0.95) for k = 1..8
    expect = np.zeros((12, 12, 12), dtype=bool)
    expect[1:9, 1:9, 1:9] = True
    assert np.array_equal(deep, expect)
    d = solids.distance_to_eroded(np.array([[0.5, 0.5, 0.5], [1.25, 0.5, 0.5], [1.0, 1.0, 1.0]]))
    assert np.allclose(d, [0.0, 0.3, np.sqrt(3) * 0.05])


def test_deep_voxels_of_a_grid_aligned_box_equal_the_corner_test_of_a_turned_one():
    # a box of 0.83 x 0.5 x 0.36 m turned by 90 degrees about z (the corner test) against
    # the same box with swapped extents and no rotation (the index ranges)
    T = np.eye(4)
    T[:3, 3] = [0.61, 0.4, 0.2]
    Rz = T.copy()
    Rz[:2, :2] = [[0.0, -1.0], [1.0, 0.0]]
    spec = GridSpec((0.0, 0.0, -0.1), 0.05, (30, 30, 14))
    turned = CellSolids((Solid("a", [0.25, 0.415, 0.18], Rz),), tol=0.005).deep_voxels(spec)
    aligned = CellSolids((Solid("b", [0.415, 0.25, 0.18], T),), tol=0.005).deep_voxels(spec)
    # x: (0.2, 1.02) holds voxels 5..19; y: (0.155, 0.645) 4..11; z: (0.025, 0.375) 3..8
    assert turned.sum() == 15 * 8 * 6 and np.array_equal(turned, aligned)


def test_bad_solids_are_refused():
    with pytest.raises(GeometryError, match="bad solid"):
        Solid("x", [0.1, -0.1, 0.1], np.eye(4))
    with pytest.raises(GeometryError, match="contact tolerance"):
        CellSolids((), tol=-0.001)


@pytest.mark.slow
def test_collision_aware_reach_covers_20000_collision_free_configurations():
    """The benchmark's check (benchmarks/bench_reach_cell.py, 10^6 configurations) with
    fewer samples: 0 surface points of sampled collision-free configurations outside."""
    robot = _ur5()
    floor = np.array([[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]])
    solids = _table_solids()
    for h, cells in ((0.05, CollisionOptions()), (0.03, None), (0.02, None)):
        spec = cell_grid_spec(floor, [robot], h)
        rv = reach_volume(robot, spec, solids=solids, joint_cells=cells)
        c = check_cover(robot, rv.grid, solids, 20000, np.random.default_rng(11))
        assert c.misses == 0, c.miss_points
        assert c.sampled == 20000 and c.free > 10000 and c.points > 10**6
