"""The experiment: calibrate on the nominal arm, make each cell's command once, then run the
seeded trials of every stroke cell and towing speed and the rigid arm on every cell."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from mjsoft.experiments.hydro.matching import StrokeCommand, stroke_command
from mjsoft.experiments.hydro.paper import paper_figures
from mjsoft.experiments.hydro.reading import Trial
from mjsoft.experiments.hydro.rigid import run_rigid_trial
from mjsoft.experiments.hydro.strokes import StrokeCalibration, calibrate, pressure_rating, run_trial
from mjsoft.experiments.hydro.task import STROKES, TOWING, HydroTask, current_direction, trial_seed
from mjsoft.experiments.hydro.trial_logs import TrialLog, TrialLogs
from mjsoft.experiments.log_budget import LogBudget, budget, measure_log_rate
from mjsoft.spec.arm import ArmSpec
from mjsoft.spec.variation import randomize


def _mean_std(values) -> tuple[float, float]:
    v = np.asarray(values, dtype=float)
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


@dataclass(frozen=True)
class StrokeCell:
    amplitude: float
    frequency: float
    trials: tuple[Trial, ...]
    command: StrokeCommand  # the one command every trial of the cell ran

    @property
    def reachable(self) -> bool:
        return self.command.reachable

    def stat(self, name: str) -> tuple[float, float]:
        return _mean_std([getattr(t, name) for t in self.trials])

    @property
    def paper(self) -> tuple[float | None, float | None]:
        return paper_figures(self.amplitude, self.frequency)


@dataclass(frozen=True)
class TowingCell:
    speed: float
    direction: tuple[float, float, float]  # world unit vector of the current
    trials: tuple[Trial, ...]
    command: StrokeCommand  # the same at every speed: matched (or not) in still water

    def stat(self, name: str) -> tuple[float, float]:
        return _mean_std([getattr(t, name) for t in self.trials])

    def drag(self) -> tuple[float, float]:
        """Time-mean zeroed force along the current (N): mean and std over trials."""
        c = np.array(self.direction)
        return _mean_std([float(np.array(t.mean_force) @ c) for t in self.trials])


@dataclass(frozen=True)
class RigidCell:
    amplitude: float
    frequency: float
    rigid: Trial


Commands = dict[tuple[float, float], StrokeCommand]


@dataclass
class HydroResult:
    task: HydroTask
    spec: ArmSpec
    calibration: StrokeCalibration
    strokes: list[StrokeCell] = field(default_factory=list)
    towing: list[TowingCell] = field(default_factory=list)
    rigid: list[RigidCell] = field(default_factory=list)
    # Every cell's command, keyed by (amplitude, frequency): made once, shared by strokes and towing.
    commands: Commands = field(default_factory=dict)


Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    pass


def trial_duration(task: HydroTask, frequency: float) -> float:
    """Simulated seconds one logged trial of stroke frequency `frequency` records (from the zeroing)."""
    st = task.strokes
    return st.approach_time + st.hold_time + st.cycles / frequency


def planned_logs(task: HydroTask, spec: ArmSpec | None = None, every: int = TrialLogs.every, *,
                 strokes: bool = True, towing: bool = True) -> LogBudget:
    """The logs a run of `task` writes: one per seeded trial (the nominal trials that match a
    command, and the rigid arm, are not logged), and about how many bytes (measured on the
    nominal arm: mjsoft.experiments.log_budget)."""
    st, tw = task.strokes, task.towing
    seconds = ([trial_duration(task, f) for f in st.frequencies for _ in st.amplitudes for _ in range(st.trials)]
               if strokes else [])
    seconds += [trial_duration(task, tw.frequency)] * (len(tw.speeds) * tw.trials) if towing else []
    if not seconds:
        return LogBudget(0, 0.0)
    rate = measure_log_rate(task.arm_spec(spec), every=every)
    return budget([(rate, t) for t in seconds])


def cell_command(task: HydroTask, spec: ArmSpec, calibration: StrokeCalibration, amplitude: float,
                 frequency: float, commands: Commands | None = None, progress: Progress = _quiet) -> StrokeCommand:
    """The command of a cell: from `commands` where it is there, else made (and kept there).
    A `commands` dict belongs to one task and arm: its keys do not say the profile or the arm."""
    key = (amplitude, frequency)
    if commands is not None and key in commands:
        return commands[key]
    wall = time.perf_counter()
    command = stroke_command(task.arm_spec(spec), calibration, task.strokes, amplitude, frequency)
    if command.mode == "matched":
        progress(f"matched {frequency:g} Hz, {amplitude * 1e3:g} mm on the nominal arm: {command.note} "
                 f"({time.perf_counter() - wall:.1f} s)")
    if commands is not None:
        commands[key] = command
    return command


def _opener(logs: TrialLogs | None, task: HydroTask, arm: ArmSpec, name: str, config: dict):
    if logs is None:
        return None
    config = {**config, "task": task.as_dict()}
    return lambda sim: TrialLog(sim, logs.directory / f"{name}.mcap", arm, config, task.seed, logs.every)


def run_strokes(task: HydroTask, spec: ArmSpec, calibration: StrokeCalibration, progress: Progress = _quiet,
                logs: TrialLogs | None = None, commands: Commands | None = None) -> list[StrokeCell]:
    """Every amplitude at every frequency, `strokes.trials` seeded trials each, all running the
    cell's command (taken from `commands` where it is there, else made and put there)."""
    spec = task.arm_spec(spec)
    st = task.strokes
    commands = {} if commands is None else commands
    cells = []
    total = len(st.amplitudes) * len(st.frequencies) * st.trials
    done = 0
    for f in st.frequencies:
        for a in st.amplitudes:
            command = cell_command(task, spec, calibration, a, f, commands, progress)
            trials = []
            for k in range(st.trials):
                arm = randomize(spec, trial_seed(task, STROKES, (a, f), k), task.variation)
                opener = _opener(logs, task, arm, f"stroke-f{f * 1e3:.0f}mHz-A{a * 1e3:.0f}mm-t{k}",
                                 {"experiment": "strokes", "amplitude_m": a, "frequency_hz": f, "trial": k,
                                  "amplitude_mode": command.mode, "command_scale": command.scale})
                trial = run_trial(arm, calibration, st, a, f, log_opener=opener, scale=command.scale)
                trials.append(trial)
                done += 1
                progress(f"[{done}/{total}] stroke {f:g} Hz, {a * 1e3:g} mm, trial {k + 1}: "
                         f"force {trial.force:.3f} N, torque {trial.torque:.4f} N m, "
                         f"amplitude {trial.amplitude * 1e3:.0f} mm ({trial.wall_time:.1f} s)")
            cells.append(StrokeCell(a, f, tuple(trials), command))
    return cells


