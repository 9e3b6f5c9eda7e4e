"""Policies for the tasks: the experts, random and zero actions.

A policy here is what drives a dm_control environment: `reset()` before an episode,
`__call__(time_step) -> action`. The experts see only the observation (the measured tip pose,
the object's and the cup's measured positions, the gripper state) and the *nominal* arm spec:
never the episode's randomized arm.

Both experts plan in the tool point's world position and reach it through
mjsoft.envs.tip_control.TipController (PCC inverse kinematics with 004's chamber statics or
001's quasistatic model, corrected by the measured tool position while they dwell):

- moves are minimum-jerk blends between the pressures of two solved tool positions (the arm's
  lowest bending mode is lightly damped in water: a step in pressure rings for seconds, a
  smooth blend barely excites it), and the measured tool velocity is fed back against itself
  through the model (TipController.damping_pressures) to damp that mode; the offset that
  corrects the model is integrated only while the tool is at rest;
- `ReachExpert`: one move to the target, then dwell with correction;
- `PickPlaceExpert`: 004's grasping loop (section 3.3): above the object, down onto it with
  the suction on, lift, along `path` (waypoints as tool positions or as 004's attitudes
  {phi1, theta1, phi2, theta2}) and along the arc to above the cup, release, back to rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjsoft.envs import POLICY_NAMES, arena
from mjsoft.envs.base import CONTROL_PERIOD
from mjsoft.envs.pick_place import CUP, OBJECT
from mjsoft.envs.tip_control import TipController, chamber_pressures
from mjsoft.errors import UsageError
from mjsoft.mechanics.chambers import ChamberStatics, lengths_from_attitude
from mjsoft.spec.arm import ArmSpec


def min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


@dataclass(frozen=True)
class Attitude:
    """004's waypoint {phi1, theta1, phi2, theta2} (rad): each segment's bending direction and angle."""

    phi1: float
    theta1: float
    phi2: float
    theta2: float


def attitude_pressures(spec: ArmSpec, attitude: Attitude) -> np.ndarray:
    """004's inverse transformation: attitudes -> chamber lengths (eqs. 10-13, the chamber inside
    the bend at its initial length) -> pressures (the chamber statics, inverted)."""
    out = []
    for seg, (phi, theta) in zip(spec.segments, ((attitude.phi1, attitude.theta1), (attitude.phi2, attitude.theta2))):
        st = ChamberStatics.from_segment(seg)
        _, centre = lengths_from_attitude(theta, phi, seg.length, seg.offset)
        centre = float(centre)
        kappa = theta / centre
        p = chamber_pressures(st, kappa * np.array([math.cos(phi), math.sin(phi)]), centre)
        out.append(np.clip(p, 0.0, seg.actuator.pressure_rating))
    return np.concatenate(out)


class _Phase:
    """One stage of a plan: blend to `pressures` over `duration`, then dwell (with correction on
    `target`) for at least `dwell` and until within `tolerance` or `max_dwell`."""

    def __init__(self, name, target=None, pressures=None, duration=1.0, dwell=0.0, max_dwell=0.0,
                 tolerance=0.003, suction=None):
        self.name, self.target, self.pressures = name, target, pressures
        self.duration, self.dwell, self.max_dwell, self.tolerance = duration, dwell, max(dwell, max_dwell), tolerance
        self.suction = suction


class _PlanFollower:
    """Runs a list of phases on a TipController; subclasses make the plan from observations."""

    correct_every = 5  # decisions between corrections while dwelling (0.2 s)

    def __init__(self, spec: ArmSpec, tool_offset: float):
        self.spec = spec
        self.controller = TipController(spec, tool_offset)
        self.n_arm = sum(s.n_actuators for s in spec.segments)
        self.ratings = np.concatenate([[s.actuator.pressure_rating] * s.n_actuators for s in spec.segments])

    def reset(self) -> None:
        self.controller.reset()
        self.phases: list[_Phase] = []
        self.phase = None
        self.command = np.zeros(self.n_arm)
        self.suction = 0.0
        self.t = 0.0
        self.done = False
        self.last_tool = None
        self.velocity = np.zeros(3)

    def tool(self, obs) -> np.ndarray:
        return self.controller.tool_position(obs["tip_position"], obs["tip_orientation"].reshape(3, 3))

    def _start(self, phase: _Phase) -> None:
        self.phase, self.t = phase, 0.0
        self.start_command = self.command.copy()
        if phase.pressures is None:
            phase.pressures = self.controller.pressures_for(phase.target)
        self.dwell_steps = 0

    def next_phase(self, obs) -> _Phase | None:
        return self.phases.pop(0) if self.phases else None

    def step(self, obs) -> None:
        tool = self.tool(obs)
        if self.last_tool is not None:
            self.velocity = (tool - self.last_tool) / CONTROL_PERIOD
        self.last_tool = tool
        self._advance(obs, tool)

    def _advance(self, obs, tool) -> None:
        if self.phase is None:
            phase = self.next_phase(obs)
            if phase is None:
                self.done = True
                return
            self._start(phase)
        phase = self.phase
        self.t += CONTROL_PERIOD
        if phase.suction is not None:
            self.suction = phase.suction
        if self.t < phase.duration:
            s = min_jerk(self.t / phase.duration)
            self.command = self.start_command + s * (phase.pressures - self.start_command)
            return
        self.command = phase.pressures
        dwelt = self.t - phase.duration
        if phase.target is not None and dwelt > 0:
            self.dwell_steps += 1
            error = np.linalg.norm(tool - phase.target)
            if dwelt >= phase.dwell and error <= phase.tolerance:
                self.phase = None
            elif (self.dwell_steps % self.correct_every == 0
                  and np.linalg.norm(self.velocity) < self.controller.gains.settled_speed):
                # only at rest: an error read mid-swing would wind the offset up with the swing
                self.controller.correct(phase.target, tool, self.correct_every * CONTROL_PERIOD)
                phase.pressures = self.command = self.controller.pressures_for(phase.target, evaluations=8)
        if dwelt >= phase.max_dwell:
            self.phase = None

    def action(self) -> np.ndarray:
        damped = self.command + self.controller.damping_pressures(self.velocity)
        return np.clip(damped / self.ratings, 0.0, 1.0)


class ReachExpert(_PlanFollower):
    """Reach: one smooth move to the measured target, then hold it, correcting from the measured tip."""

    name = "expert"

    def __init__(self, spec: ArmSpec):
        super().__init__(spec, 0.0)

    def __call__(self, time_step) -> np.ndarray:
        obs = time_step.observation
        if time_step.first():
            self.reset()
            target = np.asarray(obs["target_position"], dtype=float)
            self.phases = [_Phase("move", target, duration=2.5, dwell=60.0, tolerance=0.0)]
        self.step(obs)
        return self.action()


class PickPlaceExpert(_PlanFollower):
    """004's pick-and-place with the suction gripper, from the object's and the cup's measured positions.

    path: waypoints between the lift and the approach to the cup, each a tool position (3,
    world, m) or an Attitude; by default none (the arc at carrying height is always added).
    """

    name = "expert"
    carry_clearance = 0.006  # m between the carried object's bottom and the cup's rim

    def __init__(self, spec: ArmSpec, gripper: arena.GripperSpec = arena.GripperSpec(), path=()):
        super().__init__(spec, arena.pad_offset(spec, gripper))
        self.gripper = gripper
        self.path = list(path)
        for w in self.path:
            if not isinstance(w, Attitude) and np.shape(w) != (3,):
                raise UsageError(f"path: waypoints are tool positions (x, y, z) or Attitude(...), got {w!r}")

    def __call__(self, time_step) -> np.ndarray:
        obs = time_step.observation
        if time_step.first():
            self.reset()
            self.phases = self.plan(obs)
        self.step(obs)
        return np.r_[self.action(), self.suction]

    def plan(self, obs) -> list[_Phase]:
        tip = np.asarray(obs["tip_position"], dtype=float)
        obj = tip + obs["object_to_tip"]
        cup = tip + obs["cup_to_tip"]
        pad = self.gripper.half_height
        top = obj[2] + OBJECT.half_height
        above_obj = np.r_[obj[:2], top + pad + 0.012]
        on_obj = np.r_[obj[:2], top + pad - 0.003]
        carry_z = cup[2] + CUP.wall_height + 2 * OBJECT.half_height + pad + self.carry_clearance
        lifted = np.r_[obj[:2], max(top + pad + 0.015, carry_z)]
        above_cup = np.r_[cup[:2], carry_z]
        phases = [_Phase("approach", above_obj, duration=2.0, dwell=0.4, max_dwell=8.0, tolerance=0.003),
                  _Phase("descend", on_obj, duration=1.2, dwell=0.8, max_dwell=0.8, suction=1.0),
                  _Phase("lift", lifted, duration=1.5, dwell=0.3, max_dwell=0.3)]
        for w in self.path:
            if isinstance(w, Attitude):
                phases.append(_Phase("waypoint", pressures=attitude_pressures(self.spec, w), duration=2.0))
            else:
                phases.append(_Phase("waypoint", np.asarray(w, dtype=float), duration=2.0))
        centre = np.asarray(self.spec.base.position[:2], dtype=float)
        start = lifted if not self.path or isinstance(self.path[-1], Attitude) else np.asarray(self.path[-1])
        for point in arc_points(centre, start, above_cup, step=math.radians(40)):
            phases.append(_Phase("carry", point, duration=1.2))
        phases += [_Phase("above cup", above_cup, duration=1.5, dwell=0.5, max_dwell=8.0, tolerance=0.004),
                   _Phase("release", above_cup, duration=0.0, dwell=1.5, max_dwell=1.5, suction=0.0),
                   _Phase("retreat", pressures=np.zeros(self.n_arm), duration=2.0)]
        return phases


def arc_points(centre, start, end, step: float) -> list[np.ndarray]:
    """Points strictly between start and end along the arc about the arm's axis (radius and height
    blended), at most `step` rad apart."""
    a0 = math.atan2(start[1] - centre[1], start[0] - centre[0])
    a1 = math.atan2(end[1] - centre[1], end[0] - centre[0])
    da = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
    r0, r1 = np.hypot(*(start[:2] - centre)), np.hypot(*(end[:2] - centre))
    n = max(1, int(math.ceil(abs(da) / step)))
    out = []
    for k in range(1, n):
        f = k / n
        a, r = a0 + f * da, r0 + f * (r1 - r0)
        out.append(np.r_[centre + r * np.array([math.cos(a), math.sin(a)]), start[2] + f * (end[2] - start[2])])
    return out


class RandomPolicy:
    """Uniform random actions within the action spec, seeded."""

    name = "random"

    def __init__(self, action_spec, seed: int = 0):
        self.spec, self.rng = action_spec, np.random.default_rng(seed)

    def __call__(self, time_step) -> np.ndarray:
        return self.rng.uniform(self.spec.minimum, self.spec.maximum).astype(self.spec.dtype)


class ZeroPolicy:
    """Every actuator vented, suction off."""

    name = "zero"

    def __init__(self, action_spec):
        self.spec = action_spec

    def __call__(self, time_step) -> np.ndarray:
        return np.zeros(self.spec.shape, self.spec.dtype)




def make_policy(name: str, task, action_spec, seed: int = 0):
    """A policy by name for a task (mjsoft.envs.base.ArmTask); the expert sees the nominal arm."""
    if name == "expert":
        return PickPlaceExpert(task.nominal, task.gripper) if task.name == "pick_place" else ReachExpert(task.nominal)
    if name == "random":
        return RandomPolicy(action_spec, seed)
    if name == "zero":
        return ZeroPolicy(action_spec)
    raise UsageError(f"--policy: must be one of {', '.join(POLICY_NAMES)}, got {name!r}")
