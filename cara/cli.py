"""The ``cara`` command: parses arguments and calls the library; computes nothing itself.

Each sub-command lives in ``cara/commands/<name>.py`` with ``add_arguments(parser)`` and
``run(args) -> int``; modules are imported only when their command runs, so ``cara assess``
never imports torch.

Exit codes: 0 success; 1 only for ``cara assess --fail-on`` finding a residual risk at or
above the level; 2 bad input (a :class:`~cara.errors.CaraError`: one message naming the file,
the key path, what was found and what was expected; also bad arguments); 3 an internal error
(a bug: one line saying so and where to report it; ``--debug`` shows the traceback); 130
interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from cara import __version__
from cara.errors import CaraError

__all__ = [
    "main",
    "internal_error_line",
    "EXIT_OK",
    "EXIT_FAIL_ON",
    "EXIT_BAD_INPUT",
    "EXIT_INTERNAL",
]

EXIT_OK, EXIT_FAIL_ON, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3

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
    "verify": ("cara.commands.verify", "roll a policy out on a scenario split (verification.json)"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cara",
        description="Computer-aided risk assessment of human-robot collaboration cells.",
    )
    parser.add_argument("--version", action="version", version=f"cara {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the traceback of an internal error"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument(
            "--debug",
            action="store_true",
            default=argparse.SUPPRESS,
            help="show the traceback of an internal error",
        )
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
    try:
        mod = importlib.import_module(args._module)
        return int(mod.run(args) or 0)
    except CaraError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the last line of defence: a bug, said once
        if args.debug:
            raise
        print(internal_error_line(exc), file=sys.stderr)
        return EXIT_INTERNAL


def internal_error_line(exc: BaseException) -> str:
    """The one line printed for an unexpected exception (a bug in cara, not bad input)."""
    what = " ".join(f"{type(exc).__name__}: {exc}".split())
    if len(what) > 200:
        what = what[:197] + "..."
    return (
        f"internal error in cara {__version__} ({what}); this is a bug: please report it to the "
        "cara developers with the command and its input (README.md, 'Reporting a bug'); "
        "rerun with --debug for the traceback"
    )


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
