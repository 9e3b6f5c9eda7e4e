"""The one rollout loop: a simulation, a policy, a duration, an optional recorder, the checks.

Every run that advances an arm in time goes through `rollout`: sweeps, hydrodynamic strokes,
the demo, the controllers and the tasks. So stepping, stability checks, recording and the
bounds on commands work the same everywhere, and a log of any of them replays the same way.

A policy maps (time, observation) to a pressure command per actuator, at its own rate:

    class MyPolicy(Policy):
        period = 0.02                       # s between decisions; commands hold in between
        def observe(self, sim):             # what the hardware would read (default: Observation.of(sim))
            ...
        def act(self, time, observation):   # -> (nu,) gauge pressures in Pa, within [0, rating]
            ...

or any callable `f(time, observation) -> pressures`, which `as_policy` wraps to decide every
step on noiseless readings. Per step k (time k dt) the loop does, in this order:

    record the state reached (with the command that drove it)   -> what re-simulation replays
    every `check_every` s: the stability check (SimulationUnstable names the interval)
    at a control instant: observation, then the policy's command (checked against the actuators' ranges)
    at a requested sample step: `on_sample(j)` sees the state and the command about to act
    mj_step (not after the last instant: a rollout of n steps visits n + 1 states)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

import mujoco
import numpy as np

from mjsoft.errors import MjsoftError
from mjsoft.sim.arm_sim import ArmSim

CHECK_INTERVAL = 0.25  # s of simulated time between stability checks


class PolicyError(MjsoftError, RuntimeError):
    """A policy returned a command of the wrong shape, non-finite, or outside the actuators' range
    (an arm's: [0, rating] Pa)."""


class Simulation(Protocol):
    """What the loop asks of a simulation: ArmSim, or any MuJoCo model with the same few members
    (the rigid comparison arm of mjsoft.experiments.hydro.rigid)."""

    model: mujoco.MjModel
    data: mujoco.MjData

    @property
    def time(self) -> float: ...

    def check_stable(self, since: float | None = None) -> None: ...


@dataclass(frozen=True)
class Observation:
    """Noiseless readings of the arm at one instant (SI): what `Policy.observe` returns by default.

    Controllers that stand for real hardware observe through their own sensor models (noise,
    capture rate, latency) instead; see mjsoft.control.
    """

    time: float
    pressure: np.ndarray  # actual actuator pressures (Pa), model actuator order
    curvature: np.ndarray  # per segment (1/m; signed on planar segments)
    bending_plane: np.ndarray  # per segment (rad)
    arc_length: np.ndarray  # per segment (m)
    tip_position: np.ndarray  # (3,) world frame (m)

    @classmethod
    def of(cls, sim: ArmSim) -> "Observation":
        shapes = sim.segment_shapes()
        return cls(time=sim.time, pressure=sim.pressures(), curvature=shapes.curvature,
                   bending_plane=shapes.bending_plane, arc_length=shapes.arc_length,
                   tip_position=sim.tip_pose()[0])


class Policy:
    """Base of every policy and controller: override `act`, and `observe`, `reset`, `period` as needed."""

    period: float = 0.0  # s between decisions; 0: every step
    name: str = "policy"
    # True where reset() has checked every command the policy can give (an open-loop table):
    # the loop then skips the check per decision.
    prechecked: bool = False

    def reset(self, sim: Simulation) -> None:
        """Called once before the first step of a rollout."""

    def observe(self, sim: Simulation) -> Any:
        return Observation.of(sim)

    def act(self, time: float, observation: Any) -> np.ndarray:
        raise NotImplementedError

    def describe(self) -> dict:
        """The policy's name and parameters, for logs (JSON-serializable)."""
        return {"name": self.name, "period": self.period}


class _CallablePolicy(Policy):
    def __init__(self, fn: Callable[[float, Any], Any]):
        self.fn = fn
        self.name = getattr(fn, "__name__", "callable")

    def act(self, time, observation):
        return self.fn(time, observation)


class CommandTable(Policy):
    """Open loop: row k of `commands` is held over the k-th step of the rollout, the one from
    time t0 + k dt, t0 the time the rollout starts at (a precomputed schedule). Past the last
    row, the last row holds.

    `actuators` are the model indices the columns drive; the others stay at zero.
    """

    name = "command-table"

    def __init__(self, commands: np.ndarray, actuators, nu: int, timestep: float):
        self.commands = np.asarray(commands, dtype=float)
        self.actuators = list(actuators)
        self.timestep = float(timestep)
        self._full = np.zeros((len(self.commands), nu))
        self._full[:, self.actuators] = self.commands
        self._rows = list(self._full)  # indexing a list of rows is ~5x cheaper than a 2-D array
        self._n, self._per_step = len(self._rows), 1.0 / self.timestep
        self._start = 0.0

    prechecked = True

    def reset(self, sim: Simulation) -> None:
        check_command(self._full, command_bounds(sim), self, sim.time)
        self._start = sim.time

    def observe(self, sim):
        return None  # open loop: nothing to read

    def act(self, time, observation):
        k = int((time - self._start) * self._per_step + 0.5)
        return self._rows[k] if k < self._n else self._rows[-1]

    def describe(self) -> dict:
        return {"name": self.name, "actuators": self.actuators, "steps": len(self.commands)}


class Hold(Policy):
    """Open loop: one command (Pa per actuator, model order) held for the whole run."""

    name = "hold"
    prechecked = True

    def __init__(self, command):
        self.command = np.array(command, dtype=float)

    def reset(self, sim: Simulation) -> None:
        check_command(self.command, command_bounds(sim), self, sim.time)

    def observe(self, sim):
        return None

    def act(self, time, observation):
        return self.command

    def describe(self) -> dict:
        return {"name": self.name, "command": self.command.tolist()}


def as_policy(policy: Policy | Callable[[float, Any], Any]) -> Policy:
    return policy if isinstance(policy, Policy) else _CallablePolicy(policy)


class Recording(Protocol):
    """What the loop asks of a recorder (mjsoft.logs.Recorder): one call per step."""

    def record(self, force: bool = False) -> None: ...


@dataclass(frozen=True)
class RolloutResult:
    steps: int  # mj_step calls
    decisions: int  # policy.act calls
    time: float  # simulated time at the end (s)


@dataclass(frozen=True)
class CommandBounds:
    """The range every actuator's command must lie in (model order), and its unit for messages."""

    low: np.ndarray
    high: np.ndarray
    unit: str = ""


def command_bounds(sim: Simulation) -> CommandBounds:
    """The model's control ranges: [0, rating] Pa on an arm (the builder limits every pressure
    actuator to its rating), (-inf, inf) on an actuator without a range."""
    m = sim.model
    limited = m.actuator_ctrllimited.astype(bool)
    low = np.where(limited, m.actuator_ctrlrange[:, 0], -np.inf)
    high = np.where(limited, m.actuator_ctrlrange[:, 1], np.inf)
    return CommandBounds(low, high, " Pa" if isinstance(sim, ArmSim) else "")


def check_command(command, bounds: CommandBounds, policy: Policy, time: float) -> np.ndarray:
    """The command (or a table of them, (..., nu)) as floats, or PolicyError naming the policy,
    the time and what is wrong."""
    u = np.asarray(command, dtype=float)
    low, high = bounds.low, bounds.high
    if u.shape[-1:] != high.shape:
        raise PolicyError(f"{policy.name} at t = {time:.3f} s: command of shape {u.shape}, the model has "
                          f"{high.shape[0]} actuators")
    ok = (u >= low) & (u <= high) & np.isfinite(u)  # a NaN fails every comparison
    if not ok.all():
        bad = np.argwhere(~ok)[0]
        i = bad[-1]
        raise PolicyError(f"{policy.name} at t = {time:.3f} s: actuator {i} commanded "
                          f"{float(u[tuple(bad)]):g}{bounds.unit}, outside [{low[i]:g}, {high[i]:g}]{bounds.unit}")
    return u


def rollout(sim: Simulation, policy: Policy | Callable[[float, Any], Any], duration: float | None = None, *,
            steps: int | None = None, recorder: Recording | None = None, check_every: float = CHECK_INTERVAL,
            sample_at=(), on_sample: Callable[[int], None] | None = None,
            stop: Callable[[Simulation], bool] | None = None) -> RolloutResult:
    """Run `policy` on `sim` for `duration` seconds (or `steps` steps) from its current state.

    `recorder.record()` is called at every step's state, the first and the last included (the
    last with force=True, so the final instant also gets a display frame). `sample_at`: step
    indices (from this call's start) at which `on_sample(j)` is called for the j-th of them,
    after the command for that step is set and before it acts. `stop(sim)`, checked at each
    control instant after the first, ends the run there (that state recorded as the last).
    Raises SimulationUnstable naming the interval in which the state went bad, and
    PolicyError for a command outside the actuators' range ([0, rating] on an arm).
    """
    policy = as_policy(policy)
    dt = sim.model.opt.timestep
    if steps is None:
        if duration is None or not duration >= 0:
            raise ValueError(f"duration: give a time >= 0 s (or steps), got {duration!r}")
        steps = int(round(duration / dt))
    every = max(1, int(round(policy.period / dt))) if policy.period > 0 else 1
    check = max(1, int(round(check_every / dt)))
    bounds = command_bounds(sim)
    m, d = sim.model, sim.data
    ctrl = d.ctrl
    samples = [int(k) for k in sample_at]
    j, next_sample = 0, (samples[0] if samples else -1)
    policy.reset(sim)
    act, observe, prechecked = policy.act, policy.observe, policy.prechecked
    record = recorder.record if recorder is not None else None
    step = mujoco.mj_step  # the hot loop: ~1 us of Python per step on top of mj_step
    checked, decisions, stepped = d.time, 0, 0
    for k in range(steps + 1):
        stopped = stop is not None and 0 < k < steps and k % every == 0 and stop(sim)
        if record is not None:
            record(force=(k == steps or stopped))
        if k % check == 0 and k > 0:
            sim.check_stable(since=checked)
            checked = d.time
        if stopped:
            break
        if k % every == 0:
            # Also at the last instant, unstepped: a sample taken there sees the command of its time.
            t = d.time
            command = act(t, observe(sim))
            ctrl[:] = command if prechecked else check_command(command, bounds, policy, t)
            decisions += 1
        if k == next_sample:
            on_sample(j)
            j += 1
            next_sample = samples[j] if j < len(samples) else -1
        if k < steps:
            step(m, d)
            stepped += 1
    sim.check_stable(since=checked)
    return RolloutResult(steps=stepped, decisions=decisions, time=sim.time)
