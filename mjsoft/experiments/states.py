"""Random arm states the arm itself reaches: seeded pressures, held until the arm settles.

    states = reachable_states(spec, 25, seed=7)
    states[0].kappa, states[0].tip, states[0].command     # 1/m per segment, m (arm frame), Pa

A state is reachable by construction: every segment gets one of its actuators at a pressure
drawn uniformly in [0, fraction x rating] (the actuator drawn uniformly too; fraction 0 leaves a
segment vented), the command is held from rest through `mjsoft.sim.rollout` for `duration`, and
the state is the mean of the simulator's readings (curvature, arc length, tip) over the last
`measure` seconds. So the loads, the medium and the randomized arm given are all in it, which
no closed-form bound on the curvatures is (a loaded segment reaches less than its unloaded reach).
Works for any arm of the spec format, planar or spatial.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjsoft.mechanics.kinematics import world_to_arm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Hold, command_bounds, rollout
from mjsoft.spec.arm import ArmSpec, SpecError

# How many readings the final stretch is averaged over.
MEASURE_SAMPLES = 25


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


def reachable_states(spec: ArmSpec, n: int, seed, fraction: float = 0.9, duration: float = 12.0,
                     measure: float = 2.0) -> list[ReachableState]:
    """`n` seeded random states of `spec` (in its medium), each reached by the simulated arm (module notes)."""
    from mjsoft.build.generator import arm_model

    model = arm_model(spec)
    return [settled_state(spec, c, duration, measure, model) for c in random_commands(spec, n, seed, fraction)]


__all__ = ["ReachableState", "random_commands", "reachable_states", "settled_state"]
