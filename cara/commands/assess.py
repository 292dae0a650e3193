"""``cara assess LAYOUT [-o DIR] [--fail-on LEVEL] [--resolution M]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

LEVELS = ("a", "b", "c", "d", "e")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("layout", type=Path, help="the cell layout (layout.yaml)")
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="output folder (default: reports/<layout file stem>/)",
    )
    p.add_argument(
        "--fail-on",
        metavar="LEVEL",
        default=None,
        help="exit 1 if a residual risk is at or above LEVEL (PLr a..e for iso13849, "
        "SIL 1..3 for iec62061, an HRN band for hrn)",
    )
    p.add_argument(
        "--resolution",
        type=float,
        default=None,
        metavar="M",
        help="voxel edge in metres (overrides assessment.resolution)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")


def run(args: argparse.Namespace) -> int:
    from cara.errors import ConfigError
    from cara.pipeline import assess, residual_at_or_above, write_outputs
    from cara.terminal import Progress, print_summary

    if args.resolution is not None and not args.resolution > 0:
        raise ConfigError(
            "bad --resolution",
            key_path="--resolution",
            found=repr(args.resolution),
            expected="a voxel edge in metres > 0, e.g. 0.02",
        )
    progress = Progress(enabled=not args.quiet, stream=sys.stderr)
    result = assess(args.layout, resolution=args.resolution, progress=progress)
    out = args.output or Path("reports") / Path(args.layout).stem
    with progress.step("writing report"):
        paths = write_outputs(result, out)
    if not args.quiet:
        print_summary(result, paths, stream=sys.stdout)
    if args.fail_on is not None and residual_at_or_above(result, args.fail_on):
        print(f"residual risk at or above {args.fail_on}: exit 1", file=sys.stderr)
        return 1
    return 0
