"""The soft arm's stroke: the chambers that bend it in the stroke plane, the static calibration of
tip offset against pressure, and one trial (rest, approach, hold, stroke cycles), each run
through the one rollout loop as a precomputed command table."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import mujoco
import numpy as np

from mjsoft.experiments.hydro.reading import PeakReading, Trial, static_wrench
from mjsoft.experiments.hydro.task import StrokeTask
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import CommandTable, rollout
from mjsoft.sim.wrench import Wrench
from mjsoft.spec.arm import ArmSpec, SegmentSpec, SpecError, pointing_quat

if TYPE_CHECKING:
    from mjsoft.experiments.hydro.trial_logs import TrialLog

# --- chamber combinations that bend the arm in the stroke plane ------------------------------


def bending_weights(seg: SegmentSpec, angle: float) -> np.ndarray:
    """Relative actuator pressures (the largest 1) that bend a segment towards `angle` (arm frame).

    An extending chamber bends the segment away from itself, a contracting one towards itself;
    the wanted direction lies between two neighbouring actuators' directions (or on one), and
    their pressures are chosen so that the sideways moments cancel.
    """
    angles = np.array(seg.actuator_angles())
    sign = -1.0 if seg.actuator.kind == "extending" else 1.0
    dirs = sign * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    want = np.array([math.cos(angle), math.sin(angle)])
    best, best_gain = None, 0.0
    n = len(dirs)
    for i in range(n):
        if dirs[i] @ want > 1 - 1e-9:
            w = np.zeros(n)
            w[i] = 1.0
            return w
        for j in range(i + 1, n):
            mat = np.stack([dirs[i], dirs[j]], axis=1)
            if abs(np.linalg.det(mat)) < 1e-9:
                continue
            a, b = np.linalg.solve(mat, want)
            if a < -1e-12 or b < -1e-12:
                continue
            w = np.zeros(n)
            w[i], w[j] = max(a, 0.0), max(b, 0.0)
            gain = 1.0 / w.max()  # bending per unit of the highest pressure
            if gain > best_gain:
                best, best_gain = w * gain, gain
    if best is None:
        raise SpecError(f"strokes.direction: no actuators of this {seg.layout} segment bend it at "
                        f"{math.degrees(angle):.0f} degrees in the arm frame")
    return best


@dataclass(frozen=True)
class StrokePlane:
    """Pressure vectors (model actuator order, per unit pressure) that move the tip along +d or -d."""

    direction: np.ndarray  # world unit vector of the stroke
    plus: np.ndarray
    minus: np.ndarray

    def pressures(self, p):
        """Signed stroke pressure p (Pa; a number or an array of them): > 0 moves the tip towards
        +direction. Returns (nu,) pressures, or (..., nu) for an array."""
        if np.ndim(p) == 0:
            return self.plus * p if p >= 0 else self.minus * -p
        p = np.asarray(p, dtype=float)[..., None]
        return np.where(p >= 0, self.plus * p, self.minus * -p)


def stroke_plane(spec: ArmSpec, strokes: StrokeTask) -> StrokePlane:
    direction = strokes.unit_vector
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.array(pointing_quat(spec.base.pointing)))
    local = rot.reshape(3, 3).T @ direction  # the stroke direction in the arm frame
    angle = math.atan2(local[1], local[0])
    plus, minus = [], []
    for i, seg in enumerate(spec.segments):
        a = angle + (math.pi if strokes.shape == "S" and i % 2 == 1 else 0.0)
        plus.append(bending_weights(seg, a))
        minus.append(bending_weights(seg, a + math.pi))
    return StrokePlane(direction, np.concatenate(plus), np.concatenate(minus))


def pressure_rating(spec: ArmSpec) -> float:
    return min(seg.actuator.pressure_rating for seg in spec.segments)


# --- calibration: tip offset against pressure ---------------------------------------------


@dataclass(frozen=True)
class StrokeCalibration:
    """Static tip offset (m, along the stroke direction, from rest) against stroke pressure (Pa)."""

    pressures: np.ndarray  # 0 .. rating, increasing
    plus: np.ndarray  # offset towards +direction at each pressure, increasing
    minus: np.ndarray  # offset towards -direction (positive numbers), increasing

    @property
    def reach(self) -> float:
        """Largest offset reachable on both sides within the rating."""
        return float(min(self.plus[-1], self.minus[-1]))

    def pressure_for(self, offset):
        """Signed stroke pressure that holds the tip at a signed offset (clipped to the rating);
        a number, or an array for an array of offsets (element by element the same bits)."""
        if np.ndim(offset) == 0:
            if offset >= 0:
                return float(np.interp(offset, self.plus, self.pressures))
            return -float(np.interp(-offset, self.minus, self.pressures))
        offset = np.asarray(offset, dtype=float)
        return np.where(offset >= 0, np.interp(offset, self.plus, self.pressures),
                        -np.interp(-offset, self.minus, self.pressures))


def _half_cosine(x: float) -> float:
    """0 -> 1 smoothly as x goes 0 -> 1 (zero slope at both ends)."""
    x = min(max(x, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * x)


def calibrate(spec: ArmSpec, strokes: StrokeTask, levels: int = 9, ramp: float = 3.0, hold: float = 3.0,
              average: float = 2.0) -> StrokeCalibration:
    """Measure the static tip offset at `levels` stroke pressures from 0 to the rating, each side.

    Pressure goes up level by level with a slow half-cosine ramp, a hold, and the offset averaged
    over the last `average` s of the hold (the arm's first bending mode is lightly damped; the
    average removes what is left of its ringing).
    """
    plane = stroke_plane(spec, strokes)
    rating = pressure_rating(spec)
    pressures = np.linspace(0.0, rating, levels)
    sides = []
    for sign in (1.0, -1.0):
        sim = ArmSim(spec)
        sim.reset(settle=True)
        rest = sim.tip_pose()[0]
        dt = sim.model.opt.timestep
        n_ramp, n_hold, n_avg = int(round(ramp / dt)), int(round(hold / dt)), int(round(average / dt))
        per_level = n_ramp + n_hold
        # The command held over each step: up level by level, as a table for the rollout.
        levels_p = [lo + (hi - lo) * _half_cosine((k + 1) / n_ramp)
                    for lo, hi in zip(pressures[:-1], pressures[1:]) for k in range(per_level)]
        commands = plane.pressures(sign * np.array(levels_p))
        # The offset after each of the last n_avg steps of every level.
        after = [i * per_level + k + 1 for i in range(levels - 1) for k in range(per_level - n_avg, per_level)]
        offsets = np.empty(len(after))

        def read(j: int) -> None:
            offsets[j] = sign * float(plane.direction @ (sim.tip_pose()[0] - rest))

        rollout(sim, CommandTable(commands, range(sim.n_actuators), sim.n_actuators, dt), steps=len(commands),
                sample_at=after, on_sample=read)
        means = [0.0] + [float(np.mean(offsets[i * n_avg:(i + 1) * n_avg])) for i in range(levels - 1)]
        means = np.array(means)
        if not np.all(np.diff(means) > 0):
            raise SpecError(f"{spec.name}: tip offset does not grow with stroke pressure "
                            f"({', '.join(f'{v * 1e3:.1f}' for v in means)} mm); cannot calibrate the stroke")
        sides.append(means)
    return StrokeCalibration(pressures, sides[0], sides[1])


# --- one trial -------------------------------------------------------------------------------


def target_offset(t: float, amplitude: float, frequency: float, profile: str) -> float:
    """Target tip offset at time t after the stroke start; the tip starts at -A/2."""
    half = amplitude / 2
    if profile == "cosine":
        return -half * math.cos(2 * math.pi * frequency * t)
    return half if (t * frequency) % 1.0 < 0.5 else -half


@dataclass(frozen=True)
class StrokeSchedule:
    """The target tip offset over every step of a trial: approach from rest to -A/2 (half
    cosine), hold there, then the stroke cycles; `read_from` is the first step of the cycles."""

    offsets: np.ndarray  # (steps,) the offset whose static pressure is held over each step
    read_from: int


def stroke_schedule(strokes: StrokeTask, amplitude: float, frequency: float, dt: float) -> StrokeSchedule:
    start = -amplitude / 2
    n_approach = int(round(strokes.approach_time / dt))
    n_hold = int(round(strokes.hold_time / dt))
    n = int(round(strokes.cycles / frequency / dt))
    # Each step's target is that of the instant it ends at: the command leads the state by one step.
    offsets = ([start * _half_cosine((k + 1) / n_approach) for k in range(n_approach)] + [start] * n_hold
               + [target_offset((k + 1) * dt, amplitude, frequency, strokes.profile) for k in range(n)])
    return StrokeSchedule(np.array(offsets), n_approach + n_hold)


def run_trial(spec: ArmSpec, calibration: StrokeCalibration, strokes: StrokeTask, amplitude: float,
              frequency: float, current: np.ndarray | None = None,
              log_opener: Callable[[ArmSim], "TrialLog"] | None = None, scale: float = 1.0) -> Trial:
    """Rest (transducer zeroed), approach the start point, hold, then `strokes.cycles` stroke cycles.

    The command at every step is the static pressure for `scale` times the target offset (scale 1:
    the static calibration as is; a StrokeCommand's scale: the matched stroke), approach and hold
    included, so the command is one smooth signal.
    `current` (m/s, world) is switched on after zeroing, before the approach: towing.
    `log_opener(sim)` opens the trial's log (a TrialLog), recorded from the zeroing on.
    """
    wall = time.perf_counter()
    plane = stroke_plane(spec, strokes)
    sim = ArmSim(spec)
    m, d = sim.model, sim.data
    m.opt.wind[:] = 0.0
    sim.reset(settle=True)
    zero = sim.base_wrench()
    rest = sim.tip_pose()[0]
    if current is not None:
        m.opt.wind[:] = current
    plan = stroke_schedule(strokes, amplitude, frequency, m.opt.timestep)
    commands = plane.pressures(calibration.pressure_for(scale * plan.offsets))
    mount = np.array(spec.base.position)
    reading = PeakReading(zero)
    offsets = np.empty(len(plan.offsets) - plan.read_from)
    peak = [0.0]

    def read(j: int) -> None:  # after each step of the stroke cycles
        still, lift = static_wrench(m, d, mount), sim.inflation_buoyancy()  # both in the base wrench
        reading.add(sim.base_wrench(), Wrench(still.force + lift.force, still.torque + lift.torque))
        offsets[j] = plane.direction @ (sim.tip_pose()[0] - rest)
        peak[0] = max(peak[0], float(np.max(d.act)))

    log = log_opener(sim) if log_opener is not None else None
    try:
        rollout(sim, CommandTable(commands, range(sim.n_actuators), sim.n_actuators, m.opt.timestep),
                steps=len(commands), recorder=log.recorder if log is not None else None,
                sample_at=range(plan.read_from + 1, len(commands) + 1), on_sample=read)
    except BaseException:
        if log is not None:
            log.abandon()
        raise
    trial = reading.trial(float(np.ptp(offsets)), peak[0])
    if log is not None:
        log.close(trial)
    return dataclasses.replace(trial, wall_time=time.perf_counter() - wall)
