"""``cara scenarios LAYOUT``: generate a training, validation or blocked scenario file.

``--split blocked -n N``: N scenarios of a static strategy's training distribution that are
winnable, that the truly straight motion loses (some part of the arm touches a box) and that
the OMPL planner wins (:func:`cara.planning.blocked.blocked_split`; its counts are in the file's
warnings).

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
    parser.add_argument(
        "--split",
        choices=("train", "validation", "blocked"),
        default="train",
        help="blocked: -n scenarios the straight line loses and the planner wins "
        "(cara.planning.blocked; static strategies only, e.g. --strategy static3)",
    )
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
    from cara.scenarios.files import save_scenarios
    from cara.scenarios.generate import generate
    from cara.scenarios.strategy import load_strategy

    strategy = load_strategy(args.strategy)
    if args.split in ("train", "blocked") and args.n is None:
        raise ScenarioError(
            f"a {'training' if args.split == 'train' else 'blocked'} set needs a size",
            key_path="-n",
            found="none",
            expected="-n N (N >= 1)",
        )
    loaded = load_layout(args.layout)
    ctx, env = layout_context(loaded, args.robot, args.task, args.zones)
    try:
        if args.split == "blocked":
            from cara.planning.blocked import blocked_split

            result, _ = blocked_split(env, ctx, strategy, args.n, args.seed)
        else:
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


def layout_context(loaded, robot: str | None, task: str | None, zones_path: str | None):
    """``(ScenarioContext, env)`` of a loaded layout's robot and task (also used by
    ``cara verify``): reach and hazard zones from ``zones_path`` (a ``zones.npz``) or the reach
    computed (no zones); keep-out and winnability check from the layout env
    (``SafeReachEnv.from_layout``, returned: the caller closes it).

    Layout problems raise the env's LayoutError / ModelLoadError (exit 2); anything else (a
    missing simulator, a bug) is not caught."""
    from cara.envs import SafeReachEnv
    from cara.layout.select import select_task
    from cara.scenarios.context import context_from_layout
    from cara.scenarios.zones_file import read_zones_file

    robot_id = str(select_task(loaded, robot, task).robot.id)  # task errors before any reach
    if zones_path:
        reach, zones = read_zones_file(zones_path, robot_id)
    else:
        reach, zones = _compute_reach(loaded, robot_id), ()
    # The context resolves the robot and task ids (and checks the task box and table) with the
    # usual messages; its keep-out is then the layout env's home-pose keep-out.
    ctx = context_from_layout(loaded, reach, zones, robot=robot, task=task)
    env = SafeReachEnv.from_layout(loaded, robot=ctx.robot_id, task=ctx.task_id)
    segments, radii = env.home_keepout()
    ctx = dataclasses.replace(
        ctx,
        keepout_segments=segments,
        keepout_radii=radii,
        winnability=env.winnability_check(),
    )
    return ctx, env


def _compute_reach(loaded, robot_id):
    """The robot's free-space reach on the layout's assessment grid: the grid ``cara assess``
    uses (:func:`cara.preflight.prepare`: every robot's reach box and the floor, cut at the
    floor, at ``assessment.resolution``), so that a computed reach and a ``zones.npz`` one
    share their voxels."""
    from cara.errors import ScenarioError

    try:
        from cara.geometry.reach import reach_volume
        from cara.preflight import prepare
    except ImportError as exc:
        raise ScenarioError(
            "the reach computation is not available in this build",
            key_path="--zones",
            found=f"no reach module ({exc.name})",
            expected="--zones reports/<layout>/zones.npz from `cara assess`",
        ) from None
    from cara.layout.select import select_robot

    _, entry = select_robot(loaded, robot_id)
    prepared = prepare(loaded)
    return reach_volume(prepared.robots[entry.id], prepared.spec).grid
