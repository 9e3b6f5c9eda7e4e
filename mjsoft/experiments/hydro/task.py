"""The hydro task file (tasks/hydro.toml): its tables, their checks, and the seed of every trial."""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjsoft.spec.arm import ArmSpec, SpecError, choice, from_table, load_toml, quantity, validate
from mjsoft.spec.reference import TASKS_DIR, load_arm, resolve_task_path
from mjsoft.spec.variation import Variation

DEFAULT_TASK = TASKS_DIR / "hydro.toml"


def _whole(table: str, obj, name: str) -> None:
    """Counts come through from_table as floats: check they are whole and store them as int."""
    value = getattr(obj, name)
    if isinstance(value, bool) or not float(value).is_integer() or value < 1:
        raise SpecError(f"{table}.{name}: must be a whole number >= 1, got {value!r}")
    object.__setattr__(obj, name, int(value))


def horizontal(angle: float) -> np.ndarray:
    """The world unit vector in the horizontal plane at `angle` (rad) from +x."""
    return np.array([math.cos(angle), math.sin(angle), 0.0])


@dataclass(frozen=True)
class StrokeTask:
    """The point-to-point strokes of 004 2.3.2: every amplitude at every frequency."""

    amplitudes: tuple[float, ...] = quantity("length", ">0", (0.05, 0.10, 0.15, 0.20),
                                             doc="distance between the two end points of the tip")
    frequencies: tuple[float, ...] = quantity("frequency", ">0", (0.3, 0.4, 0.5),
                                              doc="stroke cycles (there and back) per second")
    trials: int = quantity("", ">0", 5, doc="trials per cell, each a seeded variation of the arm")
    cycles: int = quantity("", ">0", 3, doc="stroke cycles per trial over which the peaks are taken")
    profile: str = choice(("cosine", "step"), "cosine",
                          doc="smooth half-cosine moves, or valves switched at each half period")
    shape: str = choice(("C", "S"), "C", doc="C: every segment bends the same way; S: the second bends back")
    direction: float = quantity("angle", "", 0.0, doc="stroke direction in the world horizontal plane, from +x")
    approach_time: float = quantity("time", ">0", 2.0, doc="half-cosine move from rest to the start point")
    hold_time: float = quantity("time", ">=0", 4.0, doc="hold at the start point before the strokes")
    amplitude_mode: str = choice(("matched", "static"), "matched",
                                 doc="matched: the command scaled per cell until the nominal arm's stroke is A; "
                                     "static: the static calibration as is (open loop)")
    match_tolerance: float = quantity("", "(0,1)", 0.02, doc="relative tolerance on the nominal arm's stroke")
    match_iterations: int = quantity("", ">0", 8, doc="most nominal trials spent matching one cell")

    def __post_init__(self):
        _whole("strokes", self, "trials")
        _whole("strokes", self, "cycles")
        _whole("strokes", self, "match_iterations")
        validate(self, "strokes")

    @property
    def unit_vector(self) -> np.ndarray:
        """World unit vector of the stroke direction (the one place it is made)."""
        return horizontal(self.direction)


@dataclass(frozen=True)
class TowingTask:
    """The arm undulating in a current (004: A = 120 mm, 0.5 Hz, 0-0.3 m/s)."""

    speeds: tuple[float, ...] = quantity("velocity", ">=0", (0.0, 0.1, 0.2, 0.3), doc="current (towing) speeds")
    amplitude: float = quantity("length", ">0", 0.12)
    frequency: float = quantity("frequency", ">0", 0.5)
    current: str = choice(("across", "along"), "across",
                          doc="current across the stroke plane (fish-like undulation) or along the stroke")
    trials: int = quantity("", ">0", 5)

    def __post_init__(self):
        _whole("towing", self, "trials")
        validate(self, "towing")


def current_direction(strokes: StrokeTask, towing: TowingTask) -> np.ndarray:
    """World unit vector of the current: across the stroke plane, or along the stroke."""
    direction = horizontal(strokes.direction + (math.pi / 2 if towing.current == "across" else 0.0))
    return np.where(np.abs(direction) < 1e-12, 0.0, direction)  # exact zeros, for the JSON


@dataclass(frozen=True)
class RigidArmSpec:
    """A rigid arm of the soft arm's envelope: one solid cylinder pivoting at the mount."""

    mass: float = quantity("mass", ">0", 1.17)
    length: float = quantity("length", ">0", 0.25)
    diameter: float = quantity("length", ">0", 0.034)
    timestep: float = quantity("time", ">0", 0.002)
    servo_bandwidth: float = quantity("frequency", ">0", 30.0, doc="natural frequency of the joint servo")

    def __post_init__(self):
        validate(self, "rigid")


