"""Training benchmarks (not CI). Each prints its figure next to the paper's.

python benchmarks/bench_training.py throughput [--steps 1000]
    env steps/s of cara's training set-up against stable-baselines3 defaults, same run,
    same env (UR5, 3 static obstacles), same network, each arm in its own process.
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


ARMS = ("sb3_defaults", "cara")
_WARMUP = 400  # >= n_envs (4) x 100-step episodes: a complete episode before sampling


def _arm(name: str, steps: int, net: list[int]) -> dict:

    from cara.training.config import parse_config
    from cara.training.run import _vec_env, make_model

    base = dict(
        name=f"bench_{name}",
        env=dict(robot="ur5", n_obstacles=3),
        total_steps=steps + _WARMUP,
        validation=dict(episodes=1),
    )
    if name == "sb3_defaults":
        import torch as th  # default intra-op threads (all cores)
        from stable_baselines3 import TD3, HerReplayBuffer

        cfg = parse_config({**base, "agent": {"algo": "her_td3"}})
        venv = _vec_env(cfg)
        model = TD3(
            "MultiInputPolicy",
            venv,
            replay_buffer_class=HerReplayBuffer,
            replay_buffer_kwargs=dict(copy_info_dict=True),
            policy_kwargs=dict(net_arch=net),
            learning_starts=_WARMUP,
            seed=0,
            device="cpu",
        )
        threads = th.get_num_threads()
    else:
        import torch as th

        th.set_num_threads(1)
        cfg = parse_config(
            {
                **base,
                "n_envs": 4,
                "agent": {
                    "algo": "her_td3",
                    "net_arch": net,
                    "hyperparameters": {
                        "learning_starts": _WARMUP,
                        "batch_size": 512,
                        "train_freq": 1,
                        "gradient_steps": 1,
                    },
                },
            }
        )
        venv = _vec_env(cfg)
        model = make_model(cfg, venv)
        threads = 1
    model.learn(_WARMUP)  # warm-up: fill learning_starts, no timing
    t = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t
    return {
        "arm": name,
        "steps": steps,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "torch_threads": threads,
        "n_envs": venv.num_envs,
        "updates": int(model._n_updates),
    }


def throughput(steps: int) -> None:
    net = [256, 256, 256]
    res = {}
    for arm in ARMS:
        code = (
            "import json, sys; sys.path.insert(0, 'benchmarks'); import bench_training as b; "
            f"print('RESULT', json.dumps(b._arm({arm!r}, {steps}, {net!r})))"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, check=True
        ).stdout
        res[arm] = json.loads(out.split("RESULT", 1)[1])
        r = res[arm]
        print(
            f"{arm:13s} {r['steps_per_s']:8.1f} env steps/s  ({r['steps']} steps, "
            f"{r['updates']} gradient updates, n_envs={r['n_envs']}, "
            f"torch threads={r['torch_threads']})"
        )
    ratio = res["cara"]["steps_per_s"] / res["sb3_defaults"]["steps_per_s"]
    print(f"ratio cara / sb3_defaults = {ratio:.2f}x   (target >= 3x)")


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
    return cfg.model_copy(update={"env": cfg.env.model_copy(update={"robot": robot})})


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
        throughput(a.steps)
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
