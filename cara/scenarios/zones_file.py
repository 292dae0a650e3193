"""Read a robot's reach and hazard zones back from ``cara assess``'s ``zones.npz``.

Layout (the layout format's contract): ``<robot>_reach`` (bool (nx, ny, nz)), one bool grid per
hazard zone id, ``origin`` (3,) and ``voxel_size``. Zone ids are ``<robot>-<type>-<n>``; the
``assessment.json`` beside the file, when present, gives each zone's type and body regions.
Both are read by :func:`cara.report.outputs.read_outputs` (AssessmentError for a bad file).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cara.errors import ScenarioError
from cara.geometry.grid import GridSpec, VoxelGrid
from cara.report.outputs import read_outputs

__all__ = ["ZoneRecord", "read_zones_file"]


@dataclass(frozen=True)
class ZoneRecord:
    """A hazard zone read from a file (duck-compatible with ``cara.hazards.HazardZone``)."""

    id: str
    type: str
    body_regions: tuple[str, ...]
    grid: VoxelGrid
    bounds: list[list[float]] | None


def read_zones_file(
    path: str | Path, robot: str | None
) -> tuple[VoxelGrid, tuple[ZoneRecord, ...]]:
    """``(reach grid, zones of that robot)`` from a ``zones.npz``."""
    outputs = read_outputs(zones=path)
    data = outputs.grids
    reach_keys = sorted(k[: -len("_reach")] for k in data if k.endswith("_reach"))
    if robot is None and len(reach_keys) == 1:
        robot = reach_keys[0]
    key = f"{robot}_reach"
    if key not in data:
        raise ScenarioError(
            "no reach grid for this robot",
            file=outputs.zones_path,
            key_path=key,
            found="missing",
            expected=f"one of {[k + '_reach' for k in reach_keys]}",
        )
    occ = np.asarray(data[key], dtype=bool)
    spec = GridSpec(
        tuple(float(v) for v in outputs.origin.reshape(3)),
        outputs.voxel_size,
        tuple(int(n) for n in occ.shape),
    )
    zones = []
    for name in sorted(data):
        if not name.startswith(f"{robot}-") or data[name].shape != occ.shape:
            continue
        grid = VoxelGrid(spec, np.asarray(data[name], dtype=bool))
        if grid.count == 0:
            continue
        info = outputs.hazard_zone(name)
        parts = name.split("-")
        zones.append(
            ZoneRecord(
                id=name,
                type=str(info.get("type", parts[1] if len(parts) > 2 else "impact")),
                body_regions=tuple(info.get("body_regions", ())),
                grid=grid,
                bounds=grid.bounds(),
            )
        )
    return VoxelGrid(spec, occ), tuple(zones)
