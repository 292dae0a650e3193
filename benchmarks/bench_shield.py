"""The safety shield (issue #18 item 2): contacts, safe success and time, with and without it.

Run: ``python benchmarks/bench_shield.py --robot ur5 --blocked scenarios/blocked/ur5_static3_500.npz
[--grid-seeds 0] [--policies random straight liftover MODEL.zip ...] [--batch 8]
[--human N] [--timing N] [--json FILE]``

For every policy, on the blocked split (the whole file) and on the 5 cm static3 validation grid
of the robot's built-in cell (one pass per grid seed), the same episodes are rolled out without
and with :class:`cara.shield.Shield` (default settings), in the same process one after the
other: safe success, success, episodes with a box contact, and the shield's time per step
(wall and CPU of the thread), intervention and stop rates. ``--human N``: N scenarios of the
``human`` strategy (a person in every one) on ``--human-layout``'s cell (default the UR5
workbench) with the straight and random policies, counting
the steps on which the arm moved and touched the person (the shield's claim: none), the
shield's stop time set to ``--human-stop-time``. ``--timing N``: N random-policy steps on one
env, env step time without the shield against shield time in the same run (state load
printed). ``--walker N``: a person walking through the UR5 cell against N random-policy
episodes, without the shield and with it for each ``--walker-stop-times``. A ``MODEL.zip`` is a ``cara train`` model (its run folder's config builds the env).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

# the hand-built scenario of the env tests (tests/envs_support.py)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def _load():
    return tuple(round(x, 2) for x in os.getloadavg())


def _envs(robot: str, batch: int, model: str | None, human: bool = False):
    from cara.envs import EnvConfig, SafeReachEnv

    if model is None:
        cfg = EnvConfig(n_obstacles=3, human=human)
    else:
        from cara.commands.verify import _run_config

        cfg = _run_config(Path(model)).env
    return [SafeReachEnv(robot=robot, config=cfg) for _ in range(batch)]


def _policy(name: str, envs, seed: int):
    from cara.verify import baselines as b

    env = envs[0]
    if name.endswith(".zip"):
        from stable_baselines3.common.vec_env import DummyVecEnv

        from cara.commands.verify import _run_config
        from cara.training.run import _model_class

        venv = DummyVecEnv([lambda: env])
        return _model_class(_run_config(Path(name))).load(name, env=venv, device="cpu")
    step = env.config.step_size
    return {
        "straight": lambda: b.StraightLinePolicy(step),
        "liftover": lambda: b.LiftOverPolicy.for_env(env),
        "random": lambda: b.RandomPolicy(seed),
    }[name]()


def _roll(name, envs, scenarios, seed, shield: bool) -> dict:
    from cara.shield import ShieldStats, install_shield
    from cara.verify import RolloutStats, rollout_episodes

    shields = [install_shield(e) for e in envs] if shield else []
    if not shield:
        for e in envs:
            e.motion_filter = None
    pol = _policy(name, envs, seed)
    t0 = time.perf_counter()
    recs = rollout_episodes(pol, envs, scenarios=scenarios)
    wall = time.perf_counter() - t0
    st = RolloutStats.from_episodes(recs)
    out = {
        "episodes": st.episodes,
        "safe_success": st.safe_success,
        "success": st.success,
        "contact_episodes": int(sum(r.collided for r in recs)),
        "wall_s": round(wall, 1),
    }
    if shield:
        out["shield"] = ShieldStats.combine(s.stats() for s in shields).to_dict()
        for e in envs:
            e.motion_filter = None
    return out


def _grid(env, seed: int):
    from cara.scenarios import generate
    from cara.training.validation import cell_context

    return list(
        generate(cell_context(env, env.cell.robot.name), "static3", "validation", None, seed)
    )


def _line(label, name, a, b) -> str:
    sh = b["shield"]
    return (
        f"{label:8s} {Path(name).name:22s} n={a['episodes']:4d}  safe success {a['safe_success']:.3f}"
        f" -> {b['safe_success']:.3f}  success {a['success']:.3f} -> {b['success']:.3f}  contact "
        f"episodes {a['contact_episodes']:4d} -> {b['contact_episodes']:4d}  shield "
        f"{sh['ms_per_step']:.3f} ms/step wall, {sh['cpu_ms_per_step']:.3f} ms CPU, "
        f"intervention {sh['intervention_rate']:.3f}, stop {sh['stop_rate']:.3f}  "
        f"({a['wall_s']:.0f} s / {b['wall_s']:.0f} s)"
    )


def _max_person_speeds(scenarios, dt: float = 0.01) -> tuple[float, float]:
    """(arm/hand, other) largest capsule endpoint speeds, m/s, of the scenarios' person motions
    (finite differences over the first 4 s at ``dt``): whether assumption A3 of docs/shield.md
    holds for them."""
    from cara.scenarios.human import CAPSULE_NAMES

    arm = np.array([("arm" in n or "hand" in n) for n in CAPSULE_NAMES])
    best = np.zeros(2)
    for sc in scenarios:
        prev = None
        for t in np.arange(0.0, 4.0, dt):
            seg = np.asarray(sc.human.capsules_at(t)[0])
            if prev is not None:
                v = np.linalg.norm(seg - prev, axis=-1).max(axis=1) / dt
                best = np.maximum(best, [v[arm].max(), v[~arm].max()])
            prev = seg
    return float(best[0]), float(best[1])


def _human(
    layout: str, n: int, stop_time: float, seed: int, speeds: tuple[float, float] | None = None
) -> list[dict]:
    """Person episodes (strategy ``human`` on a layout's cell): steps on which the arm moved
    and touched the person."""
    from cara.commands.scenarios import layout_context
    from cara.envs import EnvConfig, SafeReachEnv
    from cara.layout import load_layout
    from cara.scenarios import generate
    from cara.shield import ShieldConfig, install_shield
    from cara.verify import baselines as b

    loaded = load_layout(layout)
    ctx, probe = layout_context(loaded, None, None, None)
    probe.close()
    cfg = EnvConfig(n_obstacles=3, human=True)
    env = SafeReachEnv.from_layout(loaded, robot=ctx.robot_id, task=ctx.task_id, config=cfg)
    scen = list(generate(ctx, "human", "train", n, seed))
    arm_v, body_v = _max_person_speeds(scen)
    print(json.dumps({"person_max_speed_m_s": {"arm_hand": arm_v, "other": body_v}}))
    extra = {} if speeds is None else {"hand_arm_speed": speeds[0], "walking_speed": speeds[1]}
    k = env.config.n_obstacles
    rows = []
    for name in ("straight", "random"):
        for shielded in (False, True):
            shield = (
                install_shield(env, ShieldConfig(stop_time_s=stop_time, **extra))
                if shielded
                else None
            )
            if not shielded:
                env.motion_filter = None
            pol = (
                b.StraightLinePolicy(env.config.step_size)
                if name == "straight"
                else (b.RandomPolicy(seed))
            )
            moving_contacts = stopped_contacts = moved_steps = steps = 0
            safe = 0
            for sc in scen:
                obs, _ = env.reset(options={"scenario": sc})
                q = env.sim.data.qpos.copy()
                info = {}
                for _ in range(env.config.max_steps):
                    a, _ = pol.predict(obs)
                    obs, _, term, trunc, info = env.step(a)
                    q_new = env.sim.data.qpos.copy()
                    moved = not np.array_equal(q, q_new)
                    touch = bool(info["contact"][k])
                    steps += 1
                    moved_steps += moved
                    moving_contacts += moved and touch
                    stopped_contacts += (not moved) and touch
                    q = q_new
                    if term or trunc:
                        break
                safe += bool(info.get("safe_success", False))
            row = {
                "policy": name,
                "shielded": shielded,
                "episodes": len(scen),
                "steps": steps,
                "moved_steps": moved_steps,
                "person_contact_steps_while_moving": moving_contacts,
                "person_contact_steps_while_stopped": stopped_contacts,
                "safe_success": safe / len(scen),
            }
            if shield is not None:
                row["shield"] = shield.stats().to_dict()
            rows.append(row)
            print(json.dumps(row))
    env.motion_filter = None
    return rows


def _walker_scenario(env, start_x: float = 1.8, speed: float = 1.0):
    """UR5 cell: a person walking along -x at ``speed`` m/s from ``start_x`` straight through
    the robot's table (the env's person model does not collide with the table), no boxes."""
    from envs_support import cell_scenario

    from cara.scenarios.types import HumanMotion

    cell = env.cell
    motion = HumanMotion(
        kind="sudden_approach",
        stature=1.75,
        times=np.array([0.0, 4.0]),
        root=np.array([[start_x, 0.0, 0.0], [start_x - 4.0 * speed, 0.0, 0.0]]),
        yaw=np.array([np.pi, np.pi]),
        lean=np.zeros(2),
        hand_target=np.full((2, 3), np.nan),
    )
    return cell_scenario(cell, [0.65, -0.35, 0.88], human=motion, process_seed=1)


def _walker(seeds: int, stop_times: list[float]) -> list[dict]:
    """The walking person of :func:`_walker_scenario` against the random policy (seeds 0..n-1,
    100 steps each, episodes not ended at success): steps on which the arm moved and touched
    the person, without the shield and with it for each stop time."""
    from cara.envs import EnvConfig, SafeReachEnv
    from cara.shield import ShieldConfig, install_shield
    from cara.verify.baselines import RandomPolicy

    env = SafeReachEnv(
        robot="ur5", config=EnvConfig(n_obstacles=0, human=True, end_at_success="never")
    )
    env.reset(seed=0)
    scen = _walker_scenario(env)
    rows = []
    for stop in [None, *stop_times]:
        tot = np.zeros(3, dtype=int)
        for seed in range(seeds):
            if stop is None:
                env.motion_filter = None
            else:
                install_shield(env, ShieldConfig(stop_time_s=stop))
            pol = RandomPolicy(seed)
            obs, _ = env.reset(options={"scenario": scen})
            q = env.sim.data.qpos.copy()
            for _ in range(env.config.max_steps):
                a, _ = pol.predict(obs)
                obs, _, _, _, info = env.step(a)
                q_new = env.sim.data.qpos.copy()
                moved = not np.array_equal(q, q_new)
                touch = bool(info["contact"][0])
                tot += (moved, moved and touch, (not moved) and touch)
                q = q_new
        row = {
            "stop_time_s": stop,
            "steps": seeds * env.config.max_steps,
            "moved_steps": int(tot[0]),
            "person_contact_steps_while_moving": int(tot[1]),
            "person_contact_steps_while_stopped": int(tot[2]),
        }
        rows.append(row)
        print(json.dumps(row))
    env.motion_filter = None
    return rows


def _timing(robot: str, n: int) -> dict:
    """Env step time without the shield against the shield's own time, same run, one env."""
    from cara.shield import install_shield
    from cara.verify.baselines import RandomPolicy

    (env,) = _envs(robot, 1, None)
    grid = _grid(env, 0)
    out = {"load_before": _load()}
    for shielded in (False, True):
        shield = install_shield(env) if shielded else None
        if not shielded:
            env.motion_filter = None
        pol = RandomPolicy(0)
        wall = cpu = 0.0
        for i in range(n):
            if i % 100 == 0:
                obs, _ = env.reset(options={"scenario": grid[(i // 100) % len(grid)]})
            a, _ = pol.predict(obs)
            t0, c0 = time.perf_counter(), time.thread_time()
            obs, *_ = env.step(a)
            wall += time.perf_counter() - t0
            cpu += time.thread_time() - c0
        key = "shielded" if shielded else "plain"
        out[key] = {"env_step_ms_wall": 1e3 * wall / n, "env_step_ms_cpu": 1e3 * cpu / n}
        if shield is not None:
            out[key]["shield"] = shield.stats().to_dict()
    out["load_after"] = _load()
    sh = out["shielded"]["shield"]
    out["shield_cpu_over_env_step_cpu"] = sh["cpu_ms_per_step"] / out["plain"]["env_step_ms_cpu"]
    print(json.dumps(out))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--blocked", help="cara.scenarios/1 file of split blocked")
    ap.add_argument("--grid-seeds", type=int, nargs="*", default=[0])
    ap.add_argument("--policies", nargs="*", default=["random", "straight"])
    ap.add_argument("--seed", type=int, default=1, help="random policy seed")
    ap.add_argument("--batch", type=int, default=8, help="envs in lockstep")
    ap.add_argument("--human", type=int, default=0, help="person episodes (0: none)")
    ap.add_argument("--human-stop-time", type=float, default=0.3)
    ap.add_argument("--human-layout", default="layouts/ur5_workbench.yaml")
    ap.add_argument(
        "--human-speeds",
        type=float,
        nargs=2,
        metavar=("ARM", "BODY"),
        help="the shield's person speeds (m/s) instead of ISO 13855's 2.0 / 1.6",
    )
    ap.add_argument("--walker", type=int, default=0, help="walking-person episodes (0: none)")
    ap.add_argument("--walker-stop-times", type=float, nargs="*", default=[0.1, 0.3, 1.0])
    ap.add_argument("--timing", type=int, default=0, help="steps of the timing run (0: none)")
    ap.add_argument("--json", help="write all figures to this file")
    args = ap.parse_args()
    result = {"load_before": _load(), "runs": []}
    if args.timing:
        result["timing"] = _timing(args.robot, args.timing)
    for name in args.policies:
        model = name if name.endswith(".zip") else None
        envs = _envs(args.robot, args.batch, model)
        sets = []
        if args.blocked:
            from cara.scenarios import load_scenarios

            s = load_scenarios(args.blocked)
            sets.append(("blocked", list(s)))
        sets += [(f"grid s{g}", _grid(envs[0], g)) for g in args.grid_seeds]
        for label, scen in sets:
            a = _roll(name, envs, scen, args.seed, shield=False)
            b = _roll(name, envs, scen, args.seed, shield=True)
            result["runs"].append({"set": label, "policy": name, "plain": a, "shielded": b})
            print(_line(label, name, a, b), flush=True)
    if args.walker:
        result["walker"] = _walker(args.walker, args.walker_stop_times)
    if args.human:
        speeds = tuple(args.human_speeds) if args.human_speeds else None
        result["human"] = _human(
            args.human_layout, args.human, args.human_stop_time, args.seed, speeds
        )
    result["load_after"] = _load()
    print("load average before / after:", result["load_before"], result["load_after"])
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
