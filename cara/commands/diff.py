"""``cara diff OLD NEW [--html FILE]``: compare two assessments after a reconfiguration.

OLD and NEW are assessment.json files or report folders holding one. Prints which hazards
appeared, disappeared or changed (risk, or place and extent by more than one voxel), which
measures must change and which layout inputs differ; exits 0 when the assessments are
identical in all of these, 1 when they differ, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("old", type=Path, help="the earlier assessment.json or report folder")
    p.add_argument("new", type=Path, help="the later assessment.json or report folder")
    p.add_argument(
        "--html",
        type=Path,
        default=None,
        metavar="FILE",
        help="also write the comparison as a self-contained HTML page",
    )


def run(args: argparse.Namespace) -> int:
    from cara.io import atomic_write_text
    from cara.report.diff import diff_assessments
    from cara.report.diff_render import format_diff_text, render_diff_html
    from cara.report.document import load_assessment

    old = load_assessment(args.old)
    new = load_assessment(args.new)
    diff = diff_assessments(old, new)
    sys.stdout.write(format_diff_text(diff))
    if args.html is not None:
        atomic_write_text(args.html, render_diff_html(diff))
        print(f"wrote {args.html}")
    return 0 if diff.identical else 1
