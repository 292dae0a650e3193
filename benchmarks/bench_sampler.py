"""The env's training sampler (cara.scenarios with the winnability check): bands, redraws, speed.

Run: ``python benchmarks/bench_sampler.py [-n 10000] [--seed 0] [--robots ur5 fetch]``. For each
built-in cell it generates ``n`` training scenarios with the env's own sampler strategy (three
static boxes, cara defaults) and context (``env.scenario_context()``), and prints:

- the realised near / mid / far shares of the placed static boxes (target 40 / 40 / 20, the
  paper's "20 % far, 40 % middle, 40 % small range") and how many boxes were placed;
- the redraw counts of the winnability check (the file header's ``winnability``);
- scenarios per second with the check against the same generation without it (the baseline,
  same run, same context), and the ratio;
- the static3 validation grid: goals dropped (unreachable) and, for the same grid generated
  without the check, the share of scenarios the check finds winnable (the old ceiling);
- env resets per second with the own sampler (chunks of up to 64 scenarios per generate call).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from cara.envs.safe_reach import SafeReachEnv
from cara.envs.scenario_source import training_strategy
from cara.envs.winnable import winnable
from cara.scenarios import generate


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def measure(robot: str, n: int, seed: int, resets: int) -> None:
    """Print the figures of the module docstring for one built-in robot."""
    env = SafeReachEnv(robot=robot, n_obstacles=3, dynamic=False)
    ctx = env.scenario_context()
    strategy = training_strategy(env.config)
    plain = dataclasses.replace(ctx, winnability=None)
    _, t_base = _timed(lambda: generate(plain, strategy, "train", n, seed))
    s, t_chk = _timed(lambda: generate(ctx, strategy, "train", n, seed))
    b = s.batch
    band = b.obstacle_band[b.obstacle_active & ~b.obstacle_dynamic]
    shares = np.bincount(band, minlength=3)[:3] / max(len(band), 1)
    w = s.winnability
    print(f"{robot}: {n} training scenarios ({strategy.name}), seed {seed}")
    print(
        f"  near/mid/far {shares[0]:.4f} / {shares[1]:.4f} / {shares[2]:.4f} "
        f"(target 0.40 / 0.40 / 0.20); boxes placed {len(band)} of {3 * n}"
    )
    print(
        f"  redraws {w.redraws} (goal {w.goal_redraws}, obstacles {w.obstacle_redraws}), "
        f"unresolved {w.unresolved}; warnings {list(s.warnings)}"
    )
    print(
        f"  scenarios/s: with check {n / t_chk:9.0f}, without (baseline) "
        f"{n / t_base:9.0f}, ratio {t_base / t_chk:.3f}"
    )
    old = generate(plain, "static3", "validation", None, seed)
    res, t_w = _timed(lambda: winnable(env, list(old)))
    new = generate(ctx, "static3", "validation", None, seed)
    print(
        f"  static3 validation grid: {len(new)} scenarios with the check "
        f"({new.winnability.dropped_goals} unreachable goals dropped, "
        f"{new.winnability.obstacle_redraws} obstacle redraws); without it {len(old)}, "
        f"of which {res.ok.mean():.4f} winnable ({len(old) / t_w:.0f} checked/s)"
    )
    env.reset(seed=seed)
    _, t_r = _timed(lambda: [env.reset() for _ in range(resets)])
    print(f"  env resets/s (own sampler, static x3): {resets / t_r:.0f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robots", nargs="+", default=["ur5", "fetch"])
    ap.add_argument("--resets", type=int, default=300)
    a = ap.parse_args(argv)
    for robot in a.robots:
        measure(robot, a.n, a.seed, a.resets)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
