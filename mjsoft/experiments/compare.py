"""Controllers side by side: every controller on every goal of a task, from rest, logged.

    task = load_task("tasks/compare-curvature.toml")
    result = run_compare(task, [("curvature-pi", {}), ("quasistatic", {})], out_dir=Path("logs/cmp"))
    print(summary_table(result)); plot_compare(result, "cmp.png")

A run starts the arm straight at rest (zero pressure), sets the controller's goal and runs it
for `run.duration` through `mjsoft.sim.rollout`; the reached state is the mean of the
simulator's noiseless readings over the last `run.measure` seconds (what the controller saw is
logged beside them). For each run:

    curvature error   reached - goal curvature, per segment (1/m), the goal as resolved (clipped
                      to reach, or from IK for a tip goal)
    tip error         |reached tip - the PCC tip at the goal curvatures and rest lengths| (001's
                      expected location before link shortening, Fig. 3's square)
    tip error (arc)   the same against the PCC tip at the goal curvatures and the reached arc
                      lengths: what is left once the segments' shortening is accounted for

Every controller on a goal gets the same seed (the same sensor offsets, paired comparisons);
goals get seeds spawned from the task seed. `run_controlled` is the piece later experiments
(001's Experiments 2 and 3) build on: one controller, one arm, one goal, one log.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from mjsoft.build.generator import arm_mjcf, arm_model
from mjsoft.control.controller import Controller
from mjsoft.control.goals import Goal
from mjsoft.control.hardware import Hardware
from mjsoft.control.log import ControlLog
from mjsoft.control.registry import Setup, label, make_controller
from mjsoft.experiments import learned  # noqa: F401 - registers the learned load models (network, fits)
from mjsoft.files import save_figure
from mjsoft.logs import DISPLAY_RATE, LogWriter, Recorder
from mjsoft.mechanics.kinematics import PCCArm, world_to_arm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import rollout
from mjsoft.spec.arm import MEDIA, ArmSpec, MediumSpec, SpecError, from_table, load_toml, quantity, validate
from mjsoft.spec.reference import TASKS_DIR, load_arm

DEFAULT_TASK = TASKS_DIR / "compare-curvature.toml"


# --- the task -------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunSettings:
    duration: float = quantity("time", ">0", 15.0, doc="controlled time of each run, from rest")
    measure: float = quantity("time", ">0", 2.0, doc="the final stretch over which the reached state is averaged")
    sample_rate: float = quantity("frequency", ">0", 25.0, doc="readings per second in that stretch")
    display_rate: float = quantity("frequency", ">0", DISPLAY_RATE, doc="the logs' display channels")

    def __post_init__(self):
        validate(self, "run")
        if self.measure > self.duration:
            raise SpecError(f"run.measure: {self.measure:g} s is longer than run.duration ({self.duration:g} s)")


@dataclass(frozen=True)
class RandomGoals:
    """`count` curvature goals drawn uniformly within `fraction` of each segment's reach."""

    count: int = 0
    fraction: float = quantity("", "(0,1)", 0.6, doc="of each segment's unloaded reach")
    seed: int = 0


@dataclass(frozen=True)
class CompareTask:
    """A comparison: an arm, its medium, goals, the controllers to run and their options."""

    name: str
    arm: str
    goals: tuple[Goal, ...]
    description: str = ""
    medium: str | None = None
    seed: int = 0
    controllers: tuple[str, ...] = ("curvature-pi", "quasistatic")
    run: RunSettings = RunSettings()
    hardware: Hardware = Hardware()
    options: dict = field(default_factory=dict)  # controller name -> its [options.NAME] table

    def spec(self) -> ArmSpec:
        spec = load_arm(self.arm)
        return spec.replace(medium=MediumSpec.named(self.medium)) if self.medium else spec


TASK_KEYS = ("name", "description", "arm", "medium", "seed", "controllers", "options", "run", "goals", "random",
             "hardware", "noise")


