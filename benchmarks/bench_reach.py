"""Reach-volume benchmark: time, peak memory, conservativeness, tightness vs Monte Carlo.

    python benchmarks/bench_reach.py                         # UR5 + Panda at 5 and 2 cm
    python benchmarks/bench_reach.py --check-configs 1000000 # the full conservativeness check
    python benchmarks/bench_reach.py --robots ur5 --sizes 0.02 --no-cell

For every robot and voxel size it prints the reach time, the reach's peak traced memory, the
Monte Carlo baseline's time in the same run and the ratio of the two, the tightness (reach
voxels / voxels of the Monte Carlo occupancy dilated by one voxel) and the conservativeness
check (surface points of every link at random joint vectors that fall outside the reach;
target 0). Then the time of the three-robot cell (layouts/three_robot_cell.yaml) at 2 cm.

Monte Carlo baseline: plain FK sampling, q uniform in the effective limits, fixed surface
points of every collision mesh marked into the voxels (no hole filling). A sparse baseline
misses boundary voxels, so the tightness printed is an upper bound that falls as
--mc-configs / --mc-points grow. Times: wall clock and the process CPU time (the machine may
be shared).
Targets (issue "Reach, human access and hazard zones"): UR5 at 2 cm < 2 s on one core, cell
< 10 s, memory < 2 GiB, tightness <= 1.15, zero misses.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from pathlib import Path

import numpy as np
from scipy import ndimage

from cara.geometry import GridSpec
from cara.geometry.reach import cell_grid_spec, reach_bounds, reach_volume
from cara.geometry.reach_check import check_cover, occupancy
from cara.robots import load_builtin

ROOT = Path(__file__).resolve().parents[1]


def _uniform(robot, n: int, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.nq))


def monte_carlo(robot, spec, n, seed, pts_per_link=200, chunk=2000):
    """Plain Monte Carlo occupancy (bool, spec.shape): uniform q in the effective limits,
    ``pts_per_link`` fixed surface points of every collision mesh (plus its vertices)."""
    rng = np.random.default_rng(seed)
    return occupancy(
        robot, spec, None, n, rng, points_per_link=pts_per_link, sampler=_uniform, chunk=chunk
    )[0]


def misses(robot, grid, n, seed, pts_per_link=32, chunk=5000) -> tuple[int, int]:
    """(points outside ``grid``, points checked): ``n`` configurations (uniform, corners,
    stretched), each with ``pts_per_link`` fresh random surface points of every link."""
    c = check_cover(
        robot,
        grid,
        None,
        n,
        np.random.default_rng(seed),
        points_per_link=pts_per_link,
        chunk=chunk,
    )
    return c.misses + c.below_floor, c.points


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def peak_gib(fn) -> float:
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2**30
    finally:
        tracemalloc.stop()


def bench_robot(name, h, a) -> None:
    robot = load_builtin(name)
    spec = GridSpec.covering(*reach_bounds(robot), h)
    c0 = time.process_time()
    rv, dt = timed(lambda: reach_volume(robot, spec))
    cpu = time.process_time() - c0
    peak = peak_gib(lambda: reach_volume(robot, spec))
    mc_text = "MC skipped"
    if a.mc_configs > 0:
        pts = a.mc_points or max(200, round(200 * 0.05 / h))
        mc, dmc = timed(lambda: monte_carlo(robot, spec, a.mc_configs, 0, pts))
        outside = np.count_nonzero(mc & ~rv.grid.occupancy)
        dil = np.count_nonzero(ndimage.binary_dilation(mc, np.ones((3, 3, 3), bool)))
        mc_text = (
            f"MC {a.mc_configs} configs x {pts} points/link {dmc:.1f} s (reach/MC time "
            f"{dt / dmc:.3f}); tightness {rv.grid.count / max(1, dil):.3f} (reach "
            f"{rv.grid.count} / dilated MC {dil} voxels); MC voxels outside {outside}"
        )
    (miss, total), dchk = timed(lambda: misses(robot, rv.grid, a.check_configs, 1))
    print(
        f"{name} h={h}: reach {dt:.2f} s (cpu {cpu:.2f} s), peak {peak:.2f} GiB; {mc_text}; "
        f"check {a.check_configs} configs: {miss} misses of {total} points ({dchk:.0f} s); "
        f"dilation {rv.dilation_m:.4f} m",
        flush=True,
    )


def bench_cell(path: Path, h: float) -> None:
    from cara.layout import load_layout
    from cara.robots import load_robot

    loaded = load_layout(path)
    lay = loaded.layout
    robots = [
        load_robot(r, loaded.root, file=loaded.path, key_path=f"robots[{i}]")
        for i, r in enumerate(lay.robots)
    ]
    spec = cell_grid_spec(np.asarray(lay.cell.floor, dtype=float), robots, h)

    def run():
        return [reach_volume(r, spec) for r in robots]

    c0 = time.process_time()
    _, dt = timed(run)
    cpu = time.process_time() - c0
    peak = peak_gib(run)
    print(
        f"cell {path.name} h={h}: {len(robots)} robots reach {dt:.2f} s (cpu {cpu:.2f} s; "
        "target < 10 s), "
        f"peak {peak:.2f} GiB, grid {spec.shape}",
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--mc-configs", type=int, default=20_000, help="MC baseline configs (0: skip)")
    ap.add_argument(
        "--mc-points", type=int, default=0, help="MC surface points per link (0: 200 * 5 cm / h)"
    )
    ap.add_argument("--check-configs", type=int, default=20_000, help="conservativeness check")
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.05, 0.02])
    ap.add_argument("--robots", nargs="*", default=["ur5", "panda"], help="none: cell only")
    ap.add_argument("--cell", default=str(ROOT / "layouts" / "three_robot_cell.yaml"))
    ap.add_argument("--no-cell", action="store_true")
    a = ap.parse_args()
    for name in a.robots:
        for h in a.sizes:
            bench_robot(name, h, a)
    if not a.no_cell:
        bench_cell(Path(a.cell), 0.02)


if __name__ == "__main__":
    main()