@dataclass(frozen=True)
class HydroTask:
    arm: str = "spatial-2seg"
    seed: int = 2024
    # True / False: the strip-theory added mass on or off for both arms (the arm spec's
    # medium.added_mass overridden); None: as the arm's spec says (the core's default: on).
    added_mass: bool | None = None
    calibration_levels: int = 9
    strokes: StrokeTask = field(default_factory=StrokeTask)
    towing: TowingTask = field(default_factory=TowingTask)
    rigid: RigidArmSpec = field(default_factory=RigidArmSpec)
    variation: Variation = field(default_factory=Variation)

    def __post_init__(self):
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise SpecError(f"seed: must be a whole number >= 0, got {self.seed!r}")
        if self.added_mass is not None and not isinstance(self.added_mass, bool):
            raise SpecError(f"added_mass: expected true or false, got {self.added_mass!r}")
        if not isinstance(self.calibration_levels, int) or self.calibration_levels < 3:
            raise SpecError(f"calibration_levels: must be a whole number >= 3, got {self.calibration_levels!r}")

    def replace(self, **changes) -> "HydroTask":
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict:
        """Every field, tables as dicts and lists as lists (SI): for results.json and the logs."""
        def plain(obj):
            if dataclasses.is_dataclass(obj):
                return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
            if isinstance(obj, tuple):
                return [plain(v) for v in obj]
            return obj
        return plain(self)

    def arm_spec(self, spec: ArmSpec | None = None) -> ArmSpec:
        """The task's arm (or `spec`), with the task's added-mass choice where it makes one."""
        spec = spec if spec is not None else load_arm(self.arm)
        if self.added_mass is None or spec.medium.added_mass == self.added_mass:
            return spec
        return spec.replace(medium=dataclasses.replace(spec.medium, added_mass=self.added_mass))


_TABLES = {"strokes": StrokeTask, "towing": TowingTask, "rigid": RigidArmSpec, "variation": Variation}
_FIELDS = ["arm", "seed", "added_mass", "calibration_levels", *_TABLES]
# Top-level fields of the other kind of task file (mjsoft.datasets.task), to say which it is.
_DATASET_FIELDS = {"split", "configurations", "protocol", "noise", "stitch"}


def task_from_dict(data: dict) -> HydroTask:
    """A HydroTask from a TOML-shaped dict; every error names its field.

    An empty dict is refused: a task file that says nothing is a mistake (the wrong file, or one
    not yet written), not a request for every default; those are tasks/hydro.toml.
    """
    if not data:
        raise SpecError(f"holds no fields: give at least one of {', '.join(_FIELDS)} "
                        f"(the defaults are tasks/hydro.toml, used when no --task is given)")
    if _DATASET_FIELDS & set(data):
        raise SpecError("is a dataset task file (it has " + ", ".join(sorted(_DATASET_FIELDS & set(data)))
                        + "): give it to `mjsoft dataset`, not `mjsoft experiment hydro`")
    for key in data:
        if key not in _FIELDS:
            hint = difflib.get_close_matches(key, _FIELDS, n=1)
            raise SpecError(f"{key}: unknown field" + (f" (did you mean {hint[0]!r}?)" if hint
                                                       else f" (known: {', '.join(_FIELDS)})"))
    kwargs = {}
    if "arm" in data:
        if not isinstance(data["arm"], str):
            raise SpecError(f"arm: expected a string, got {data['arm']!r}")
        kwargs["arm"] = data["arm"]
    if "added_mass" in data:
        if not isinstance(data["added_mass"], bool):
            raise SpecError(f"added_mass: expected true or false, got {data['added_mass']!r}")
        kwargs["added_mass"] = data["added_mass"]
    for key in ("seed", "calibration_levels"):
        if key in data:
            if isinstance(data[key], bool) or not isinstance(data[key], int):
                raise SpecError(f"{key}: expected a whole number, got {data[key]!r}")
            kwargs[key] = data[key]
    for key, cls in _TABLES.items():
        if key in data:
            kwargs[key] = from_table(cls, data[key], key)
    return HydroTask(**kwargs)


def load_task(path: str | Path = DEFAULT_TASK) -> HydroTask:
    """Read an experiment file (a path, or the name of a shipped one: "hydro"). Errors name the
    file and the field."""
    return load_toml(resolve_task_path(path), task_from_dict, "task")


STROKES, TOWING = 0, 1  # experiment keys of trial_seed


def trial_seed(task: HydroTask, kind: int, values: tuple[float, ...], trial: int) -> np.random.SeedSequence:
    """The seed of one trial: the task seed, keyed by the experiment, the cell's values and the trial."""
    key = (kind, *(int(round(v * 1e6)) for v in values), trial)
    return np.random.SeedSequence(task.seed, spawn_key=key)
