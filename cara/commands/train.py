"""``cara train CONFIG [-o DIR] [--steps N] [--no-resume]``: train an agent from a config.

Imports torch and stable-baselines3 only inside :func:`run`. The run folder gets epochs.csv,
progress.csv, TensorBoard events, learning_curve.png, checkpoint/ (resume), model.zip and
summary.json (see docs/training.md). ``model.zip`` and ``checkpoint/*`` are pickle-based
stable-baselines3 files: load only files you trust.
"""

from __future__ import annotations

import argparse
import json

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", help="training config (training/*.yaml)")
    parser.add_argument("-o", "--output", help="run folder (default: runs/<name>)")
    parser.add_argument("--steps", type=int, help="total env steps (overrides total_steps)")
    parser.add_argument(
        "--no-resume", action="store_true", help="start afresh even if a checkpoint exists"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from cara.errors import ConfigError
    from cara.training.config import load_config
    from cara.training.run import train

    if args.steps is not None and args.steps < 1:
        raise ConfigError(
            "--steps must be positive", key_path="--steps", found=str(args.steps), expected=">= 1"
        )
    cfg = load_config(args.config)
    summary = train(
        cfg,
        output=args.output,
        resume=not args.no_resume,
        progress_bar=not args.no_progress,
        total_steps=args.steps,
    )
    d = summary.to_dict()
    d.pop("records")
    print(json.dumps(d, indent=2))
    return 0 if summary.status == "completed" else 130
