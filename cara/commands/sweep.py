"""``cara sweep SWEEP.yaml [--address ADDR] [-o DIR]``: a hyper-parameter sweep on Ray Tune.

Without ``--address`` a local Ray instance is started (``num_cpus`` from the sweep file, default
2; nothing to set up); with it, the trials run on that existing cluster. Imports ray and torch
only inside :func:`run`. Results: ``<DIR>/results.csv`` (also printed) and ``results.png``.
"""

from __future__ import annotations

import argparse

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sweep", help="sweep file (training/sweep_*.yaml)")
    parser.add_argument("--address", help="existing Ray cluster (e.g. auto, ray://host:10001)")
    parser.add_argument("-o", "--output", help="sweep folder (default: runs/<name>)")


def run(args: argparse.Namespace) -> int:
    from cara.training.sweep import format_table, run_sweep

    rows = run_sweep(args.sweep, output=args.output, address=args.address)
    print(format_table(rows))
    return 0
