"""The ``cara`` command: parses arguments and calls the library; computes nothing itself.

Each sub-command lives in ``cara/commands/<name>.py`` with ``add_arguments(parser)`` and
``run(args) -> int``; modules are imported only when their command runs, so ``cara assess``
never imports torch.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from cara import __version__
from cara.errors import CaraError

__all__ = ["main"]

# name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "assess": ("cara.commands.assess", "assess a cell layout and write the report"),
    "check": ("cara.commands.check", "validate a layout and print a summary"),
    "schema": ("cara.commands.schema", "print the JSON Schema of layout.yaml"),
    "robots": ("cara.commands.robots", "list the built-in robot models"),
    "diff": ("cara.commands.diff", "compare two assessments after a reconfiguration"),
    "scenarios": ("cara.commands.scenarios", "generate training or validation scenarios"),
    "train": ("cara.commands.train", "train an agent from a training config"),
    "sweep": ("cara.commands.sweep", "run a hyper-parameter sweep on Ray Tune"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cara",
        description="Computer-aided risk assessment of human-robot collaboration cells.",
    )
    parser.add_argument("--version", action="version", version=f"cara {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module)
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            p.set_defaults(_missing=True)
            continue
        mod.add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    if getattr(args, "_missing", False):
        print(f"cara {args.command}: not implemented yet in cara {__version__}", file=sys.stderr)
        return 2
    mod = importlib.import_module(args._module)
    try:
        return int(mod.run(args) or 0)
    except CaraError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
