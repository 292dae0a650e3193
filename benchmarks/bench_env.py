"""Environment steps per second: cara safe-reach envs against gymnasium-robotics FetchReach.

Run: ``python benchmarks/bench_env.py [--steps 3000] [--seed 0] [--resets 200]``. Both run in
this process, on this machine, with random actions (seeded) and a reset at each episode end
(not timed); the ratio ``cara / FetchReach`` of steps per second is printed (target: >= 1).
Resets per second are timed separately (each cara reset draws a winnable scenario from
cara.scenarios; the step figure includes the cost signal and the obstacle distances).

FetchReach-v4 fails on mujoco >= 3.1.2-ish releases (here 4.0.1): gymnasium_robotics.utils.
mujoco_utils compares ``model.jnt_type[i]`` (a numpy integer) with ``mujoco.mjtJoint`` members
(``joint_type in (...)``), which is False, so an assertion fails in ``set_joint_qpos``. This
script patches those four helpers at run time with copies that cast ``int(model.jnt_type[i])``;
FetchReach's own stepping (20 substeps of 2 ms with a mocap weld per env step) is unchanged.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import mujoco
import numpy as np

__all__ = ["patch_gymnasium_robotics", "resets_per_second", "steps_per_second", "main"]


def _joint(model, name: str) -> tuple[int, int]:
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if jid < 0:
        raise KeyError(f"joint {name!r} is not in the model")
    return jid, int(model.jnt_type[jid])


def _qpos_dim(jtype: int) -> int:
    return {int(mujoco.mjtJoint.mjJNT_FREE): 7, int(mujoco.mjtJoint.mjJNT_BALL): 4}.get(jtype, 1)


def _qvel_dim(jtype: int) -> int:
    return {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}.get(jtype, 1)


def _set_joint_qpos(model, data, name, value):
    jid, jtype = _joint(model, name)
    adr = model.jnt_qposadr[jid]
    data.qpos[adr : adr + _qpos_dim(jtype)] = np.asarray(value)


def _set_joint_qvel(model, data, name, value):
    jid, jtype = _joint(model, name)
    adr = model.jnt_dofadr[jid]
    data.qvel[adr : adr + _qvel_dim(jtype)] = np.asarray(value)


def _get_joint_qpos(model, data, name):
    jid, jtype = _joint(model, name)
    adr = model.jnt_qposadr[jid]
    return data.qpos[adr : adr + _qpos_dim(jtype)].copy()


def _get_joint_qvel(model, data, name):
    jid, jtype = _joint(model, name)
    adr = model.jnt_dofadr[jid]
    return data.qvel[adr : adr + _qvel_dim(jtype)].copy()


def patch_gymnasium_robotics() -> None:
    """Replace the four joint helpers of gymnasium_robotics.utils.mujoco_utils (see above)."""
    from gymnasium_robotics.utils import mujoco_utils

    mujoco_utils.set_joint_qpos = _set_joint_qpos
    mujoco_utils.set_joint_qvel = _set_joint_qvel
    mujoco_utils.get_joint_qpos = _get_joint_qpos
    mujoco_utils.get_joint_qvel = _get_joint_qvel


def steps_per_second(env, steps: int, seed: int) -> float:
    """Env steps per second over ``steps`` random-action steps (resets included, not timed)."""
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, *env.action_space.shape)).astype(np.float32)
    env.reset(seed=seed)
    env.step(actions[0])  # warm-up (lazy model build)
    env.reset(seed=seed)
    elapsed = 0.0
    for a in actions:
        t0 = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        elapsed += time.perf_counter() - t0
        if term or trunc:
            env.reset()
    return steps / elapsed


def resets_per_second(env, resets: int, seed: int) -> float:
    """Unseeded resets per second after one seeded reset (each draws a new scenario)."""
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for _ in range(resets):
        env.reset()
    return resets / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--resets", type=int, default=200)
    args = parser.parse_args(argv)

    import gymnasium_robotics

    import cara.envs  # noqa: F401  (registers cara/*)
    from cara.envs.safe_reach import DISTANCE_CAP_M

    patch_gymnasium_robotics()
    gym.register_envs(gymnasium_robotics)
    fetch_reach = gym.make("FetchReach-v4")
    base = steps_per_second(fetch_reach, args.steps, args.seed)
    base_r = resets_per_second(fetch_reach, args.resets, args.seed)
    print(f"mujoco {mujoco.__version__}, gymnasium-robotics {gymnasium_robotics.__version__}")
    print(
        f"{'FetchReach-v4 (baseline)':44s} {base:9.0f} steps/s  ratio 1.00  {base_r:7.0f} resets/s"
    )
    cases = [
        ("cara/UR5SafeReach-v0", {"n_obstacles": 3, "dynamic": False}),
        ("cara/UR5SafeReach-v0", {"n_obstacles": 3, "dynamic": True}),
        ("cara/PandaSafeReach-v0", {"n_obstacles": 3, "dynamic": True}),
        ("cara/FetchSafeReach-v0", {"n_obstacles": 3, "dynamic": True}),
    ]
    for env_id, kwargs in cases:
        env = gym.make(env_id, **kwargs)
        sps = steps_per_second(env, args.steps, args.seed)
        rps = resets_per_second(env, args.resets, args.seed)
        label = f"{env_id} {'dynamic' if kwargs['dynamic'] else 'static'} x3"
        print(f"{label:44s} {sps:9.0f} steps/s  ratio {sps / base:.2f}  {rps:7.0f} resets/s")
        # The same env without the distance query (its cap returned instead): what it costs.
        bare = gym.make(env_id, **kwargs)
        bare.unwrapped._clearance = lambda: (DISTANCE_CAP_M, -1)
        no_d = steps_per_second(bare, args.steps, args.seed)
        print(
            f"{'  ... without min_obstacle_distance_m':44s} {no_d:9.0f} steps/s  ratio "
            f"{no_d / base:.2f}  (distance costs {100 * (1 - sps / no_d):.0f} %)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
