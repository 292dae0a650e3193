"""Shared builders for the scenario tests: real layouts (written to disk, loaded by
cara.layout), a UR5-like reach grid and hazard zones cut from it (no tests here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cara.geometry.grid import GridSpec, VoxelGrid
from cara.hazards.zones import HazardZone
from cara.layout import load_layout
from cara.scenarios import context_from_layout

UR5_LAYOUT = """\
cara: 1
name: UR5 screw-driving workbench
cell:
  floor: [[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.80], rpy: [0, 0, 0]}
objects:
  - id: workbench
    kind: table
    box: {size: [1.2, 0.8, 0.8], xyz: [0.6, 0.0, 0.4]}
human_access:
  areas:
    - id: operator_station
      polygon: [[0.0, -1.4], [1.2, -1.4], [1.2, -0.4], [0.0, -0.4]]
      activity: loading parts
      exposure: {per_hour: 30, duration_s: 20}
tasks:
  - id: screw_driving
    robot: ur5
    region: {box: {size: [0.6, 0.5, 0.3], xyz: [0.6, 0.0, 0.95]}}
"""

# Held out: another robot position, a table turned by 90 degrees, an L-shaped area, a task box
# that sticks out of the reach, two tasks, and a population with taller people.
HELD_OUT_LAYOUT = """\
cara: 1
name: held-out panda corner
cell:
  floor: [[-3, -3], [3, -3], [3, 3], [-3, 3]]
robots:
  - id: arm
    model: panda
    base: {xyz: [-1.0, 1.0, 0.75], rpy: [0, 0, 90]}
objects:
  - id: bench
    kind: table
    box: {size: [1.0, 0.7, 0.75], xyz: [-1.0, 1.45, 0.375], rpy: [0, 0, 90]}
  - id: side_table
    kind: table
    box: {size: [0.5, 0.5, 0.9], xyz: [2.0, -2.0, 0.45]}
human_access:
  areas:
    - id: l_shape
      polygon: [[-2.5, -0.5], [0.5, -0.5], [0.5, 2.5], [-0.3, 2.5], [-0.3, 0.3], [-2.5, 0.3]]
      exposure: {per_hour: 4, duration_s: 60}
  population:
    stature: [1.60, 1.95]
    shoes: 0.03
tasks:
  - id: far_pick
    robot: arm
    region: {box: {size: [0.6, 0.6, 0.4], xyz: [-1.0, 1.7, 1.0]}}
  - id: other
    robot: arm
    region: {box: {size: [0.2, 0.2, 0.2], xyz: [-1.0, 1.3, 0.9]}}
"""


def write_layout(folder: Path, text: str, name: str = "layout.yaml") -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def arm_reach(base, radius: float, hole: float, voxel: float = 0.02) -> VoxelGrid:
    """A UR5-like reach: a ball of ``radius`` about the shoulder, minus a vertical cylinder of
    radius ``hole`` about the base axis (where the arm cannot reach itself)."""
    base = np.asarray(base, dtype=float)
    spec = GridSpec.covering(base - radius - 0.1, base + radius + 0.1, voxel)
    c = spec.centers().reshape(*spec.shape, 3) - base
    occ = (np.linalg.norm(c, axis=-1) <= radius) & (np.linalg.norm(c[..., :2], axis=-1) >= hole)
    return VoxelGrid(spec, occ)


def zone_from(reach: VoxelGrid, zid: str, robot: str, lo, hi, zone_type="impact") -> HazardZone:
    """A hazard zone = reach ∩ box [lo, hi] (the part of the reach above an access area)."""
    pts = reach.spec.centers().reshape(*reach.spec.shape, 3)
    inside = np.all((pts >= np.asarray(lo)) & (pts <= np.asarray(hi)), axis=-1)
    grid = VoxelGrid(reach.spec, reach.occupancy & inside)
    b = grid.bounds()
    return HazardZone(
        id=zid,
        robot=robot,
        type=zone_type,
        body_regions=("hands_fingers", "lower_arms_wrists"),
        areas=("operator_station",),
        grid=grid,
        volume_m3=grid.volume_m3,
        bounds=b,
        clamping_objects=(),
        min_gap_m=None,
        nearest_approach_m=0.0,
        height_range_m=(b[0][2], b[1][2]),
    )


def ur5_context(folder: Path):
    loaded = load_layout(write_layout(folder, UR5_LAYOUT))
    reach = arm_reach([0.0, 0.0, 0.8], 0.90, 0.12)
    zone = zone_from(reach, "ur5-impact-1", "ur5", [-0.2, -1.0, 0.8], [1.0, -0.35, 1.8])
    return context_from_layout(loaded, reach, [zone]), reach, zone


def held_out_context(folder: Path):
    loaded = load_layout(write_layout(folder, HELD_OUT_LAYOUT))
    reach = arm_reach([-1.0, 1.0, 1.08], 0.85, 0.10)
    zone = zone_from(reach, "arm-impact-1", "arm", [-1.8, 0.0, 0.75], [0.5, 0.3, 1.9])
    return (
        context_from_layout(loaded, reach, [zone], robot="arm", task="far_pick"),
        reach,
        zone,
    )
