"""Training scenarios per second: cara.scenarios.generate (vectorised) against a per-scenario loop.

Run: ``python benchmarks/bench_scenarios.py [-n 20000] [--seed 0]``. Both run in this process
on the same context (the UR5 example workbench, a UR5-like reach: a 0.90 m ball about the
shoulder minus a 0.12 m column, on a 2 cm grid; one hazard zone). The baseline draws one
scenario at a time with the same rules (goal by rejection in the task box ∩ reach, three static
obstacles by band with rejection); it is a reference for the speed-up, not a second generator.
Printed: scenarios per second for each strategy, the target (10,000 /s) and the ratio
``vectorised / loop``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_scenarios_support import ur5_context  # noqa: E402

from cara.scenarios import generate  # noqa: E402

TARGET = 10_000


def loop_baseline(ctx, n: int, seed: int) -> np.ndarray:
    """One scenario at a time (static3 rules); returns goals and obstacle centres (n, 4, 3)."""
    rng = np.random.default_rng(seed)
    out = np.zeros((n, 4, 3))
    t_lo, t_hi = ctx.task_lower, ctx.task_upper
    tab_lo = ctx.table_center - ctx.table_half_size
    tab_hi = ctx.table_center + ctx.table_half_size
    top = ctx.table_top
    ceil = max(top + 0.5, float(t_hi[2]))
    for i in range(n):
        while True:
            g = t_lo + rng.random(3) * (t_hi - t_lo)
            if ctx.reach.contains_points(g[None])[0]:
                break
        out[i, 0] = g
        for k in range(3):
            band = rng.choice(3, p=[0.4, 0.4, 0.2])
            h = rng.uniform(0.02, 0.05, 3)
            for _ in range(240):
                if band == 2:
                    c = np.array(
                        [
                            *(tab_lo[:2] + rng.random(2) * (tab_hi[:2] - tab_lo[:2])),
                            top + rng.random() * (ceil - top),
                        ]
                    )
                    if np.linalg.norm(c - g) <= 0.25:
                        continue
                else:
                    r = rng.uniform(*((0.0, 0.10) if band == 0 else (0.10, 0.25)))
                    u = rng.standard_normal(3)
                    c = g + r * u / np.linalg.norm(u)
                if np.linalg.norm(np.maximum(np.abs(g - c) - h, 0)) <= 0.03:
                    continue
                if np.any(c[:2] - h[:2] < tab_lo[:2]) or np.any(c[:2] + h[:2] > tab_hi[:2]):
                    continue
                if c[2] - h[2] < top or c[2] + h[2] > ceil:
                    continue
                if np.linalg.norm(c - ctx.robot_base) <= 0.30 + np.linalg.norm(h):
                    continue
                out[i, 1 + k] = c
                break
    return out


def rate(fn, n: int, repeats: int = 3) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n / best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--baseline-n", type=int, default=500)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        ctx, _, _ = ur5_context(Path(d))
    base = rate(lambda: loop_baseline(ctx, args.baseline_n, args.seed), args.baseline_n, 1)
    print(f"loop baseline (static3 rules): {base:12.0f} scenarios/s")
    for name in ("default", "static3", "dynamic3", "human"):
        r = rate(lambda name=name: generate(ctx, name, "train", args.n, args.seed), args.n)
        ok = "ok" if r >= TARGET else "BELOW TARGET"
        print(
            f"generate {name:9s} n={args.n}: {r:12.0f} scenarios/s  "
            f"target {TARGET} ({ok}); ratio vs loop {r / base:8.1f}x"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
