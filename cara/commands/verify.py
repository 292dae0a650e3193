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

``--assessment DIR`` (a ``cara assess`` output folder of the same layout, checked by sha256,
else exit 2): rolls the policy out on the validation split (strategy ``human`` unless
``--strategy``: a person in every scenario, half of them at a hazard zone) and the blocked split
(``--blocked-n``, default 50, strategy ``static3``; 0 skips it; the generated set is kept as
``DIR/verification_blocked.npz`` and reused while layout, robot, task, seed and size match),
then writes the ``verification`` section (:func:`cara.verify.report_section.verification_section`)
into ``DIR/assessment.json`` and re-renders ``DIR/report.html`` with it, as one set
(:func:`cara.io.write_file_set`; an earlier ``report.pdf``, which lacks the section, is removed).
``-o`` is then not used.

``--explain K`` (a ``MODEL.zip`` of ``agent.algo: hra``): after the rollouts the first K
episodes are rolled out again recording the critic's head values (goal, each box, the person)
of every action (:mod:`cara.training.explain`): a table on stdout, ``DIR/explain/episode_NNN.png``
and ``DIR/explain.json``; ``verification.json`` lists them under ``explain``.

``--shield`` (not with ``--assessment``): the policy acts through :class:`cara.shield.Shield`
(installed as the env's motion filter); ``verification.json`` then has ``shield`` with
``ms_per_step``, ``intervention_rate``, ``stop_rate``, ``mean_scale`` (totals over the envs'
shields) and the shield's settings with their sources.

Episodes run :data:`ROLLOUT_ENVS` at a time in lockstep on copies of the env
(:func:`cara.verify.rollout_episodes`): one batched policy query per step. The records are
those of one env except through the float rounding of a batched network evaluation (and the
``random`` policy's draws, which follow the batching).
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
    parser.add_argument(
        "--strategy",
        default=None,
        help="strategy name or YAML file (default static3; human with --assessment)",
    )
    parser.add_argument("-n", type=int, default=None, help="episodes (see the split)")
    parser.add_argument("--seed", type=int, default=0, help="seed (integer >= 0)")
    parser.add_argument("--zones", help="zones.npz of the layout (from cara assess)")
    parser.add_argument("--scenarios", help="a cara scenarios file to use instead of the split")
    parser.add_argument("-o", "--output", help="output folder (verification.json)")
    parser.add_argument(
        "--explain",
        type=int,
        default=0,
        metavar="K",
        help="HRA models: per-step critic head values of the first K episodes (table, "
        "DIR/explain/episode_NNN.png, DIR/explain.json)",
    )
    parser.add_argument(
        "--shield",
        action="store_true",
        help="run the policy through the safety shield (cara.shield, docs/shield.md)",
    )
    parser.add_argument(
        "--shield-config",
        metavar="SETTINGS.yaml",
        help="the shield's settings (ShieldConfig keys, docs/shield.md); implies --shield",
    )
    parser.add_argument(
        "--assessment",
        metavar="DIR",
        help="cara assess folder of LAYOUT: write the verification section into its "
        "assessment.json and report.html (validation and blocked splits)",
    )
    parser.add_argument(
        "--blocked-n", type=int, default=50, help="blocked episodes with --assessment (0: none)"
    )


def _bad(what: str, key: str, found, expected: str):
    from cara.errors import ConfigError

    return ConfigError(what, key_path=key, found=str(found), expected=expected)


def _check_args(args) -> None:
    from cara.robots.builtin import BUILTIN_MODEL_IDS

    if args.explain < 0:
        raise _bad("--explain must not be negative", "--explain", args.explain, "K >= 0")
    if args.explain and not args.policy.endswith(".zip"):
        raise _bad(
            "--explain needs an HRA model", "--policy", args.policy, "a MODEL.zip (algo hra)"
        )
    if args.shield_config is not None:
        args.shield = True
    if args.assessment is None and args.output is None:
        raise _bad("no output folder", "-o", "nothing", "-o DIR (or --assessment DIR)")
    if args.assessment is not None:
        if args.output is not None:
            raise _bad(
                "-o and --assessment exclude each other",
                "-o / --assessment",
                "both",
                "one: --assessment writes into the assessment folder",
            )
        if args.layout is None:
            raise _bad(
                "--assessment needs the layout", "LAYOUT", "none", "the layout file assessed"
            )
        if args.shield:
            raise _bad(
                "--shield and --assessment exclude each other",
                "--shield",
                "both",
                "one: the assessment's verification section measures the policy alone",
            )
        if args.scenarios:
            raise _bad(
                "--scenarios and --assessment exclude each other",
                "--scenarios",
                args.scenarios,
                "no --scenarios (--assessment runs both splits)",
            )
        if args.blocked_n < 0:
            raise _bad("--blocked-n must not be negative", "--blocked-n", args.blocked_n, ">= 0")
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
            "a layout file or --robot " + "|".join(BUILTIN_MODEL_IDS),
        )
    if args.layout is None and args.robot is not None and args.robot not in BUILTIN_MODEL_IDS:
        raise _bad(
            "no built-in cell for this robot",
            "--robot",
            repr(args.robot),
            " | ".join(BUILTIN_MODEL_IDS),
        )
    if args.layout is None and (args.task or args.zones):
        raise _bad(
            "--task and --zones need a layout", "--task/--zones", "no LAYOUT", "a layout file"
        )
    args._default_strategy = args.strategy is None
    if args.strategy is None:
        args.strategy = "human" if args.assessment is not None else "static3"


def _run_config(model: Path):
    """The TrainConfig of a model's ``cara train`` run folder (``checkpoint/state.json``)."""
    import json

    for folder in (model.parent, model.parent.parent):
        state = folder / "checkpoint" / "state.json"
        if state.is_file():
            from cara.training.run import checkpoint_config

            return checkpoint_config(json.loads(state.read_text()), state)
    raise _bad(
        "the model's training config was not found",
        "--policy",
        str(model),
        "a model.zip inside a `cara train` run folder (with checkpoint/state.json)",
    )


def _has_person(strategy: str) -> bool:
    from cara.scenarios.strategy import load_strategy

    return load_strategy(strategy).human.share > 0


def _env_and_policy(args, loaded=None):
    """(env, policy, context). ``loaded``: the layout, when the caller has loaded it."""
    from cara.envs import EnvConfig, SafeReachEnv

    policy_name = args.policy
    cfg = None
    if policy_name.endswith(".zip"):
        tcfg = _run_config(Path(policy_name))
        cfg = tcfg.env
        robot = args.robot or tcfg.env.robot
        if getattr(args, "_default_strategy", False):
            # The model's own scenario strategy (its env's slots fit it); else a person only
            # where the model's env has person slots.
            args.strategy = cfg.strategy or (args.strategy if cfg.human else "static3")
    else:
        cfg = EnvConfig(n_obstacles=3, human=_has_person(args.strategy))
        robot = args.robot
    if args.layout:
        from cara.commands.scenarios import layout_context
        from cara.layout import load_layout

        loaded = loaded or load_layout(args.layout)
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


#: Envs a rollout steps in lockstep: the policy is queried once per step for all of them (one
#: batched network evaluation instead of one per episode), cara default.
ROLLOUT_ENVS = 16


def _env_group(env, n: int, args) -> tuple[list, list]:
    """``(envs, shields)``: ``env`` and ``n - 1`` copies of it (each builds its own MuJoCo
    model; at most :data:`ROLLOUT_ENVS` in all), with ``args.shield`` one
    :class:`cara.shield.Shield` (``args._shield_settings``: ``--shield-config``'s, read
    by :func:`run` before any work; None: the defaults)
    installed on each (else ``shields`` is empty)."""
    import copy

    envs = [env] + [copy.deepcopy(env) for _ in range(max(min(n, ROLLOUT_ENVS), 1) - 1)]
    if not getattr(args, "shield", False):
        return envs, []
    from cara.shield import install_shield

    settings = getattr(args, "_shield_settings", None)
    return envs, [install_shield(e, settings) for e in envs]


def _roll(args, env, policy, ctx, split: str, n):
    """One split: (scenarios, records, stats, totals, notes, wall_s, shields) (see
    :func:`_scenarios`); the episodes run :data:`ROLLOUT_ENVS` at a time on copies of
    ``env`` (with ``args.shield``, each through its own shield)."""
    from cara.verify.measured_risk import verification_counts
    from cara.verify.rollout import RolloutStats, rollout_episodes

    args.split, args.n = split, n
    t0 = time.perf_counter()
    scenarios, notes = _scenarios(args, env, ctx)
    t_scen = time.perf_counter() - t0
    envs, shields = _env_group(env, len(scenarios), args)
    t1 = time.perf_counter()
    records = rollout_episodes(policy, envs, scenarios=scenarios)
    t_roll = time.perf_counter() - t1
    stats = verification_counts(envs, scenarios, records)
    totals = RolloutStats.from_episodes(records)
    wall = {"scenarios": round(t_scen, 3), "rollouts": round(t_roll, 3)}
    return scenarios, records, stats, totals, notes, wall, shields


def _policy_name(args) -> str:
    return args.policy if args.policy in _SCRIPTED else Path(args.policy).name


def _summary_line(name, n, split, ctx, doc, wall_s) -> str:
    lo, hi = doc["collision_rate_ci95"]
    return (
        f"{name} on {n} {split} episodes ({ctx.robot_id}): safe success "
        f"{doc['safe_success']:.3f}  success {doc['success']:.3f}  collision "
        f"{doc['collision_rate']:.3f} [{lo:.3f}, {hi:.3f}]  ({wall_s:.1f} s)"
    )


def run(args: argparse.Namespace) -> int:
    from cara.io import atomic_write_json
    from cara.verify.measured_risk import measured_risk

    _check_args(args)
    if args.assessment is not None:
        return _run_assessment(args)
    out = Path(args.output)
    env, policy, ctx = _env_and_policy(args)
    if args.shield and args.shield_config is not None:
        from cara.shield.config import load_shield_config

        args._shield_settings = load_shield_config(args.shield_config)
    scenarios, _, stats, totals, notes, wall, shields = _roll(
        args, env, policy, ctx, args.split, args.n
    )
    name = _policy_name(args)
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
            "wall_s": wall,
        }
    )
    if shields:
        from cara.shield import ShieldStats

        stats_all = ShieldStats.combine(sh.stats() for sh in shields)
        doc["shield"] = dict(stats_all.to_dict(), settings=shields[0].describe())
    if args.explain:
        doc["explain"] = _explain(args, env, policy, scenarios[: args.explain], out)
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
    label = name + (" (shielded)" if shields else "")
    line = _summary_line(label, len(scenarios), args.split, ctx, doc, wall["rollouts"])
    print(f"{line} -> {out / 'verification.json'}")
    return 0


