"""Access is everything that is not guarded: the whole floor people can walk onto, on a real UR5
(example-robot-data) reach at 5 cm, with fences on three, four and no sides of the cell.

Cell: floor [-2, 2]², UR5 on a 0.8 m pedestal at the origin (reach ~1.2 m), fences 2.8 m high
(above the 2.7 m upward reach: nothing reaches over them) on the lines x = ±1.45, y = +1.45;
the fourth side (y = −1.45) is open or closed. A declared station lies outside the fences on the
open side, so the floor inside is undeclared.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry import box as sbox

from cara.access import accessible_volume
from cara.access.floor import accessible_floor, polygon_columns
from cara.access.scene import Scene, box_obstacle, scene_from_layout
from cara.errors import GeometryError
from cara.hazards import hazard_zones
from cara.hazards.field import QUAD_SEGS, protective_field, zone_footprint

RES = 0.05
FLOOR = [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
F = 1.45  # fence lines
SIDES = {
    "east": {"size": [0.05, 2.95, 2.8], "xyz": [F, 0.0, 1.4]},
    "west": {"size": [0.05, 2.95, 2.8], "xyz": [-F, 0.0, 1.4]},
    "north": {"size": [2.95, 0.05, 2.8], "xyz": [0.0, F, 1.4]},
    "south": {"size": [2.95, 0.05, 2.8], "xyz": [0.0, -F, 1.4]},
}


def layout_data(sides, *, height=2.8, not_accessible=(), ssm=False):
    objects = [
        {"id": "pedestal", "kind": "box", "box": {"size": [0.3, 0.3, 0.8], "xyz": [0, 0, 0.4]}}
    ]
    for name in sides:
        b = dict(SIDES[name])
        b["size"] = [*b["size"][:2], height]
        b["xyz"] = [*b["xyz"][:2], height / 2]
        objects.append({"id": f"fence_{name}", "kind": "fence", "box": b})
    return {
        "cara": 1,
        "name": "fenced UR5",
        "cell": {"floor": FLOOR},
        "robots": [
            {
                "id": "ur5",
                "model": "ur5",
                "base": {"xyz": [0.0, 0.0, 0.8]},
                "payload": 0.5,
                "tcp_speed": 1.0,
                "stopping": {"time": 0.35, "distance": 0.25},
                "tool": {"capsule": {"length": 0.1, "radius": 0.03}, "edges": "blunt", "mass": 1},
            }
        ],
        "objects": objects,
        "human_access": {
            "areas": [
                {
                    "id": "station",
                    "polygon": [[-0.5, -1.95], [0.5, -1.95], [0.5, -1.6], [-0.5, -1.6]],
                    "exposure": {"per_hour": 2, "duration_s": 30},
                }
            ],
            "not_accessible": list(not_accessible),
        },
        "assessment": {"resolution": RES},
    }


def load(data):
    from cara.layout import Layout

    return Layout.model_validate(data)


@pytest.fixture(scope="module")
def geometry():
    """Spec and UR5 reach (independent of the fences: computed once)."""
    from cara.geometry.cell import above_floor as _above_floor
    from cara.geometry.reach import cell_grid_spec, reach_volume
    from cara.robots import load_robot

    lay = load(layout_data(()))
    robot = load_robot(lay.robots[0], Path("."), file=None, key_path="robots[0]")
    spec = _above_floor(cell_grid_spec(np.asarray(FLOOR, float), [robot], RES))
    return spec, reach_volume(robot, spec).grid


def zones_of(geometry, sides, **kw):
    spec, reach = geometry
    lay = load(layout_data(sides, **kw))
    av = accessible_volume(lay, spec)
    zones = hazard_zones(lay, ["ur5"], {"ur5": reach}, av, spec)
    union = np.zeros(spec.shape, dtype=bool)
    for z in zones:
        union |= z.grid.occupancy
    return zones, union, av


def open_floor_reach(geometry):
    """Reach voxels above the open floor inside the fences (off the pedestal and one voxel off
    the fences) below the 2.7 m upward reach."""
    spec, reach = geometry
    inside = sbox(-F + 0.1, -F + 0.1, F - 0.1, F - 0.1).difference(sbox(-0.25, -0.25, 0.25, 0.25))
    cols = polygon_columns(inside, spec)
    z0 = spec.origin[2] + spec.voxel_size * np.arange(spec.shape[2])
    return reach.occupancy & cols[:, :, None] & (z0 + spec.voxel_size <= 2.65)[None, None, :]


def test_three_fences_leave_the_robots_whole_reach_over_the_open_floor_hazardous(geometry):
    zones, union, av = zones_of(geometry, ("east", "west", "north"))
    target = open_floor_reach(geometry)
    assert target.sum() > 10_000  # the UR5 reach over the floor inside, a few m³
    assert union[target].all()  # every reach voxel above the open floor is in a zone
    assert {"impact", "crushing"} <= {z.type for z in zones}
    # the floor inside is undeclared: the zones say so (and get its default exposure)
    assert av.undeclared == "floor"
    assert all("floor" in z.areas for z in zones)
    # the old model (declared areas only) saw the part the station reaches into, no more
    station = av.areas["station"].occupancy
    assert (station & target).sum() < 0.5 * target.sum()


def test_closing_the_fourth_side_with_tall_fences_removes_the_zones(geometry):
    zones, union, av = zones_of(geometry, ("east", "west", "north", "south"))
    assert zones == ()
    assert not union.any()
    assert av.floor.enclosed.area > 7.0  # the 2.9 m square inside, less the pedestal
    assert any("closed off by fences" in a for a in av.assumptions)
    inside = polygon_columns(sbox(-1.3, -1.3, 1.3, 1.3), geometry[0])
    assert not av.standing["floor"].occupancy[inside].any()


def test_removing_fences_only_adds_hazard_zones(geometry):
    """Monotone: no fences ⊇ three fences ⊇ four fences (= nothing)."""
    _, none_, _ = zones_of(geometry, ())
    _, three, _ = zones_of(geometry, ("east", "west", "north"))
    _, four, _ = zones_of(geometry, ("east", "west", "north", "south"))
    assert not (three & ~none_).any() and not (four & ~three).any()
    assert none_.sum() >= three.sum() > 0 == four.sum()
    assert none_[open_floor_reach(geometry)].all()


def test_low_fences_are_reached_over_from_outside(geometry):
    """Four 1.3 m fences (too high to lean over): the inside is closed off but reached over
    (ISO 13855 C_RO, the arm model), so zones remain next to the fences, none in the middle."""
    zones, union, av = zones_of(geometry, ("east", "west", "north", "south"), height=1.3)
    _, none_, _ = zones_of(geometry, ())
    spec = geometry[0]
    assert zones and not (union & ~none_).any() and union.sum() < none_.sum()
    i, j, _ = spec.index_of(np.array([[0.0, 0.0, 1.0]]))[0]
    assert none_[i, j].any() and not union[i, j].any()  # over the pedestal: out of reach
    near = polygon_columns(sbox(F - 0.35, -0.3, F - 0.1, 0.3), spec)
    assert union[near].any()


def test_declared_not_accessible_floor_is_an_assumption_with_its_measure(geometry):
    closed = {
        "id": "inside",
        "polygon": [[-1.4, -1.4], [1.4, -1.4], [1.4, 1.4], [-1.4, 1.4]],
        "ensured_by": "locked_door",
        "measure": "door locked during operation, key with the shift lead",
    }
    zones, union, av = zones_of(geometry, ("east", "west", "north"), not_accessible=[closed])
    # people stand only south of y = −1.4 now: their reach (0.2 m overhang + 0.85 m arm +
    # voxel margins) ends well before y = −0.1
    far = polygon_columns(sbox(-1.3, -0.1, 1.3, 1.3), geometry[0])
    assert not union[far].any()
    assert union[open_floor_reach(geometry) & far[:, :, None]].sum() == 0 < union.sum()
    note = next(a for a in av.assumptions if "'inside'" in a)
    assert "a locked door" in note and "key with the shift lead" in note
    assert av.floor.closed.area == pytest.approx(2.8 * 2.8)


def test_not_accessible_must_not_overlap_a_declared_area(geometry):
    bad = {
        "id": "x",
        "polygon": [[-1.0, -1.99], [1.0, -1.99], [1.0, -1.7], [-1.0, -1.7]],
        "ensured_by": "organisational",
        "measure": "m",
    }
    with pytest.raises(GeometryError, match="not_accessible\\[0\\].polygon"):
        accessible_volume(load(layout_data((), not_accessible=[bad])), geometry[0])


def raised_fences(bottom):
    z = bottom + (2.8 - bottom) / 2
    return [
        box_obstacle("e", "fence", [0.05, 2.95, 2.8 - bottom], [F, 0, z]),
        box_obstacle("w", "fence", [0.05, 2.95, 2.8 - bottom], [-F, 0, z]),
        box_obstacle("n", "fence", [2.95, 0.05, 2.8 - bottom], [0, F, z]),
        box_obstacle("s", "fence", [2.95, 0.05, 2.8 - bottom], [0, -F, z]),
    ]


def test_feet_and_legs_reach_under_a_low_gap_by_the_iso13857_distance():
    """Fences raised 100 mm: the inside is closed off, but legs reach 1.1 m under them
    (ISO 13857, leg through a slot up to 180 mm), hands along paths under the gap."""
    from cara.access import load_anthropometry
    from cara.geometry.grid import GridSpec

    pop = load_anthropometry().default_population
    spec = GridSpec.covering([-2, -2, 0], [2, 2, 2.8], RES)
    av = accessible_volume(Scene(sbox(-2, -2, 2, 2), tuple(raised_fences(0.1)), None, pop), spec)
    legs = av.regions["lower_legs"]
    x_in = F - 0.025  # inner face of the east fence
    assert legs.contains_points(np.array([[x_in - 0.95, 0.0, 0.05]]))[0]
    assert not legs.contains_points(np.array([[x_in - 1.35, 0.0, 0.05]]))[0]
    assert not av.regions["thighs_knees"].contains_points(np.array([[0.0, 0.0, 0.6]]))[0]
    assert any("Gaps under fences" in a for a in av.assumptions)


def test_a_raised_fence_is_crawled_under_a_low_gap_is_not():
    """A fence whose bottom is more than 180 mm above the floor lets a body under it."""
    floor = sbox(-2, -2, 2, 2)
    sides = []
    for bottom in (0.25, 0.1):
        walls = raised_fences(bottom)
        from cara.access import load_anthropometry

        pop = load_anthropometry().default_population
        fl = accessible_floor(Scene(floor, tuple(walls), None, pop), pop.tallest)
        sides.append(fl.standing.contains(Point(0, 0)))
    assert sides == [True, False]


# ----------------------------------------------------------------------- protective field


def test_protective_field_contains_the_offset_and_stays_on_the_accessible_floor():
    """Polygon level: a zone next to a fence; the field is every accessible point within D of
    the footprint (sampled), nothing behind the fence, and the shortfall is D − entry distance."""
    from cara.access import load_anthropometry

    pop = load_anthropometry().default_population
    fence = box_obstacle("f", "fence", [0.05, 4.0, 2.8], [1.0, 0.0, 1.4])
    table = box_obstacle("t", "table", [0.4, 0.4, 0.8], [-0.6, 0.0, 0.4])
    closed_side = box_obstacle("n", "fence", [3.0, 0.05, 2.8], [2.5, 1.0, 1.4])
    closed_side2 = box_obstacle("s", "fence", [3.0, 0.05, 2.8], [2.5, -1.0, 1.4])
    floor = sbox(-3, -2, 2.5, 2)
    fl = accessible_floor(
        Scene(floor, (fence, table, closed_side, closed_side2), None, pop), pop.tallest
    )
    behind = sbox(1.025, -0.975, 2.5, 0.975)  # enclosed by the fence, two sides and... open east
    foot = sbox(0.2, -0.3, 0.8, 0.3)
    d = 1.5
    pf = protective_field("z", foot, d, fl)
    # never behind a fence or inside an object, never outside the cell
    assert pf.field.intersection(fence.footprint()).area < 1e-9
    assert pf.field.intersection(table.footprint()).area < 1e-9
    assert pf.field.difference(floor).area < 1e-9
    assert pf.field.difference(fl.standing).area < 1e-9
    rng = np.random.default_rng(3)
    pts = [Point(x, y) for x, y in rng.uniform([-3, -2], [2.5, 2], (4000, 2))]
    for p in pts:
        if fl.standing.contains(p) and foot.distance(p) <= d:
            assert pf.field.buffer(1e-9).contains(p)
        if foot.distance(p) > d / np.cos(np.pi / (4 * QUAD_SEGS)) + 1e-9:
            assert not pf.field.contains(p)
    # the floor behind the fence opens to the east boundary: standing room, but the field only
    # reaches it through the fence (Euclidean growth, a superset) where it is within D
    assert fl.standing.intersection(behind).area > 1.0
    # people walk in from the west boundary x = −3 (3.2 m away) and from behind (east, 1.7 m):
    assert pf.entry_distance_m == pytest.approx(1.7, abs=1e-6)
    assert pf.feasible and pf.shortfall_m == 0.0
    # a declared area drawn across the fence does not put the field on the fence
    from cara.access import StandingArea

    across = (StandingArea("op", sbox(0.5, -1.5, 1.5, -1.1)),)
    fl2 = accessible_floor(
        Scene(floor, (fence, table, closed_side, closed_side2), across, pop), pop.tallest
    )
    assert fl2.standing.intersection(fence.footprint()).area < 1e-9
    assert protective_field("z", foot, d, fl2).field.intersection(fence.footprint()).area < 1e-9
    tight = protective_field("z", foot, 2.0, fl)
    assert not tight.feasible and tight.shortfall_m == pytest.approx(0.3, abs=1e-6)
    assert "not feasible" in tight.notes[0] and "0.30 m" in tight.notes[0]


def test_zone_footprint_is_the_union_of_its_columns():
    occ = np.zeros((4, 3, 2), dtype=bool)
    occ[0, 0, 1] = occ[1, 0, 0] = occ[1, 1, 0] = occ[3, 2, 1] = True
    fp = zone_footprint(occ, (1.0, 2.0, 0.0), 0.5)
    expect = shapely.union_all(
        [sbox(1.0, 2.0, 1.5, 2.5), sbox(1.5, 2.0, 2.0, 3.0), sbox(2.5, 3.0, 3.0, 3.5)]
    )
    assert fp.symmetric_difference(expect).area < 1e-12


def test_assessment_field_never_crosses_a_fence_and_says_when_it_does_not_fit(tmp_path):
    """The pipeline on the three-fenced cell with 1.4 m fences: fields stay inside the cell, on
    the accessible floor, off every fence; the open side is 1.45 m from the reach, less than
    S_p, so separation monitoring is not feasible there, by S_p − that distance."""
    import yaml

    from cara.layout import load_layout
    from cara.pipeline import assess

    data = layout_data(("east", "west", "north"), height=1.4)
    data["safety_devices"] = [
        {
            "id": "scanner",
            "kind": "laser_scanner",
            "pose": {"xyz": [0.3, -0.3, 0.3], "rpy": [0, 0, 90]},
            "height": 0.3,
            "detection_capability": 0.07,
            "response_time": 0.08,
        }
    ]
    path = tmp_path / "cell.yaml"
    path.write_text(yaml.safe_dump(data))
    result = assess(load_layout(path))
    doc = result.document
    fences = [
        o.footprint() for o in scene_from_layout(result.loaded).obstacles if o.kind == "fence"
    ]
    floor = Polygon(FLOOR)
    access_floor = result.access.floor.standing
    ssm = [m for m in doc["measures"] if m["kind"] == "ssm"]
    assert ssm
    zones = {z.id: z for z in result.zones}
    for m in ssm:
        p = m["parameters"]
        field = shapely.union_all(
            [Polygon(q["exterior"], q["holes"]) for q in p["protective_field_cell"]]
        )
        assert field.area > 0
        for f in fences:
            assert field.intersection(f).area < 1e-9, m["id"]
        assert field.difference(floor).area < 1e-9
        assert field.difference(access_floor).area < 1e-6
        # grown from the zone's own footprint, by S_p (not the whole floor)
        z = zones[m["hazard_zone"]]
        foot = zone_footprint(z.grid.occupancy, z.grid.spec.origin, z.grid.spec.voxel_size)
        assert field.difference(foot.buffer(p["separation_distance_m"] * 1.01)).area < 1e-9
        assert field.area < access_floor.area
        # the open side: people step onto the floor at y = −2, closer than S_p
        d_entry = foot.distance(Polygon(FLOOR).exterior.intersection(access_floor.buffer(1e-6)))
        assert p["entry_distance_m"] == pytest.approx(d_entry, abs=1e-3)
        assert not p["feasible"]
        assert p["shortfall_m"] == pytest.approx(p["separation_distance_m"] - d_entry, abs=1e-3)
        assert any(m["id"] in w and "not feasible" in w for w in doc["warnings"])
        # the same polygon in the scanner's frame (x along the cell's y, origin at the scanner)
        sc = p["protective_field_scanner"]
        assert sc["device"] == "scanner"
        ring = np.asarray(sc["polygons"][0]["exterior"])
        cell_ring = np.asarray(p["protective_field_cell"][0]["exterior"])
        back = np.column_stack([0.3 - ring[:, 1], -0.3 + ring[:, 0]])
        np.testing.assert_allclose(back, cell_ring, atol=1e-5)
    # the undeclared floor's exposure is an assumption with its source
    assert any(
        "Exposure of the undeclared accessible floor" in a["text"] for a in doc["assumptions"]
    )
    assert doc["cell"]["accessible_floor"] and doc["cell"]["undeclared_area"] == "floor"


def test_a_field_inside_an_enclosure_with_a_declared_area_is_not_demonstrated():
    """People are declared inside a closed fence: that floor is accessible, but its doors are
    not modelled, so where they enter is unknown and SSM feasibility is not claimed."""
    from cara.access import StandingArea, load_anthropometry

    pop = load_anthropometry().default_population
    inside = sbox(-1.0, -1.0, 1.0, -0.6)
    sc = Scene(sbox(-2, -2, 2, 2), tuple(walls_closed()), None, pop)
    sc = Scene(sc.floor, sc.obstacles, (StandingArea("op", inside),), pop)
    fl = accessible_floor(sc, pop.tallest)
    assert fl.standing.contains(Point(0.0, 0.0))  # walked onto: someone is declared there
    assert fl.unknown_entry.contains(Point(0.0, 0.0))
    assert not fl.unknown_entry.contains(Point(1.8, 0.0))  # outside: from the boundary
    pf = protective_field("z", sbox(-0.2, -0.2, 0.2, 0.2), 0.5, fl)
    assert not pf.entry_known and not pf.feasible and pf.shortfall_m == 0.0
    assert any("not demonstrated" in n for n in pf.notes)
    # a zone outside the fence, fed only from the boundary side: known entries
    out = protective_field("z", sbox(1.6, -0.2, 1.7, 0.2), 0.1, fl)
    assert out.entry_known and out.feasible


def walls_closed():
    return [
        box_obstacle("e", "fence", [0.05, 2.95, 2.8], [F, 0, 1.4]),
        box_obstacle("w", "fence", [0.05, 2.95, 2.8], [-F, 0, 1.4]),
        box_obstacle("n", "fence", [2.95, 0.05, 2.8], [0, F, 1.4]),
        box_obstacle("s", "fence", [2.95, 0.05, 2.8], [0, -F, 1.4]),
    ]
