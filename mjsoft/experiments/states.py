"""Random reachable arm states: the goals of 001's Experiment 3 (Table VI) and of the experiments after it.

Two samplers, for two needs:

    goals = reachable_states(load_arm("80-65-35"), 25, seed=18)      # closed form, no simulation
    states = settled_states(spec, 25, seed=7)                        # simulated, reached by construction
    states[0].kappa, states[0].tip, states[0].command                # 1/m per segment, m (arm frame), Pa

001 (IV-D) controls each arm "to 25 distinct, randomly generated arm states within the reachable
workspace".

`reachable_states`: a state is a curvature per segment, each drawn uniformly within +-`fraction`
of that segment's unloaded reach (mjsoft.mechanics.kinematics.PCCArm.from_spec: the quasistatic
model's curvature at the pressure rating), independently and seeded. The default fraction, 0.4,
is that of the shipped compare tasks: in air a loaded segment reaches less than its unloaded
bound (80-65-50's base about 1.32 of 2.5 1/m with the middle at 1.0, docs/control.md), and
within 40 % of every reach each staged arm holds its state under curvature feedback. The same
seed gives the same draws on every arm, scaled by that arm's reaches, so arms are compared on
corresponding states.

`settled_states` (mjsoft experiment end-effector): a state is reachable by construction: every
segment gets one of its actuators at a pressure drawn uniformly in [0, fraction x rating] (the
actuator drawn uniformly too), the command is held from rest through `mjsoft.sim.rollout` for
`duration`, and the state is the mean of the simulator's readings (curvature, arc length, tip)
over the last `measure` seconds. So the loads, the medium and the randomized arm given are all
in it, which no closed-form bound on the curvatures is. Works for any arm of the spec format,
planar or spatial.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mjsoft.control.goals import Goal
from mjsoft.experiments.compare import random_goals
from mjsoft.mechanics.kinematics import PCCArm, world_to_arm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Hold, command_bounds, rollout
from mjsoft.spec.arm import ArmSpec, SpecError

REACHABLE_FRACTION = 0.4
# How many readings the final stretch of a settled state is averaged over.
MEASURE_SAMPLES = 25


def reachable_states(spec: ArmSpec, n: int, seed: int, fraction: float = REACHABLE_FRACTION) -> list[Goal]:
    """`n` curvature goals (labelled "state K"), each segment uniform within +-fraction of its reach."""
    if not 0 < fraction <= 1:
        raise SpecError(f"fraction: of each segment's reach, in (0, 1], got {fraction!r}")
    goals = random_goals(PCCArm.from_spec(spec), n, fraction, seed)
    return [dataclasses.replace(g, label=f"state {k}") for k, g in enumerate(goals)]


@dataclass(frozen=True)
class ReachableState:
    """One settled state: the command that holds it (Pa per actuator, model order) and what it reached."""

    command: np.ndarray
    kappa: np.ndarray
    arc_length: np.ndarray
    tip: np.ndarray  # arm frame (mjsoft.mechanics.kinematics), m

    def to_json(self) -> dict:
        return {"command": self.command.tolist(), "kappa": self.kappa.tolist(), "arc_length": self.arc_length.tolist(),
                "tip": self.tip.tolist()}


def settled_state(spec: ArmSpec, command, duration: float = 12.0, measure: float = 2.0, model=None) -> ReachableState:
    """Hold `command` from rest for `duration` s; the mean state over the last `measure` s."""
    if not 0 < measure <= duration:
        raise SpecError(f"measure: must be in (0, duration = {duration:g} s], got {measure!r}")
    sim = ArmSim(spec, model)
    dt = sim.model.opt.timestep
    steps = int(round(duration / dt))
    at = np.unique(np.linspace(steps - int(round(measure / dt)), steps, MEASURE_SAMPLES).round().astype(int))
    kappa, arc, tip = (np.empty((len(at), spec.n_segments)), np.empty((len(at), spec.n_segments)),
                       np.empty((len(at), 3)))

    def take(j: int) -> None:
        shapes = sim.segment_shapes()
        kappa[j], arc[j], tip[j] = shapes.curvature, shapes.arc_length, sim.tip_pose()[0]

    rollout(sim, Hold(command), steps=steps, sample_at=at, on_sample=take)
    return ReachableState(np.array(command, dtype=float), kappa.mean(0), arc.mean(0), world_to_arm(spec, tip.mean(0)))


def random_commands(spec: ArmSpec, n: int, seed, fraction: float = 0.9) -> np.ndarray:
    """(n, nu) commands: per segment one actuator drawn uniformly, at a pressure uniform in [0, fraction x rating]."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise SpecError(f"states: the number of states must be an integer >= 0, got {n!r}")
    if not 0 <= fraction <= 1:
        raise SpecError(f"fraction: must be within [0, 1], got {fraction!r}")
    sim = ArmSim(spec)
    top = command_bounds(sim).high
    rng = np.random.default_rng(seed)
    out = np.zeros((n, sim.n_actuators))
    for k in range(n):
        for i, seg in enumerate(spec.segments):
            # Both draws every time, so that one segment's choice never shifts the others'.
            which, level = rng.integers(seg.n_actuators), rng.uniform()
            a = sim.actuator_index(i, int(which))
            out[k, a] = level * fraction * top[a]
    return out


def settled_states(spec: ArmSpec, n: int, seed, fraction: float = 0.9, duration: float = 12.0,
                   measure: float = 2.0) -> list[ReachableState]:
    """`n` seeded random states of `spec` (in its medium), each reached by the simulated arm (module notes)."""
    from mjsoft.build.generator import arm_model

    model = arm_model(spec)
    return [settled_state(spec, c, duration, measure, model) for c in random_commands(spec, n, seed, fraction)]


__all__ = ["REACHABLE_FRACTION", "ReachableState", "random_commands", "reachable_states", "settled_state",
           "settled_states"]
