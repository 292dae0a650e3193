"""``cara scenarios LAYOUT``: generate a training or validation scenario file.

The robot's reach and the hazard zones come from ``--zones ZONES.npz`` (the ``zones.npz`` that
``cara assess`` writes; its ``assessment.json`` beside it, if present, gives each zone's type and
body regions). Without ``--zones`` the reach is computed with
``cara.geometry.reach.reach_volume`` (no hazard zones then: human erroneous motions fall back to
normal motion, with a warning).

Obstacles never start on the robot: the start keep-out is the home-pose keep-out of the layout
environment that consumes the file (``SafeReachEnv.from_layout(LAYOUT, robot=, task=)
.home_keepout()``: one capsule around each robot and tool collision geom, grown by
``cara.envs.safe_reach.KEEPOUT_MARGIN_M``). Every scenario is winnable in that environment
(``env.winnability_check()``: a contact-free arm configuration with the TCP at the goal);
unwinnable ones are redrawn and the counts go into the file header (``winnability``,
``redraws``). A layout that cannot give that environment is an error (exit 2, the
environment's message).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("layout", help="layout file (layout.yaml)")
    parser.add_argument("--robot", help="robot id (default: the task's robot)")
    parser.add_argument("--task", help="task id (default: the layout's only task)")
    parser.add_argument("--split", choices=("train", "validation"), default="train")
    parser.add_argument(
        "--strategy", default="default", help="strategy name (scenarios/*.yaml) or YAML file"
    )
    parser.add_argument(
        "-n", type=int, default=None, help="number of training scenarios (not for validation)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the set (integer >= 0)")
    parser.add_argument(
        "--zones", help="zones.npz from `cara assess` (reach grid and hazard-zone grids)"
    )
    parser.add_argument("-o", "--output", required=True, help="output file (.npz)")


def run(args: argparse.Namespace) -> int:
    from cara.errors import ScenarioError
    from cara.layout import load_layout
    from cara.scenarios.context import context_from_layout
    from cara.scenarios.files import save_scenarios
    from cara.scenarios.generate import generate
    from cara.scenarios.strategy import load_strategy
    from cara.scenarios.zones_file import read_zones_file

    loaded = load_layout(args.layout)
    strategy = load_strategy(args.strategy)
    robot_id = args.robot
    if robot_id is None:
        tasks = list(loaded.layout.tasks or [])
        match = [t for t in tasks if args.task is None or t.id == args.task]
        robot_id = str(match[0].robot) if match else None
    if args.split == "train" and args.n is None:
        raise ScenarioError(
            "a training set needs a size", key_path="-n", found="none", expected="-n N (N >= 1)"
        )
    if args.zones:
        reach, zones = read_zones_file(args.zones, robot_id)
    else:
        reach, zones = _compute_reach(loaded, robot_id), ()
    # The context resolves the robot and task ids (and checks the task box and table) with the
    # usual messages; its keep-out is then the layout env's home-pose keep-out.
    ctx = context_from_layout(loaded, reach, zones, robot=args.robot, task=args.task)
    env = _layout_env(loaded, ctx.robot_id, ctx.task_id)
    try:
        segments, radii = env.home_keepout()
        ctx = dataclasses.replace(
            ctx,
            keepout_segments=segments,
            keepout_radii=radii,
            winnability=env.winnability_check(),
        )
        result = generate(ctx, strategy, args.split, args.n, args.seed)
    finally:
        env.close()
    out = save_scenarios(result, Path(args.output))
    print(
        f"{len(result)} {args.split} scenarios ({strategy.name}, seed {args.seed}, "
        f"robot {ctx.robot_id}, task {ctx.task_id}) -> {out}"
    )
    w = result.winnability
    print(
        f"winnability: {w.redraws} redraw(s) ({w.goal_redraws} goal, {w.obstacle_redraws} "
        f"obstacle), {w.dropped_goals} grid goal(s) dropped, {w.unresolved} unresolved"
    )
    for warning in result.warnings:
        print(f"warning: {warning}")
    return 0


def _layout_env(loaded, robot_id: str, task_id: str):
    """The layout env (``SafeReachEnv.from_layout``) of this robot and task: its home-pose
    keep-out capsules and its winnability check go into the scenario context.

    Layout problems raise the env's LayoutError / ModelLoadError (exit 2); anything else (a
    missing simulator, a bug) is not caught."""
    from cara.envs import SafeReachEnv

    return SafeReachEnv.from_layout(loaded, robot=robot_id, task=task_id)


def _compute_reach(loaded, robot_id):
    from cara.errors import ScenarioError

    try:
        from cara.geometry.reach import cell_grid_spec, reach_volume
        from cara.robots import load_robot
    except ImportError as exc:
        raise ScenarioError(
            "the reach computation is not available in this build",
            key_path="--zones",
            found=f"no reach module ({exc.name})",
            expected="--zones reports/<layout>/zones.npz from `cara assess`",
        ) from None
    layout = loaded.layout
    spec_robot = next((r for r in layout.robots if r.id == robot_id), None)
    if spec_robot is None:
        raise ScenarioError(
            "no robot with this id",
            file=loaded.path,
            key_path="robots",
            found=repr(robot_id),
            expected=f"one of {[r.id for r in layout.robots]}",
        )
    robot = load_robot(spec_robot, loaded.root)
    res = layout.assessment.resolution if layout.assessment else 0.02
    spec = cell_grid_spec(layout.cell.floor, [robot], res)
    return reach_volume(robot, spec).grid