def task_from_dict(data: dict) -> CompareTask:
    for key in data:
        if key not in TASK_KEYS:
            raise SpecError(f"{key}: unknown field (known: {', '.join(TASK_KEYS)})")
    for key in ("name", "arm"):
        if not isinstance(data.get(key), str) or not data[key]:
            raise SpecError(f"{key}: missing (a string)")
    medium = data.get("medium")
    if medium is not None and medium not in MEDIA:
        raise SpecError(f"medium: must be one of {', '.join(sorted(MEDIA))}, got {medium!r}")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"seed: must be an integer >= 0, got {seed!r}")
    names = data.get("controllers", list(CompareTask.controllers))
    if not (isinstance(names, list) and names and all(isinstance(c, str) for c in names)):
        raise SpecError(f"controllers: a list of controller names, got {names!r}")
    options = data.get("options", {})
    if not isinstance(options, dict):
        raise SpecError(f"options: expected [options.NAME] tables, got {options!r}")
    for name, table in options.items():
        if not isinstance(table, dict):
            raise SpecError(f"options.{name}: expected a table of options, got {table!r}")
    spec = load_arm(data["arm"])
    arm = PCCArm.from_spec(spec)
    goals = [_goal(g, f"goals[{i}]", spec.n_segments) for i, g in enumerate(data.get("goals", []))]
    if "random" in data:
        random = from_table(RandomGoals, data["random"], "random")
        goals += random_goals(arm, random.count, random.fraction, random.seed)
    if not goals:
        raise SpecError("goals: give at least one [[goals]] table or a [random] table with count >= 1")
    return CompareTask(name=data["name"], arm=data["arm"], goals=tuple(goals), description=data.get("description", ""),
                       medium=medium, seed=seed, controllers=tuple(names),
                       run=from_table(RunSettings, data.get("run", {}), "run"),
                       hardware=Hardware.from_table(data.get("hardware"), data.get("noise")),
                       options={k: dict(v) for k, v in options.items()})


def _goal(table, path: str, n: int) -> Goal:
    from mjsoft.spec.units import to_si

    if not isinstance(table, dict) or set(table) - {"curvature", "tip", "label", "segments"}:
        raise SpecError(f"{path}: a goal is a table with curvature = [...] (1/m) or tip = [x, y, z] (arm frame), "
                        f"and optionally label and segments")
    if ("curvature" in table) == ("tip" in table):
        raise SpecError(f"{path}: give curvature or tip, not both or neither")
    kind, dim, want = ("curvature", "curvature", n) if "curvature" in table else ("tip", "length", 3)
    values = table[kind]
    if not isinstance(values, list) or len(values) != want:
        raise SpecError(f"{path}.{kind}: expected a list of {want} values, got {values!r}")
    converted = tuple(to_si(v, dim, f"{path}.{kind}[{i}]") for i, v in enumerate(values))
    segments = table.get("segments")
    if segments is not None and not (isinstance(segments, list) and segments
                                     and all(isinstance(i, int) and 0 <= i < n for i in segments)):
        raise SpecError(f"{path}.segments: a list of segment indices 0..{n - 1}, got {segments!r}")
    return Goal(**{kind: converted}, label=str(table.get("label", "")),
                segments=None if segments is None else tuple(segments))


def load_task(path: str | Path) -> CompareTask:
    return load_toml(path, task_from_dict, "task")


