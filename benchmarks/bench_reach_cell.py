"""Collision-aware reach on a layout: conservativeness and tightness against sampled
collision-free configurations, time against the free-space reach in the same run.

    python benchmarks/bench_reach_cell.py                       # UR5 workbench, 2 cm
    python benchmarks/bench_reach_cell.py --check-configs 1000000 --mc-configs 200000

Collision-free configurations are sampled uniformly in the effective limits (10 % at limit
corners, 10 % stretched, as bench_reach.py) and kept when no dense surface sample of a moving
link (``--classify-points`` per link plus the vertices) lies inside a solid eroded by the
contact tolerance (a sampled test: it may call a grazing configuration free, which only adds
points to check). Check: fresh random surface points of every link of every kept
configuration that fall outside the reach grid (target 0). Tightness: reach voxels / voxels of
the Monte Carlo occupancy of kept configurations dilated by one voxel (target <= 1.15).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import trimesh
from scipy import ndimage

from cara.access import scene_from_layout
from cara.geometry.cell import above_floor as _above_floor
from cara.geometry.cell import cell_solids
from cara.geometry.configspace import CollisionOptions, moving_links
from cara.geometry.reach import cell_grid_spec, reach_volume
from cara.layout import load_layout
from cara.preflight import load_layout_robot as _load_robot

ROOT = Path(__file__).resolve().parents[1]


def _placed(F, pts: dict, li: dict) -> np.ndarray:
    """(m, total points, 3) world points."""
    out = []
    for k, p in pts.items():
        T = F[:, li[k]]
        out.append(np.matmul(T[:, :3, :3], p.T).transpose(0, 2, 1) + T[:, None, :3, 3])
    return np.concatenate(out, axis=1)


def free_configs(robot, solids, n, rng, classify_points, chunk=4000):
    """Yield (Q (m, nq), F (m, n_links, 4, 4)) of sampled collision-free configurations."""
    from bench_reach import configurations

    meshes = robot.collision_meshes()
    moving = moving_links(robot)
    li = {k: i for i, k in enumerate(robot.link_names)}
    dense = {
        k: np.vstack([trimesh.sample.sample_surface(m, classify_points, seed=1)[0], m.vertices])
        for k, m in meshes.items()
        if k in moving
    }
    for s in range(0, n, chunk):
        Q = configurations(robot, min(chunk, n - s), rng)
        F = robot.fk_batch(Q)
        P = _placed(F, dense, li)
        d = solids.distance_to_eroded(P.reshape(-1, 3)).reshape(len(Q), -1)
        ok = np.all(d > 0, axis=1)
        yield Q[ok], F[ok]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--layout", default=str(ROOT / "layouts" / "ur5_workbench.yaml"))
    ap.add_argument("--resolution", type=float, default=0.02)
    ap.add_argument("--check-configs", type=int, default=100_000)
    ap.add_argument("--mc-configs", type=int, default=40_000)
    ap.add_argument("--mc-points", type=int, default=400)
    ap.add_argument("--classify-points", type=int, default=400)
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
        rng = np.random.default_rng(0)
        meshes = robot.collision_meshes()
        li = {k: i for i, k in enumerate(robot.link_names)}
        miss = total = kept = deep = below = 0
        for Q, F in free_configs(robot, solids, a.check_configs, rng, a.classify_points):
            pts = {
                k: trimesh.sample.sample_surface(m, 32, seed=int(rng.integers(2**31)))[0]
                for k, m in meshes.items()
            }
            P = _placed(F, pts, li).reshape(-1, 3)
            inside = grid.contains_points(P)
            out = P[~inside]
            # a point inside an eroded solid belongs to a configuration in collision that the
            # sampled classification called free: not a counterexample
            pen = solids.distance_to_eroded(out) <= 0
            low = ~pen & (out[:, 2] < 0)  # the assessment grid starts at the floor, z = 0
            deep += int(pen.sum())
            below += int(low.sum())
            bad = out[~pen & ~low]
            miss += len(bad)
            if len(bad):
                print(f"  outside the reach: {bad.tolist()}", flush=True)
            total += inside.size
            kept += len(Q)
        print(
            f"  check: {kept} of {a.check_configs} sampled configurations collision-free; "
            f"{miss} of {total} surface points outside the reach (target 0); {below} below the "
            f"floor (z < 0, within the contact tolerance; the grid starts at z = 0); {deep} more "
            "outside lie inside a solid deeper than the tolerance (configurations in collision "
            "that the sampled classification missed)",
            flush=True,
        )
        if a.mc_configs <= 0:
            continue
        spec = grid.spec
        occ = spec.empty()
        pts = {
            k: np.vstack([trimesh.sample.sample_surface(m, a.mc_points, seed=0)[0], m.vertices])
            for k, m in meshes.items()
        }
        t3 = time.perf_counter()
        for _, F in free_configs(robot, solids, a.mc_configs, rng, a.classify_points):
            idx = spec.index_of(_placed(F, pts, li).reshape(-1, 3))
            i = idx[spec.inside(idx)]
            occ[i[:, 0], i[:, 1], i[:, 2]] = True
        dil = int(ndimage.binary_dilation(occ, np.ones((3, 3, 3), bool)).sum())
        print(
            f"  tightness: reach {grid.count} / dilated MC {dil} = {grid.count / max(1, dil):.3f}"
            f" (target <= 1.15; free-space reach {free.grid.count / max(1, dil):.3f}); MC "
            f"{a.mc_configs} configs x {a.mc_points} points/link {time.perf_counter() - t3:.0f}"
            f" s; MC voxels outside {int((occ & ~grid.occupancy).sum())}",
            flush=True,
        )


if __name__ == "__main__":
    main()
