"""cara.scenarios: statistics with fixed seeds, geometry invariants, determinism, held-out layout."""

from __future__ import annotations

import numpy as np
import pytest
from test_scenarios_support import held_out_context, ur5_context

from cara.body import BODY_REGIONS
from cara.errors import LayoutError, ScenarioError
from cara.scenarios import (
    CAPSULE_REGIONS,
    HUMAN_KINDS,
    body_capsules,
    generate,
    load_strategy,
    parse_strategy,
)
from cara.scenarios.files import scenarios_to_bytes

N = 20000


@pytest.fixture(scope="module")
def ur5(tmp_path_factory):
    return ur5_context(tmp_path_factory.mktemp("ur5"))


@pytest.fixture(scope="module")
def held_out(tmp_path_factory):
    return held_out_context(tmp_path_factory.mktemp("held"))


@pytest.fixture(scope="module")
def static_set(ur5):
    return generate(ur5[0], "static3", "train", N, seed=11)


@pytest.fixture(scope="module")
def dynamic_set(ur5):
    return generate(ur5[0], "dynamic3", "train", N, seed=12)


def _in_box(p, lo, hi):
    return np.all((p >= lo) & (p <= hi), axis=-1)


def _box_point(c, h, p):
    return np.linalg.norm(np.maximum(np.abs(p - c) - h, 0.0), axis=-1)


def _box_segment(c, h, a, b, samples=257):
    """Distance from boxes (..., 3) to segment a-b, by dense sampling of the segment (an upper
    bound of the true distance within (|b - a| / (samples - 1)) / 2)."""
    if np.allclose(a, b):
        return _box_point(c, h, a)
    t = np.linspace(0.0, 1.0, samples)
    pts = a + t[:, None] * (b - a)
    return np.min(_box_point(c[..., None, :], h[..., None, :], pts), axis=-1)


def _check_obstacle_rules(ss, ctx):
    """Goal clearance, start keep-out and pairwise non-overlap of every obstacle."""
    b = ss.batch
    act = b.obstacle_active
    c, h = b.obstacle_center, b.obstacle_half_size
    d_goal = _box_point(c, h, b.goal[:, None])
    assert np.all(d_goal[act] > ss.strategy.goal.clearance)
    for seg, rad in zip(ctx.keepout_segments, ctx.keepout_radii, strict=True):
        d = _box_segment(c[act], h[act], seg[0], seg[1])
        assert np.all(d > rad)
    for i in range(3):
        for j in range(i + 1, 3):
            both = act[:, i] & act[:, j]
            overlap = np.all(np.abs(c[:, i] - c[:, j]) < h[:, i] + h[:, j], axis=-1)
            assert not np.any(both & overlap)


def test_goals_inside_reach_and_task_region(ur5, static_set):
    ctx, reach, _ = ur5
    g = static_set.batch.goal
    assert g.shape == (N, 3)
    assert reach.contains_points(g).all()
    assert _in_box(g, ctx.task_lower, ctx.task_upper).all()
    # Uniform over the reachable task region: the goals fill it (every 5 cm cell hit).
    assert g[:, 0].min() < ctx.task_lower[0] + 0.01 and g[:, 0].max() > ctx.task_upper[0] - 0.01


def test_static_band_shares_within_binomial_tolerance(static_set):
    b = static_set.batch
    act = b.obstacle_active & ~b.obstacle_dynamic
    assert act.sum() >= 0.99 * 3 * N  # almost no slot left empty
    band = b.obstacle_band[act]
    total = len(band)
    for code, p in ((0, 0.4), (1, 0.4), (2, 0.2)):
        share = np.mean(band == code)
        sigma = np.sqrt(p * (1 - p) / total)
        assert abs(share - p) < 4 * sigma + 0.003, (code, share)


