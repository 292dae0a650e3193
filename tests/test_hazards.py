"""cara.hazards: zones = reach ∩ access, typed, on real voxel geometry (5 cm grids).

Reach grids are real regions built here (a ball, a box) until the reach module's UR5 volume is
used in the slow test.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import box as sbox

from cara.access import Scene, StandingArea, accessible_volume, box_obstacle, load_anthropometry
from cara.errors import GeometryError
from cara.geometry.grid import GridSpec, VoxelGrid
from cara.hazards import hazard_zones

S = 0.05
SPEC = GridSpec.covering([-1.0, -1.5, 0.0], [4.0, 1.5, 2.8], S)
POP = load_anthropometry().default_population
GAPS = load_anthropometry().min_gaps
TABLE = box_obstacle("bench", "table", [1.0, 0.8, 0.8], [0.5, 0.0, 0.4])


def scene(areas, obstacles=(TABLE,)):
    # the cell floor is exactly the areas: every other floor would be accessible too
    return Scene(
        shapely.union_all([p for _, p in areas]),
        tuple(obstacles),
        tuple(StandingArea(i, p) for i, p in areas),
        POP,
    )


def ball(centre, radius, spec=SPEC):
    c = spec.centers().reshape(*spec.shape, 3)
    return VoxelGrid(spec, np.linalg.norm(c - np.asarray(centre), axis=-1) <= radius)


def box_region(lo, hi, spec=SPEC):
    c = spec.centers().reshape(*spec.shape, 3)
    return VoxelGrid(spec, np.all((c >= lo) & (c <= hi), axis=-1))


def zones_for(areas, reach, obstacles=(TABLE,)):
    sc = scene(areas, obstacles)
    av = accessible_volume(sc, SPEC)
    return hazard_zones(sc, ["ur5"], {"ur5": reach}, av, SPEC), av


def test_zones_partition_the_intersection_and_are_ordered():
    reach = ball([0.5, 0.0, 1.0], 0.8)
    zones, av = zones_for(
        [("op", sbox(0.0, -1.2, 1.0, -0.4)), ("side", sbox(1.6, -0.5, 2.2, 0.5))], reach
    )
    impact = reach.occupancy & av.grid.occupancy
    for kind in ("impact", "crushing"):
        zs = [z for z in zones if z.type == kind]
        assert [z.id for z in zs] == [f"ur5-{kind}-{n}" for n in range(1, len(zs) + 1)]
        vols = [z.volume_m3 for z in zs]
        assert vols == sorted(vols, reverse=True)
        union = np.zeros(SPEC.shape, bool)
        for z in zs:
            assert not (union & z.grid.occupancy).any()
            union |= z.grid.occupancy
        if kind == "impact":
            assert (union == impact).all()
            assert sum(vols) == pytest.approx(impact.sum() * S**3)
        else:
            assert not (union & ~impact).any()
    imp = [z for z in zones if z.type == "impact"]
    assert imp and set(imp[0].areas) == {"op", "side"}
    assert imp[0].nearest_approach_m == 0.0
    assert imp[0].clamping_objects == () and imp[0].min_gap_m is None


def test_moving_the_area_away_removes_the_zone():
    reach = ball([0.5, 0.0, 1.0], 0.6)
    near, _ = zones_for([("op", sbox(0.0, -1.2, 1.0, -0.5))], reach, ())
    assert any(z.type == "impact" and z.areas == ("op",) for z in near)
    far, av = zones_for([("op", sbox(2.8, -1.2, 3.8, 1.2))], reach, ())
    assert far == ()
    assert not (av.grid.occupancy & reach.occupancy).any()


def test_nearest_approach_is_monotone_in_the_area_distance():
    reach = ball([0.0, 0.0, 1.0], 0.4)
    values = []
    for x0 in (0.3, 0.55, 0.8, 1.05):
        zones, _ = zones_for([("op", sbox(x0, -0.5, x0 + 0.6, 0.5))], reach, ())
        z = [z for z in zones if z.type == "impact"]
        assert len(z) == 1
        values.append(z[0].nearest_approach_m)
        # a lower bound: never more than the true gap between the ball and the area's edge
        assert z[0].nearest_approach_m <= max(x0 - 0.4, 0.0) + 1e-9
        assert z[0].nearest_approach_m >= x0 - 0.4 - 2 * np.sqrt(3) * S - 1e-9
    assert values == sorted(values) and values[-1] > values[0]


def test_crushing_against_a_table_names_it_and_keeps_only_regions_with_larger_gaps():
    # reach stops 0.15 m above the table top (0.8 m), over the table only
    reach = box_region([0.05, -0.35, 0.95], [0.95, 0.35, 1.6])
    zones, av = zones_for([("op", sbox(0.0, -1.2, 1.0, -0.4))], reach)
    crush = [z for z in zones if z.type == "crushing"]
    assert crush
    for z in crush:
        assert z.clamping_objects == ("bench",)
        assert z.min_gap_m > 0.0
        assert z.body_regions
        for r in z.body_regions:
            assert GAPS[r] > z.min_gap_m
        assert "hands_fingers" not in z.body_regions  # 100 mm < gap
        assert z.height_range_m[0] >= 0.9
    assert min(z.min_gap_m for z in crush) <= 0.15
    # head over the table when bending over it
    assert any("skull_forehead" in z.body_regions for z in crush)
    # the reach touching the table top: fingers can be clamped too
    touching = box_region([0.05, -0.35, 0.8], [0.95, 0.35, 1.6])
    zones2, _ = zones_for([("op", sbox(0.0, -1.2, 1.0, -0.4))], touching)
    c2 = [z for z in zones2 if z.type == "crushing"]
    lowest = min(c2, key=lambda z: z.min_gap_m)
    assert lowest.min_gap_m == 0.0 and "hands_fingers" in lowest.body_regions
    assert all(z.clamping_objects == ("bench",) for z in c2)


def test_no_fixed_object_no_crushing():
    zones, _ = zones_for([("op", sbox(0.0, -1.2, 1.0, -0.4))], ball([0.5, 0, 1.0], 0.8), ())
    assert zones and all(z.type == "impact" for z in zones)


def test_grid_mismatch_and_missing_reach_are_geometry_errors():
    sc = scene([("op", sbox(0.0, -1.2, 1.0, -0.4))])
    av = accessible_volume(sc, SPEC)
    other = GridSpec.covering([-1, -1.5, 0], [4, 1.5, 2.8], 0.1)
    with pytest.raises(GeometryError, match=r"reaches\[ur5\]"):
        hazard_zones(sc, ["ur5"], {"ur5": VoxelGrid(other, other.empty())}, av, SPEC)
    with pytest.raises(GeometryError, match=r"reaches\[ur10\].*expected one of ur5"):
        hazard_zones(sc, ["ur10"], {"ur5": ball([0, 0, 1], 0.3)}, av, SPEC)


def test_as_dict_is_json_ready():
    import json

    zones, _ = zones_for([("op", sbox(0.0, -1.2, 1.0, -0.4))], ball([0.5, 0, 1.0], 0.8))
    doc = json.loads(json.dumps([z.as_dict() for z in zones], allow_nan=False))
    assert {d["type"] for d in doc} == {"impact", "crushing"}
    assert all(d["bounds"] for d in doc)


@pytest.mark.slow
def test_real_ur5_reach_on_the_example_layout():
    """The reach module's conservative UR5 volume on layouts/ur5_workbench.yaml: the operator
    station gives impact and crushing zones (workbench and jig clamp); with the station moved
    1.5 m beyond the reach and the floor near the robot closed off, it gives none."""
    from pathlib import Path

    import yaml

    from cara.geometry.reach import reach_volume
    from cara.layout import Layout, load_layout
    from cara.robots import load_robot

    path = Path(__file__).resolve().parent.parent / "layouts" / "ur5_workbench.yaml"
    loaded = load_layout(path)
    spec = GridSpec.covering([-1.5, -1.5, 0.0], [5.0, 1.5, 2.8], S)
    reach = reach_volume(load_robot(loaded.layout.robots[0], loaded.root), spec).grid
    av = accessible_volume(loaded, spec)
    zones = hazard_zones(loaded, ["ur5"], {"ur5": reach}, av, spec)
    kinds = {z.type for z in zones}
    assert kinds == {"impact", "crushing"}
    crush = [z for z in zones if z.type == "crushing"]
    assert "workbench" in set().union(*(z.clamping_objects for z in crush))
    # every walkable floor is accessible (issue #12): the undeclared floor is the area "floor"
    assert all(set(z.areas) <= {"operator_station", "floor"} for z in zones)
    assert any("operator_station" in z.areas for z in zones)
    assert zones[0].id == "ur5-impact-1" and zones[0].nearest_approach_m == 0.0

    data = yaml.safe_load(path.read_text())
    data["cell"]["floor"] = [[-1.5, -1.5], [5.0, -1.5], [5.0, 1.5], [-1.5, 1.5]]
    data["human_access"]["areas"][0]["polygon"] = [[3.8, -1.0], [4.8, -1.0], [4.8, 1.0], [3.8, 1.0]]
    # the floor near the robot is closed off (with its measure); only far floor stays walkable
    data["human_access"]["not_accessible"] = [
        {
            "id": "guarded",
            "polygon": [[-1.5, -1.5], [3.6, -1.5], [3.6, 1.5], [-1.5, 1.5]],
            "ensured_by": "guard",
            "measure": "perimeter guard (test)",
        }
    ]
    moved = Layout.model_validate(data, context={"root": path.parent})
    av2 = accessible_volume(moved, spec)
    assert hazard_zones(moved, ["ur5"], {"ur5": reach}, av2, spec) == ()


def test_two_robots_get_their_own_zone_ids_and_results_are_deterministic():
    sc = scene([("op", sbox(0.0, -1.2, 1.0, -0.4))])
    av = accessible_volume(sc, SPEC)
    reaches = {"left": ball([0.2, 0.0, 1.0], 0.5), "right": ball([3.4, 0.0, 1.0], 0.5)}
    zones = hazard_zones(sc, ["right", "left"], reaches, av, SPEC)
    ids = [z.id for z in zones]
    assert ids[0].startswith("left-") or ids[0].startswith("right-")
    assert [z.robot for z in zones] == sorted([z.robot for z in zones], key=["right", "left"].index)
    assert all(z.id.startswith(z.robot + "-") for z in zones)
    assert "left-impact-1" in ids and not any(i.startswith("right-") for i in ids)
    again = hazard_zones(sc, ["right", "left"], reaches, accessible_volume(sc, SPEC), SPEC)
    assert [z.id for z in again] == ids
    for a, b in zip(zones, again, strict=True):
        assert (a.grid.occupancy == b.grid.occupancy).all() and a.as_dict() == b.as_dict()
