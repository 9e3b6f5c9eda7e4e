"""The one controller interface: a goal and an observation in, a pressure per actuator out.

A controller is a `mjsoft.sim.rollout.Policy`, so `rollout(sim, controller, duration)` runs it
at its own rate (the valve board's period) with the loop's checks and recorder:

    controller = Quasistatic(spec, Goal(curvature=(1.0, 0.5, 0.0)), seed=3)
    rollout(sim, controller, 10.0, recorder=recorder)
    controller.status          # () when all is well, else one reason per line

and it works outside `rollout` just as well (a dm_control task, a notebook):

    controller.reset(sim)
    u = controller.act(sim.time, controller.observe(sim))   # (nu,) Pa, always within [0, rating]

Every controller is an outer law that gives each actuator a target pressure (`_targets`), the
pressure loop under it (mjsoft.control.valves: on-off valves or PI) that turns the target into
a command from the sensed pressure, and the safety layer (mjsoft.control.safety) that bounds the
command. Observations come from `observe`: the sensors of mjsoft.control.hardware, seeded with
`seed` at every reset, motion capture only for the controllers that use it (`uses_mocap`).
Bad inputs (non-finite or missing readings, goals out of reach, a missing calibration) never
reach the actuators: the controller holds a safe command and says why in `status`, and each
change of status is kept in `events` (and logged, mjsoft.control.log).

The planar segments of 001 have two actuators, one pressurized at a time (001 III-B): a segment's
signed "drive" (Pa; positive bends towards positive curvature) pressurizes the actuator on that
side and vents the other. A goal may control only some segments (`Goal.segments`, 001's
Experiment 2): the others are vented.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from mjsoft.control.goals import Goal, ResolvedGoal, resolve
from mjsoft.control.hardware import Hardware, Readings, Sensors
from mjsoft.control.safety import bound, safe_command
from mjsoft.control.valves import make_loop
from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Policy, command_bounds
from mjsoft.spec.arm import ArmSpec, validate


class Controller(Policy):
    """Base of every controller: subclasses give `_targets` (and `_start`, `_on_goal` as needed)."""

    name = "controller"
    uses_mocap = False
    # Whether the law reads a curvature (motion capture, or the arm's strain gauges), and what
    # that sensor is called in the status.
    reads_curvature = False
    curvature_sensor = "motion-capture"
    Params: type | None = None  # the law's parameters (a spec-style dataclass), if it has any

    def __init__(self, spec: ArmSpec, goal: Goal | None = None, *, hardware: Hardware = Hardware(),
                 loop: str = "on-off", loop_params: dict | None = None, params=None, seed=0):
        if not all(s.layout == "planar" for s in spec.segments):
            raise UsageError(f"{spec.name}: the controllers drive planar (two-actuator) segments; "
                             f"the spatial arm's are not built yet")
        self.spec, self.hardware, self.seed = spec, hardware, seed
        self.period = hardware.valve_period
        self.params = params if params is not None else (self.Params() if self.Params is not None else None)
        if self.params is not None:
            validate(self.params, "params")
        self.loop_kind, self.loop_params = loop, dict(loop_params or {})
        make_loop(loop, np.ones(1), hardware, self.loop_params)  # checks the loop and its parameters now
        self.quasistatic = tuple(QuasistaticModel.from_segment(s) for s in spec.segments)
        self.arm = PCCArm(tuple(s.length for s in spec.segments), tuple(s.dead_length for s in spec.segments),
                          False, tuple(m.max_curvature for m in self.quasistatic))
        self.reach = np.asarray(self.arm.max_curvature)
        # The actuator that bends each segment towards positive curvature (actuator 0 for the
        # reference arms' contracting actuators).
        self._positive = np.array([int(m.pressure(1e-3).actuator) for m in self.quasistatic])
        self.log = None  # a mjsoft.control.log.ControlLog, attached by whoever logs the run
        self.goal: ResolvedGoal | None = None
        self.status: tuple[str, ...] = ()
        self.events: list[tuple[float, tuple[str, ...]]] = []
        self.sensors: Sensors | None = None
        self._ready = False
        if goal is not None:
            self.set_goal(goal)

    # --- the Policy interface ----------------------------------------------------------------

    def set_goal(self, goal: Goal) -> ResolvedGoal:
        """Resolve `goal` (curvatures, or a tip through IK) and aim at it from the next decision on."""
        self.goal = resolve(goal, self.arm)
        if self._ready:
            self._on_goal()
            if self.log is not None:
                self.log.goal(self)
        return self.goal

    def reset(self, sim: ArmSim) -> None:
        if sim.spec.n_segments != self.spec.n_segments:
            raise UsageError(f"{self.name}: built for {self.spec.name} ({self.spec.n_segments} segments), "
                             f"given {sim.spec.name} ({sim.spec.n_segments})")
        self.ratings = command_bounds(sim).high
        index = np.array([[sim.actuator_index(i, k) for k in range(2)] for i in range(self.spec.n_segments)])
        segments = np.arange(self.spec.n_segments)
        self._on_positive = index[segments, self._positive]
        self._on_negative = index[segments, 1 - self._positive]
        self._segment_rating = self.ratings[self._on_positive]
        self.sensors = Sensors(sim, self.hardware, self.uses_mocap, self.seed, self._curvature_source())
        self.loop = make_loop(self.loop_kind, self.ratings, self.hardware, self.loop_params)
        self.loop.reset()
        self._last: np.ndarray | None = None
        self.status, self.events = (), []
        self._ready = True
        self._start()
        self._on_goal()
        if self.log is not None:
            self.log.start(self)

    def observe(self, sim: ArmSim) -> Readings:
        return self.sensors.read()

    def act(self, time: float, observation: Any) -> np.ndarray:
        """The command for this instant: (nu,) Pa, finite and within [0, rating] whatever the inputs."""
        if not self._ready:
            raise UsageError(f"{self.name}: call reset(sim) before act()")
        reasons = list(self.goal.reasons) if self.goal is not None else ["goal: none set, holding"]
        readings = self._checked(observation, reasons)
        last = self._last

        def fallback():
            return safe_command(self.ratings, held=None if readings is None else readings.held, last=last)

        target = None
        if readings is None:
            command = fallback()
        else:
            if self.goal is None or self.goal.kappa is None:
                target = np.full(self.ratings.shape, np.nan)  # no usable goal: the loop holds
            else:
                target = self._targets(readings, reasons)
            command = self.loop.command(readings.time, target, readings)
        command, more = bound(command, self.ratings, fallback)
        reasons += more
        self._last = command
        status = tuple(reasons)
        when = _number(time)
        if status != self.status:
            self.status = status
            self.events.append((when, status))
            if self.log is not None:
                self.log.event(when, status)
        if self.log is not None:
            self.log.decision(when, readings, target, command)
        return command

    def describe(self) -> dict:
        out = {"name": self.name, "period": self.period, "seed": str(self.seed), "uses_mocap": self.uses_mocap,
               "loop": {"kind": self.loop_kind, **self.loop_params}, "hardware": self.hardware.describe()}
        if self.params is not None:
            out["params"] = dataclasses.asdict(self.params)
        if self.goal is not None:
            out["goal"] = self.goal.goal.describe()
            out["goal_curvature"] = None if self.goal.kappa is None else self.goal.kappa.tolist()
        return out

    # --- for the laws --------------------------------------------------------------------------

    def _start(self) -> None:
        """Reset the law's own state (integrators); called by reset() before _on_goal()."""

    def _curvature_source(self):
        """A factory (sim, rng) -> curvature sensor other than motion capture (None: none)."""
        return None

    def _on_goal(self) -> None:
        """The goal changed (or the run starts): precompute what depends on it."""

    def _targets(self, readings: Readings, reasons: list[str]) -> np.ndarray:
        """Target pressure of every actuator (model order, Pa); NaN where the loop is to hold."""
        raise NotImplementedError

    def _split(self, drive: np.ndarray) -> np.ndarray:
        """Per-actuator targets from each segment's signed drive (Pa): that side pressurized, the other
        vented; a NaN drive holds both."""
        target = np.empty(self.ratings.shape)
        if not self.goal.active.all():
            drive = np.where(self.goal.active, drive, 0.0)  # segments the goal leaves alone: vented
        positive = drive >= 0
        target[self._on_positive] = np.where(positive, drive, 0.0)
        target[self._on_negative] = np.where(positive, 0.0, -drive)
        bad = ~np.isfinite(drive)
        if bad.any():
            target[self._on_positive[bad]] = target[self._on_negative[bad]] = np.nan
        return target

    def _checked(self, observation: Any, reasons: list[str]) -> Readings | None:
        """The observation with every field of the right shape (NaN where a value is unusable), or
        None when it is not an observation at all."""
        if not isinstance(observation, Readings):
            reasons.append(f"observation: not Readings ({type(observation).__name__}), holding")
            return None
        nu, nseg = self.ratings.shape[0], self.spec.n_segments
        pressure = _vector(observation.pressure, nu)
        held = _vector(observation.held, nu)
        finite = np.isfinite(pressure)
        if not finite.all():
            reasons.append(f"observation: pressure sensors {np.flatnonzero(~finite).tolist()} not finite, "
                           f"holding those actuators")
        curvature, when = observation.curvature, observation.curvature_time
        if self.reads_curvature:
            if curvature is None:
                reasons.append(f"observation: no {self.curvature_sensor} frame yet")
            else:
                curvature = _vector(curvature, nseg)
                finite = np.isfinite(curvature)
                if not finite.all():
                    reasons.append(f"observation: {self.curvature_sensor} curvature of segments "
                                   f"{np.flatnonzero(~finite).tolist()} not finite, holding their drive")
                when = _number(when)
        time = observation.time
        if type(time) is not float:
            time = _number(time)
        if (pressure is observation.pressure and held is observation.held and curvature is observation.curvature
                and when is observation.curvature_time and time is observation.time):
            return observation  # already what a law needs (the sensors' own readings)
        return Readings(time=time, pressure=pressure, held=held, curvature=curvature, curvature_time=when,
                        gauges=observation.gauges)


def _number(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def _vector(values, n: int) -> np.ndarray:
    """`values` as n floats; all NaN if it is not n numbers."""
    if type(values) is np.ndarray and values.shape == (n,) and values.dtype == float:
        return values
    try:
        v = np.array(values, dtype=float)
    except (TypeError, ValueError):
        return np.full(n, np.nan)
    return v if v.shape == (n,) else np.full(n, np.nan)


__all__ = ["Controller"]