def test_static_obstacles_lie_in_their_distance_band(static_set):
    b = static_set.batch
    d = np.linalg.norm(b.obstacle_center - b.goal[:, None], axis=-1)
    act = b.obstacle_active
    near, mid, far = (act & (b.obstacle_band == k) for k in range(3))
    assert np.all(d[near] <= 0.10)
    assert np.all((d[mid] >= 0.10) & (d[mid] <= 0.25))
    assert np.all(d[far] > 0.25)
    # Inside the static region: over the table top, from the top to the ceiling.
    lo = b.table_center - b.table_half_size
    hi = b.table_center + b.table_half_size
    c, h = b.obstacle_center[act], b.obstacle_half_size[act]
    assert np.all(c[:, :2] - h[:, :2] >= lo[:2] - 1e-9)
    assert np.all(c[:, :2] + h[:, :2] <= hi[:2] + 1e-9)
    assert np.all(c[:, 2] - h[:, 2] >= hi[2] - 1e-9)


def test_static_obstacles_avoid_goal_keepout_and_each_other(ur5, static_set):
    _check_obstacle_rules(static_set, ur5[0])


def test_dynamic_obstacles_start_in_border_band_towards_goal(ur5, dynamic_set):
    b = dynamic_set.batch
    dyn = b.obstacle_dynamic
    assert dyn.sum() >= 0.99 * 3 * N
    c = b.obstacle_center[dyn]
    lo = (b.table_center - b.table_half_size)[:2]
    hi = (b.table_center + b.table_half_size)[:2]
    outside = np.maximum(np.maximum(lo - c[:, :2], c[:, :2] - hi), 0.0).max(axis=1)
    assert np.all(outside > 0.0)  # off the table
    assert np.all(outside <= 0.20 + 1e-12)  # within the 20 cm border
    assert outside.max() > 0.19  # the band is used up to its edge
    v = b.obstacle_velocity[dyn]
    speed = np.linalg.norm(v, axis=1)
    assert np.all((speed >= 0.1 - 1e-12) & (speed <= 0.6 + 1e-12))
    to_goal = np.broadcast_to(b.goal[:, None], b.obstacle_center.shape)[dyn] - c
    cos = np.sum(v * to_goal, axis=1) / (speed * np.linalg.norm(to_goal, axis=1))
    # Aimed towards the goal within the 20 deg jitter cone (uniform on the cap: the mean of
    # cos over the cap is (1 + cos 20 deg) / 2), not exactly at it.
    jitter = np.radians(20.0)
    assert np.all(cos >= np.cos(jitter) - 1e-9)
    assert abs(cos.mean() - (1 + np.cos(jitter)) / 2) < 1e-3
    _check_obstacle_rules(dynamic_set, ur5[0])


def test_dynamic_speed_never_above_limit_over_whole_trajectories(dynamic_set):
    dt, steps = 0.05, 400  # 20 s
    towards = away = respawns = 0
    for i in range(0, 120):
        sc = dynamic_set[i]
        tr = sc.dynamic_process().trajectory(steps, dt)
        assert np.linalg.norm(tr.velocity, axis=-1).max() <= 0.6 + 1e-12
        moved = np.linalg.norm(np.diff(tr.center, axis=0), axis=-1) / dt
        # Between samples without a replacement the obstacle moves at most 0.6 m/s (bounces at
        # the ceiling or table top fold the path, which only shortens it).
        assert moved[~tr.respawned[1:]].max() <= 0.6 + 1e-9
        respawns += int(tr.respawned.sum())
        lo, hi = sc.workspace_lower, sc.workspace_upper
        h = np.array([o.half_size for o in sc.obstacles])
        assert np.all(tr.center[..., 2] >= lo[2] + h[:, 2] - 1e-9)
        assert np.all(tr.center[..., 2] <= hi[2] - h[:, 2] + 1e-9)
        assert np.all(tr.center[..., :2] >= lo[:2] - 0.6 * dt - 1e-9)
        to_goal = sc.goal - tr.center
        dots = np.sum(tr.velocity * to_goal, axis=-1)
        towards += int((dots > 0).sum())
        away += int((dots < 0).sum())
    assert respawns > 20  # obstacles do leave and get replaced
    assert towards > 0 and away > 0  # direction changes both ways


