"""Reach-volume benchmark: time, peak memory, conservativeness, tightness vs Monte Carlo.

python benchmarks/bench_reach.py [--configs 100000] [--check 1000000] [--sizes 0.05 0.02]
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np
from scipy import ndimage

from cara.geometry import GridSpec
from cara.geometry.reach import reach_bounds, reach_volume
from cara.robots import load_builtin


def monte_carlo(robot, spec, n, seed, pts_per_link=200, chunk=2000):
    """Plain Monte Carlo occupancy (uniform q in the effective limits, mesh surface points)."""
    import trimesh

    rng = np.random.default_rng(seed)
    meshes = robot.collision_meshes()
    li = {k: i for i, k in enumerate(robot.link_names)}
    pts = {
        k: trimesh.sample.sample_surface(m, pts_per_link, seed=seed)[0] for k, m in meshes.items()
    }
    occ = spec.empty()
    for s in range(0, n, chunk):
        Q = rng.uniform(robot.lower, robot.upper, size=(min(chunk, n - s), robot.nq))
        F = robot.fk_batch(Q)
        for k, p in pts.items():
            T = F[:, li[k]]
            w = (np.einsum("mij,nj->mni", T[:, :3, :3], p) + T[:, None, :3, 3]).reshape(-1, 3)
            idx = spec.index_of(w)
            ok = spec.inside(idx)
            i = idx[ok]
            occ[i[:, 0], i[:, 1], i[:, 2]] = True
    return occ


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--configs", type=int, default=20_000, help="Monte Carlo baseline configs")
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.05, 0.02])
    ap.add_argument("--robots", nargs="+", default=["ur5", "panda"])
    a = ap.parse_args()
    for name in a.robots:
        robot = load_builtin(name)
        for h in a.sizes:
            spec = GridSpec.covering(*reach_bounds(robot), h)
            tracemalloc.start()
            t = time.perf_counter()
            rv = reach_volume(robot, spec)
            dt = time.perf_counter() - t
            peak = tracemalloc.get_traced_memory()[1] / 2**30
            tracemalloc.stop()
            t = time.perf_counter()
            mc = monte_carlo(robot, spec, a.configs, seed=0)
            dmc = time.perf_counter() - t
            missed = np.count_nonzero(mc & ~rv.grid.occupancy)
            dil = ndimage.binary_dilation(ndimage.binary_fill_holes(mc), np.ones((3, 3, 3), bool))
            ratio = rv.grid.count / max(1, np.count_nonzero(dil))
            print(
                f"{name} h={h}: reach {dt:.2f} s (target UR5@2cm < 2 s), peak {peak:.2f} GiB "
                f"(< 2), MC {a.configs} configs {dmc:.1f} s, MC voxels outside reach {missed} "
                f"(target 0), tightness {ratio:.3f} (target <= 1.15), dilation {rv.dilation_m:.4f} m"
            )


if __name__ == "__main__":
    main()
