"""cara.access: anthropometry data, conservative voxelisation, accessible volume, body regions.

Real geometry throughout (shapely polygons, trimesh meshes, scipy/scikit-image distances) on
5 cm grids.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
import trimesh
from shapely.geometry import box as sbox

from cara.access import (
    Person,
    Population,
    Scene,
    StandingArea,
    accessible_volume,
    box_obstacle,
    fixed_objects_grid,
    load_anthropometry,
    population_from_statures,
    voxelize_obstacle,
)
from cara.access.scene import Obstacle
from cara.body import BODY_REGIONS
from cara.errors import ConfigError, GeometryError
from cara.geometry.grid import GridSpec

ROOT = Path(__file__).resolve().parent.parent
S = 0.05
ANTHRO = load_anthropometry()
POP = ANTHRO.default_population


def spec_for(lo, hi):
    return GridSpec.covering(lo, hi, S)


def scene(obstacles, areas, floor=None, pop=POP):
    """A scene; with areas and no ``floor`` the cell floor is exactly the areas (so that the
    per-area mechanisms are tested alone: every other floor would be accessible too)."""
    if floor is None:
        floor = shapely.union_all([p for _, p in areas]) if areas else sbox(-1.0, -1.0, 3.0, 1.0)
    elif not hasattr(floor, "geom_type"):
        floor = sbox(*floor)
    areas = None if areas is None else tuple(StandingArea(i, p) for i, p in areas)
    return Scene(floor, tuple(obstacles), areas, pop)


def voxel_of(spec, p):
    return tuple(spec.index_of(np.asarray(p, float))[0])


# ------------------------------------------------------------------ data


def test_statures_and_gaps_cell_by_cell():
    st = ANTHRO.statures
    assert st[("british", "male", "p95")] == 1.855
    assert st[("british", "male", "p5")] == 1.625
    assert st[("british", "female", "p5")] == 1.505
    assert st[("us", "male", "p95")] == 1.870
    assert ANTHRO.allowances["shoes"] == 0.025
    assert POP.tallest == pytest.approx(1.880)
    assert POP.shortest == pytest.approx(1.505)
    assert dict(ANTHRO.min_gaps) == {
        "skull_forehead": 0.3,
        "face": 0.3,
        "neck": 0.3,
        "back_shoulders": 0.5,
        "chest": 0.5,
        "abdomen": 0.5,
        "pelvis": 0.5,
        "upper_arms_elbows": 0.12,
        "lower_arms_wrists": 0.12,
        "hands_fingers": 0.1,
        "thighs_knees": 0.18,
        "lower_legs": 0.18,
    }
    assert ANTHRO.figure("upward_high_risk").value == 2.7
    assert ANTHRO.figure("upward_high_risk").verified is True
    assert ANTHRO.figure("torso_lean").verified is False


def test_barefoot_bands_reproduce_the_standards_table():
    import yaml

    doc = yaml.safe_load(ANTHRO.path.read_text())
    barefoot = Population(POP.persons, 0.0)
    bands = ANTHRO.height_bands(barefoot)
    assert set(bands) == set(BODY_REGIONS)
    for region, (lo, hi) in bands.items():
        ref_lo, ref_hi = doc["height_bands"]["regions"][region]["reference_mm"]
        assert lo * 1000 == pytest.approx(ref_lo, abs=30), region
        assert hi * 1000 == pytest.approx(ref_hi, abs=30), region
    assert bands["skull_forehead"][1] == pytest.approx(1.855)
    assert bands["lower_legs"][0] == 0.0


def test_bad_population_and_data_file_raise_config_errors(tmp_path):
    with pytest.raises(ConfigError, match=r"population\.tall.*3\.1"):
        population_from_statures({"tall": 3.1})
    bad = tmp_path / "a.yaml"
    bad.write_text(ANTHRO.path.read_text().replace("neck: {low: shoulder", "neck: {low: nose"))
    with pytest.raises(ConfigError) as err:
        load_anthropometry(bad)
    msg = str(err.value)
    assert "a.yaml" in msg and "height_bands.regions.neck.low" in msg and "'nose'" in msg


# ------------------------------------------------------------------ voxelisation


def test_box_voxelisation_is_conservative_and_tight():
    spec = spec_for([-1, -1, 0], [1, 1, 1])
    rng = np.random.default_rng(3)
    for rot in (np.eye(3), trimesh.transformations.rotation_matrix(0.4, [0.3, 0.2, 1])[:3, :3]):
        ob = box_obstacle("b", "box", [0.43, 0.31, 0.27], [0.11, -0.07, 0.42], rot)
        g = voxelize_obstacle(ob, spec)
        local = rng.uniform(-0.5, 0.5, size=(5000, 3)) * [0.43, 0.31, 0.27]
        pts = local @ rot.T + [0.11, -0.07, 0.42]
        assert g.contains_points(pts).all()
        assert g.volume_m3 < (0.43 + 2 * S * 1.8) * (0.31 + 2 * S * 1.8) * (0.27 + 2 * S * 1.8)
    aligned = voxelize_obstacle(box_obstacle("t", "table", [0.4, 0.2, 0.3], [0, 0, 0.15]), spec)
    assert aligned.volume_m3 == pytest.approx(0.4 * 0.2 * 0.3)


def test_mesh_voxelisation_covers_the_solid(tmp_path):
    spec = spec_for([-1, -1, 0], [1, 1, 1])
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.23)
    mesh.apply_translation([0.1, 0.05, 0.5])
    g = voxelize_obstacle(Obstacle("s", "fixture", mesh), spec)
    rng = np.random.default_rng(0)
    d = rng.normal(size=(4000, 3))
    pts = d / np.linalg.norm(d, axis=1)[:, None] * 0.229 * rng.uniform(0, 1, (4000, 1)) ** (1 / 3)
    assert g.contains_points(pts + [0.1, 0.05, 0.5]).all()
    assert g.volume_m3 < 4 / 3 * np.pi * (0.23 + 2 * np.sqrt(3) * S) ** 3


def test_fixed_objects_grid_of_the_example_layout():
    from cara.layout import load_layout

    loaded = load_layout(ROOT / "layouts" / "ur5_workbench.yaml")
    spec = spec_for([-1.5, -1.5, 0], [2.5, 1.5, 2.8])
    grids = fixed_objects_grid(loaded, spec)
    assert set(grids) == {"workbench", "jig", "back_fence"}
    assert (
        grids["workbench"].contains_points(np.array([[0.6, 0.0, 0.4], [0.01, -0.39, 0.79]])).all()
    )
    assert grids["back_fence"].bounds()[1][2] == pytest.approx(1.4)
    assert grids["jig"].count > 0


# ------------------------------------------------------------------ access volume


def test_standing_volume_reaches_exactly_the_stature():
    spec = spec_for([-1, -1, 0], [3, 1, 3])
    av = accessible_volume(scene([], [("op", sbox(0, -0.5, 1, 0.5))]), spec)
    st = av.standing["op"]
    assert st.bounds()[1][2] == pytest.approx(np.ceil(POP.tallest / S) * S)
    assert st.bounds()[0] == [0.0, -0.5, 0.0] and st.bounds()[1][:2] == [1.0, 0.5]
    z_top = st.bounds()[1][2]
    above = np.zeros(spec.shape, bool)
    above[:, :, int(round(z_top / S)) :] = True
    for region, g in av.regions.items():
        has = (g.occupancy & above).any()
        assert has == (region in ("hands_fingers", "lower_arms_wrists", "upper_arms_elbows")), (
            region
        )
    # nothing above the ISO 13857 upward reach, and the arms do get up to it
    assert av.grid.bounds()[1][2] == pytest.approx(2.7)
    taller = accessible_volume(
        scene([], [("op", sbox(0, -0.5, 1, 0.5))], pop=Population((Person("x", 2.0),), 0.0)),
        spec,
    )
    assert taller.standing["op"].bounds()[1][2] == pytest.approx(2.0)


def test_body_regions_follow_height_bands():
    spec = spec_for([-1, -1, 0], [3, 1, 3])
    av = accessible_volume(scene([], [("op", sbox(0, -0.5, 1, 0.5))]), spec)
    b = av.bands
    zr = {r: (g.bounds()[0][2], g.bounds()[1][2]) for r, g in av.regions.items()}
    assert zr["lower_legs"][0] == 0.0 and zr["lower_legs"][1] <= b["lower_legs"][1] + S
    assert zr["thighs_knees"][0] >= b["thighs_knees"][0] - S
    # no object to bend over: head and face never below their standing band
    for r in ("skull_forehead", "face"):
        assert zr[r][0] >= b[r][0] - S and zr[r][0] > 1.2
    # hands anywhere within reach: at the floor beside the area and up at 2.6 m
    hands = av.regions["hands_fingers"]
    assert hands.contains_points(np.array([[1.5, 0, 0.02], [0.5, 0, 2.6], [-0.6, 0, 1.5]])).all()
    assert not hands.contains_points(np.array([[2.5, 0, 1.5]]))[0]
    assert (hands.occupancy == av.grid.occupancy).all()
    for g in av.regions.values():
        assert not (g.occupancy & ~av.grid.occupancy).any()


def test_bending_over_a_table_brings_the_head_down_to_table_plus_clearance():
    spec = spec_for([-1, -1, 0], [3, 1, 3])
    table = box_obstacle("bench", "table", [1.2, 0.8, 0.8], [1.6, 0, 0.4])
    av = accessible_volume(scene([table], [("op", sbox(0, -0.5, 1.0, 0.5))]), spec)
    head = av.regions["skull_forehead"]
    # over the table, within the torso lean: down to 0.8 + 0.3 (one voxel of rounding)
    assert head.contains_points(np.array([[1.3, 0, 1.12]]))[0]
    over = (
        head.occupancy
        & fixed_objects_grid(scene([table], None), spec)["bench"].occupancy.any(axis=2)[:, :, None]
    )
    assert over.any()
    assert head.spec.centers(over)[:, 2].min() >= 0.8 + 0.3 - S
    # far over the table (beyond lean + margin) no head
    assert not head.contains_points(np.array([[1.9, 0, 1.3]]))[0]
    # lower legs never over the table top
    assert not av.regions["lower_legs"].contains_points(np.array([[1.3, 0, 0.9]]))[0]


def test_fence_taller_than_upward_reach_closes_off_what_is_behind_it():
    spec = spec_for([-1, -1, 0], [3, 1, 3])
    fence = box_obstacle("f", "fence", [0.05, 2.0, 2.8], [1.3, 0, 1.4])
    av = accessible_volume(scene([fence], [("op", sbox(0, -1, 1.25, 1))]), spec)
    behind = np.array([[1.45, 0, 1.0], [1.45, 0, 2.6], [1.6, 0.5, 0.1]])
    assert not av.grid.contains_points(behind).any()
    assert av.grid.contains_points(np.array([[1.2, 0, 2.6]]))[0]


def test_hands_reach_over_a_low_fence_within_the_upper_limb_reach():
    spec = spec_for([-1, -1, 0], [3.5, 1, 3])
    fence = box_obstacle("f", "fence", [0.05, 2.0, 1.2], [1.3, 0, 0.6])
    av = accessible_volume(scene([fence], [("op", sbox(0, -1, 1.25, 1))]), spec)
    hands = av.regions["hands_fingers"]
    assert hands.contains_points(np.array([[1.35 + 0.6, 0, 1.2], [1.4, 0, 0.6]])).all()
    # far beyond lean + arm reach (0.5 + 0.85 + margins) nothing
    assert not av.grid.contains_points(np.array([[1.35 + 1.9, 0, 1.3]]))[0]
    # no standing-only region (thighs) behind the fence
    assert not av.regions["thighs_knees"].contains_points(np.array([[1.5, 0, 0.6]]))[0]


def test_without_areas_the_floor_enclosed_by_a_fence_is_not_standing_room():
    spec = spec_for([-1, -1, 0], [5, 3, 3])
    walls = [
        box_obstacle("n", "fence", [2.0, 0.05, 2.8], [2.0, 2.0, 1.4]),
        box_obstacle("s", "fence", [2.0, 0.05, 2.8], [2.0, 0.0, 1.4]),
        box_obstacle("w", "fence", [0.05, 2.0, 2.8], [1.0, 1.0, 1.4]),
        box_obstacle("e", "fence", [0.05, 2.0, 2.8], [3.0, 1.0, 1.4]),
        box_obstacle("t", "table", [0.6, 0.6, 0.8], [-0.5, 2.5, 0.4]),
    ]
    av = accessible_volume(scene(walls, None, floor=(-1, -1, 5, 3)), spec)
    st = av.standing["floor"]
    assert not av.grid.contains_points(np.array([[2.0, 1.0, 1.0], [1.5, 1.5, 0.1]])).any()
    assert st.contains_points(np.array([[4.0, 1.0, 1.0], [0.0, 0.0, 0.1]])).all()
    assert not st.contains_points(np.array([[-0.5, 2.5, 0.3]]))[0]  # under the table
    assert any("closed off by fences" in a for a in av.assumptions)
    # a door (the fence lets a body through) opens the enclosure
    door = [
        *walls[:3],
        box_obstacle("e", "fence", [0.05, 2.0, 2.8], [3.0, 1.0, 1.4], body_passes=True),
    ]
    av2 = accessible_volume(scene(door, None, floor=(-1, -1, 5, 3)), spec)
    assert av2.standing["floor"].contains_points(np.array([[2.0, 1.0, 1.0]]))[0]


def test_area_outside_the_grid_is_a_geometry_error():
    spec = spec_for([-1, -1, 0], [1, 1, 2])
    with pytest.raises(GeometryError, match="human_access.areas\\[far\\]"):
        accessible_volume(scene([], [("far", sbox(5, 5, 6, 6))]), spec)


def test_example_layout_access():
    from cara.layout import load_layout

    loaded = load_layout(ROOT / "layouts" / "ur5_workbench.yaml")
    spec = spec_for([-1.5, -1.5, 0], [2.5, 1.5, 2.8])
    av = accessible_volume(loaded, spec)
    # the declared station, and the rest of the floor people can walk onto
    assert set(av.areas) == {"operator_station", "floor"} and av.undeclared == "floor"
    assert av.population.tallest == pytest.approx(1.88)
    assert av.regions["skull_forehead"].contains_points(np.array([[0.6, -0.3, 1.15]]))[0]
    # behind the back fence: the strip still touches the cell boundary, so people stand there
    assert av.standing["floor"].contains_points(np.array([[2.3, 1.4, 1.0]]))[0]
    assert not av.areas["operator_station"].contains_points(np.array([[2.3, 1.4, 1.0]]))[0]
    assert len(av.assumptions) >= 8


def _over_fence_length(xa, f, t, b, p, z_top, n=400):
    """True shortest length (x-z plane) from a shoulder at x = xa, 0 <= z <= z_top, to the point
    p = (x, z) beyond a fence occupying [f, f + t] x [0, b]."""
    zs = np.linspace(0.0, z_top, n)
    px, pz = p
    best = np.inf
    for zs_ in zs:
        # straight segment blocked if its height at either face of the fence is below b
        za = zs_ + (pz - zs_) * (f - xa) / (px - xa)
        zb = zs_ + (pz - zs_) * (f + t - xa) / (px - xa)
        if min(za, zb) >= b:
            d = np.hypot(px - xa, pz - zs_)
        else:
            d = np.hypot(f - xa, b - zs_) + t + np.hypot(px - f - t, pz - b)
        best = min(best, d)
    return best


def test_reach_over_a_fence_contains_every_point_within_the_true_arm_reach():
    """Conservative: each point whose true obstacle-avoiding distance from a standing shoulder
    is within 0.85 m is in the hands region; and the over-approximation stays bounded."""
    spec = spec_for([-1, -1, 0], [3.5, 1, 3])
    xa, f, t, b = 1.25, 1.30, 0.05, 1.4  # 1.4 m: no leaning over it (top above head band)
    fence = box_obstacle("f", "fence", [t, 2.0, b], [f + t / 2, 0, b / 2])
    av = accessible_volume(scene([fence], [("op", sbox(0, -1, xa, 1))]), spec)
    hands = av.regions["hands_fingers"]
    rng = np.random.default_rng(7)
    pts = np.column_stack([rng.uniform(f + t + 0.01, f + 1.2, 300), rng.uniform(0.02, 2.65, 300)])
    r_arm = ANTHRO.figure("upper_limb_from_shoulder").value
    z_top = ANTHRO.figure("upward_high_risk").value - r_arm
    lengths = np.array([_over_fence_length(xa, f, t, b, p, z_top) for p in pts])
    xyz = np.column_stack([pts[:, 0], np.zeros(len(pts)), pts[:, 1]])
    inside = hands.contains_points(xyz)
    assert (lengths <= r_arm).sum() > 30
    assert inside[lengths <= r_arm].all()
    # bounded over-approximation: nothing beyond 1.13 * (reach + 4 voxel diagonals)
    assert not inside[lengths > 1.13 * (r_arm + 4 * np.sqrt(3) * S)].any()


def _example_data():
    import yaml

    path = ROOT / "layouts" / "ur5_workbench.yaml"
    return path, yaml.safe_load(path.read_text())


def test_layout_population_sets_the_standing_height():
    from cara.layout import Layout

    path, data = _example_data()
    data["human_access"]["population"] = {"stature": [1.6, 1.95], "shoes": 0.05}
    lay = Layout.model_validate(data, context={"root": path.parent})
    spec = spec_for([-1.5, -1.5, 0], [2.5, 1.5, 2.8])
    av = accessible_volume(lay, spec)
    assert av.population.tallest == pytest.approx(2.0)
    assert av.standing["operator_station"].bounds()[1][2] == pytest.approx(2.0)
    assert av.bands["skull_forehead"][0] == pytest.approx(0.870 * 1.6)


def test_layout_without_areas_uses_the_floor_minus_objects():
    from cara.layout import Layout

    path, data = _example_data()
    del data["human_access"]
    lay = Layout.model_validate(data, context={"root": path.parent})
    spec = spec_for([-1.5, -1.5, 0], [2.5, 1.5, 2.8])
    av = accessible_volume(lay, spec)
    st = av.standing["floor"]
    # the 1.4 m back fence spans the cell's width but the floor behind it still touches the
    # cell boundary: accessible
    assert st.contains_points(np.array([[-1.0, 0.0, 1.0], [2.3, 0.0, 1.0]])).all()
    assert not st.contains_points(np.array([[0.6, 0.0, 0.3]]))[0]  # under the workbench
    assert any("Every floor people can walk onto is accessible" in a for a in av.assumptions)


@pytest.mark.parametrize(
    ("size", "shape", "s_r"),
    [
        (0.035, "square", 0.200),
        (0.010, "square", 0.025),
        (0.025, "slot", 0.850),
        (0.05, "round", 0.850),
    ],
)
def test_reach_through_fence_openings_by_iso13857_table4(size, shape, s_r):
    from cara.layout import Layout

    assert ANTHRO.reach_through(size, shape) == s_r
    path, data = _example_data()
    fence = data["objects"][2]
    fence["box"] = {"size": [0.05, 3.0, 2.8], "xyz": [2.0, 0.0, 1.4]}
    fence["openings"] = {"size": size, "shape": shape}
    data["human_access"]["areas"][0]["polygon"] = [
        [1.4, -1.0],
        [1.95, -1.0],
        [1.95, 1.0],
        [1.4, 1.0],
    ]
    # nobody behind the fence (the strip there touches the cell boundary: declared closed)
    data["human_access"]["not_accessible"] = [
        {
            "id": "behind",
            "polygon": [[2.025, -1.5], [2.5, -1.5], [2.5, 1.5], [2.025, 1.5]],
            "ensured_by": "organisational",
            "measure": "test: nobody walks behind the fence",
        }
    ]
    lay = Layout.model_validate(data, context={"root": path.parent})
    spec = spec_for([-1.5, -1.5, 0], [2.5, 1.5, 2.8])
    av = accessible_volume(lay, spec)
    hands = av.regions["hands_fingers"]
    p_near = np.array([[2.025 + 0.15, 0.0, 1.0]])
    p_far = np.array([[2.45, 0.0, 1.3]])
    assert hands.contains_points(p_near)[0] == (s_r >= 0.15)
    assert hands.contains_points(p_far)[0] == (s_r >= 0.85)
    assert not av.regions["thighs_knees"].contains_points(p_near)[0]


def test_body_of_a_person_at_the_edge_protrudes_past_the_area_by_the_overhang():
    spec = spec_for([-1, -1, 0], [3, 1, 3])
    av = accessible_volume(scene([], [("op", sbox(0, -0.5, 1.0, 0.5))]), spec)
    over = ANTHRO.figure("body_overhang").value
    for region, z in (("thighs_knees", 0.6), ("chest", 1.3), ("skull_forehead", 1.7)):
        g = av.regions[region]
        assert g.contains_points(np.array([[1.0 + over - 0.01, 0.0, z]]))[0], region
        assert not g.contains_points(np.array([[1.0 + over + 2 * S, 0.0, z]]))[0], region
    # the standing volume itself stays on the area
    assert av.standing["op"].bounds()[1][0] == pytest.approx(1.0)


def test_standards_entries_name_editions_and_unverified_figures():
    entries = {e["id"]: e for e in ANTHRO.standards()}
    assert entries["ISO 13857"]["edition"] == "2019"
    assert entries["ISO 13854"]["edition"] == "2017"
    assert entries["ISO 13855"]["unverified_values"] == ["Table 1 C_RO a=1200 mm, b=1300 mm"]
    unverified = entries["cara anthropometry"]["unverified_values"]
    assert "reach.torso_lean" in unverified and "reach.upward_high_risk" not in unverified
    assert ANTHRO.openings[0] == (0.004, 0.002, 0.002, 0.002)
    assert ANTHRO.openings[-1] == (0.120, 0.850, 0.850, 0.850)
    assert ANTHRO.reach_through(0.2, "square") is None


def test_reach_over_a_fence_covers_the_iso13855_c_ro_table():
    """Every tabulated (a, b) -> C_RO of ISO 13855:2010 Table 1: with the person at the fence,
    a hand can be at height a up to C_RO beyond it."""
    from cara.access.reach_over import load_c_ro

    table = load_c_ro()
    assert table.c.shape == (15, 12) and table.c[table.a == 1.4][0][0] == 1.2
    spec = spec_for([-1, -1, 0], [3.5, 1, 2.8])
    xa, t = 1.0, 0.05
    for j, b in enumerate(table.b[:8]):
        fence = box_obstacle("f", "fence", [t, 2.0, b], [xa + t / 2, 0, b / 2])
        av = accessible_volume(scene([fence], [("op", sbox(0, -1, xa, 1))]), spec)
        hands = av.regions["hands_fingers"]
        for i, a in enumerate(table.a):
            c = table.c[i, j]
            if c <= 0 or a > 2.65:
                continue
            p = np.array([[xa + t + c - 0.01, 0.0, max(a, 0.01)]])
            assert hands.contains_points(p)[0], (a, b, c)
