"""reach: the tip to a random reachable target.

- Arm: any generated arm; by default 001's planar 80-65-50, hanging in a vertical plane (its
  bending plane is the world x-z plane), in water.
- Target: drawn per episode from the PCC workspace of the nominal arm (mjsoft.mechanics
  .kinematics): curvatures uniform within TARGET_REACH of each segment's unloaded reach, with
  the quasistatic (planar) or chamber-statics (spatial) arc lengths; so every target is one
  the arm's own model can reach with margin.
- Observation: pressures (fraction of rating, per actuator), curvatures (per segment, the
  curvature vector kappa (cos phi, sin phi)), tip_position (m, world), tip_orientation (tip
  frame's rotation, 9), target_position (m, world), target_to_tip (target - tip, m).
- Action: (n_actuators,) pressure fractions in [0, 1] (mjsoft.envs.base).
- Reward: dm_control's tolerance on the tip-target distance: 1 within 1 cm, falling smoothly
  (gaussian) to 0.1 at 10 cm beyond.
- Success: the tip within 1 cm of the target for 1 s; the episode then ends (discount 0).
- Control period 40 ms (25 Hz); time limit 12 s.
"""

from __future__ import annotations

import numpy as np
from dm_control.utils import rewards

from mjsoft.envs import arena
from mjsoft.envs.base import ArmTask
from mjsoft.mechanics.kinematics import PCCArm, arm_frame

SUCCESS_RADIUS = 0.01  # m
TARGET_REACH = 0.6  # fraction of each segment's unloaded curvature reach the targets are drawn within


class Reach(ArmTask):
    name = "reach"
    time_limit = 12.0

    def draw_layout(self, rng: np.random.Generator) -> arena.Layout:
        return arena.Layout(target=tuple(reachable_target(self.nominal, rng)))

    def get_observation(self, physics):
        obs = self.arm_observation(physics)
        target = physics.target_position()
        obs["target_position"] = target
        obs["target_to_tip"] = target - obs["tip_position"]
        return obs

    def distance(self, physics) -> float:
        return float(np.linalg.norm(physics.target_position() - physics.tip_position()))

    def get_reward(self, physics) -> float:
        return float(rewards.tolerance(self.distance(physics), bounds=(0.0, SUCCESS_RADIUS), margin=0.1))

    def success_condition(self, physics) -> bool:
        return self.distance(physics) <= SUCCESS_RADIUS


def reachable_target(spec, rng: np.random.Generator) -> np.ndarray:
    """A world point the nominal arm's PCC model reaches with every curvature within TARGET_REACH."""
    from mjsoft.envs.tip_control import PlanarModel, SpatialModel

    arm = PCCArm.from_spec(spec)
    n = arm.n_segments
    if arm.spatial:
        model = SpatialModel(spec, 0.0)
        # pressures of two neighbouring chambers per segment, within TARGET_REACH of the rating
        p = np.zeros((n, 3))
        for i in range(n):
            first = rng.integers(3)
            p[i, first] = rng.uniform(0.2, TARGET_REACH) * model.ratings[i, first]
            p[i, (first + 1) % 3] = rng.uniform(0.0, TARGET_REACH) * model.ratings[i, first]
        tip = model.tool(p)[:3]
    else:
        model = PlanarModel(spec, 0.0)
        kappa = rng.uniform(-TARGET_REACH, TARGET_REACH, n) * model.max_kappa
        tip = model.tool(kappa)[:3]
    origin, rot = arm_frame(spec)
    return origin + rot @ tip
