"""Baselines side by side on the 5 cm validation grid and on a blocked split (issue #17).

Run: ``python benchmarks/bench_verify.py --robot ur5 --blocked BLOCKED.npz [--grid-seeds 0 1 2]
[--planner-seeds 1 2 3] [--policies straight axisclip liftover random planner]
[--planner-grid-seeds 0]``

BLOCKED.npz is a ``cara.scenarios/1`` file of split ``blocked`` for the robot's built-in cell
(``cara.planning.blocked.blocked_split``; see docs/results.md for the command). For every policy
it prints safe success, success and collision rate (mean and range over the seeds where the
policy or the grid depends on one), the wall time of the rollouts, and for the planner the plan
outcomes and the time per plan. Scripted policies are deterministic: on the fixed blocked split
they are run once. All figures come from the same process, one after the other.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _policy(name, env, seed):
    from cara.planning.policy import PlannerPolicy
    from cara.verify import baselines as b

    step = env.config.step_size
    return {
        "straight": lambda: b.StraightLinePolicy(step),
        "axisclip": lambda: b.AxisClippedPolicy(step),
        "liftover": lambda: b.LiftOverPolicy.for_env(env),
        "random": lambda: b.RandomPolicy(seed),
        "planner": lambda: PlannerPolicy(seed=seed),
    }[name]()


def _run(name, env, scenarios, seed):
    from cara.verify import RolloutStats, rollout_episodes

    pol = _policy(name, env, seed)
    t0 = time.perf_counter()
    st = RolloutStats.from_episodes(rollout_episodes(pol, env, scenarios=scenarios))
    return st, time.perf_counter() - t0, getattr(pol, "plans", None)


def _fmt(vals):
    v = np.asarray(vals, float)
    return f"{v.mean():.3f}" if len(v) == 1 else f"{v.mean():.3f} [{v.min():.3f}, {v.max():.3f}]"


def _report(label, name, runs):
    if not runs:
        return
    ss = [r[0].safe_success for r in runs]
    sc = [r[0].success for r in runs]
    co = [r[0].collision for r in runs]
    n = runs[0][0].episodes
    wall = sum(r[1] for r in runs) / len(runs)
    line = (
        f"{label:9s} {name:9s} n={n:4d} x{len(runs)}  safe {_fmt(ss)}  success {_fmt(sc)}  "
        f"collision {_fmt(co)}  rollout {wall:.1f} s"
    )
    plans = [p for r in runs if r[2] for p in r[2]]
    if plans:
        t = np.array([p.plan_time_s for p in plans])
        solved = sum(p.solved for p in plans)
        status = {}
        for p in plans:
            status[p.status] = status.get(p.status, 0) + 1
        line += (
            f"\n{'':9s} planner: {solved}/{len(plans)} solved {status}; time per plan mean "
            f"{t.mean():.3f} s, median {np.median(t):.3f} s, max {t.max():.3f} s"
        )
    print(line, flush=True)


def _timing(robot: str, n: int) -> None:
    from cara.envs import SafeReachEnv
    from cara.training.validation import validation_scenarios
    from cara.verify import rollout_episodes
    from cara.verify.baselines import StraightLinePolicy

    env = SafeReachEnv(robot=robot, n_obstacles=3)
    scen, s = [], 0
    while len(scen) < n:
        scen.extend(validation_scenarios(env, "static3", None, s))
        s += 1
    scen = scen[:n]
    policy = StraightLinePolicy(env.config.step_size)

    class Unmarked:  # the same actions without the stationary mark: every episode 100 steps
        def predict(self, obs, deterministic=True):
            return policy.predict(obs)

    out = {}
    for name, pol in (("early end", policy), ("full (baseline)", Unmarked())):
        t0, c0 = time.perf_counter(), time.process_time()
        rec = rollout_episodes(pol, env, scenarios=scen)
        out[name] = (time.perf_counter() - t0, time.process_time() - c0, rec)
        print(f"{name:16s} {n} episodes: wall {out[name][0]:.1f} s, CPU {out[name][1]:.1f} s")
    same = out["early end"][2] == out["full (baseline)"][2]
    ratio = out["full (baseline)"][1] / out["early end"][1]
    print(f"records equal: {same}; CPU-time ratio full / early end: {ratio:.1f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--blocked", help="blocked split file of the robot's built-in cell")
    ap.add_argument("--grid-seeds", type=int, nargs="*", default=[0, 1, 2])
    ap.add_argument("--planner-seeds", type=int, nargs="*", default=[1, 2, 3])
    ap.add_argument("--planner-grid-seeds", type=int, nargs="*", default=[0])
    ap.add_argument(
        "--policies", nargs="*", default=["straight", "axisclip", "liftover", "random", "planner"]
    )
    ap.add_argument(
        "--timing",
        type=int,
        default=0,
        metavar="N",
        help="only time N grid episodes of the straight line with the exact early end and "
        "without it (the baseline), in this process",
    )
    a = ap.parse_args()
    if a.timing:
        _timing(a.robot, a.timing)
        return

    from cara.envs import SafeReachEnv
    from cara.scenarios import load_scenarios
    from cara.training.validation import validation_scenarios

    env = SafeReachEnv(robot=a.robot, n_obstacles=3)
    if a.grid_seeds:
        print(f"robot {a.robot}: whole 5 cm grid (static3, grid seeds {a.grid_seeds})", flush=True)
    grids = {s: validation_scenarios(env, "static3", None, s) for s in a.grid_seeds}
    for name in a.policies:
        seeds = a.planner_grid_seeds if name == "planner" else a.grid_seeds
        # random: policy seed = grid seed; planner: planner seed = grid seed.
        _report("grid", name, [_run(name, env, grids[s], s) for s in seeds if s in grids])
    if a.blocked:
        split = load_scenarios(a.blocked)
        if split.split != "blocked":
            raise SystemExit(f"{a.blocked}: split {split.split!r}, expected 'blocked'")
        scen = list(split)
        print(f"blocked split {a.blocked}: {len(scen)} scenarios; {split.warnings[0]}", flush=True)
        for name in a.policies:
            seeds = a.planner_seeds if name in ("planner", "random") else a.planner_seeds[:1]
            _report("blocked", name, [_run(name, env, scen, s) for s in seeds])


if __name__ == "__main__":
    main()
