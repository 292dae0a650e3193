"""``cara assess LAYOUT [-o DIR] [--fail-on LEVEL] [--resolution M] [--max-memory SIZE] [--pdf]``.

Every argument is checked before any work, then every check of :func:`cara.preflight.prepare`
(the checks of ``cara check``) before any geometry; the three outputs are written as one set
(:func:`cara.pipeline.write_outputs`); ``--pdf`` adds report.pdf, printed from the report by
headless Chromium (:func:`cara.report.pdf.pdf_bytes`), to that set."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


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
    add_grid_arguments(p)
    p.add_argument(
        "--pdf",
        action="store_true",
        help="also print report.pdf (A4) through headless Chromium (Debian 'chromium')",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress output")


def add_grid_arguments(p: argparse.ArgumentParser) -> None:
    """``--resolution M`` and ``--max-memory SIZE``, the grid arguments of ``cara assess``
    and ``cara check`` (both validate them with :func:`check_arguments`)."""
    p.add_argument(
        "--resolution",
        type=float,
        default=None,
        metavar="M",
        help="voxel edge in metres (overrides assessment.resolution)",
    )
    p.add_argument(
        "--max-memory",
        metavar="SIZE",
        default=None,
        help="refuse grids estimated above SIZE, e.g. 8G or 512M (default: half of the "
        "machine's memory)",
    )


def check_arguments(args: argparse.Namespace) -> int | None:
    """Validate the numeric arguments; returns ``--max-memory`` in bytes (None: default).
    Raises ConfigError. Shared with ``cara check``."""
    from cara.errors import ConfigError
    from cara.preflight import parse_memory

    res = getattr(args, "resolution", None)
    if res is not None and not (res > 0 and res < float("inf")):
        raise ConfigError(
            "bad --resolution",
            key_path="--resolution",
            found=repr(res),
            expected="a voxel edge in metres > 0, e.g. 0.02",
        )
    mm = getattr(args, "max_memory", None)
    return None if mm is None else parse_memory(mm)


def check_output(out: Path) -> None:
    """The output folder must be a folder (or not exist yet) whose parent is a folder."""
    from cara.errors import ConfigError

    if out.exists() and not out.is_dir():
        raise ConfigError(
            "output is not a folder",
            key_path="--output",
            found=f"{out} (a file)",
            expected="a folder for report.html, assessment.json and zones.npz",
        )
    parent = out.absolute().parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(
            "cannot write the output folder",
            key_path="--output",
            found=f"{out} ({parent} is not a writable folder)",
            expected="an output folder in a writable place",
        )


def run(args: argparse.Namespace) -> int:
    from cara.layout import load_layout
    from cara.pipeline import assess, residual_at_or_above, write_outputs
    from cara.preflight import prepare
    from cara.risk.levels import fail_on_rank
    from cara.terminal import Progress, print_summary

    max_memory = check_arguments(args)
    out = args.output or Path("reports") / Path(args.layout).stem
    check_output(out)
    progress = Progress(enabled=not args.quiet, stream=sys.stderr)
    with progress.step("checking layout and models"):
        loaded = load_layout(args.layout)
        if args.fail_on is not None:
            fail_on_rank(loaded.layout.assessment.method, args.fail_on)
        prepared = prepare(loaded, resolution=args.resolution, max_memory=max_memory)
    result = assess(prepared, progress=progress)
    with progress.step("writing report"):
        paths = write_outputs(result, out, pdf=bool(getattr(args, "pdf", False)))
    if not args.quiet:
        print_summary(result, paths, stream=sys.stdout)
    if args.fail_on is not None and residual_at_or_above(result, args.fail_on):
        print(f"residual risk at or above {args.fail_on}: exit 1", file=sys.stderr)
        return 1
    return 0
