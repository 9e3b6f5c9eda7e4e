"""The command of one stroke cell: the static calibration as is, or scaled until the nominal arm's
achieved stroke is the cell's amplitude A (the arm's first bending mode lies in the stroke band,
so the static command misses A badly)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from mjsoft.experiments.hydro.reading import Trial
from mjsoft.experiments.hydro.strokes import StrokeCalibration, run_trial
from mjsoft.experiments.hydro.task import StrokeTask
from mjsoft.spec.arm import ArmSpec


@dataclass(frozen=True)
class StrokeCommand:
    """The pressure command of one (A, f) stroke: the static pressure for `scale` x the target offset.

    `tried` lists every (scale, nominal arm's achieved amplitude) the matching ran, in order;
    `nominal_amplitude` is the one at `scale` (None where nothing was run: static mode).
    """

    amplitude: float
    frequency: float
    mode: str  # "matched" or "static"
    scale: float
    reachable: bool  # matched: A reached within the rating; static: A/2 within the static reach
    converged: bool  # matched: within the tolerance (static: True, nothing to match)
    nominal_amplitude: float | None = None
    tried: tuple[tuple[float, float], ...] = ()
    nominal_trial: Trial | None = field(default=None, compare=False, repr=False)  # the nominal trial at `scale`

    @property
    def flag(self) -> str:
        """What the table says beside the cell, "" when there is nothing to say."""
        if not self.reachable:
            return ("beyond reach: largest reachable, command peak at the rating" if self.mode == "matched"
                    else "beyond the static reach: driven at the rating")
        if not self.converged:
            return f"not matched within {len(self.tried)} trials"
        return ""

    @property
    def note(self) -> str:
        """The matching as the progress line says it."""
        if self.mode == "static":
            return "static command (scale 1)"
        steps = ", ".join(f"{s:.3f} -> {a * 1e3:.1f} mm" for s, a in self.tried)
        return f"scale {steps}" + (f" ({self.flag})" if self.flag else "")


@dataclass(frozen=True)
class ScaleMatch:
    scale: float
    achieved: float
    reachable: bool
    converged: bool
    tried: tuple[tuple[float, float], ...]


def match_scale(achieved: Callable[[float], float], target: float, top: float, tolerance: float,
                iterations: int) -> ScaleMatch:
    """The scale s in (0, top] at which achieved(s) = target within `tolerance` (relative).

    achieved(s) grows with s and is nearly proportional to it (the static inverse has taken out
    the arm's stiffening; what is left is the drag's): start at s = 1 (the static command), take
    one proportional step, then secant steps, never past `top` (the command's peak at the
    pressure rating). Short at `top`: beyond reach, `top` returned. At most `iterations` calls.
    """
    tried: list[tuple[float, float]] = []

    def run(scale: float) -> float:
        value = float(achieved(scale))
        tried.append((scale, value))
        return value

    def within(value: float) -> bool:
        return abs(value - target) <= tolerance * target

    scale = min(1.0, top)
    value = run(scale)
    while not within(value) and len(tried) < iterations:
        if scale >= top and value < target:
            break  # the rating caps the command: beyond reach
        step = None
        if len(tried) >= 2:
            (s0, a0), (s1, a1) = tried[-2], tried[-1]
            if (a1 - a0) * (s1 - s0) > 0:
                step = s1 + (target - a1) * (s1 - s0) / (a1 - a0)
        if step is None or step <= 0:
            step = scale * target / value if value > 0 else 2 * scale
        scale = min(step, top)
        value = run(scale)
    best = min(tried, key=lambda t: abs(t[1] - target))
    if within(best[1]):
        return ScaleMatch(best[0], best[1], True, True, tuple(tried))
    at_top = [t for t in tried if t[0] >= top]
    if at_top and at_top[-1][1] < target:
        return ScaleMatch(top, at_top[-1][1], False, False, tuple(tried))
    return ScaleMatch(best[0], best[1], True, False, tuple(tried))


def stroke_command(spec: ArmSpec, calibration: StrokeCalibration, strokes: StrokeTask, amplitude: float,
                   frequency: float) -> StrokeCommand:
    """The command of one cell, as `strokes.amplitude_mode` says, for the nominal arm `spec`
    (matched: nominal trials in still water, read as the table reads the trials)."""
    top = calibration.reach / (amplitude / 2)  # the scale at which the command's peak is the rating
    if strokes.amplitude_mode == "static":
        return StrokeCommand(amplitude, frequency, "static", 1.0, reachable=top >= 1.0, converged=True)

    trials: dict[float, Trial] = {}

    def achieved(scale: float) -> float:
        trials[scale] = run_trial(spec, calibration, strokes, amplitude, frequency, scale=scale)
        return trials[scale].amplitude

    m = match_scale(achieved, amplitude, top, strokes.match_tolerance, strokes.match_iterations)
    return StrokeCommand(amplitude, frequency, "matched", m.scale, m.reachable, m.converged, m.achieved, m.tried,
                         trials[m.scale])