def test_respawned_obstacles_restart_in_border_band(dynamic_set):
    sc = dynamic_set[0]
    proc = sc.dynamic_process()
    lo = (sc.table_center - sc.table_half_size)[:2]
    hi = (sc.table_center + sc.table_half_size)[:2]
    seen = 0
    for _ in range(2000):
        new = proc.step(0.05)
        for c in proc.center[new]:
            out = np.maximum(np.maximum(lo - c[:2], c[:2] - hi), 0.0).max()
            assert 0.0 < out <= 0.2 + 1e-12
            seen += 1
    assert seen > 0


def test_process_is_deterministic_for_seed_and_dt(dynamic_set):
    sc = dynamic_set[5]
    a = sc.dynamic_process().trajectory(100, 0.02)
    b = sc.dynamic_process().trajectory(100, 0.02)
    np.testing.assert_array_equal(a.center, b.center)
    other = dynamic_set[6].dynamic_process().trajectory(100, 0.02)
    assert not np.allclose(a.center[-1], other.center[-1])


def test_validation_grid_exactly_5cm_inside_reach_and_task(ur5):
    ctx, reach, _ = ur5
    v = generate(ctx, "static3", "validation", None, seed=3)
    g = v.batch.goal
    assert reach.contains_points(g).all()
    assert _in_box(g, ctx.task_lower, ctx.task_upper).all()
    assert len(np.unique(g, axis=0)) == len(g)  # static: one scenario per goal
    for a in range(3):
        xs = np.unique(np.round(g[:, a], 12))
        np.testing.assert_allclose(np.diff(xs), 0.05, atol=1e-12)
    # Grid ∩ reach: every reachable grid point is a goal (13 x 11 x 7 = 1001 points).
    assert 0 < len(g) < 1001
    # Static starts are points of the goal grid, uniformly drawn.
    act = v.batch.obstacle_active
    starts = v.batch.obstacle_center[act]
    d = np.min(np.linalg.norm(starts[:, None] - g[None], axis=-1), axis=1)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    assert np.all(v.batch.obstacle_band[act] == 3)
    assert len(np.unique(starts, axis=0)) > 0.5 * len(g)
    _check_obstacle_rules(v, ctx)


def test_validation_dynamic_repeats_each_goal_10_times(ur5):
    ctx = ur5[0]
    v = generate(ctx, "dynamic3", "validation", None, seed=4)
    g = v.batch.goal
    uniq, counts = np.unique(g, axis=0, return_counts=True)
    assert np.all(counts == 10)
    first = g.reshape(-1, 10, 3)
    np.testing.assert_array_equal(first, np.repeat(first[:, :1], 10, axis=1))
    c = v.batch.obstacle_center.reshape(len(uniq), 10, 3, 3)
    vel = v.batch.obstacle_velocity.reshape(len(uniq), 10, 3, 3)
    # The 10 repeats of a goal all differ in obstacle positions and velocities.
    for rep in range(1, 10):
        assert np.all(np.any(c[:, rep] != c[:, 0], axis=(1, 2)))
        assert np.all(np.any(vel[:, rep] != vel[:, 0], axis=(1, 2)))
    assert len(np.unique(v.batch.process_seed)) == len(g)
    with pytest.raises(ScenarioError, match="fixed by its goal grid"):
        generate(ctx, "dynamic3", "validation", 100, seed=4)


def test_same_seed_same_bytes_different_seed_different(ur5):
    ctx = ur5[0]
    a = scenarios_to_bytes(generate(ctx, "human", "train", 300, seed=7))
    b = scenarios_to_bytes(generate(ctx, "human", "train", 300, seed=7))
    c = scenarios_to_bytes(generate(ctx, "human", "train", 300, seed=8))
    assert a == b
    assert a != c


