"""What every arm task shares: the episode's arm and scene, the action, the arm's observations.

Action (float32 or float64, shape (n_actuators [+ 1],), each in [0, 1]): the pressure command of
every arm actuator as a fraction of its rating, spec order (segment by segment), then the
gripper's suction level where the task has a gripper. Values outside [0, 1] are clipped (so no
command ever exceeds a rating); an action of the wrong shape, a non-float dtype or a NaN is an
`ActionError` (one line). The command holds for one control period (CONTROL_PERIOD).

Each episode builds its scene anew (mjsoft.envs.arena): the layout drawn from the episode's
seed, and, with `randomize_arm`, an arm drawn by mjsoft.spec.variation.randomize (stiffness,
strength, masses, damping, lag, offsets), so no two episodes share an arm. The arm then settles
at zero pressure for SETTLE_TIME before the first observation.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_env import specs

from mjsoft.envs import arena
from mjsoft.envs.physics import ArmPhysics
from mjsoft.errors import MjsoftError
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Hold, rollout
from mjsoft.spec.arm import ArmSpec
from mjsoft.spec.variation import Variation, randomize

CONTROL_PERIOD = 0.04  # s: 25 Hz decisions
SETTLE_TIME = 1.5  # s at zero pressure before an episode's first observation


class ActionError(MjsoftError, ValueError):
    """An action of the wrong shape or dtype, or not finite."""


class ArmTask(base.Task):
    """Base of the mjsoft tasks: subclasses draw a layout and define reward, success, observation."""

    name = "task"
    time_limit = 10.0  # s
    has_gripper = False
    success_hold = 1.0  # s the success condition must hold
    # The physics step the task's default arm is checked at (mjsoft.envs.make_task uses it for
    # that arm; None: the arm's own). It may be longer than the arm's spec says where measured
    # stable and as accurate against a 1 ms run (docs/envs.md, tests/test_envs.py).
    default_timestep: float | None = None

    def __init__(self, spec: ArmSpec, *, randomize_arm: bool | Variation = False, seed=None,
                 gripper: arena.GripperSpec = arena.GripperSpec(), timestep: float | None = None):
        """timestep: the physics step of every episode's scene (s; None: the arm spec's own)."""
        super().__init__(random=seed)
        if timestep is not None and spec.simulation.timestep != timestep:
            spec = spec.replace(simulation=dataclasses.replace(spec.simulation, timestep=float(timestep)))
        self.nominal = spec
        self.variation = (Variation() if randomize_arm is True else randomize_arm) or None
        self.gripper = gripper
        self._next_seed = None
        self.episode_seed = None
        self.layout = arena.Layout()
        self.spec = spec
        self.success_since = None
        self.succeeded_at = None
        self.start_time = 0.0
        self.n_arm = sum(seg.n_actuators for seg in spec.segments)

    # --- the scene ----------------------------------------------------------------------------

    def draw_layout(self, rng: np.random.Generator) -> arena.Layout:
        raise NotImplementedError

    def scene(self, spec: ArmSpec, layout: arena.Layout):
        """The MjSpec of this task's scene for an arm and a layout."""
        return arena.task_mjspec(spec, layout, gripper=self.gripper if self.has_gripper else None)

    def build_physics(self) -> ArmPhysics:
        """A first physics (nominal arm, a layout from seed 0) so the environment can be made."""
        layout = self.draw_layout(np.random.default_rng(0))
        return ArmPhysics.from_sim(ArmSim(self.nominal, self.scene(self.nominal, layout).compile()))

    def seed_next_episode(self, seed: int) -> None:
        """Make the next episode the one of `seed` (layout and arm), whatever came before."""
        self._next_seed = int(seed)

    def initialize_episode(self, physics: ArmPhysics) -> None:
        seed = self._next_seed if self._next_seed is not None else int(self.random.randint(0, 2**31 - 1))
        self._next_seed = None
        self.episode_seed = seed
        rng = np.random.default_rng(seed)
        self.layout = self.draw_layout(rng)
        # The arm's draw uses its own stream: the same seed gives the same layout with or without it.
        self.spec = (randomize(self.nominal, np.random.SeedSequence([seed, 1]), self.variation)
                     if self.variation is not None else self.nominal)
        self._mjspec = self.scene(self.spec, self.layout)
        physics.load(ArmSim(self.spec, self._mjspec.compile()))
        rollout(physics.arm, Hold(np.zeros(physics.arm.n_actuators)), SETTLE_TIME)
        self.success_since = self.succeeded_at = None
        self.start_time = physics.time()
        self.after_settle(physics)

    def scene_xml(self) -> str:
        """The MJCF of this episode's scene (for reading: MJCF keeps six digits, replay uses the MJB)."""
        return self._mjspec.to_xml()

    def after_settle(self, physics: ArmPhysics) -> None:
        """Hook: anything an episode sets up once the arm has settled."""

    # --- actions ------------------------------------------------------------------------------

    def action_spec(self, physics) -> specs.BoundedArray:
        n = self.n_arm + (1 if self.has_gripper else 0)
        return specs.BoundedArray((n,), np.float64, np.zeros(n), np.ones(n), name="command")

    def before_step(self, action, physics: ArmPhysics) -> None:
        a = np.asarray(action)
        n = self.n_arm + (1 if self.has_gripper else 0)
        if a.shape != (n,):
            raise ActionError(f"action: expected shape ({n},) ({self.n_arm} pressure fractions"
                              f"{' and the suction level' if self.has_gripper else ''}), got {a.shape}")
        if not np.issubdtype(a.dtype, np.floating):
            raise ActionError(f"action: expected a float32 or float64 array, got dtype {a.dtype}")
        if not np.all(np.isfinite(a)):
            raise ActionError(f"action: not finite at index {int(np.flatnonzero(~np.isfinite(a))[0])}")
        a = np.clip(a.astype(np.float64), 0.0, 1.0)
        physics.set_pressure_fractions(a[:self.n_arm])
        if self.has_gripper:
            physics.set_suction(a[self.n_arm])

    # --- observations -------------------------------------------------------------------------

    def arm_observation(self, physics: ArmPhysics) -> dict:
        tip, rot = physics.tip_pose()
        return {
            "pressures": physics.pressures() / physics.ratings,
            "curvatures": physics.curvature_vectors().reshape(-1),
            "tip_position": tip,
            "tip_orientation": rot.reshape(-1),
        }

    # --- success ------------------------------------------------------------------------------

    def success_condition(self, physics: ArmPhysics) -> bool:
        raise NotImplementedError

    def after_step(self, physics: ArmPhysics) -> None:
        if self.success_condition(physics):
            if self.success_since is None:
                self.success_since = physics.time()
            if self.succeeded_at is None and physics.time() - self.success_since >= self.success_hold - 1e-9:
                self.succeeded_at = physics.time()
        else:
            self.success_since = None

    @property
    def seconds_to_success(self) -> float | None:
        """From the first observation to the instant the success condition had held long enough."""
        return None if self.succeeded_at is None else self.succeeded_at - self.start_time

    @property
    def success(self) -> bool:
        return self.succeeded_at is not None

    def get_termination(self, physics):
        return 0.0 if self.success else None


def environment(task: ArmTask) -> control.Environment:
    """A dm_control Environment of `task` at CONTROL_PERIOD, ending at the task's time limit."""
    physics = task.build_physics()
    return control.Environment(physics, task, time_limit=task.time_limit, control_timestep=CONTROL_PERIOD,
                               legacy_step=False)
