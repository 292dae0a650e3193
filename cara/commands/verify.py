"""``cara verify [LAYOUT | --robot R] --policy P --split validation|blocked [-n N] [--seed S] -o DIR``.

Rolls a policy out on a scenario split of a cell and writes ``DIR/verification.json``
(atomically): ``policy``, ``split``, ``episodes``, ``safe_success``, ``success``,
``collision_rate`` with its Wilson 95 % interval ``collision_rate_ci95``, per-zone counts
(``hazard_zones``) when the scenarios carry zones, and for the planner its plan statistics.

The cell: a layout (``LAYOUT``, with ``--robot`` / ``--task`` to pick, ``--zones`` for its
``zones.npz``) or a built-in cell (``--robot ur5`` without LAYOUT). Policies: ``straight``
(direction kept), ``axisclip`` (the earlier per-axis-clipped script), ``liftover``, ``planner``
(OMPL RRT-Connect, seed ``--seed``), ``random`` (seed ``--seed``) -- see
:mod:`cara.verify.baselines` -- or a ``MODEL.zip`` from a ``cara train`` run folder (its
``checkpoint/state.json`` gives the env settings; only then is torch imported, and the file is
pickle-based: load only models you trust).

Splits: ``validation`` -- the strategy's 5 cm goal grid (seed ``--seed``); ``-n N`` below its
size takes N evenly spaced scenarios, above it further grid passes with seeds S+1, S+2, ...
``blocked`` -- ``-n`` (default 500) scenarios of :func:`cara.planning.blocked.blocked_split`
(seed ``--seed``; minutes to generate: the set is also written to ``DIR/scenarios.npz``).
``--scenarios FILE`` uses a ``cara scenarios`` file (or that one) instead (its first N).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

__all__ = ["add_arguments", "run"]

_SCRIPTED = ("straight", "liftover", "planner", "random", "axisclip")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("layout", nargs="?", help="layout file (omit for a built-in cell)")
    parser.add_argument("--robot", help="robot id of the layout, or a built-in cell's robot")
    parser.add_argument("--task", help="task id (default: the layout's only task)")
    parser.add_argument(
        "--policy", required=True, help=" | ".join(_SCRIPTED) + " | MODEL.zip (cara train)"
    )
    parser.add_argument("--split", choices=("validation", "blocked"), default="validation")
    parser.add_argument("--strategy", default="static3", help="strategy name or YAML file")
    parser.add_argument("-n", type=int, default=None, help="episodes (see the split)")
    parser.add_argument("--seed", type=int, default=0, help="seed (integer >= 0)")
    parser.add_argument("--zones", help="zones.npz of the layout (from cara assess)")
    parser.add_argument("--scenarios", help="a cara scenarios file to use instead of the split")
    parser.add_argument("-o", "--output", required=True, help="output folder")


def _bad(what: str, key: str, found, expected: str):
    from cara.errors import ConfigError

    return ConfigError(what, key_path=key, found=str(found), expected=expected)


def _check_args(args) -> None:
    from cara.envs.robots import BUILTIN_ROBOTS

    if args.n is not None and args.n < 1:
        raise _bad("-n must be at least 1", "-n", args.n, "an integer >= 1")
    if args.seed < 0:
        raise _bad("--seed must not be negative", "--seed", args.seed, "an integer >= 0")
    p = args.policy
    if p not in _SCRIPTED:
        if not p.endswith(".zip"):
            raise _bad("unknown policy", "--policy", repr(p), " | ".join(_SCRIPTED) + " | a .zip")
        if not Path(p).is_file():
            raise _bad("model file not found", "--policy", p, "an existing MODEL.zip")
    if args.layout is None and args.robot is None and not p.endswith(".zip"):
        raise _bad(
            "no cell",
            "LAYOUT / --robot",
            "neither",
            "a layout file or --robot " + "|".join(BUILTIN_ROBOTS),
        )
    if args.layout is None and args.robot is not None and args.robot not in BUILTIN_ROBOTS:
        raise _bad(
            "no built-in cell for this robot",
            "--robot",
            repr(args.robot),
            " | ".join(BUILTIN_ROBOTS),
        )
    if args.layout is None and (args.task or args.zones):
        raise _bad(
            "--task and --zones need a layout", "--task/--zones", "no LAYOUT", "a layout file"
        )


def _run_config(model: Path):
    """The TrainConfig of a model's ``cara train`` run folder (``checkpoint/state.json``)."""
    import json

    for folder in (model.parent, model.parent.parent):
        state = folder / "checkpoint" / "state.json"
        if state.is_file():
            from cara.training.config import TrainConfig

            return TrainConfig.model_validate(json.loads(state.read_text())["config"])
    raise _bad(
        "the model's training config was not found",
        "--policy",
        str(model),
        "a model.zip inside a `cara train` run folder (with checkpoint/state.json)",
    )


def _env_and_policy(args):
    """(env, policy, context or None, description)."""
    from cara.envs import EnvConfig, SafeReachEnv

    policy_name = args.policy
    cfg = None
    if policy_name.endswith(".zip"):
        from cara.training.run import make_env

        tcfg = _run_config(Path(policy_name))
        proto = make_env(tcfg)
        cfg = proto.config
        robot = args.robot or tcfg.env.robot
    else:
        cfg = EnvConfig(n_obstacles=3)
        robot = args.robot
    if args.layout:
        from cara.commands.scenarios import layout_context
        from cara.layout import load_layout

        loaded = load_layout(args.layout)
        ctx, probe = layout_context(loaded, args.robot, args.task, args.zones)
        probe.close()
        env = SafeReachEnv.from_layout(loaded, robot=ctx.robot_id, task=ctx.task_id, config=cfg)
    else:
        from cara.training.validation import cell_context

        env = SafeReachEnv(robot=robot, config=cfg)
        ctx = cell_context(env, robot)
    return env, _policy(policy_name, env, args.seed), ctx


