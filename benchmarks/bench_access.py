"""Human-accessible volume and hazard zones on a layout, against the previous geodesic
(scikit-image ``MCP_Geometric`` Dijkstra) in the same run, with a result-equality check.

Run: ``python benchmarks/bench_access.py [--layout layouts/ur5_workbench.yaml]
[--resolution 0.02] [--repeat 3]``. Prints the median wall time of ``accessible_volume`` with
cara's geodesic sweeps and with the MCP baseline, their ratio, the median time of
``hazard_zones`` (+ ``fixed_objects_grid``), and how many voxels of the MCP volumes (every
region, every area) the new ones miss (must be 0) or add (the float32 rounding margin). Target (issue "cara assess"): access + hazards ≲ 1.5 s at 2 cm on
the UR5 workbench.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from unittest import mock

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def mcp_geodesic(sources, free, voxel_size, limit):
    """The previous implementation (cara 0.x): multi-source Dijkstra by scikit-image."""
    from scipy import ndimage
    from skimage.graph import MCP_Geometric

    out = np.full(free.shape, np.inf)
    src = sources & free
    if not src.any():
        return out
    surface = src & ~ndimage.binary_erosion(src, structure=np.ones((3, 3, 3), bool), border_value=1)
    idx = np.argwhere(surface)
    pad = int(np.ceil(limit / voxel_size)) + 1
    lo = np.maximum(idx.min(axis=0) - pad, 0)
    hi = np.minimum(idx.max(axis=0) + pad + 1, free.shape)
    sl = tuple(slice(int(a), int(b)) for a, b in zip(lo, hi, strict=True))
    costs, _ = MCP_Geometric(np.where(free[sl], 1.0, np.inf), fully_connected=True).find_costs(
        idx - lo
    )
    out[sl] = costs * voxel_size
    out[src] = 0.0
    return out


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def mcp_within(sources, free, voxel_size, limit, thresholds):
    """``geodesic_within`` on the MCP distances (the seam ``accessible_volume`` calls)."""
    g = mcp_geodesic(sources, free, voxel_size, limit)
    return [g <= t for t in thresholds]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layout", default=str(ROOT / "layouts/ur5_workbench.yaml"))
    ap.add_argument("--resolution", type=float, default=0.02)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()

    from cara.access import accessible_volume, fixed_objects_grid
    from cara.geometry.reach import cell_grid_spec, reach_volume
    from cara.hazards import hazard_zones
    from cara.layout import load_layout
    from cara.robots import load_robot

    loaded = load_layout(a.layout)
    lay = loaded.layout
    robots = {
        r.id: load_robot(r, loaded.root, file=loaded.path, key_path=f"robots[{i}]")
        for i, r in enumerate(lay.robots)
    }
    spec = cell_grid_spec(np.asarray(lay.cell.floor, float), list(robots.values()), a.resolution)
    reaches = {rid: reach_volume(r, spec).grid for rid, r in robots.items()}

    new_t, old_t, haz_t = [], [], []
    for _ in range(a.repeat):
        dt, acc = _timed(lambda: accessible_volume(loaded, spec))
        new_t.append(dt)
        with mock.patch("cara.access.volume.geodesic_within", mcp_within):
            dt, ref = _timed(lambda: accessible_volume(loaded, spec))
        old_t.append(dt)
        dt, zones = _timed(
            lambda acc=acc: hazard_zones(
                loaded, list(robots), reaches, acc, spec, fixed_objects_grid(loaded, spec)
            )
        )
        haz_t.append(dt)
    pairs = [(acc.grid, ref.grid)] + [(acc.regions[r], ref.regions[r]) for r in acc.regions]
    pairs += [(acc.areas[k], ref.areas[k]) for k in acc.areas]
    missing = sum(int((o.occupancy & ~g.occupancy).sum()) for g, o in pairs)
    extra = sum(int((g.occupancy & ~o.occupancy).sum()) for g, o in pairs)
    n, o, h = (statistics.median(x) for x in (new_t, old_t, haz_t))
    print(f"layout {a.layout} at {a.resolution} m, grid {spec.shape}, median of {a.repeat}")
    print(f"  accessible_volume, MCP_Geometric (baseline) {o:6.2f} s")
    print(f"  accessible_volume, cara sweeps              {n:6.2f} s   ratio {o / n:5.1f}x faster")
    print(f"  hazard_zones + fixed_objects_grid           {h:6.2f} s   ({len(zones)} zones)")
    print(f"  access + hazards                            {n + h:6.2f} s   target <= 1.5 s")
    print(
        f"  voxels of the MCP volumes (grid, every region, area) missing: {missing} "
        f"(must be 0), extra: {extra} (float32 rounding margin, conservative)"
    )


if __name__ == "__main__":
    main()