def test_human_motions(ur5):
    ctx, _, zone = ur5
    ss = generate(ctx, "human", "train", 4000, seed=21)
    b = ss.batch
    assert b.human_present.all()
    kinds = b.human_kind
    share_near = np.mean(kinds > 0)
    assert abs(share_near - 0.5) < 4 * np.sqrt(0.25 / 4000)
    assert set(np.unique(kinds).tolist()) == {0, 1, 2, 3}
    np.testing.assert_array_equal(b.near_hazard, kinds > 0)
    lo, hi = ctx.stature_range
    assert np.all((b.human_stature >= lo) & (b.human_stature <= hi))
    # Roots stay in the (convex) access area.
    area = ctx.areas[0]
    r = b.human_root
    assert np.all((r[..., 0] >= area[:, 0].min() - 1e-9) & (r[..., 0] <= area[:, 0].max() + 1e-9))
    assert np.all((r[..., 1] >= area[:, 1].min() - 1e-9) & (r[..., 1] <= area[:, 1].max() + 1e-9))
    np.testing.assert_array_equal(r[..., 2], 0.0)
    speed = np.linalg.norm(np.diff(r, axis=1), axis=-1) / np.diff(b.human_times)
    assert speed[kinds != 3].max() <= 1.4 + 1e-9
    assert speed[kinds == 3].max() == pytest.approx(1.6, abs=1e-9)
    # Reaching: the hand target is a voxel of the hazard zone.
    reach_rows = kinds == HUMAN_KINDS.index("reach_into_zone")
    tgt = b.human_hand_target[reach_rows]
    fin = np.all(np.isfinite(tgt), axis=-1)
    assert fin.any()
    assert zone.grid.contains_points(tgt[fin]).all()
    # Leaning over the table ends bent by 60 degrees with the hand on the table top.
    lean_rows = kinds == HUMAN_KINDS.index("lean_over_table")
    arrived = np.isfinite(b.human_hand_target[lean_rows, -1, 0])
    np.testing.assert_allclose(b.human_lean[lean_rows][arrived, -1], np.deg2rad(60.0))
    np.testing.assert_allclose(b.human_hand_target[lean_rows][arrived, -1, 2], ctx.table_top)
    sc = ss[int(np.flatnonzero(lean_rows)[0])]
    assert sc.human.kind == "lean_over_table" and sc.human.zone == zone.id


def test_body_capsules_cover_the_stature_and_use_body_regions():
    assert set(CAPSULE_REGIONS) <= set(BODY_REGIONS)
    assert set(CAPSULE_REGIONS) == set(BODY_REGIONS)  # every ISO/TS 15066 region is modelled
    h = np.array([1.53, 1.88])
    seg, rad = body_capsules(h, np.zeros((2, 3)), np.zeros(2), np.zeros(2), np.full((2, 3), np.nan))
    top = np.max(seg[..., 2] + rad[:, :, None], axis=(1, 2))
    bottom = np.min(seg[..., 2] - rad[:, :, None], axis=(1, 2))
    assert np.all(top >= h)  # over-approximates the height
    assert np.all(bottom <= 0.0 + 1e-9)
    # A reaching hand gets to a target within arm's length, in the cell frame.
    target = np.array([[0.4, -0.3, 1.2]])
    seg, rad = body_capsules(
        np.array([1.75]), np.array([[0.0, 0.0, 0.0]]), np.array([0.0]), np.array([0.3]), target
    )
    hand = CAPSULE_REGIONS.index("hands_fingers")
    np.testing.assert_allclose(seg[0, hand, 1], target[0], atol=1e-9)
    # Yaw turns the body: facing +y puts the face forward in +y.
    seg_y, _ = body_capsules(
        np.array([1.75]),
        np.array([[1.0, 2.0, 0.0]]),
        np.array([np.pi / 2]),
        np.array([0.0]),
        np.full((1, 3), np.nan),
    )
    face = CAPSULE_REGIONS.index("face")
    assert seg_y[0, face, 0, 1] > 2.0 and abs(seg_y[0, face, 0, 0] - 1.0) < 1e-9


def test_capsules_at_interpolates_the_motion(ur5):
    ss = generate(ur5[0], "human", "train", 50, seed=2)
    m = ss[0].human
    seg0, rad0, regions = m.capsules_at(0.0)
    assert regions == CAPSULE_REGIONS and seg0.shape == (len(regions), 2, 3)
    seg_mid, _, _ = m.capsules_at(0.5 * (m.times[3] + m.times[4]))
    s3, _, _ = m.capsules_at(m.times[3])
    s4, _, _ = m.capsules_at(m.times[4])
    pelvis = regions.index("pelvis")
    np.testing.assert_allclose(seg_mid[pelvis], 0.5 * (s3[pelvis] + s4[pelvis]), atol=1e-9)