def random_goals(arm: PCCArm, count: int, fraction: float, seed: int) -> list[Goal]:
    """`count` curvature goals, each segment uniform in +-fraction of its reach (seeded)."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise SpecError(f"random.count: must be an integer >= 0, got {count!r}")
    rng = np.random.default_rng(seed)
    reach = np.asarray(arm.max_curvature)
    draws = rng.uniform(-fraction, fraction, size=(count, arm.n_segments)) * reach
    return [Goal(curvature=tuple(float(v) for v in row), label=f"random {k}") for k, row in enumerate(draws)]


# --- one run --------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunResult:
    """One controller on one goal: what it reached (means over the final stretch, SI, arm frame)."""

    controller: str
    goal_index: int
    goal: Goal
    kappa_goal: np.ndarray
    kappa: np.ndarray
    kappa_std: np.ndarray
    arc_length: np.ndarray
    tip: np.ndarray
    tip_goal: np.ndarray
    tip_goal_arc: np.ndarray
    status: tuple[str, ...]
    events: list
    log: Path | None = None

    active: np.ndarray | None = None  # the segments the goal controls (None: all)
    phi_goal: np.ndarray | None = None  # the goal's bending planes on a spatial arm

    @property
    def curvature_error(self) -> np.ndarray:
        """reached - goal per segment (1/m); NaN for the segments the goal leaves alone."""
        error = self.kappa - self.kappa_goal
        return error if self.active is None else np.where(self.active, error, np.nan)

    @property
    def tip_error(self) -> float:
        return float(np.linalg.norm(self.tip - self.tip_goal))

    @property
    def tip_error_arc(self) -> float:
        return float(np.linalg.norm(self.tip - self.tip_goal_arc))

    def to_json(self) -> dict:
        return {"controller": self.controller, "goal_index": self.goal_index, "goal": self.goal.describe(),
                "kappa_goal": _finite(self.kappa_goal), "kappa": self.kappa.tolist(),
                "kappa_std": self.kappa_std.tolist(), "curvature_error": _finite(self.curvature_error),
                "arc_length": self.arc_length.tolist(), "tip": self.tip.tolist(), "tip_goal": self.tip_goal.tolist(),
                "segments": None if self.active is None else np.flatnonzero(self.active).tolist(),
                "tip_goal_arc": self.tip_goal_arc.tolist(), "tip_error": self.tip_error,
                "tip_error_arc": self.tip_error_arc, "status": list(self.status),
                "events": [[t, list(s)] for t, s in self.events], "log": None if self.log is None else str(self.log)}


def _finite(values) -> list:
    """A list for JSON, None where a value is not finite (a segment the goal leaves alone)."""
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float)]


def run_controlled(spec: ArmSpec, controller: Controller, settings: RunSettings = RunSettings(), *,
                   model: mujoco.MjModel | None = None, writer: LogWriter | None = None, goal_index: int = 0,
                   name: str | None = None) -> RunResult:
    """Run `controller` (its goal set) on `spec` from rest for `settings.duration`; measure the end.

    With a `writer`, the run is logged: the Recorder's streams and the controller's /control/*
    channels (mjsoft.control.log). The writer is left open for the caller to close.
    """
    if controller.goal is None:
        raise SpecError(f"{controller.name}: no goal set")
    sim = ArmSim(spec, model)
    recorder = None
    if writer is not None:
        controller.log = ControlLog(writer)
        recorder = Recorder(sim, writer, display_rate=settings.display_rate)
    dt = sim.model.opt.timestep
    steps = int(round(settings.duration / dt))
    first = steps - int(round(settings.measure / dt))
    every = max(1, int(round(1.0 / (settings.sample_rate * dt))))
    at = np.arange(steps, first - 1, -every)[::-1]
    n = len(at)
    kappa, arc, tip = np.empty((n, spec.n_segments)), np.empty((n, spec.n_segments)), np.empty((n, 3))

    def take(j: int) -> None:
        shapes = sim.segment_shapes()
        kappa[j], arc[j], tip[j] = shapes.curvature, shapes.arc_length, sim.tip_pose()[0]

    rollout(sim, controller, steps=steps, recorder=recorder, sample_at=at, on_sample=take)
    resolved = controller.goal
    goal_kappa = resolved.kappa if resolved.kappa is not None else np.full(spec.n_segments, np.nan)
    arm = PCCArm.from_spec(spec, bounded=False)
    mean_arc = arc.mean(0)
    phi = resolved.phi  # the bending planes of a spatial arm's goal (None on planar arms)
    return RunResult(controller=name or controller.name, goal_index=goal_index, goal=resolved.goal,
                     kappa_goal=goal_kappa, kappa=kappa.mean(0), kappa_std=kappa.std(0), arc_length=mean_arc,
                     tip=world_to_arm(spec, tip.mean(0)), tip_goal=arm.tip_position(goal_kappa, phi),
                     tip_goal_arc=arm.tip_position(goal_kappa, phi, lengths=mean_arc), status=controller.status,
                     events=list(controller.events), log=None if writer is None else writer.path,
                     active=resolved.active, phi_goal=phi)


def run_logged(spec: ArmSpec, controller: Controller, settings: RunSettings, path: Path | None, *, command: str,
               config: dict, seed=None, model: mujoco.MjModel | None = None, mjcf: str | None = None,
               goal_index: int = 0, name: str | None = None) -> RunResult:
    """`run_controlled`, logged to the MCAP file `path` (None: not logged) with `config` and the run
    settings in its metadata and the errors in its summary; a run that fails leaves no log."""
    writer = None
    if path is not None:
        writer = LogWriter(path, spec=spec, mjcf=mjcf if mjcf is not None else arm_mjcf(spec), command=command,
                           seed=seed, config={**config, "run": dataclasses.asdict(settings)})
    try:
        result = run_controlled(spec, controller, settings, model=model, writer=writer, goal_index=goal_index,
                                name=name)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    if writer is not None:
        writer.close(summary={"curvature_error": _finite(result.curvature_error), "tip_error": result.tip_error,
                              "tip_error_arc": result.tip_error_arc, "status": list(result.status)})
    return result


# --- the comparison -------------------------------------------------------------------------


@dataclass(frozen=True)
class CompareResult:
    task: CompareTask
    spec: ArmSpec
    controllers: tuple[str, ...]  # labels, in the order given
    runs: tuple[RunResult, ...]

    def of(self, controller: str) -> list[RunResult]:
        return [r for r in self.runs if r.controller == controller]


def run_compare(task: CompareTask, controllers: list[tuple[str, dict]], *, out_dir: Path | None = None,
                progress: Callable[[int, int, str], None] | None = None, spec: ArmSpec | None = None) -> CompareResult:
    """Every controller on every goal of `task`. With `out_dir`, one MCAP log per run in out_dir/runs/.

    controllers: (registered name, options); options from the task's [options.NAME] table
    come first, those given here override them. progress(done, total, what) after each run.
    """
    spec = spec if spec is not None else task.spec()
    model = arm_model(spec)
    mjcf = arm_mjcf(spec) if out_dir is not None else None
    cache: dict = {}
    labels, configured = [], []
    for name, options in controllers:
        merged = {**task.options.get(name, {}), **options}
        labels.append(label(name, options))
        configured.append((name, merged))
        make_controller(name, spec, None, Setup(task.hardware, 0, merged, cache))  # bad options fail before any run
    if len(set(labels)) != len(labels):
        raise SpecError(f"--controllers: {', '.join(labels)} names one controller twice")
    runs, total = [], len(task.goals) * len(configured)
    for g, goal in enumerate(task.goals):
        seed = np.random.SeedSequence(task.seed, spawn_key=(g,))
        for (name, options), tag in zip(configured, labels):
            controller = make_controller(name, spec, goal, Setup(task.hardware, seed, options, cache))
            path = None if out_dir is None else out_dir / "runs" / f"goal{g:02d}-{_safe(tag)}.mcap"
            result = run_logged(spec, controller, task.run, path, command="compare", seed=task.seed,
                                config={"task": task.name, "goal_index": g, "goal": goal.describe(), "controller": tag},
                                model=model, mjcf=mjcf, goal_index=g, name=tag)
            runs.append(result)
            if progress is not None:
                progress(len(runs), total, f"goal {g} {tag}")
    return CompareResult(task, spec, tuple(labels), tuple(runs))


def _safe(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


# --- reporting ------------------------------------------------------------------------------


def _stats(values) -> dict:
    v = np.abs(np.asarray(values, dtype=float)).ravel()
    v = v[np.isfinite(v)]
    if not len(v):
        return {"mean": None, "std": None, "max": None}
    return {"mean": float(v.mean()), "std": float(v.std()), "max": float(v.max())}


def controller_summary(result: CompareResult, controller: str) -> dict:
    runs = result.of(controller)
    return {"curvature_error": _stats([r.curvature_error for r in runs]),
            "tip_error": _stats([r.tip_error for r in runs]),
            "tip_error_arc": _stats([r.tip_error_arc for r in runs]),
            "runs_with_status": sum(1 for r in runs if r.status)}


def summary_table(result: CompareResult) -> str:
    """One row per controller: |curvature error| over every goal and segment, tip errors."""
    head = (f"{'controller':<28s} {'|dk| mean+-std 1/m':>20s} {'max':>7s} {'tip mm mean+-std':>17s} {'max':>6s} "
            f"{'tip(arc) mm':>11s} {'status':>6s}")
    lines = [f"{result.task.name}: {result.spec.name} in {result.spec.medium.kind}, {len(result.task.goals)} goals, "
             f"{result.task.run.duration:g} s each (reached state: mean of the last {result.task.run.measure:g} s)",
             head, "-" * len(head)]
    for c in result.controllers:
        s = controller_summary(result, c)
        k, t, a = s["curvature_error"], s["tip_error"], s["tip_error_arc"]
        lines.append(f"{c:<28s} {_pm(k['mean'], k['std'], 3):>20s} {_num(k['max'], 3):>7s} "
                     f"{_pm(_mm(t['mean']), _mm(t['std']), 1):>17s} {_num(_mm(t['max']), 1):>6s} "
                     f"{_num(_mm(a['mean']), 1):>11s} {s['runs_with_status']:>6d}")
    lines.append("status: runs that ended with a safety or goal reason (see the JSON and the logs' /control/status)")
    return "\n".join(lines)


def _mm(v):
    return None if v is None else 1000.0 * v


def _num(v, digits):
    return "-" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def _pm(mean, std, digits):
    return "-" if mean is None else f"{mean:.{digits}f} +- {std:.{digits}f}"


def result_json(result: CompareResult) -> dict:
    task = result.task
    return {"task": task.name, "arm": result.spec.name, "medium": result.spec.medium.kind, "seed": task.seed,
            "run": dataclasses.asdict(task.run), "hardware": task.hardware.describe(),
            "goals": [g.describe() for g in task.goals],
            "controllers": {c: controller_summary(result, c) for c in result.controllers},
            "runs": [r.to_json() for r in result.runs],
            "units": {"curvature_error": "1/m", "tip_error": "m", "tip_error_arc": "m"}}


def plot_compare(result: CompareResult, path: str | Path) -> Path:
    """Left: |curvature error| of every run and segment, per controller. Right: the arm plane (x, z,
    arm frame): each goal's PCC shape at rest lengths, its expected tip (square) and each
    controller's reached tip (dots), as 001's Fig. 3."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = result.spec
    arm = PCCArm.from_spec(spec, bounded=False)
    fig, (ax_k, ax_t) = plt.subplots(1, 2, figsize=(12, 5.5), gridspec_kw={"width_ratios": [1, 1.3]})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, name in enumerate(result.controllers):
        errors = np.abs(np.array([r.curvature_error for r in result.of(name)]))  # (goals, segments)
        for i in range(spec.n_segments):
            x = c + (i - (spec.n_segments - 1) / 2) * 0.18
            ax_k.scatter(np.full(len(errors), x), errors[:, i], s=14, color=colours[i % len(colours)],
                         label=f"segment {i} ({spec.segments[i].width * 1000:g} mm)" if c == 0 else None)
        ax_k.hlines(np.nanmean(errors), c - 0.4, c + 0.4, color="k", lw=1)
    ax_k.set_xticks(range(len(result.controllers)), result.controllers, rotation=20, ha="right")
    ax_k.set_ylabel("|reached - goal curvature| (1/m)")
    ax_k.set_title("curvature error (line: mean)")
    ax_k.legend(fontsize=8)
    for g, goal in enumerate(result.task.goals):
        runs = [r for r in result.runs if r.goal_index == g]
        if not runs or not np.all(np.isfinite(runs[0].kappa_goal)):
            continue
        line = arm.backbone(runs[0].kappa_goal, runs[0].phi_goal)
        ax_t.plot(line[:, 0] * 100, line[:, 2] * 100, color="0.8", lw=1, zorder=1)
        ax_t.scatter(runs[0].tip_goal[0] * 100, runs[0].tip_goal[2] * 100, marker="s", s=40, color="tab:orange",
                     zorder=3, label="expected tip (PCC, rest lengths)" if g == 0 else None)
        for c, name in enumerate(result.controllers):
            r = next(r for r in runs if r.controller == name)
            ax_t.scatter(r.tip[0] * 100, r.tip[2] * 100, s=18, color=colours[(c + 3) % len(colours)], zorder=4,
                         label=name if g == 0 else None)
    ax_t.set_xlabel("x (cm, arm frame)")
    ax_t.set_ylabel("z (cm, along the straight arm)")
    ax_t.set_aspect("equal")
    ax_t.invert_yaxis()  # the arm hangs down from its base
    ax_t.set_title("goal shapes, expected and reached tips")
    ax_t.legend(fontsize=8, loc="best")
    fig.suptitle(f"{result.task.name}: {spec.name} in {spec.medium.kind}")
    fig.tight_layout()
    out = save_figure(fig, path, dpi=120)
    plt.close(fig)
    return out


__all__ = ["CompareResult", "CompareTask", "DEFAULT_TASK", "RandomGoals", "RunResult", "RunSettings", "load_task",
           "plot_compare", "random_goals", "result_json", "run_compare", "run_controlled", "run_logged",
           "summary_table", "task_from_dict"]
