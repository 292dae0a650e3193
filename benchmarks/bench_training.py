"""Training benchmarks (not CI). Each prints its figure next to the paper's.

python benchmarks/bench_training.py throughput --equal-updates [--steps 1000] [--rounds 2]
    env steps/s of cara's training against stable-baselines3 defaults at the same gradient
    updates per env step and batch size (HER + TD3, UR5, 3 static obstacles, [256]*3), each
    arm in its own process, the arms interleaved --rounds times in the same run; every run
    records the load average and torch's threads, ratios are given per round and split into
    idle / loaded. Without --equal-updates: sb3_defaults against the 4-env cara_fast schedule.
python benchmarks/bench_training.py time-to-target free|static1 [--seeds 0 1 2] [--arms ...]
    train wall time (validation excluded) until the validation safe success first reaches
    0.95 (obstacle-free UR5) / 0.85 (UR5, one static obstacle), per seed and arm (sb3_defaults
    first: the baseline), and the success of the policy at the stop on 500 fresh episodes
    with 95 % Wilson intervals.
python benchmarks/bench_training.py reach RUN_DIR
    obstacle-free UR5 reach with HER+TD3 (training/ur5_free_her_td3.yaml): the first
    step at which validation success >= 95 % (paper / issue target: within 20,000 steps).
python benchmarks/bench_training.py table1 RUN_DIR [RUN_DIR ...]
    final and best validation safe success of finished 300k-step runs against Table I.
python benchmarks/bench_training.py equal-success RUN_DIR [RUN_DIR ...] [--episodes 1000]
    the final policies of runs with different update schedules (e.g. ur5_static1_her and
    ur5_static1_her_fast, same env steps) on the same episodes, with 95 % intervals.
python benchmarks/bench_training.py transfer MODEL.zip ROBOT [--episodes 100] [--grid]
    a policy trained on one robot evaluated on another (same observation space: same
    n_obstacles and no person; the observation in the run's env.observation_frame);
    --grid: on the target robot's 5 cm validation grid (the paper's figure): the whole grid
    with --episodes 0, else that many scenarios spread evenly over it.
python benchmarks/bench_training.py transfer-matrix RUN_DIR [RUN_DIR ...] [--episodes 100] [--grid]
    every run's policy on every run's robot, same run: the diagonal is the source robot,
    the rest transfer; pass cell-frame runs too as the baseline (e.g. the *_free_her_td3
    runs next to the *_free_her_td3_tcpframe runs).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

#: Table I of the seed paper: best safe success rate (over punish weights) on the 5 cm
#: validation grid after 1.5 M steps, keyed (robot, obstacles "static1".."dynamic3", agent).
PAPER_TABLE1 = {
    (robot, f"{kind}{n}", agent): v
    for agent, row in {
        "her": (0.816, 0.635, 0.855, 0.625, 0.811, 0.717, 0.734, 0.835),
        "hra2": (0.755, 0.601, 0.849, 0.637, 0.783, 0.692, 0.710, 0.850),
        "hran": (0.794, 0.619, 0.863, 0.672, 0.823, 0.671, 0.671, 0.844),
    }.items()
    for (kind, robot, n), v in zip(
        [(k, r, n) for k in ("static", "dynamic") for r in ("fetch", "ur5") for n in (1, 3)],
        row,
        strict=True,
    )
}
PAPER_TABLE1.update(
    {
        ("fetch", "static1", "ppo"): 0.067,
        ("fetch", "static3", "ppo"): 0.040,
        ("ur5", "static1", "ppo"): 0.020,
        ("ur5", "static3", "ppo"): 0.007,
    }
)


def _paper_key(cfg) -> tuple[str, str, str]:
    """(robot, "static3"-like, agent) of a training config, as in PAPER_TABLE1."""
    e, a = cfg.env, cfg.agent
    agent = {"sparse": "her", "hra2": "hra2", "hran": "hran"}.get(e.reward.mode, e.reward.mode)
    if a.algo == "ppo":
        agent = "ppo"
    return e.robot, f"{'dynamic' if e.dynamic else 'static'}{e.n_obstacles}", agent


_WARMUP = 400  # >= n_envs (4) x 100-step episodes: a complete episode before sampling

#: The algorithm of every arm (HER + TD3, the hyperparameters of cara's ``her_td3``): the arms
#: differ in implementation, threads, vectorisation and update schedule only.
_ALGO_HP = dict(learning_rate=1e-3, batch_size=256, gamma=0.95, tau=0.05)

#: Arms. ``sb3_defaults``: SB3's ``TD3`` + SB3's ``HerReplayBuffer(copy_info_dict=True)``, one
#: env, buffer 1e6, torch's default threads (all cores), one 256-sample update per env step;
#: ``sb3_t1`` the same with one torch thread (separates cara's implementation from threads);
#: ``sbx`` the same with sbx-rl's JAX ``TD3`` (one XLA thread; needs ``--sbx-python``, an
#: interpreter with sbx-rl installed).
#: The ``cara*`` arms are cara's ``make_model`` (ensemble critic, fused Adam, vectorised HER
#: sampling, buffer sized to the run): ``cara`` / ``cara_t2`` / ``cara_subproc`` do the same
#: updates per env step with the same batch as ``sb3_defaults`` (``--equal-updates``);
#: ``cara_fast`` is the 4-env schedule of the ``*_fast`` configs (one 512-sample update per 4
#: env steps: a quarter of the updates, 128 samples per env step against 256).
ARM_SPECS = {
    "sb3_defaults": dict(n_envs=1, threads=None),
    "sb3_t1": dict(n_envs=1, threads=1),
    "sbx": dict(n_envs=1, threads=1),
    "cara": dict(n_envs=1, threads=1, hp=dict(train_freq=1, gradient_steps=1)),
    "cara_t2": dict(n_envs=1, threads=2, hp=dict(train_freq=1, gradient_steps=1)),
    "cara_subproc": dict(
        n_envs=2, vec_env="subproc", threads=1, hp=dict(train_freq=1, gradient_steps=2)
    ),
    "cara_fast": dict(n_envs=4, threads=1, hp=dict(train_freq=1, gradient_steps=1, batch_size=512)),
}
EQUAL_ARMS = ("sb3_defaults", "sb3_t1", "cara", "cara_t2", "cara_subproc")
FAST_ARMS = ("sb3_defaults", "cara_fast")

#: time-to-target tasks: env, validation-success target, epoch, step budget.
TARGETS = {
    "free": dict(env=dict(robot="ur5", n_obstacles=0), target=0.95, epoch=1000, budget=12000),
    "static1": dict(env=dict(robot="ur5", n_obstacles=1), target=0.85, epoch=2500, budget=40000),
}


def _conditions() -> dict:
    import os

    import torch as th

    return {
        "load_avg": [round(x, 2) for x in os.getloadavg()],
        "cpus": os.cpu_count(),
        "torch_threads": th.get_num_threads(),
        "torch_interop_threads": th.get_num_interop_threads(),
        "nice": os.nice(0),
        "xla_flags": os.environ.get("XLA_FLAGS"),
    }


def _build(arm: str, env: dict, total: int, seed: int, learning_starts: int):
    """(model, venv) of ``arm`` on ``env``; sets torch's threads for the arm."""
    import torch as th

    from cara.training.config import parse_config
    from cara.training.run import _vec_env, make_model, quiet_logger

    spec = ARM_SPECS[arm]
    if spec["threads"] is not None:
        th.set_num_threads(spec["threads"])
    hp = {**_ALGO_HP, "learning_starts": learning_starts, **spec.get("hp", {})}
    cfg = parse_config(
        {
            "name": f"bench_{arm}",
            "env": env,
            "total_steps": total,
            "seed": seed,
            "n_envs": spec["n_envs"],
            "vec_env": spec.get("vec_env", "dummy"),
            "validation": {"episodes": 1},
            "agent": {"algo": "her_td3", "net_arch": [256, 256, 256], "hyperparameters": hp},
        }
    )
    venv = _vec_env(cfg)
    if not arm.startswith("sb"):
        return make_model(cfg, venv), venv
    import numpy as np
    from stable_baselines3 import TD3, HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    if arm == "sbx":
        from sbx import TD3

    model = TD3(
        "MultiInputPolicy",
        venv,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs=dict(copy_info_dict=True),
        policy_kwargs=dict(net_arch=[256, 256, 256]),
        action_noise=NormalActionNoise(np.zeros(3), 0.1 * np.ones(3)),
        seed=seed,
        **({} if arm == "sbx" else {"device": "cpu"}),
        **hp,
    )
    model.set_logger(quiet_logger())  # SB3's own logger would make an empty /tmp/SB3-<date>
    return model, venv