#: The blocked set ``--assessment`` keeps in the assessment folder for the next run.
BLOCKED_FILE = "verification_blocked.npz"


def _reusable_blocked(path: Path, ctx, args):
    """The blocked set kept in the assessment folder, when it fits this run (same layout
    sha256, robot, task, seed, strategy name and at least ``--blocked-n`` scenarios), else
    None (it is then generated afresh)."""
    from cara.errors import CaraError
    from cara.scenarios import load_scenarios

    if not path.is_file():
        return None
    try:
        s = load_scenarios(path)
    except CaraError:
        return None
    same = (s.split, s.layout_sha256, s.robot_id, s.task_id, s.seed) == (
        "blocked",
        ctx.layout_sha256,
        ctx.robot_id,
        ctx.task_id,
        args.seed,
    )
    return (
        s
        if same and s.strategy.name == Path(args.blocked_strategy).stem and len(s) >= args.blocked_n
        else None
    )


def _run_assessment(args) -> int:
    """``--assessment DIR``: both splits, the section into assessment.json, report.html."""
    from cara.io import json_bytes, write_file_set
    from cara.layout import load_layout
    from cara.report import render_report
    from cara.report.outputs import read_outputs
    from cara.verify.report_section import check_same_layout, verification_section

    outputs = read_outputs(args.assessment)
    apath, document = outputs.document_path, outputs.document
    folder = apath.parent
    loaded = load_layout(args.layout)
    check_same_layout(document, apath, loaded, args.layout)
    if args.zones is None and outputs.zones_path is not None:
        args.zones = str(outputs.zones_path)
    env, policy, ctx = _env_and_policy(args, loaded)
    name = _policy_name(args)
    val = _roll(args, env, policy, ctx, "validation", args.n)
    val_strategy = args.strategy
    print(_summary_line(name, len(val[0]), "validation", ctx, _rates(val[2]), val[5]["rollouts"]))
    blocked = None
    kept = None
    if args.blocked_n > 0:
        args.blocked_strategy = "static3"
        kept = _reusable_blocked(folder / BLOCKED_FILE, ctx, args)
        args.strategy = args.blocked_strategy
        if kept is not None:
            args.scenarios = str(folder / BLOCKED_FILE)
        blocked = _roll(args, env, policy, ctx, "blocked", args.blocked_n)
        args.scenarios = None
        print(
            _summary_line(
                name, len(blocked[0]), "blocked", ctx, _rates(blocked[2]), blocked[5]["rollouts"]
            )
        )
    section = verification_section(
        policy=name,
        ctx=ctx,
        document=document,
        validation=dict(
            stats=val[2], totals=val[3], notes=val[4], strategy=val_strategy, seed=args.seed
        ),
        blocked=None
        if blocked is None
        else dict(
            stats=blocked[2],
            totals=blocked[3],
            notes=blocked[4],
            strategy=args.blocked_strategy,
            seed=args.seed,
        ),
    )
    from cara.verify.measured_risk import attach_verification

    new_doc = attach_verification(document, section)
    html = render_report(new_doc, outputs.grids, outputs.origin, outputs.voxel_size, file=apath)
    files = {"assessment.json": json_bytes(new_doc), "report.html": html.encode("utf-8")}
    generated = getattr(args, "_generated", None)
    if generated is not None:
        from cara.scenarios.files import scenarios_to_bytes

        files[BLOCKED_FILE] = scenarios_to_bytes(generated)
    if (folder / "report.pdf").exists():  # an earlier PDF lacks the section: print it anew
        from cara.report.pdf import pdf_bytes

        files["report.pdf"] = pdf_bytes(html)
    write_file_set(folder, files)
    print(f"verification section -> {apath}; report -> {folder / 'report.html'}")
    return 0


