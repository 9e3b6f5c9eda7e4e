"""What the commands share: the parser whose errors are one line, the checked number types of
their flags, where a simulation's log goes, printing, and the experiments' --workers, --json and
--no-progress with their results files."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from mjsoft.build.generator import arm_mjcf
from mjsoft.errors import UsageError
from mjsoft.files import check_output_path
from mjsoft.logs import LogWriter, default_log_path
from mjsoft.spec.arm import ArmSpec


class CommandLineError(UsageError):
    """A flag argparse could not take (a bad number, a missing argument); `prog` is the command."""

    def __init__(self, prog: str, message: str):
        super().__init__(message)
        self.prog = prog


class Parser(argparse.ArgumentParser):
    """argparse, with its errors raised as one line (`--seed: expected a whole number, got 'x'`),
    the same as the errors of the library, instead of a usage block and an exit; subcommands
    inherit it."""

    def error(self, message: str):
        raise CommandLineError(self.prog, message.removeprefix("argument "))


def whole(minimum: int | None = None):
    """An argparse type: a whole number (>= minimum)."""
    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if minimum is not None and value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value
    return convert


def number(minimum: float | None = None, *, positive: bool = False, what: str = "number"):
    """An argparse type: a finite number (> 0 with `positive`, else >= minimum); `what` names it
    in the message ("curvature (1/m)")."""
    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"cannot read {text!r} as a {what}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite {what}, got {text!r}")
        if positive and not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {value:g}")
        if minimum is not None and value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum:g}, got {value:g}")
        return value
    return convert


def add_log_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("logging")
    group.add_argument("--log", metavar="PATH", type=Path,
                       help="write the MCAP log here (default: logs/COMMAND-ARM-TIME.mcap)")
    group.add_argument("--no-log", action="store_true", help="do not write a log")


def log_path(args, command: str, spec: ArmSpec) -> Path | None:
    """Where the log goes (None with --no-log), checked: call it before simulating."""
    if args.no_log:
        return None
    path = args.log if args.log is not None else default_log_path(command, spec.name)
    check_output_path(path, "--log")
    check_output_path(path.with_name(path.name + ".partial"), "--log")
    return path


def open_log(args, command: str, spec: ArmSpec, config: dict, seed: int | None = None) -> LogWriter | None:
    path = log_path(args, command, spec)
    if path is None:
        return None
    return LogWriter(path, spec=spec, mjcf=arm_mjcf(spec), command=command, config=config, seed=seed)


def say(text: str = "") -> None:
    print(text, flush=True)


def note(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def add_result_options(parser: argparse.ArgumentParser, workers: bool = True) -> None:
    """--workers (sweeps run in parallel), --json (the results also there), --no-progress."""
    if workers:
        parser.add_argument("--workers", type=whole(1), metavar="N",
                            help="processes for the sweeps (default: every core)")
    parser.add_argument("--json", type=Path, metavar="PATH", help="also write the results as JSON here")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def write_results(result: dict, out: Path, json_path: Path | None) -> None:
    """OUT/results.json, and the --json copy when one was asked for."""
    from mjsoft.files import write_json

    write_json(out / "results.json", result)
    if json_path is not None:
        write_json(json_path, result)
