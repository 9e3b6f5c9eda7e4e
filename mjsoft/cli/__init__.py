"""The `mjsoft` command: a thin layer of subcommands over the library.

Each subcommand lives in its own module with `register(subparsers)` (adds its parser and sets
`func`); a new module here is a new command (experiments: mjsoft/cli/experiment_NAME.py).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from mjsoft import __version__
from mjsoft.cli.common import CommandLineError, Parser
from mjsoft.errors import MjsoftError

# Missing or unwritable files are the user's to fix too; their messages name the path.
USER_ERRORS = (MjsoftError, FileNotFoundError, IsADirectoryError, PermissionError)

# The commands a new user meets first, in this order; every other command module after them.
FIRST = ["demo", "spec", "build", "dataset", "experiment", "replay"]
NOT_COMMANDS = {"common", "__main__"}


def command_modules() -> list[str]:
    found = {m.name for m in pkgutil.iter_modules(__path__)}
    found = {n for n in found if n not in NOT_COMMANDS and not n.startswith("experiment_")}
    return [n for n in FIRST if n in found] + sorted(found - set(FIRST))


def make_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="mjsoft",
        description="MuJoCo testbed for soft, tapered, staged robot arms working underwater.",
        epilog="Run `mjsoft COMMAND --help` for the options of each command. Reference arms are named "
               "by their file in models/ (e.g. 80-65-50) or given as a path to a spec TOML.")
    parser.add_argument("--version", action="version", version=f"mjsoft {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in command_modules():
        importlib.import_module(f"mjsoft.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
    except CommandLineError as exc:
        print(f"{exc.prog}: error: {exc}", file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except USER_ERRORS as exc:
        print(f"mjsoft {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"mjsoft {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
