"""Planning scenes: obstacles in the plane of a planar arm, read from TOML (tasks/plan-*.toml).

    name = "gap"
    start = [0, 0, 0]          # curvatures, 1/m, base first (default: straight)
    goal_tolerance = "5 mm"    # how close the tip must come to --goal
    [[obstacles]]
    box = ["100 mm", "300 mm", "400 mm", "320 mm"]     # xmin, zmin, xmax, zmax: four sides
    [[obstacles]]
    segment = ["-0.4", "0.3", "-0.1", "0.3"]           # x0, z0, x1, z1
    [planner]                  # PlannerSettings: planner, seed, budget, range, goal_bias, margin
    planner = "rrtconnect"
    [timing]
    speed = "20 mm/s"          # fastest any point of the arm moves along the plan

Coordinates are (x, z) in the arm frame (`mjsoft.planning.arm`): the base at the origin, z along
the straight arm; the reference arms hang down, so z is depth below the mount. Values may carry
a unit; bare numbers are SI. Every error names the file and the field, as for arm specs.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjsoft.planning.planners import PlannerSettings
from mjsoft.spec.arm import SpecError, from_table, load_toml, quantity, validate
from mjsoft.spec.reference import resolve_task_path


@dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle: a line segment, or a box given by its corners (its four sides)."""

    segment: tuple[float, ...] = quantity("length", "", (), doc="x0, z0, x1, z1 (arm frame)")
    box: tuple[float, ...] = quantity("length", "", (), doc="xmin, zmin, xmax, zmax (arm frame)")

    def segments(self, path: str) -> np.ndarray:
        if bool(self.segment) == bool(self.box):
            raise SpecError(f"{path}: give exactly one of segment = [x0, z0, x1, z1] or box = [xmin, zmin, xmax, zmax]")
        name = "segment" if self.segment else "box"
        values = self.segment or self.box
        if len(values) != 4:
            raise SpecError(f"{path}.{name}: expected 4 values, got {len(values)}")
        if self.segment:
            return np.array([values], dtype=float)
        x0, z0, x1, z1 = values
        if not (x1 > x0 and z1 > z0):
            raise SpecError(f"{path}.box: needs xmin < xmax and zmin < zmax, got {list(values)}")
        return np.array([[x0, z0, x1, z0], [x1, z0, x1, z1], [x1, z1, x0, z1], [x0, z1, x0, z0]])


@dataclass(frozen=True)
class TimingSpec:
    speed: float = quantity("velocity", ">0", 0.02, doc="fastest any point of the arm moves along the plan")

    def __post_init__(self):
        validate(self, "timing")


@dataclass(frozen=True)
class Scene:
    """A planning scene: obstacles (N, 4) segments (x0, z0, x1, z1), m, arm frame."""

    name: str
    obstacles: np.ndarray
    start: tuple[float, ...] | None = None
    goal_tolerance: float = 0.005
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    timing: TimingSpec = field(default_factory=TimingSpec)
    description: str = ""


_KEYS = ["name", "description", "start", "goal_tolerance", "obstacles", "planner", "timing"]


def scene_from_dict(data: dict, default_name: str = "scene") -> Scene:
    """A Scene from a TOML-shaped dict; every error names its field."""
    for key in data:
        if key not in _KEYS:
            hint = difflib.get_close_matches(key, _KEYS, n=1)
            raise SpecError(f"{key}: unknown field" + (f" (did you mean {hint[0]!r}?)" if hint
                                                       else f" (known: {', '.join(_KEYS)})"))
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise SpecError(f"name: expected a non-empty string, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError(f"description: expected a string, got {description!r}")
    raw = data.get("obstacles", [])
    if not isinstance(raw, list):
        raise SpecError("obstacles: expected an array of tables ([[obstacles]])")
    pieces = [from_table(ObstacleSpec, item, f"obstacles[{i}]").segments(f"obstacles[{i}]")
              for i, item in enumerate(raw)]
    obstacles = np.concatenate(pieces) if pieces else np.zeros((0, 4))
    start = data.get("start")
    if start is not None:
        if not isinstance(start, list) or not start:
            raise SpecError(f"start: expected a list of curvatures (1/m), got {start!r}")
        for i, v in enumerate(start):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise SpecError(f"start[{i}]: expected a curvature in 1/m (a number), got {v!r}")
        start = tuple(float(v) for v in start)
    tolerance = from_table(_Tolerance, {"goal_tolerance": data["goal_tolerance"]} if "goal_tolerance" in data
                           else {}, "").goal_tolerance
    planner = from_table(PlannerSettings, data["planner"], "planner") if "planner" in data else PlannerSettings()
    timing = from_table(TimingSpec, data["timing"], "timing") if "timing" in data else TimingSpec()
    return Scene(name, obstacles, start, tolerance, planner, timing, description)


@dataclass(frozen=True)
class _Tolerance:
    goal_tolerance: float = quantity("length", ">0", 0.005, doc="how close the tip must come to the goal")

    def __post_init__(self):
        validate(self)


def load_scene(name_or_path: str | Path) -> Scene:
    """A scene file, or a shipped one by name ("plan-gap" for tasks/plan-gap.toml)."""
    path = resolve_task_path(name_or_path)
    return load_toml(path, lambda data: scene_from_dict(data, Path(path).stem), "scene")
