"""Safe success of a trained run on the WHOLE 5 cm validation grid, against Table I of the seed
paper (which validates on the whole grid; training-time epochs use an evenly spread subset).

Run: ``python benchmarks/bench_validation_grid.py RUN_DIR [--model model.zip] [--batch 25]
[--episodes N]``
where RUN_DIR is a ``cara train`` output folder. Prints success, safe success and collision
rate over every goal of the grid, the same for the scripted straight-line policy
(``cara.verify.StraightLinePolicy``, obstacles ignored) and the policy's safe success on the
episodes that script loses (its obstacle avoidance), the subset figure the run logged last,
and the paper's.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument(
        "--model", default=None, help="model file (default: model.zip, else checkpoint)"
    )
    ap.add_argument("--batch", type=int, default=25, help="envs stepped in lockstep")
    ap.add_argument(
        "--episodes",
        type=int,
        default=None,
        help="evaluate that many scenarios spread evenly over the grid (default: all of it)",
    )
    a = ap.parse_args()

    from cara.training.config import TrainConfig
    from cara.training.run import _model_class, make_env
    from cara.training.validation import validation_scenarios
    from cara.verify import RolloutStats, StraightLinePolicy, rollout_episodes

    state = json.loads((a.run / "checkpoint" / "state.json").read_text())
    cfg = TrainConfig.model_validate(state["config"])
    model_path = Path(a.model) if a.model else a.run / "model.zip"
    if not model_path.exists():
        model_path = a.run / "checkpoint" / "model.zip"
    envs = [make_env(cfg) for _ in range(a.batch)]
    strategy = cfg.validation.strategy or ("static3" if cfg.env.n_obstacles else "default")
    scenarios = validation_scenarios(envs[0], strategy, a.episodes, seed=cfg.validation.seed)
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: make_env(cfg)])  # HER models need an env to load
    model = _model_class(cfg).load(model_path, env=venv, device="cpu")
    t0 = time.perf_counter()
    records = rollout_episodes(model, envs, scenarios=scenarios)
    st = RolloutStats.from_episodes(records)
    dt = time.perf_counter() - t0
    last = state["records"][-1] if state["records"] else {}
    print(f"run {cfg.name}: {model_path} after {state['steps']} steps")
    print(
        f"  {'whole 5 cm grid' if a.episodes is None else 'grid subset'} ({st.episodes} "
        f"episodes, strategy {strategy}): success {st.success:.3f}  "
        f"safe success {st.safe_success:.3f}  collision {st.collision:.3f}  ({dt:.0f} s)"
    )
    print(
        f"  reached the goal before any contact (safe success if episodes ended at the first "
        f"success): {st.reached_before_contact:.3f}"
    )
    # The scripted straight line to the goal on the same scenarios: what avoidance must beat.
    base = rollout_episodes(StraightLinePolicy(cfg.env.step_size), envs, scenarios=scenarios)
    bst = RolloutStats.from_episodes(base)
    print(
        f"  straight-line script (obstacles ignored), same scenarios: safe success "
        f"{bst.safe_success:.3f}  collision {bst.collision:.3f}  reached before contact "
        f"{bst.reached_before_contact:.3f}"
    )
    lost = [r for r, b in zip(records, base, strict=True) if not b.safe_success]
    kept = [r for r, b in zip(records, base, strict=True) if b.safe_success]
    for name, part in (("the straight line loses", lost), ("the straight line wins", kept)):
        if part:
            ss = sum(r.safe_success for r in part) / len(part)
            print(f"  policy safe success where {name} ({len(part)} episodes): {ss:.3f}")
    if last:
        print(
            f"  last epoch on the {cfg.validation.episodes}-goal subset: safe success "
            f"{last['val_safe_success']:.3f}"
        )
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from bench_training import PAPER_TABLE1, _paper_key

    robot, obst, agent = _paper_key(cfg)
    same = {a: v for (r, o, a), v in PAPER_TABLE1.items() if (r, o) == (robot, obst)}
    print(
        f"  paper Table I ({robot}, {obst}, 1.5 M steps): {agent} {same.get(agent)}; "
        f"best {max(same.values()) if same else None} (all: {same})"
    )


if __name__ == "__main__":
    main()
