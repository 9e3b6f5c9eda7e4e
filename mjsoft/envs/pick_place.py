"""pick_place: 004's underwater grasping (section 3.3, Fig. 6) with a suction gripper.

- Arm: 004's two-segment spatial arm (spatial-2seg) hanging in a tank of water, a suction pad
  beyond its tip payload (mjsoft.envs.arena.GripperSpec: MuJoCo's adhesion actuator, up to
  1 N, 150 ms vacuum lag; the object is held only by the adhesion, contact and friction).
- Scene: a tank (floor and walls) whose floor puts the object's top 8 mm below the vented pad, a shell-sized
  object (a 40 x 40 x 16 mm flattened ellipsoid, 1200 kg/m^3, with buoyancy, drag and added
  mass) on the floor at a random place 50-75 mm from the arm's axis, and a cup (30 mm inner
  radius, 10 mm rim) 95-110 mm out, at least 100 degrees around from the object.
- Observation: the arm's (pressures, curvatures, tip_position, tip_orientation; see reach),
  object_to_tip (object centre - tip, m, world), object_orientation (quaternion w x y z),
  cup_to_tip (cup centre - tip), gripper [suction level 0..1, pad touching the object 0/1,
  holding 0/1, slipped 0/1].
- Action: 6 chamber pressure fractions in [0, 1], then the suction level in [0, 1].
- A grasp is the pad touching the object with suction above 0.5. While held, the object's
  position in the pad's frame is watched: a drift of more than SLIP_DISTANCE, or losing contact
  with the suction still on, is a slip (counted in `slips`, flagged in the observation).
- Reward in [0, 1]: 0.25 x nearness of the pad to the object's top before a grasp, 0.5 +
  0.25 x nearness of the object to the point above the cup while held, 1 once it rests in the cup.
- Success: the object inside the cup (its centre within the cup's inner radius of the cup's
  axis and below the rim) and slower than 1 cm/s, not touching the pad, for 1 s; the episode
  then ends (discount 0).
- Control period 40 ms (25 Hz); time limit 40 s.
"""

from __future__ import annotations

import math

import numpy as np
from dm_control.utils import rewards

from mjsoft.envs import arena
from mjsoft.envs.base import ArmTask

SLIP_DISTANCE = 0.008  # m the object may move on the pad before a grasp counts as slipping
REST_SPEED = 0.01  # m/s
PICK_DEPTH = 0.008  # m from the vented pad down to the object's top
OBJECT = arena.ObjectSpec(half_height=0.008)
CUP = arena.CupSpec(inner_radius=0.03, wall_height=0.010)
OBJECT_RADII = (0.05, 0.075)  # m from the arm's axis
CUP_RADII = (0.095, 0.11)
CUP_AROUND = (math.radians(100), math.radians(260))  # from the object's azimuth


class PickPlace(ArmTask):
    name = "pick_place"
    time_limit = 40.0
    has_gripper = True
    default_timestep = 0.004  # s for spatial-2seg (its spec's own: 2 ms)

    def __init__(self, spec, **kwargs):
        super().__init__(spec, **kwargs)
        self.tank = tank_for(spec, self.gripper)
        self.slips = 0
        self.grasps = 0
        self._held_at = None
        self._slipped = False
        self._touching = False

    def scene(self, spec, layout):
        return arena.task_mjspec(spec, layout, gripper=self.gripper, tank=self.tank, obj=OBJECT, cup=CUP)

    def draw_layout(self, rng: np.random.Generator) -> arena.Layout:
        cx, cy = self.nominal.base.position[:2]
        a = rng.uniform(0.0, 2 * math.pi)
        r = rng.uniform(*OBJECT_RADII)
        b = a + rng.uniform(*CUP_AROUND)
        rc = rng.uniform(*CUP_RADII)
        return arena.Layout(object_xy=(cx + r * math.cos(a), cy + r * math.sin(a)), object_yaw=rng.uniform(0, math.pi),
                            cup_xy=(cx + rc * math.cos(b), cy + rc * math.sin(b)))

    def after_settle(self, physics) -> None:
        self._touching = physics.pad_touches_object()
        self.slips = self.grasps = 0
        self._held_at = None  # object position in the pad frame when the grasp began
        self._slipped = False

    # --- the grasp ----------------------------------------------------------------------------

    def _relative(self, physics) -> np.ndarray:
        rot = physics.pad_rotation()
        return rot.T @ (physics.object_position() - physics.pad_position())

    def after_step(self, physics) -> None:
        # read once per step: the success check and the observation use the same reading
        self._touching = touching = physics.pad_touches_object()
        on = physics.suction() > 0.5
        self._slipped = False
        if self._held_at is None:
            if touching and on:
                self._held_at = self._relative(physics)
                self.grasps += 1
        elif not on:
            self._held_at = None  # released
        elif not touching or np.linalg.norm(self._relative(physics) - self._held_at) > SLIP_DISTANCE:
            self._slipped = True
            self.slips += 1
            self._held_at = self._relative(physics) if touching else None
        super().after_step(physics)

    @property
    def holding(self) -> bool:
        return self._held_at is not None

    # --- observation, reward, success -----------------------------------------------------------

    def get_observation(self, physics):
        obs = self.arm_observation(physics)
        tip = obs["tip_position"]
        obs["object_to_tip"] = physics.object_position() - tip
        obs["object_orientation"] = physics.object_quaternion()
        obs["cup_to_tip"] = physics.cup_position() - tip
        obs["gripper"] = np.array([physics.suction(), float(self._touching), float(self.holding),
                                   float(self._slipped)])
        return obs

    def in_cup(self, physics) -> bool:
        obj, cup = physics.object_position(), physics.cup_position()
        inside = (np.hypot(*(obj[:2] - cup[:2])) < CUP.inner_radius
                  and obj[2] < cup[2] + CUP.wall_height + OBJECT.half_height)
        return bool(inside)

    def success_condition(self, physics) -> bool:
        return (self.in_cup(physics) and np.linalg.norm(physics.object_velocity()) < REST_SPEED
                and not self._touching)

    def object_to_cup(self, physics) -> float:
        """Distance from the object's centre to the centre of the cup's floor at rest height (m)."""
        rest = physics.cup_position() + [0.0, 0.0, OBJECT.half_height]
        return float(np.linalg.norm(physics.object_position() - rest))

    def get_reward(self, physics) -> float:
        if self.in_cup(physics) and not self.holding:
            return 1.0
        if self.holding:
            above = physics.cup_position() + [0.0, 0.0, CUP.wall_height + 2 * OBJECT.half_height + 0.01]
            near = rewards.tolerance(float(np.linalg.norm(physics.object_position() - above)), (0.0, 0.01), margin=0.15)
            return 0.5 + 0.25 * float(near)
        top = physics.object_position() + [0.0, 0.0, OBJECT.half_height + self.gripper.half_height]
        return 0.25 * float(rewards.tolerance(float(np.linalg.norm(physics.pad_position() - top)), (0.0, 0.005),
                                              margin=0.1))


def tank_for(spec, gripper: arena.GripperSpec) -> arena.TankSpec:
    """A tank whose floor puts the object's top PICK_DEPTH below the pad of the straight, vented arm:
    the arm moves over the object without touching it, and reaches down to it by extending."""
    down = 1.0 if spec.base.pointing == "down" else -1.0
    reach = spec.rest_length + arena.pad_offset(spec, gripper) + gripper.half_height
    floor = spec.base.position[2] - down * (reach + 2 * OBJECT.half_height + PICK_DEPTH)
    return arena.TankSpec(floor_height=floor)