def run_towing(task: HydroTask, spec: ArmSpec, calibration: StrokeCalibration, progress: Progress = _quiet,
               logs: TrialLogs | None = None, commands: Commands | None = None) -> list[TowingCell]:
    """The arm undulating in a uniform current (Galilean: towing it through still water), every
    speed with the one command of (towing.amplitude, towing.frequency) in still water: as 004
    programmed the same stroke at every towing speed."""
    spec = task.arm_spec(spec)
    tw = task.towing
    command = cell_command(task, spec, calibration, tw.amplitude, tw.frequency, commands, progress)
    direction = current_direction(task.strokes, tw)
    cells = []
    total = len(tw.speeds) * tw.trials
    done = 0
    for u in tw.speeds:
        trials = []
        for k in range(tw.trials):
            arm = randomize(spec, trial_seed(task, TOWING, (u,), k), task.variation)
            arm = arm.replace(medium=dataclasses.replace(arm.medium, current=tuple(u * direction)))
            opener = _opener(logs, task, arm, f"towing-{u * 1e3:.0f}mmps-t{k}",
                             {"experiment": "towing", "speed_m_s": u, "trial": k,
                              "amplitude_mode": command.mode, "command_scale": command.scale})
            trial = run_trial(arm, calibration, task.strokes, tw.amplitude, tw.frequency, current=u * direction,
                              log_opener=opener, scale=command.scale)
            trials.append(trial)
            done += 1
            drag = np.array(trial.mean_force) @ direction
            progress(f"[{done}/{total}] towing {u:g} m/s, trial {k + 1}: drag {drag:.3f} N, "
                     f"force {trial.force:.3f} N, torque {trial.torque:.4f} N m ({trial.wall_time:.1f} s)")
        cells.append(TowingCell(u, tuple(float(v) for v in direction), tuple(trials), command))
    return cells


def run_rigid(task: HydroTask, spec: ArmSpec, progress: Progress = _quiet) -> list[RigidCell]:
    """Every stroke cell with the rigid arm (prescribed motion: one trial, nothing to vary)."""
    spec = task.arm_spec(spec)
    st = task.strokes
    cells = []
    total = len(st.amplitudes) * len(st.frequencies)
    for f in st.frequencies:
        for a in st.amplitudes:
            trial = run_rigid_trial(task.rigid, spec, st, a, f)
            cells.append(RigidCell(a, f, trial))
            progress(f"[{len(cells)}/{total}] rigid arm {f:g} Hz, {a * 1e3:g} mm: force {trial.force:.3f} N, "
                     f"torque {trial.torque:.3f} N m ({trial.wall_time:.1f} s)")
    return cells


def run_experiment(task: HydroTask, spec: ArmSpec | None = None, *, strokes: bool = True, towing: bool = True,
                   rigid: bool = True, progress: Progress = _quiet, logs: TrialLogs | None = None) -> HydroResult:
    """Calibrate the stroke on the nominal arm (the task's, or `spec`, with the task's added-mass
    choice), then run the parts asked for; each cell's command is made once (matched on the
    nominal arm, or static, as the task says) and every trial of the cell runs it."""
    spec = task.arm_spec(spec)
    progress(f"calibrating the stroke of {spec.name} ({task.calibration_levels} pressures each side)")
    wall = time.perf_counter()
    calibration = calibrate(spec, task.strokes, task.calibration_levels)
    progress(f"reach at {pressure_rating(spec) / 1e3:g} kPa: {calibration.plus[-1] * 1e3:.1f} mm / "
             f"{calibration.minus[-1] * 1e3:.1f} mm either side ({time.perf_counter() - wall:.1f} s)")
    result = HydroResult(task, spec, calibration)
    if strokes:
        result.strokes = run_strokes(task, spec, calibration, progress, logs, result.commands)
    if towing:
        result.towing = run_towing(task, spec, calibration, progress, logs, result.commands)
    if rigid:
        result.rigid = run_rigid(task, spec, progress)
    return result
