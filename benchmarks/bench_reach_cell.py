"""Collision-aware reach on a layout: conservativeness and tightness against sampled
collision-free configurations, time against the free-space reach in the same run.

    python benchmarks/bench_reach_cell.py                       # UR5 workbench, 2 cm
    python benchmarks/bench_reach_cell.py --check-configs 1750000 --mc-configs 0
    python benchmarks/bench_reach_cell.py --resolution 0.05 --check-configs 0 \\
        --mc-configs 1600000 --mc-stages 8

Configurations are sampled uniformly in the effective limits (10 % at limit corners, 10 %
stretched) and kept when called collision-free (``cara.geometry.reach_check``: no vertex and
no dense surface sample, ``--classify-points`` per link, of a moving link inside a solid
eroded by the contact tolerance; a sampled test that may call a grazing configuration free,
which only adds points to check). Check: fresh random surface points of every link of every
kept configuration that fall outside the reach grid (target 0).
Tightness: reach voxels / voxels of the Monte Carlo occupancy of kept configurations dilated
by one voxel (target <= 1.15). The Monte Carlo only ever adds voxels, so the printed ratio
falls towards its limit as configurations are added; it is printed after each of
``--mc-stages`` doublings of the configuration count, for the uniform sampler and for
``aligned_configurations`` (full support, concentrated on the stretched arms that sweep the
outer shell; the same limit), and for their union (both are collision-free samples).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from cara.access import scene_from_layout
from cara.geometry.cell import above_floor as _above_floor
from cara.geometry.cell import cell_solids
from cara.geometry.configspace import CollisionOptions
from cara.geometry.reach import cell_grid_spec, reach_volume
from cara.geometry.reach_check import (
    aligned_configurations,
    check_cover,
    configurations,
    occupancy,
)
from cara.layout import load_layout
from cara.preflight import load_layout_robot as _load_robot

ROOT = Path(__file__).resolve().parents[1]


def _dilated(occ: np.ndarray) -> int:
    return int(ndimage.binary_dilation(occ, np.ones((3, 3, 3), bool)).sum())


def tightness(robot, grid, solids, a) -> None:
    """Print the tightness after each doubling of the Monte Carlo configurations."""
    spec = grid.spec
    n0 = max(1, a.mc_configs >> (a.mc_stages - 1))
    occs = {"uniform": spec.empty(), "aligned": spec.empty()}
    samplers = {"uniform": configurations, "aligned": aligned_configurations}
    rngs = {"uniform": np.random.default_rng(1), "aligned": np.random.default_rng(2)}
    done = {k: 0 for k in occs}
    kept = {k: 0 for k in occs}
    t0 = time.perf_counter()
    for stage in range(a.mc_stages):
        target = n0 << stage
        row = []
        for k in occs:
            _, nk = occupancy(
                robot,
                spec,
                solids,
                target - done[k],
                rngs[k],
                points_per_link=a.mc_points,
                classify_points=a.classify_points,
                out=occs[k],
                sampler=samplers[k],
            )
            done[k] = target
            kept[k] += nk
            d = _dilated(occs[k])
            row.append(f"{k} {kept[k]} free, dilated {d}, ratio {grid.count / max(1, d):.4f}")
        both = occs["uniform"] | occs["aligned"]
        d = _dilated(both)
        outside = int((both & ~grid.occupancy).sum())
        print(
            f"  MC {target} sampled per sampler: {'; '.join(row)}; union dilated {d}, "
            f"tightness {grid.count / max(1, d):.4f} (target <= 1.15), MC voxels outside the "
            f"reach {outside} [{time.perf_counter() - t0:.0f} s, load {os.getloadavg()[0]:.1f}]",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--layout", default=str(ROOT / "layouts" / "ur5_workbench.yaml"))
    ap.add_argument("--resolution", type=float, default=0.02)
    ap.add_argument("--check-configs", type=int, default=100_000)
    ap.add_argument("--mc-configs", type=int, default=40_000)
    ap.add_argument("--mc-stages", type=int, default=1)
    ap.add_argument("--mc-points", type=int, default=400)
    ap.add_argument("--classify-points", type=int, default=200)
    ap.add_argument(
        "--joint-cells", action="store_true", help="also drop joint-space cells in collision"
    )
    a = ap.parse_args()
    print(f"load average {os.getloadavg()}", flush=True)
    loaded = load_layout(a.layout)
    lay = loaded.layout
    robots = {r.id: _load_robot(loaded, i, r) for i, r in enumerate(lay.robots)}
    floor = np.asarray(lay.cell.floor, dtype=float)
    spec = _above_floor(cell_grid_spec(floor, list(robots.values()), a.resolution))
    solids = cell_solids(lay, scene_from_layout(loaded), spec)
    if solids is None:
        raise SystemExit(f"{a.layout}: assessment.reach_collisions is false")
    for rid, robot in robots.items():
        t0 = time.perf_counter()
        free = reach_volume(robot, spec)
        t1 = time.perf_counter()
        cells = CollisionOptions() if a.joint_cells else None
        rv = reach_volume(robot, spec, solids=solids, joint_cells=cells)
        t2 = time.perf_counter()
        grid = rv.grid
        print(
            f"{rid} h={a.resolution}: free-space reach {free.grid.count} voxels {t1 - t0:.2f} s; "
            f"collision-aware {grid.count} voxels {t2 - t1:.2f} s "
            f"(ratio {grid.count / max(1, free.grid.count):.3f}); {rv.stats['collision']}",
            flush=True,
        )
        if a.check_configs > 0:
            t3 = time.perf_counter()
            every = max(1, a.check_configs // 10)
            mark = [every]

            def progress(sampled, nfree, miss, _mark=mark, _t=t3, _every=every):
                if sampled >= _mark[0]:
                    _mark[0] += _every
                    print(
                        f"  ... {sampled} sampled, {nfree} free, {miss} misses "
                        f"[{time.perf_counter() - _t:.0f} s, load {os.getloadavg()[0]:.1f}]",
                        flush=True,
                    )

            c = check_cover(
                robot,
                grid,
                solids,
                a.check_configs,
                np.random.default_rng(0),
                classify_points=a.classify_points,
                progress=progress,
            )
            for p in c.miss_points:
                print(f"  outside the reach: {p.tolist()}")
            print(
                f"  check: {c.free} of {c.sampled} sampled configurations collision-free; "
                f"{c.misses} of {c.points} surface points outside the reach (target 0); "
                f"{c.below_floor} below the floor (z < 0, within the contact tolerance; the grid "
                f"starts at z = 0); {c.in_solid} more outside lie inside a solid deeper than the "
                "tolerance (configurations in collision that the sampled classification "
                f"missed) [{time.perf_counter() - t3:.0f} s]",
                flush=True,
            )
        if a.mc_configs > 0:
            tightness(robot, grid, solids, a)


if __name__ == "__main__":
    main()