def _policy(name: str, env, seed: int):
    from cara.verify import baselines as b

    step = env.config.step_size
    if name == "straight":
        return b.StraightLinePolicy(step)
    if name == "axisclip":
        return b.AxisClippedPolicy(step)
    if name == "liftover":
        return b.LiftOverPolicy.for_env(env)
    if name == "random":
        return b.RandomPolicy(seed)
    if name == "planner":
        from cara.planning.policy import PlannerPolicy

        return PlannerPolicy(seed=seed)
    from stable_baselines3.common.vec_env import DummyVecEnv

    from cara.training.run import _model_class

    tcfg = _run_config(Path(name))
    venv = DummyVecEnv([lambda: env])  # HER models need an env of the same spaces to load
    return _model_class(tcfg).load(name, env=venv, device="cpu")


def _scenarios(args, env, ctx):
    """(list of Scenario, split name, notes)."""
    from cara.scenarios import generate, load_scenarios

    if args.scenarios:
        s = load_scenarios(args.scenarios)
        if s.split != args.split:
            raise _bad(
                "the scenario file holds another split",
                "--scenarios",
                f"{args.scenarios}: split {s.split!r}",
                f"a {args.split} file (or --split {s.split})",
            )
        n = len(s) if args.n is None else args.n
        if n > len(s):
            raise _bad("-n is larger than the scenario file", "-n", n, f"<= {len(s)}")
        return [s[i] for i in range(n)], list(s.warnings)
    if args.split == "blocked":
        from cara.planning.blocked import blocked_split

        s, _ = blocked_split(env, ctx, args.strategy, args.n or 500, args.seed)
        args._generated = s  # saved beside verification.json (reuse it with --scenarios)
        return list(s), list(s.warnings)
    import numpy as np

    out, notes, k = [], [], 0
    while True:
        grid = generate(ctx, args.strategy, "validation", None, args.seed + k)
        size = len(grid)
        want = size if args.n is None else args.n
        if want - len(out) >= size:
            out.extend(grid)
        else:
            idx = np.unique(np.linspace(0, size - 1, want - len(out)).round().astype(int))
            out.extend(grid[int(i)] for i in idx)
        notes.extend(grid.warnings)
        k += 1
        if len(out) >= want:
            if k > 1:
                notes.append(
                    f"{k} passes over the {size}-goal grid (seeds {args.seed}..{args.seed + k - 1})"
                )
            return out, notes


def run(args: argparse.Namespace) -> int:
    from cara.io import atomic_write_json
    from cara.verify.measured_risk import measured_risk, verification_counts
    from cara.verify.rollout import RolloutStats, rollout_episodes

    _check_args(args)
    out = Path(args.output)
    env, policy, ctx = _env_and_policy(args)
    t0 = time.perf_counter()
    scenarios, notes = _scenarios(args, env, ctx)
    t_scen = time.perf_counter() - t0
    t1 = time.perf_counter()
    records = rollout_episodes(policy, env, scenarios=scenarios)
    t_roll = time.perf_counter() - t1
    stats = verification_counts(env, scenarios, records)
    totals = RolloutStats.from_episodes(records)
    name = args.policy if args.policy in _SCRIPTED else Path(args.policy).name
    doc = {"format": "cara.verification/1"}
    doc.update(measured_risk(stats, policy=name))
    doc.update(
        {
            "split": args.split,
            "strategy": args.strategy,
            "seed": args.seed,
            "robot": ctx.robot_id,
            "task": ctx.task_id,
            "layout": str(Path(args.layout).resolve()) if args.layout else None,
            "layout_sha256": ctx.layout_sha256,
            "success": stats.successes / stats.episodes,
            "reached_before_contact": totals.reached_before_contact,
            "scenario_notes": notes,
            "wall_s": {"scenarios": round(t_scen, 3), "rollouts": round(t_roll, 3)},
        }
    )
    plans = getattr(policy, "plans", None)
    if plans is not None:
        doc["planner"] = _plan_summary(plans)
    out.mkdir(parents=True, exist_ok=True)
    generated = getattr(args, "_generated", None)
    if generated is not None:
        from cara.scenarios import save_scenarios

        save_scenarios(generated, out / "scenarios.npz")
        doc["scenarios_file"] = "scenarios.npz"
    atomic_write_json(out / "verification.json", doc)
    print(
        f"{name} on {len(scenarios)} {args.split} episodes ({ctx.robot_id}): safe success "
        f"{doc['safe_success']:.3f}  success {doc['success']:.3f}  collision "
        f"{doc['collision_rate']:.3f} [{doc['collision_rate_ci95'][0]:.3f}, "
        f"{doc['collision_rate_ci95'][1]:.3f}]  ({t_roll:.1f} s) -> {out / 'verification.json'}"
    )
    return 0


def _plan_summary(plans) -> dict:
    import numpy as np

    times = np.array([p.plan_time_s for p in plans])
    statuses: dict[str, int] = {}
    for p in plans:
        statuses[p.status] = statuses.get(p.status, 0) + 1
    return {
        "planner": "OMPL RRT-Connect over the env's IK configurations (cara.planning.rrt)",
        "plans": len(plans),
        "solved": int(sum(p.solved for p in plans)),
        "status": dict(sorted(statuses.items())),
        "plan_time_s": {
            "mean": float(times.mean()) if len(times) else 0.0,
            "median": float(np.median(times)) if len(times) else 0.0,
            "max": float(times.max()) if len(times) else 0.0,
        },
    }
