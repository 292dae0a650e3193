"""``cara robots``: list the built-in robot models and their datasheet figures."""

from __future__ import annotations

import argparse
import json

__all__ = ["add_arguments", "run", "builtin_table"]

_COLUMNS = (
    ("reach", "reach", "m"),
    ("payload", "payload", "kg"),
    ("max_tcp_speed", "max TCP speed", "m/s"),
    ("stop_time", "stop time", "s"),
    ("stop_distance", "stop dist.", "m"),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print the registry as JSON")


def builtin_table() -> list[dict]:
    """One JSON-able dict per built-in model: id, title, source, file, flange, dof, joints,
    tcp_speed_bound (m/s, from the joint speed limits, or None), datasheet figures."""
    from cara.robots import BUILTIN_MODELS, load_builtin

    rows = []
    for mid, entry in BUILTIN_MODELS.items():
        robot = load_builtin(mid)
        rows.append(
            {
                "id": mid,
                "title": entry.title,
                "source": entry.source_name,
                "file": str(entry.description_path()),
                "flange": entry.flange,
                "dof": robot.nq,
                "joints": list(robot.joint_names),
                "tcp_speed_bound": robot.tcp_speed_bound(),
                "datasheet": entry.datasheet.to_dict(),
            }
        )
    return rows


def run(args: argparse.Namespace) -> int:
    rows = builtin_table()
    if args.json:
        print(json.dumps({"schema": "cara.robots/1", "models": rows}, indent=2))
        return 0
    header = ["id", "source", "DOF"] + [f"{t} [{u}]" for _, t, u in _COLUMNS]
    table = [header]
    for r in rows:
        cells = [r["id"], r["source"], str(r["dof"])]
        for key, _, _ in _COLUMNS:
            f = r["datasheet"][key]
            cells.append(f"{f['value']:g}" + (" (default)" if f["default"] else ""))
        table.append(cells)
    widths = [max(len(row[i]) for row in table) for i in range(len(header))]
    for k, row in enumerate(table):
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if k == 0:
            print("  ".join("-" * w for w in widths))
    print()
    print("(default) = cara's worst-case assumption, not manufacturer data: give measured")
    print("values in the layout (stopping, tcp_speed). Sources: cara robots --json.")
    return 0
