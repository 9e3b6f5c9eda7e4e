"""Tip tracking with a learned inverse model (003's task-pressure LSTM) as the controller.

    tracker = InverseTracker(spec, model, TipPath(points, interval, start=1.0))
    rollout(sim, tracker, tracker.duration)

The inverse model maps the 10 tip positions of a path, ending one reading ahead, to the command
that takes the arm there (mjsoft.learning.kinematics: "inverse"). The tracker feeds it the
reference path exactly as the model's training trajectories were driven
(mjsoft.experiments.trajectories): the first point's command held for `start` seconds (the
arm settles there), then one command per reference point, held for the model's interval.

Feedback (`feedback="tip"`): the motion capture of mjsoft.control.hardware with a marker on the
tip (120 Hz, 30 ms latency, 0.15 mm noise: what the lab's OptiTrack gives, never the simulator's
own state). At each decision the newest delivered frame is compared with the reference at its
capture time and a fraction `gain` of the error is added to an offset of the path the inverse
model reads (an integral action in task space: the model's own error, which varies slowly
along the workspace, is taken out; `limit` bounds the offset). Without feedback the tracker
is open loop, as 003's.

A static goal (`Goal(tip=...)`, arm frame) is a path of one point: `mjsoft compare` can run
it on tip goals like the other controllers (registered as "lstm-inverse").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjsoft.control.goals import Goal, ResolvedGoal, resolve
from mjsoft.control.hardware import Hardware, Readings, Sensors
from mjsoft.control.safety import bound, safe_command
from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.sim.rollout import Policy, command_bounds
from mjsoft.spec.arm import ArmSpec

FEEDBACK = ("none", "tip")


@dataclass(frozen=True)
class TipPath:
    """Reference tip positions (n, 3) (m, arm frame), point k due at start + k * interval; before
    the first point's time the first holds, after the last the last."""

    points: np.ndarray
    interval: float
    start: float = 1.0

    def __post_init__(self):
        p = np.asarray(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0 or not np.all(np.isfinite(p)):
            raise UsageError(f"path: finite tip positions of shape (n, 3), got shape {p.shape}")
        if not (self.interval > 0 and self.start >= 0):
            raise UsageError(f"path: interval > 0 and start >= 0, got {self.interval!r}, {self.start!r}")
        object.__setattr__(self, "points", p)

    @property
    def duration(self) -> float:
        """From time 0 to the last point's time."""
        return self.start + (len(self.points) - 1) * self.interval

    def at(self, time) -> np.ndarray:
        """The reference at `time` (s from the run's start), linear between points."""
        s = np.clip((np.asarray(time, dtype=float) - self.start) / self.interval, 0, len(self.points) - 1)
        i = np.minimum(np.floor(s).astype(int), len(self.points) - 2) if len(self.points) > 1 else np.zeros_like(s,
                                                                                                                 int)
        if len(self.points) == 1:
            return np.broadcast_to(self.points[0], np.shape(s) + (3,)).copy()
        f = (s - i)[..., None]
        return self.points[i] * (1 - f) + self.points[i + 1] * f

    def window(self, k: int, lookback: int, lead: int) -> np.ndarray:
        """The `lookback` points ending at point k + lead (indices clamped into the path)."""
        index = np.clip(np.arange(k + lead - lookback + 1, k + lead + 1), 0, len(self.points) - 1)
        return self.points[index]


class InverseTracker(Policy):
    """The inverse model as a controller (module docstring). `model` has `predict(window)`
    (lookback, 3) m -> (3,) Pa, `lookback`, `lead`, `interval` (s) and `arm` (the arm's name)."""

    name = "lstm-inverse"

    def __init__(self, spec: ArmSpec, model, path: TipPath | None = None, goal: Goal | None = None, *,
                 feedback: str = "none", gain: float = 0.5, limit: float = 0.02, hardware: Hardware = Hardware(),
                 seed=0, start: float = 1.0):
        if feedback not in FEEDBACK:
            raise UsageError(f"feedback: one of {', '.join(FEEDBACK)}, got {feedback!r}")
        if not (0 < gain <= 1) or not limit >= 0:
            raise UsageError(f"gain: in (0, 1] and limit >= 0 m, got {gain!r}, {limit!r}")
        if model.arm != spec.name:
            raise UsageError(f"{self.name}: the model was trained on {model.arm}, not {spec.name}")
        if spec.n_segments != 1 or spec.segments[0].n_actuators != 3:
            raise UsageError(f"{self.name}: drives one segment of three muscles; {spec.name} is not one")
        self.spec, self.model, self.hardware, self.seed = spec, model, hardware, seed
        self.feedback, self.gain, self.limit, self.start = feedback, float(gain), float(limit), float(start)
        self.interval = float(model.interval)
        # Decide on the model's grid; observe every step so the motion capture runs at its rate.
        self.period = 0.0
        self.arm = PCCArm.from_spec(spec, bounded=False)
        self.path: TipPath | None = None
        self.goal: ResolvedGoal | None = None
        self.status: tuple[str, ...] = ()
        self.events: list[tuple[float, tuple[str, ...]]] = []
        self.log = None
        self.sensors: Sensors | None = None
        self.correction = np.zeros(3)
        self._ready = False
        if path is not None:
            self.set_path(path)
        elif goal is not None:
            self.set_goal(goal)

    def set_path(self, path: TipPath) -> None:
        if abs(path.interval - self.interval) > 1e-12:
            raise UsageError(f"path.interval: the model reads points {self.interval:g} s apart, got {path.interval:g}")
        self.path = path
        end = path.points[-1]
        self.goal = resolve(Goal(tip=tuple(float(v) for v in end), label="path end"), self.arm)

    def set_goal(self, goal: Goal) -> ResolvedGoal:
        """A static tip goal (arm frame): a path of one point."""
        if goal.tip is None:
            raise UsageError(f"{self.name}: tracks tip goals (Goal(tip=...)), not curvatures")
        self.path = TipPath(np.array([goal.tip], dtype=float), self.interval, self.start)
        self.goal = resolve(goal, self.arm)
        return self.goal

    @property
    def duration(self) -> float:
        return self.path.duration

    def reset(self, sim) -> None:
        if self.path is None:
            raise UsageError(f"{self.name}: no path or goal set")
        self.ratings = command_bounds(sim).high
        self.sensors = Sensors(sim, self.hardware, False, self.seed, tip=self.feedback == "tip")
        self._t0 = sim.time
        self._step = sim.model.opt.timestep
        self._decision = -2  # none yet: the first act decides k = -1 (or later)
        self._command = np.zeros(self.ratings.shape)
        self._frame: float | None = None
        self.correction = np.zeros(3)
        self.status, self.events = (), []
        self._ready = True
        if self.log is not None:
            self.log.start(self)

    def observe(self, sim) -> Readings:
        return self.sensors.read()

    def act(self, time: float, observation) -> np.ndarray:
        if not self._ready:
            raise UsageError(f"{self.name}: call reset(sim) before act()")
        t = time - self._t0
        # Decision k at start + k interval (and k = -1 at the start: the first point's command).
        k = int(np.floor((t - self.path.start) / self.interval + 1e-9))
        k = max(k, -1)
        if k == self._decision:
            return self._command
        self._decision = k
        reasons: list[str] = []
        if self.feedback == "tip":
            self._update(observation, reasons)
        # k = -1 (before the first point's time): every point of the window is the first, the
        # command that holds the arm there.
        window = self.path.window(k, self.model.lookback, self.model.lead) + self.correction
        try:
            command = np.asarray(self.model.predict(window), dtype=float)
        except Exception as exc:  # noqa: BLE001 - a failing model must not take the arm with it
            command = np.full(self.ratings.shape, np.nan)
            reasons.append(f"model: {type(exc).__name__}: {exc}; holding")
        last = self._command

        def fallback():
            return safe_command(self.ratings, held=getattr(observation, "held", None), last=last)

        command, more = bound(command, self.ratings, fallback)
        reasons += more
        self._command = command
        status = tuple(reasons)
        if status != self.status:
            self.status = status
            self.events.append((float(time), status))
            if self.log is not None:
                self.log.event(float(time), status)
        if self.log is not None:
            self.log.decision(float(time), observation if isinstance(observation, Readings) else None, None, command)
        return command

    def _update(self, observation, reasons: list[str]) -> None:
        tip = getattr(observation, "tip", None)
        when = getattr(observation, "curvature_time", None)
        if tip is None or when is None:
            reasons.append("observation: no motion-capture frame yet")
            return
        tip = np.asarray(tip, dtype=float)
        if tip.shape != (3,) or not np.all(np.isfinite(tip)):
            reasons.append("observation: motion-capture tip not finite, offset held")
            return
        if when == self._frame:
            return  # no new frame since the last decision
        self._frame = when
        error = self.path.at(when - self._t0) - tip
        self.correction = np.clip(self.correction + self.gain * error, -self.limit, self.limit)

    def describe(self) -> dict:
        return {"name": self.name, "interval": self.interval, "start": self.start, "feedback": self.feedback,
                "gain": self.gain, "limit": self.limit, "seed": str(self.seed),
                "model": str(getattr(self.model, "path", "")), "hardware": self.hardware.describe(),
                "path_points": None if self.path is None else len(self.path.points)}


__all__ = ["FEEDBACK", "InverseTracker", "TipPath"]
