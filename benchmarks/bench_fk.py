"""Benchmark: vectorised numpy ``fk_batch`` vs a per-configuration pinocchio loop.

Run: ``python benchmarks/bench_fk.py [--n 100000] [--model ur5]``. Prints both timings and
the speed-up ratio (pinocchio loop time / fk_batch time), measured in the same run.
Both compute every link frame of the model in the cell frame.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cara.robots import load_builtin


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000, help="number of configurations")
    ap.add_argument("--model", default="ur5")
    ap.add_argument("--chunk", type=int, default=20_000, help="fk_batch chunk size")
    args = ap.parse_args()

    robot = load_builtin(args.model)
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower, robot.upper, size=(args.n, robot.nq))

    t0 = time.perf_counter()
    last = None
    for s in range(0, args.n, args.chunk):
        last = robot.fk_batch(Q[s : s + args.chunk])
    t_np = time.perf_counter() - t0

    backend = robot._backend  # the pinocchio seam: framesForwardKinematics per q
    t0 = time.perf_counter()
    for q in Q:
        ref = backend.frame_poses(q)
    t_pin = time.perf_counter() - t0

    err = max(
        np.abs(last[-1, i] - ref[name]).max()
        for i, name in enumerate(robot.link_names)
        if name in ref
    )
    print(f"model {args.model}: {args.n} configurations, {len(robot.link_names)} links")
    print(f"fk_batch (numpy, chunks of {args.chunk}): {t_np:.3f} s")
    print(f"pinocchio loop (framesForwardKinematics + frame copies): {t_pin:.3f} s")
    print(f"ratio pinocchio/fk_batch: {t_pin / t_np:.1f}x   (max |diff| last config {err:.1e})")


if __name__ == "__main__":
    main()