def test_held_out_layout(held_out):
    ctx, reach, zone = held_out
    # The rotated table becomes its bounding box; the population comes from the layout.
    np.testing.assert_allclose(ctx.table_half_size, [0.35, 0.5, 0.375])
    np.testing.assert_allclose(ctx.stature_range, [1.63, 1.98])
    ss = generate(ctx, "default", "train", 5000, seed=5)
    g = ss.batch.goal
    assert reach.contains_points(g).all() and _in_box(g, ctx.task_lower, ctx.task_upper).all()
    # Part of the task box lies out of reach: no goal there.
    assert not reach.contains_points(np.array([[-1.0, 2.0, 1.2]]))[0]
    _check_obstacle_rules(ss, ctx)
    hs = generate(ctx, "human", "train", 1000, seed=5)
    r = hs.batch.human_root[..., :2].reshape(-1, 2)
    import shapely

    area = shapely.Polygon(ctx.areas[0]).buffer(1e-9)
    # Waypoints are in the L-shaped area (paths between them may cut the inner corner).
    assert shapely.contains_xy(area, r[:, 0], r[:, 1]).mean() > 0.9
    v = generate(ctx, "dynamic3", "validation", None, seed=1)
    assert len(v) % 10 == 0 and reach.contains_points(v.batch.goal).all()


def test_context_errors_name_the_choices(tmp_path):
    from test_scenarios_support import HELD_OUT_LAYOUT, arm_reach, write_layout

    from cara.envs.layout_cell import cell_from_layout
    from cara.layout import load_layout
    from cara.scenarios import context_from_layout

    loaded = load_layout(write_layout(tmp_path, HELD_OUT_LAYOUT))
    reach = arm_reach([-1.0, 1.0, 1.08], 0.85, 0.10)
    with pytest.raises(LayoutError, match="several tasks") as e:
        context_from_layout(loaded, reach)
    assert "far_pick" in str(e.value) and "layout.yaml" in str(e.value)
    with pytest.raises(LayoutError, match=r"tasks: no task with this id; found 'nope'"):
        context_from_layout(loaded, reach, task="nope")
    # The envs choose a task by the same function (cara.layout.select.select_task).
    with pytest.raises(LayoutError, match="several tasks") as env_err:
        cell_from_layout(loaded)
    assert str(env_err.value) == str(e.value)


def test_strategy_files_and_errors(tmp_path):
    for name in ("default", "static3", "dynamic3", "human"):
        assert load_strategy(name).name == name
    assert load_strategy("default") == parse_strategy({"name": "default"}).model_copy(
        update={"description": load_strategy("default").description}
    )
    with pytest.raises(ScenarioError) as e:
        parse_strategy({"obstacles": {"cout": 3}}, file="s.yaml")
    assert (
        "s.yaml: obstacles.cout: unknown key 'cout' (did you mean 'count'?); found 'cout'; "
        "expected one of: count," in str(e.value)
    )
    with pytest.raises(ScenarioError) as e:
        parse_strategy({"obstacles": {"dynamics": {"max_speed": 0.8}}}, file="s.yaml")
    assert "obstacles.dynamics.max_speed" in str(e.value) and "expected a number <= 0.6" in str(
        e.value
    )
    with pytest.raises(ScenarioError, match="add up to 1"):
        parse_strategy({"obstacles": {"bands": {"near": {"max": 0.1, "share": 0.5}}}})
    with pytest.raises(ScenarioError) as e:
        load_strategy("nonexistent")
    assert "static3" in str(e.value) and "found 'nonexistent'" in str(e.value)
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: [1, 2\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="YAML syntax error"):
        load_strategy(bad)
    # read through the one config reader: the line of the bad key, duplicate keys refused
    bad.write_text("name: x\nobstacles:\n  count: 2\n  cout: 3\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"bad.yaml:4: obstacles.cout: unknown key"):
        load_strategy(bad)
    bad.write_text("name: x\nname: y\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"bad.yaml:2: name: key 'name' given twice"):
        load_strategy(bad)
