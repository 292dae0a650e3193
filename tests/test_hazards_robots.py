"""Robot-against-robot crushing (issue #12 item 2): where two robots' reaches overlap, a person
can be clamped between them, on real voxel geometry (5 cm grids, no fixed objects)."""

from __future__ import annotations

import numpy as np
from shapely.geometry import box as sbox

from cara.access import Scene, StandingArea, accessible_volume, load_anthropometry
from cara.geometry.grid import GridSpec, VoxelGrid
from cara.hazards import hazard_zones

S = 0.05
SPEC = GridSpec.covering([-1.0, -1.5, 0.0], [4.0, 1.5, 2.4], S)
POP = load_anthropometry().default_population


def _ball(centre, radius):
    c = SPEC.centers().reshape(*SPEC.shape, 3)
    return VoxelGrid(SPEC, np.linalg.norm(c - np.asarray(centre), axis=-1) <= radius)


def _zones(centres):
    sc = Scene(
        sbox(-1.0, -1.5, 4.0, 1.5), (), (StandingArea("op", sbox(0.0, -1.2, 3.0, -0.3)),), POP
    )
    av = accessible_volume(sc, SPEC)
    reaches = {f"r{i}": _ball(c, 0.7) for i, c in enumerate(centres)}
    return hazard_zones(sc, list(reaches), reaches, av, SPEC), reaches, av


def test_overlapping_reaches_make_a_crushing_zone_between_the_robots():
    zones, reaches, av = _zones([(0.5, 0.0, 1.0), (1.6, 0.0, 1.0)])  # 1.1 m apart, r = 0.7
    crush = [z for z in zones if z.type == "crushing" and "robot:r1" in z.clamping_objects]
    assert crush and all(z.robot == "r0" for z in crush)
    both = reaches["r0"].occupancy & reaches["r1"].occupancy & av.grid.occupancy
    assert both.any()
    union = np.zeros(SPEC.shape, bool)
    for z in crush:
        union |= z.grid.occupancy
    assert not (both & ~union).any()  # every accessible voxel both robots reach is crushing
    assert min(z.min_gap_m for z in crush) == 0.0
    # and the other way round
    assert any(z.robot == "r1" and "robot:r0" in z.clamping_objects for z in zones)


def test_robots_far_apart_clamp_nothing_between_them():
    zones, _, _ = _zones([(0.5, 0.0, 1.0), (3.5, 0.0, 1.0)])  # 3 m apart: > 2·0.7 + 0.5 m
    assert not any(o.startswith("robot:") for z in zones for o in z.clamping_objects)
    single, _, _ = _zones([(0.5, 0.0, 1.0)])
    assert not any(z.type == "crushing" for z in single)