def _rates(stats) -> dict:
    """The rates :func:`_summary_line` prints, from a VerificationStats."""
    from cara.verify.measured_risk import wilson_interval

    n = stats.episodes
    return {
        "safe_success": stats.safe_successes / n,
        "success": stats.successes / n,
        "collision_rate": stats.collisions / n,
        "collision_rate_ci95": wilson_interval(stats.collisions, n),
    }


def _explain(args, env, model, scenarios, out: Path) -> dict:
    """Per-step HRA head values of ``scenarios`` (:mod:`cara.training.explain`): printed as
    tables, plotted to ``out/explain/episode_NNN.png``, all values in ``out/explain.json``."""
    from cara.io import atomic_write_bytes, atomic_write_json
    from cara.training.explain import explain_episode, plot_explanation

    if _run_config(Path(args.policy)).agent.algo != "hra":
        raise _bad(
            "--explain needs an HRA model",
            "--policy",
            f"{args.policy} (agent.algo {_run_config(Path(args.policy)).agent.algo!r})",
            "a model trained with agent.algo: hra",
        )
    folder = out / "explain"
    folder.mkdir(parents=True, exist_ok=True)
    episodes, files = [], []
    for i, scen in enumerate(scenarios):
        expl = explain_episode(model, env, scen)
        name = f"episode_{i:03d}.png"
        atomic_write_bytes(folder / name, plot_explanation(expl, f"episode {i}: HRA head values"))
        files.append(f"explain/{name}")
        episodes.append(expl.to_dict())
        print(f"episode {i} (head values of the action taken, every 10th step):")
        print(expl.table())
    atomic_write_json(out / "explain.json", {"format": "cara.explain/1", "episodes": episodes})
    return {"episodes": len(episodes), "heads": episodes[0]["heads"], "plots": files}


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
