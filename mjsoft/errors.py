"""Errors a user can cause and fix: the CLI prints their one-line message, never a traceback."""

from mjsoft.logs.reader import LogError
from mjsoft.quasistatic import OutOfReach
from mjsoft.sim import SettleTimeout, SimulationUnstable
from mjsoft.spec import SpecError
from mjsoft.units import UnitError


class UsageError(ValueError):
    """A bad command-line value; the message names the option."""


class MissingDependency(RuntimeError):
    """An optional extra (or system library) a command needs is not installed; says what to install."""


USER_ERRORS = (SpecError, UnitError, LogError, UsageError, MissingDependency, SimulationUnstable, SettleTimeout,
               OutOfReach, FileNotFoundError, IsADirectoryError, PermissionError)
