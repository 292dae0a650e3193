"""The safety shield (issue #18 item 2): contacts, safe success and time, with and without it.

Run: ``python benchmarks/bench_shield.py --robot ur5 --blocked scenarios/blocked/ur5_static3_500.npz
[--grid-seeds 0] [--policies random straight liftover MODEL.zip ...] [--batch 8]
[--human N] [--timing N] [--json FILE]``

For every policy, on the blocked split (the whole file) and on the 5 cm static3 validation grid
of the robot's built-in cell (one pass per grid seed), the same episodes are rolled out without
and with :class:`cara.shield.Shield` (default settings), in the same process one after the
other: safe success, success, episodes with a box contact, and the shield's time per step
(wall and CPU of the thread), intervention and stop rates. Every committed motion is also
checked at ``--substep-samples`` (20) configurations along its joint path for a box contact
the env (which checks the steps' ends) does not see: "sub-step contact" episodes, and safe
success counting them as contacts; the episodes lost to the shield are classified (the plain
arm tunnels through a box between steps / the shield holds the arm short of the goal / other). ``--human N``: N scenarios of the
``human`` strategy (a person in every one) on ``--human-layout``'s cell (default the UR5
workbench) with the straight and random policies, counting
the steps on which the arm moved and touched the person (the shield's claim: none), the
shield's stop time set to ``--human-stop-time``. ``--timing N``: N random-policy steps on one
env, env step time without the shield against shield time in the same run (state load
printed). ``--dynamic N``: N ``dynamic3`` scenarios (three boxes moving at up to 0.6 m/s)
with the straight and random policies, box contacts on steps the arm moved / stood still.
``--walker N``: a person walking through the UR5 cell against N random-policy
episodes, without the shield and with it for each ``--walker-stop-times``. A ``MODEL.zip`` is a ``cara train`` model (its run folder's config builds the env).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import mujoco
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


class _SubstepProbe:
    """A motion filter wrapping the shield (or none) that checks every committed motion at
    ``samples`` configurations along its straight joint path (``mj_kinematics`` +
    ``mj_collision``) for a contact of the robot with an active box: the tunnelling the env,
    which looks at the steps' ends only, does not see. One entry per episode the env ran
    (an episode starts where ``env.state.steps == 0``)."""

    def __init__(self, inner, samples: int) -> None:
        self.inner, self.samples = inner, samples
        self.episodes: list[bool] = []

    def __call__(self, env, q_from, q_to):
        q = q_to if self.inner is None else self.inner(env, q_from, q_to)
        st = env.state
        if st.steps == 0:
            self.episodes.append(False)
        if self.episodes[-1] or self.samples <= 0:
            return q
        sim = env.sim
        m, d, sc = sim.model, sim.data, sim.scene
        box = sc.geom_object >= 0
        box[np.asarray(sc.human_geom, dtype=int)] = False
        arm = sc.arm_qpos
        path = q_from.copy()
        for t in np.linspace(0.0, 1.0, self.samples + 1)[1:]:
            path[arm] = q_from[arm] + t * (q[arm] - q_from[arm])
            d.qpos[:] = path
            mujoco.mj_kinematics(m, d)
            mujoco.mj_collision(m, d)
            g1, g2 = d.contact.geom1[: d.ncon], d.contact.geom2[: d.ncon]
            obj = np.where(box[g1], sc.geom_object[g1], np.where(box[g2], sc.geom_object[g2], -1))
            if np.any((obj >= 0) & st.active[np.maximum(obj, 0)]):
                self.episodes[-1] = True
                break
        return q  # the env rewrites data from its state


def _roll(name, envs, scenarios, seed, shield: bool, samples: int = 20) -> dict:
    from cara.shield import ShieldStats, install_shield
    from cara.verify import RolloutStats, rollout_episodes

    shields = [install_shield(e) for e in envs] if shield else [None] * len(envs)
    probes = [_SubstepProbe(s, samples) for s in shields]
    for e, p in zip(envs, probes, strict=True):
        e.motion_filter = p
    pol = _policy(name, envs, seed)
    t0 = time.perf_counter()
    recs = rollout_episodes(pol, envs, scenarios=scenarios)
    wall = time.perf_counter() - t0
    st = RolloutStats.from_episodes(recs)
    b = len(envs)
    sub = [probes[i % b].episodes[i // b] for i in range(len(recs))]
    out = {
        "episodes": st.episodes,
        "safe_success": st.safe_success,
        "success": st.success,
        "contact_episodes": int(sum(r.collided for r in recs)),
        "substep_samples": samples,
        "substep_contact_episodes": int(sum(sub)),
        "safe_success_substep": sum(
            r.safe_success and not c for r, c in zip(recs, sub, strict=True)
        )
        / len(recs),
        "wall_s": round(wall, 1),
        "_records": recs,
        "_substep": sub,
    }
    if shield:
        out["shield"] = ShieldStats.combine(s.stats() for s in shields).to_dict()
    for e in envs:
        e.motion_filter = None
    return out


def _classify(a: dict, b: dict) -> dict:
    """Why episodes differ between the plain run ``a`` and the shielded run ``b``: counts of
    episodes a safe success without the shield and not with it, by cause."""
    out = {"lost": 0, "lost_plain_tunnels": 0, "lost_shield_short": 0, "lost_other": 0, "won": 0}
    recs = zip(
        a.pop("_records"), a.pop("_substep"), b.pop("_records"), b.pop("_substep"), strict=True
    )
    for ra, sa, rb, _sb in recs:
        if rb.safe_success and not ra.safe_success:
            out["won"] += 1
        if not (ra.safe_success and not rb.safe_success):
            continue
        out["lost"] += 1
        if sa:  # the plain arm passed through a box between two steps
            out["lost_plain_tunnels"] += 1
        elif not rb.success and not rb.collided:
            out["lost_shield_short"] += 1  # held off the boxes, did not reach the goal
        else:
            out["lost_other"] += 1
    return out


def _grid(env, seed: int):
    from cara.scenarios import generate
    from cara.training.validation import cell_context

    return list(
        generate(cell_context(env, env.cell.robot.name), "static3", "validation", None, seed)
    )


def _line(label, name, a, b, why) -> str:
    sh = b["shield"]
    return (
        f"{label:8s} {Path(name).name:22s} n={a['episodes']:4d}  safe success {a['safe_success']:.3f}"
        f" -> {b['safe_success']:.3f} (counting sub-step contacts: {a['safe_success_substep']:.3f}"
        f" -> {b['safe_success_substep']:.3f})  success {a['success']:.3f} -> {b['success']:.3f}"
        f"  contact episodes {a['contact_episodes']:4d} -> {b['contact_episodes']:4d}, sub-step"
        f" {a['substep_contact_episodes']:4d} -> {b['substep_contact_episodes']:4d}  lost {why['lost']}"
        f" (plain tunnels {why['lost_plain_tunnels']}, shield short {why['lost_shield_short']},"
        f" other {why['lost_other']}), won {why['won']}  shield "
        f"{sh['ms_per_step']:.3f} ms/step wall, {sh['cpu_ms_per_step']:.3f} ms CPU, "
        f"intervention {sh['intervention_rate']:.3f}, stop {sh['stop_rate']:.3f}  "
        f"({a['wall_s']:.0f} s / {b['wall_s']:.0f} s)"
    )


def _max_person_speeds(scenarios, dt: float = 0.01) -> dict:
    """Largest capsule endpoint speeds, m/s, of the scenarios' person motions (finite
    differences at ``dt`` over the whole motion), arm/hand capsules and the others: whether
    assumption A3 of docs/shield.md holds for them. Also the same maxima over the intervals
    whose motion samples do not change the heading (``steady``), the share of intervals above
    ISO 13855's speeds, the share of those that lie in a heading change, and the fastest turn
    (rad/s) between two samples."""
    from cara.scenarios.human import CAPSULE_NAMES

    arm = np.array([("arm" in n or "hand" in n) for n in CAPSULE_NAMES])
    best, steady = np.zeros(2), np.zeros(2)
    over = over_turning = intervals = 0
    turn_rate = 0.0
    for sc in scenarios:
        h = sc.human
        rates = np.abs(np.angle(np.exp(1j * np.diff(h.yaw)))) / np.diff(h.times)
        turn_rate = max(turn_rate, float(rates.max(initial=0.0)))
        prev = None
        for t in np.arange(0.0, float(h.times[-1]), dt):
            seg = np.asarray(h.capsules_at(t)[0])
            if prev is not None:
                v = np.linalg.norm(seg - prev, axis=-1).max(axis=1) / dt
                v2 = np.array([v[arm].max(), v[~arm].max()])
                best = np.maximum(best, v2)
                # the sample intervals [t - dt, t] touches
                j0 = int(np.searchsorted(h.times, t - dt, side="right")) - 1
                j1 = int(np.searchsorted(h.times, t, side="right")) - 1
                turning = bool(np.any(rates[max(j0, 0) : min(j1 + 1, len(rates))] > 1e-9))
                if not turning:
                    steady = np.maximum(steady, v2)
                fast = v2[0] > 2.0 or v2[1] > 1.6
                over += fast
                over_turning += fast and turning
                intervals += 1
            prev = seg
    return {
        "arm_hand": float(best[0]),
        "other": float(best[1]),
        "steady_arm_hand": float(steady[0]),
        "steady_other": float(steady[1]),
        "share_of_intervals_above_iso13855": float(over / max(intervals, 1)),
        "share_of_those_in_a_heading_change": float(over_turning / max(over, 1)),
        "fastest_turn_rad_s": turn_rate,
    }


def _human(
    layout: str, n: int, stop_time: float, seed: int, speeds: tuple[float, float] | None = None
) -> list[dict]:
    """Person episodes (strategy ``human`` on a layout's cell): steps on which the arm moved
    and touched the person."""
    from cara.commands.scenarios import layout_context
    from cara.envs import EnvConfig, SafeReachEnv
    from cara.layout import load_layout
    from cara.scenarios import generate
    from cara.shield import ShieldConfig

    loaded = load_layout(layout)
    ctx, probe = layout_context(loaded, None, None, None)
    probe.close()
    cfg = EnvConfig(n_obstacles=3, human=True)
    env = SafeReachEnv.from_layout(loaded, robot=ctx.robot_id, task=ctx.task_id, config=cfg)
    scen = list(generate(ctx, "human", "train", n, seed))
    print(json.dumps({"person_max_speed_m_s": _max_person_speeds(scen)}))
    extra = {} if speeds is None else {"hand_arm_speed": speeds[0], "walking_speed": speeds[1]}
    k = env.config.n_obstacles
    return _motion_contacts(
        env, scen, seed, ShieldConfig(stop_time_s=stop_time, **extra), [k], "person"
    )


def _motion_contacts(env, scen, seed: int, config, cols, label: str) -> list[dict]:
    """The straight and random policies on ``scen`` without and with a shield of ``config``:
    steps on which the arm moved (its joint positions changed) and ended in contact with one
    of the collision objects ``cols`` (``info["contact"]`` indices), and those on which it
    stood still and was touched."""
    from cara.shield import install_shield
    from cara.verify import baselines as b

    cols = np.asarray(cols, dtype=int)
    rows = []
    for name in ("straight", "random"):
        for shielded in (False, True):
            shield = install_shield(env, config) if shielded else None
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
                    touch = bool(np.any(info["contact"][cols]))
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
                f"{label}_contact_steps_while_moving": moving_contacts,
                f"{label}_contact_steps_while_stopped": stopped_contacts,
                "safe_success": safe / len(scen),
            }
            if shield is not None:
                row["shield"] = shield.stats().to_dict()
            rows.append(row)
            print(json.dumps(row), flush=True)
    env.motion_filter = None
    return rows


def _dynamic(robot: str, n: int, seed: int) -> list[dict]:
    """N training scenarios of the ``dynamic3`` strategy (three boxes moving at up to 0.6 m/s)
    in the robot's built-in cell: steps on which the arm moved and ended in contact with a box
    (the shield's claim for moving boxes: none), default shield settings."""
    from cara.scenarios import generate
    from cara.shield import ShieldConfig
    from cara.training.validation import cell_context

    (env,) = _envs(robot, 1, None)
    scen = list(generate(cell_context(env, env.cell.robot.name), "dynamic3", "train", n, seed))
    k = env.config.n_obstacles
    return _motion_contacts(env, scen, seed, ShieldConfig(), range(k), "box")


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
    ap.add_argument(
        "--substep-samples",
        type=int,
        default=20,
        help="configurations checked for box contact along each committed motion (0: none)",
    )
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
    ap.add_argument("--no-plain", action="store_true", help="shielded runs only")
    ap.add_argument("--limit", type=int, default=0, help="first N episodes of each set (0: all)")
    ap.add_argument("--dynamic", type=int, default=0, help="moving-box episodes (0: none)")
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
            scen = scen[: args.limit] if args.limit else scen
            if args.no_plain:  # the shielded run only
                b = _roll(name, envs, scen, args.seed, True, args.substep_samples)
                b.pop("_records"), b.pop("_substep")
                result["runs"].append({"set": label, "policy": name, "shielded": b})
                print(label, name, json.dumps(b), flush=True)
                continue
            a = _roll(name, envs, scen, args.seed, False, args.substep_samples)
            b = _roll(name, envs, scen, args.seed, True, args.substep_samples)
            why = _classify(a, b)
            result["runs"].append(
                {"set": label, "policy": name, "plain": a, "shielded": b, "lost_won": why}
            )
            print(_line(label, name, a, b, why), flush=True)
    if args.walker:
        result["walker"] = _walker(args.walker, args.walker_stop_times)
    if args.dynamic:
        result["dynamic"] = _dynamic(args.robot, args.dynamic, args.seed)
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
