"""``cara check LAYOUT [--resolution M] [--max-memory SIZE]``: every check ``cara assess``
makes before it computes geometry (:func:`cara.preflight.prepare`: the layout, ids, files,
robot models, joint names, meshes, the grid's memory), then a summary; writes nothing.
Exit 0 when ``cara assess`` would start computing, 2 when it would refuse."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cara.commands.assess import add_grid_arguments

__all__ = ["add_arguments", "run", "summary"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("layout", type=Path, help="the cell layout (layout.yaml)")
    add_grid_arguments(p)


def _xyz(v) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"


def summary(loaded, prepared=None) -> str:
    """The text ``cara check`` prints for a :class:`cara.layout.LoadedLayout` (and, given the
    :class:`cara.preflight.Prepared`, the loaded models and the grid's memory)."""
    lay = loaded.layout
    out = [f"layout   {lay.name}", f"file     {loaded.path}", f"sha256   {loaded.sha256}"]
    lo = [min(p[k] for p in lay.cell.floor) for k in (0, 1)]
    hi = [max(p[k] for p in lay.cell.floor) for k in (0, 1)]
    out.append(
        f"cell     floor {len(lay.cell.floor)} corners, x {lo[0]:g}..{hi[0]:g} m, "
        f"y {lo[1]:g}..{hi[1]:g} m"
    )
    out.append(f"robots   {len(lay.robots)}")
    for r in lay.robots:
        source = r.model or (f"urdf {r.urdf}" if r.urdf else f"mjcf {r.mjcf}")
        extra = []
        if r.tool is not None:
            shape = next(k for k in ("capsule", "box", "sphere", "mesh") if getattr(r.tool, k))
            extra.append(f"tool {shape} ({r.tool.edges})")
        if r.tcp_speed is not None:
            extra.append(f"tcp_speed {r.tcp_speed:g} m/s")
        if r.stopping is not None:
            extra.append(f"stop {r.stopping.time:g} s / {r.stopping.distance:g} m")
        out.append(
            f"  {r.id}: {source}, base xyz {_xyz(r.base.xyz)} rpy {_xyz(r.base.rpy)} deg"
            + ("".join(", " + e for e in extra))
        )
    kinds: dict[str, list[str]] = {}
    for o in lay.objects:
        kinds.setdefault(o.kind, []).append(o.id)
    out.append(f"objects  {len(lay.objects)}")
    for kind, ids in kinds.items():
        out.append(f"  {kind}: {', '.join(ids)}")
    if lay.human_access is None:
        out.append("areas    none given (floor minus objects)")
    else:
        out.append(f"areas    {len(lay.human_access.areas)}")
        for a in lay.human_access.areas:
            out.append(
                f"  {a.id}: {a.activity or '-'}; {a.exposure.per_hour:g}/h x "
                f"{a.exposure.duration_s:g} s, {a.persons} person(s)"
            )
    out.append(f"tasks    {len(lay.tasks)}")
    for t in lay.tasks:
        b = t.region.box
        out.append(f"  {t.id}: robot {t.robot}, region {_xyz(b.size)} m at {_xyz(b.xyz)}")
    out.append(f"devices  {len(lay.safety_devices)}")
    for d in lay.safety_devices:
        out.append(f"  {d.id}: {d.kind}")
    a = lay.assessment
    out.append(
        f"assess   resolution {a.resolution:g} m, method {a.method}, "
        f"ISO 13855:{a.iso13855_edition}, {len(a.rules)} extra rule file(s)"
    )
    if prepared is not None:
        for rid, robot in prepared.robots.items():
            out.append(f"model    {rid}: {robot.nq} joints {', '.join(robot.joint_names)}")
        out.append(f"memory   {prepared.memory.describe()}")
    out.append(f"warnings {len(loaded.warnings)}")
    out += [f"  {w}" for w in loaded.warnings]
    return "\n".join(out)


def run(args: argparse.Namespace) -> int:
    from cara.commands.assess import check_arguments
    from cara.preflight import prepare

    max_memory = check_arguments(args)
    prepared = prepare(args.layout, resolution=args.resolution, max_memory=max_memory)
    sys.stdout.write(summary(prepared.loaded, prepared) + "\n")
    return 0