def _arm(name: str, steps: int) -> dict:
    """Env steps/s of ``name`` on UR5 with 3 static obstacles, after an untimed warm-up."""
    model, venv = _build(name, dict(robot="ur5", n_obstacles=3), steps + _WARMUP, 0, _WARMUP)
    before = _conditions()
    model.learn(_WARMUP)  # warm-up: fill learning_starts, no timing
    model.learn(20, reset_num_timesteps=False)  # first updates (sbx: JIT compilation), untimed
    n0 = int(model._n_updates)
    t = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t
    venv.close()
    updates = int(model._n_updates) - n0
    return {
        "arm": name,
        "steps": steps,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "n_envs": venv.num_envs,
        "updates": updates,
        "updates_per_step": updates / steps,
        "batch_size": int(model.batch_size),
        "before": before,
        "after": _conditions(),
    }


#: One XLA CPU thread for the sbx arm (as torch_threads 1).
_XLA_ONE_THREAD = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"


def _in_process(call: str, python: str | None = None) -> dict:
    """Run ``bench_training.<call>`` in a fresh interpreter; its RESULT json."""
    import os

    env = {**os.environ, "XLA_FLAGS": _XLA_ONE_THREAD}
    code = (
        "import json, sys; sys.path.insert(0, 'benchmarks'); import bench_training as b; "
        f"print('RESULT', json.dumps(b.{call}))"
    )
    out = subprocess.run(
        [python or sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        text=True,
        check=True,
        env=env,
    ).stdout
    return json.loads(out.split("RESULT", 1)[1])


def _load_label(r: dict, cpus: int) -> str:
    """'idle' when the 1-min load average stayed below half the cores before and after."""
    peak = max(r["before"]["load_avg"][0], r["after"]["load_avg"][0])
    return "idle" if peak < 0.5 * cpus else "loaded"


def throughput(
    steps: int,
    arms: tuple[str, ...],
    rounds: int,
    json_out: Path | None,
    sbx_python: str | None = None,
) -> None:
    """Arms interleaved ``rounds`` times (each run its own process); ratios per round."""
    import os
    import statistics

    cpus = os.cpu_count() or 1
    runs = []
    for rnd in range(rounds):
        for arm in arms:
            r = _in_process(f"_arm({arm!r}, {steps})", sbx_python if arm == "sbx" else None)
            r["round"] = rnd
            r["load"] = _load_label(r, cpus)
            runs.append(r)
            print(
                f"round {rnd} {arm:13s} {r['steps_per_s']:7.1f} env steps/s  ({r['steps']} steps, "
                f"{r['updates_per_step']:.2f} updates/step x batch {r['batch_size']}, "
                f"n_envs={r['n_envs']}, torch threads={r['before']['torch_threads']}, load avg "
                f"{r['before']['load_avg'][0]:.2f} -> {r['after']['load_avg'][0]:.2f}: "
                f"{r['load']})",
                flush=True,
            )
    base = arms[0]
    print(f"ratios against {base} (same round), median over rounds [min, max]:")
    for arm in arms[1:]:
        for label in ("idle", "loaded"):
            ratios = [
                a["steps_per_s"] / b["steps_per_s"]
                for a in runs
                for b in runs
                if a["arm"] == arm
                and b["arm"] == base
                and a["round"] == b["round"]
                and label == a["load"] == b["load"]
            ]
            if ratios:
                print(
                    f"  {arm:13s} {label:6s} {statistics.median(ratios):5.2f}x  "
                    f"[{min(ratios):.2f}, {max(ratios):.2f}]  ({len(ratios)} rounds)"
                )
    print("(idle: 1-min load average below half the cores before and after both arms)")
    if json_out is not None:
        from cara.io import atomic_write_json

        atomic_write_json(json_out, {"steps": steps, "runs": runs})


def _ttt_arm(
    arm: str, task: str, seed: int, episodes: int, final_episodes: int, budget: int | None = None
) -> dict:
    """Train ``arm`` on ``task`` until the validation safe success first reaches the target
    (or the step budget); wall time excludes the validation rollouts."""
    from stable_baselines3.common.callbacks import BaseCallback

    from cara.training.config import parse_config
    from cara.training.run import make_env
    from cara.verify import evaluate
    from cara.verify.measured_risk import wilson_interval

    t = dict(TARGETS[task], **({"budget": budget} if budget else {}))
    cfg = parse_config(
        {"name": "v", "env": t["env"], "agent": {"algo": "her_td3"}, "total_steps": 1}
    )
    val_envs = [make_env(cfg) for _ in range(25)]
    model, venv = _build(arm, t["env"], t["budget"], seed, 1000)
    before = _conditions()
    curve: list[tuple[int, float, float]] = []
    clock = {"train": 0.0, "val": 0.0, "t": time.perf_counter()}

    class _Val(BaseCallback):
        next_at = t["epoch"]

        def _on_step(self) -> bool:
            if self.num_timesteps < self.next_at:
                return True
            now = time.perf_counter()
            clock["train"] += now - clock["t"]
            st = evaluate(self.model, val_envs, seeds=[10_000 + i for i in range(episodes)])
            clock["t"] = time.perf_counter()
            clock["val"] += clock["t"] - now
            curve.append((int(self.num_timesteps), clock["train"], st.safe_success))
            print(f"  {arm} seed {seed} {curve[-1]}", file=sys.stderr, flush=True)
            self.next_at += t["epoch"]
            return st.safe_success < t["target"]

    model.learn(t["budget"], callback=_Val())
    hit = next((c for c in curve if c[2] >= t["target"]), None)
    final = evaluate(model, val_envs, seeds=[20_000 + i for i in range(final_episodes)])
    k = round(final.safe_success * final.episodes)
    venv.close()
    return {
        "arm": arm,
        "task": task,
        "seed": seed,
        "target": t["target"],
        "reached": hit is not None,
        "steps_to_target": hit[0] if hit else None,
        "train_s_to_target": hit[1] if hit else None,
        "curve": curve,
        "validation_s": clock["val"],
        "final_safe_success": final.safe_success,
        "final_interval": list(wilson_interval(k, final.episodes)),
        "final_episodes": final.episodes,
        "before": before,
        "after": _conditions(),
    }


def time_to_target(
    task: str,
    arms: tuple[str, ...],
    seeds: list[int],
    episodes: int,
    final_episodes: int,
    json_out: Path | None,
    budget: int | None = None,
) -> None:
    import os

    cpus = os.cpu_count() or 1
    t = dict(TARGETS[task], **({"budget": budget} if budget else {}))
    print(
        f"{task}: target validation safe success {t['target']} ({episodes} episodes every "
        f"{t['epoch']} steps), budget {t['budget']} steps; train wall time excludes validation"
    )
    runs = []
    for seed in seeds:
        for arm in arms:
            r = _in_process(
                f"_ttt_arm({arm!r}, {task!r}, {seed}, {episodes}, {final_episodes}, {budget})"
            )
            r["load"] = _load_label(r, cpus)
            runs.append(r)
            lo, hi = r["final_interval"]
            print(
                f"seed {seed} {arm:13s} target at {r['steps_to_target']} steps, "
                f"{r['train_s_to_target'] and round(r['train_s_to_target'], 1)} s train wall; "
                f"success at stop {r['final_safe_success']:.3f} [{lo:.3f}, {hi:.3f}] "
                f"({r['final_episodes']} episodes); load avg {r['before']['load_avg'][0]:.2f} "
                f"-> {r['after']['load_avg'][0]:.2f} ({r['load']}), torch threads "
                f"{r['before']['torch_threads']}",
                flush=True,
            )
            if json_out is not None:
                from cara.io import atomic_write_json

                atomic_write_json(json_out, {"task": task, "runs": runs})
    base = arms[0]
    for arm in arms[1:]:
        for seed in seeds:
            a = next(r for r in runs if r["arm"] == arm and r["seed"] == seed)
            b = next(r for r in runs if r["arm"] == base and r["seed"] == seed)
            if a["reached"] and b["reached"]:
                print(
                    f"seed {seed}: {base} / {arm} time to target = "
                    f"{b['train_s_to_target'] / a['train_s_to_target']:.2f}x ({b['load']}/{a['load']})"
                )
            else:
                print(
                    f"seed {seed}: not reached by {[r['arm'] for r in (a, b) if not r['reached']]}"
                )


def update_cost(updates: int, rounds: int) -> None:
    """ms per gradient update (sampling included) of SB3's TD3 + HerReplayBuffer against
    cara's (ensemble critic, fused Adam, vectorised sampling), in one process, one torch
    thread, alternating ``updates``-update chunks ``rounds`` times so that both see the same
    load; same 1,000 stored transitions, batch 256, [256]*3 networks."""
    import statistics

    import torch as th
    from stable_baselines3 import TD3

    from cara.training.run import quiet_logger

    th.set_num_threads(1)
    env = dict(robot="ur5", n_obstacles=3)
    sb3, venv = _build("sb3_t1", env, 2000, 0, 10_000)
    cara, cvenv = _build("cara", env, 2000, 0, 10_000)
    for m in (sb3, cara):
        m.learn(1000)  # collect only (learning_starts above): 10 complete episodes
        m.set_logger(quiet_logger())
    arms = {"sb3 (TD3.train, HerReplayBuffer)": (TD3.train, sb3), "cara": (type(cara).train, cara)}
    ms: dict[str, list[float]] = {k: [] for k in arms}
    samp: dict[str, list[float]] = {k: [] for k in arms}
    before = _conditions()
    for _ in range(rounds):
        for name, (fn, m) in arms.items():
            t = time.perf_counter()
            fn(m, updates, 256)
            ms[name].append((time.perf_counter() - t) / updates * 1e3)
            t = time.perf_counter()
            for _ in range(updates):
                m.replay_buffer.sample(256)
            samp[name].append((time.perf_counter() - t) / updates * 1e3)
    print(f"conditions before {before}, after {_conditions()}")
    for name in arms:
        print(
            f"{name:34s} update {statistics.median(ms[name]):7.2f} ms (median of {rounds}), of "
            f"which sampling ~{statistics.median(samp[name]):6.2f} ms"
        )
    names = list(arms)
    ratios = [a / b for a, b in zip(ms[names[0]], ms[names[1]], strict=True)]
    print(
        f"update-cost ratio sb3 / cara: median {statistics.median(ratios):.2f}x "
        f"[{min(ratios):.2f}, {max(ratios):.2f}] over {rounds} interleaved chunks"
    )


def reach(run: Path) -> None:
    import csv

    rows = list(csv.DictReader(open(run / "epochs.csv")))
    first = next((int(r["steps"]) for r in rows if float(r["val_success"]) >= 0.95), None)
    for r in rows:
        print(f"steps {int(r['steps']):6d}  val success {float(r['val_success']):.2f}")
    print(f"first epoch with >= 95 % success: {first} steps   (target: <= 20,000)")


def table1(runs: list[Path]) -> None:
    for run in runs:
        s = json.loads((run / "summary.json").read_text())
        key = _paper_key(_run_config(run))
        paper = PAPER_TABLE1.get(key)
        print(
            f"{s['name']:34s} steps {s['steps']:7d}  final {s['final_val_safe_success']}  "
            f"best {s['best_val_safe_success']}   paper {'/'.join(key)}: {paper}"
        )
    print("(the runs' figures are on the per-epoch validation subset; use")
    print(" benchmarks/bench_validation_grid.py RUN for the whole grid, as the paper)")


def equal_success(runs: list[Path], episodes: int) -> None:
    """Final policies of runs with different update schedules on the same episodes."""
    from cara.verify.measured_risk import wilson_interval

    print(f"final policies on {episodes} internal-sampler episodes (seeds validation.seed + i)")
    for run in runs:
        s = json.loads((run / "summary.json").read_text())
        cfg = _run_config(run)
        st = _evaluate_on(run, cfg.env.robot, episodes, grid=False)
        k = round(st.safe_success * st.episodes)
        lo, hi = wilson_interval(k, st.episodes)
        hp = cfg.agent.hyperparameters
        print(
            f"{s['name']:26s} n_envs {cfg.n_envs} batch {hp.get('batch_size', 256)}: "
            f"steps {s['steps']}  safe success {st.safe_success:.3f} [{lo:.3f}, {hi:.3f}]  "
            f"success {st.success:.3f}  collision {st.collision:.3f}  "
            f"{s['steps_per_s']:.1f} env steps/s (wall, incl. validation)"
        )
    # The scripted straight line on the same episodes (the first run's env): what final
    # success alone cannot tell apart from learned avoidance.
    from cara.training.run import make_env
    from cara.verify import StraightLinePolicy, evaluate

    cfg = _run_config(runs[0])
    envs = [make_env(cfg) for _ in range(25)]
    seeds = [cfg.validation.seed + i for i in range(episodes)]
    st = evaluate(StraightLinePolicy(cfg.env.step_size), envs, seeds=seeds)
    print(
        f"{'straight-line script':26s} same episodes: safe success {st.safe_success:.3f}  "
        f"success {st.success:.3f}  collision {st.collision:.3f}"
    )


def _run_config(run: Path):
    from cara.training.config import TrainConfig

    state = json.loads((run / "checkpoint" / "state.json").read_text())
    return TrainConfig.model_validate(state["config"])


#: Transfer figures of the seed paper (section IV.B.3, three dynamic obstacles): safe success
#: of the best agent on its own robot and run on the other one.
PAPER_TRANSFER = {
    ("ur5", "ur5"): 0.850,
    ("ur5", "fetch"): 0.520,
    ("fetch", "fetch"): 0.717,
    ("fetch", "ur5"): 0.641,
}


def _target_config(cfg, robot: str):
    return cfg.model_copy(update={"env": dataclasses.replace(cfg.env, robot=robot)})


def _evaluate_on(run: Path, robot: str, episodes: int, grid: bool, model_path: Path | None = None):
    """RolloutStats of ``run``'s final policy on ``robot``'s built-in cell.

    grid : the target robot's 5 cm validation grid of the run's validation strategy (as the
    paper's figures): the whole grid with ``episodes`` 0, else that many scenarios evenly spread
    over it; not grid: ``episodes`` internal-sampler episodes, seeds validation.seed + i.
    """
    from stable_baselines3.common.vec_env import DummyVecEnv

    from cara.training.run import _model_class, make_env
    from cara.training.validation import validation_scenarios
    from cara.verify import evaluate

    cfg = _run_config(run)
    target = _target_config(cfg, robot)
    venv = DummyVecEnv([lambda: make_env(target)])
    if model_path is None:  # the final model, else the last checkpoint (an interrupted run)
        model_path = run / "model.zip"
        if not model_path.exists():
            model_path = run / "checkpoint" / "model.zip"
    model = _model_class(cfg).load(model_path, env=venv, device="cpu")
    envs = [make_env(target) for _ in range(25)]
    if grid:
        strategy = cfg.validation.strategy or ("static3" if cfg.env.n_obstacles else "default")
        scenarios = validation_scenarios(
            envs[0], strategy, episodes or None, seed=cfg.validation.seed
        )
        return evaluate(model, envs, scenarios=scenarios)
    seeds = [cfg.validation.seed + i for i in range(episodes)]
    return evaluate(model, envs, seeds=seeds)


def transfer_matrix(runs: list[Path], episodes: int, grid: bool = False) -> None:
    robots = list(dict.fromkeys(_run_config(r).env.robot for r in runs))
    if grid:
        where = f"{episodes} scenarios spread over the grid" if episodes else "the whole grid"
    else:
        where = f"{episodes} episodes (seeds validation.seed ..)"
    print(f"safe success (success, collision, reached before contact) on {where}; rows: policy")
    print(f"{'run':34s} {'frame':6s} " + " ".join(f"{r:>28s}" for r in robots))
    for run in runs:
        cfg = _run_config(run)
        cells = []
        for robot in robots:
            st = _evaluate_on(run, robot, episodes, grid)
            mark = "*" if robot == cfg.env.robot else " "
            cells.append(
                f"{st.safe_success:6.3f} ({st.success:.2f}, {st.collision:.2f}, "
                f"{st.reached_before_contact:.2f}){mark}"
            )
        print(f"{cfg.name:34s} {cfg.env.observation_frame:6s} " + " ".join(cells))
    print("(* the source robot)")
    print(
        "paper (best agents, three dynamic obstacles): "
        + ", ".join(f"{a} policy on {b}: {v:.3f}" for (a, b), v in PAPER_TRANSFER.items())
    )


def transfer(model_path: Path, robot: str, episodes: int, grid: bool = False) -> None:
    run = model_path.parent
    cfg = _run_config(run)
    for name, r in (("source " + cfg.env.robot, cfg.env.robot), ("target " + robot, robot)):
        st = _evaluate_on(run, r, episodes, grid, model_path)
        print(
            f"{name:14s} success {st.success:.3f}  safe success {st.safe_success:.3f}  "
            f"collision {st.collision:.3f}  reached before contact "
            f"{st.reached_before_contact:.3f}  ({st.episodes} episodes)"
        )
    print(f"(trained by {cfg.name}); paper: {PAPER_TRANSFER}")


def main() -> None:
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("throughput")
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument(
        "--equal-updates",
        action="store_true",
        help="arms with the same updates per env step and batch as sb3_defaults",
    )
    p.add_argument("--arms", nargs="+", choices=list(ARM_SPECS), default=None)
    p.add_argument("--rounds", type=int, default=2, help="arms interleaved this many times")
    p.add_argument("--sbx-python", default=None, help="interpreter with sbx-rl (arm sbx)")
    p.add_argument("--json", type=Path, default=None)
    p = sub.add_parser("update-cost")
    p.add_argument("--updates", type=int, default=10)
    p.add_argument("--rounds", type=int, default=6)
    p = sub.add_parser("time-to-target")
    p.add_argument("task", choices=list(TARGETS))
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--arms", nargs="+", choices=list(ARM_SPECS), default=["sb3_defaults", "cara"])
    p.add_argument("--episodes", type=int, default=100, help="validation episodes per epoch")
    p.add_argument("--final-episodes", type=int, default=500)
    p.add_argument("--budget", type=int, default=None, help="override the task's step budget")
    p.add_argument("--json", type=Path, default=None)
    p = sub.add_parser("reach")
    p.add_argument("run", type=Path)
    p = sub.add_parser("table1")
    p.add_argument("runs", type=Path, nargs="+")
    p = sub.add_parser("equal-success")
    p.add_argument("runs", type=Path, nargs="+")
    p.add_argument("--episodes", type=int, default=1000)
    p = sub.add_parser("transfer")
    p.add_argument("model", type=Path)
    p.add_argument("robot")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument(
        "--grid",
        action="store_true",
        help="the target's validation grid (whole with --episodes 0, else a spread subset)",
    )
    p = sub.add_parser("transfer-matrix")
    p.add_argument("runs", type=Path, nargs="+")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument(
        "--grid",
        action="store_true",
        help="the target's validation grid (whole with --episodes 0, else a spread subset)",
    )
    a = ap.parse_args()
    if a.cmd == "throughput":
        arms = a.arms or (EQUAL_ARMS if a.equal_updates else FAST_ARMS)
        throughput(a.steps, tuple(arms), a.rounds, a.json, a.sbx_python)
    elif a.cmd == "update-cost":
        update_cost(a.updates, a.rounds)
    elif a.cmd == "time-to-target":
        time_to_target(
            a.task, tuple(a.arms), a.seeds, a.episodes, a.final_episodes, a.json, a.budget
        )
    elif a.cmd == "reach":
        reach(a.run)
    elif a.cmd == "table1":
        table1(a.runs)
    elif a.cmd == "equal-success":
        equal_success(a.runs, a.episodes)
    elif a.cmd == "transfer-matrix":
        transfer_matrix(a.runs, a.episodes, a.grid)
    else:
        transfer(a.model, a.robot, a.episodes, a.grid)


if __name__ == "__main__":
    main()
