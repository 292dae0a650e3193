"""Read a robot's reach and hazard zones back from ``cara assess``'s ``zones.npz``.

Layout (the layout format's contract): ``<robot>_reach`` (bool (nx, ny, nz)), one bool grid per
hazard zone id, ``origin`` (3,) and ``voxel_size``. Zone ids are ``<robot>-<type>-<n>``; the
``assessment.json`` beside the file, when present, gives each zone's type and body regions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cara.errors import ScenarioError
from cara.geometry.grid import GridSpec, VoxelGrid, read_grids_file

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
    path = Path(path)
    data, origin, voxel_size = read_grids_file(path, ScenarioError)
    reach_keys = sorted(k[: -len("_reach")] for k in data if k.endswith("_reach"))
    if robot is None and len(reach_keys) == 1:
        robot = reach_keys[0]
    key = f"{robot}_reach"
    if key not in data:
        raise ScenarioError(
            "no reach grid for this robot",
            file=path,
            key_path=key,
            found="missing",
            expected=f"one of {[k + '_reach' for k in reach_keys]}",
        )
    occ = np.asarray(data[key], dtype=bool)
    spec = GridSpec(
        tuple(float(v) for v in origin.reshape(3)), voxel_size, tuple(int(n) for n in occ.shape)
    )
    meta = {}
    doc = path.with_name("assessment.json")
    if doc.is_file():
        try:
            meta = {z["id"]: z for z in json.loads(doc.read_text("utf-8")).get("hazard_zones", [])}
        except (json.JSONDecodeError, KeyError, TypeError, AttributeError):
            meta = {}
    zones = []
    for name in sorted(data):
        if not name.startswith(f"{robot}-") or data[name].shape != occ.shape:
            continue
        grid = VoxelGrid(spec, np.asarray(data[name], dtype=bool))
        if grid.count == 0:
            continue
        info = meta.get(name, {})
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
