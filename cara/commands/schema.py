"""``cara schema [-o FILE]``: the JSON Schema of ``layout.yaml`` (for editor completion)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="write to FILE (atomically) instead of stdout",
    )


def run(args: argparse.Namespace) -> int:
    from cara.io import atomic_write_text
    from cara.layout import layout_json_schema

    text = json.dumps(layout_json_schema(), indent=2, allow_nan=False) + "\n"
    if args.output is None:
        sys.stdout.write(text)
    else:
        atomic_write_text(args.output, text)
        print(f"wrote {args.output}", file=sys.stderr)
    return 0
