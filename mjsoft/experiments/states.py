"""Random reachable arm states: the goals of 001's Experiment 3 (Table VI) and of the experiments after it.

    goals = reachable_states(load_arm("80-65-35"), 25, seed=18)

001 (IV-D) controls each arm "to 25 distinct, randomly generated arm states within the reachable
workspace". Here a state is a curvature per segment, each drawn uniformly within +-`fraction`
of that segment's unloaded reach (mjsoft.mechanics.kinematics.PCCArm.from_spec: the quasistatic
model's curvature at the pressure rating), independently and seeded. The default fraction, 0.4,
is that of the shipped compare tasks: in air a loaded segment reaches less than its unloaded
bound (80-65-50's base about 1.32 of 2.5 1/m with the middle at 1.0, docs/control.md), and
within 40 % of every reach each staged arm holds its state under curvature feedback. The same
seed gives the same draws on every arm, scaled by that arm's reaches, so arms are compared on
corresponding states.
"""

from __future__ import annotations

import dataclasses

from mjsoft.control.goals import Goal
from mjsoft.experiments.compare import random_goals
from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.spec.arm import ArmSpec, SpecError

REACHABLE_FRACTION = 0.4


def reachable_states(spec: ArmSpec, n: int, seed: int, fraction: float = REACHABLE_FRACTION) -> list[Goal]:
    """`n` curvature goals (labelled "state K"), each segment uniform within +-fraction of its reach."""
    if not 0 < fraction <= 1:
        raise SpecError(f"fraction: of each segment's reach, in (0, 1], got {fraction!r}")
    goals = random_goals(PCCArm.from_spec(spec), n, fraction, seed)
    return [dataclasses.replace(g, label=f"state {k}") for k, g in enumerate(goals)]


__all__ = ["REACHABLE_FRACTION", "reachable_states"]
