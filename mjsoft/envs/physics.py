"""The dm_control Physics of a task scene: named readings of the arm, the gripper and the object.

`ArmPhysics` wraps the same mjData as an `ArmSim` (mjsoft.sim), so every arm reading is
ArmSim's (curvature fitted from plate positions, tip pose, pressures), and tasks never index
MuJoCo arrays themselves. Stepping goes through the project's one rollout loop
(mjsoft.sim.rollout.rollout), so a dm_control episode is stepped, checked for stability and
recorded exactly like every other run: `physics.recorder` (a mjsoft.logs.Recorder, or None)
gets every physics step.
"""

from __future__ import annotations

import mujoco as mj
import numpy as np
from dm_control import mujoco
from dm_control.mujoco import wrapper

from mjsoft.envs import arena
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Policy, command_bounds, rollout


class _TaskCommand(Policy):
    """The command the task's before_step set, applied by the rollout loop and held over one control
    period (the loop records the instant, then applies it: the same order as every other run)."""

    name = "task-action"

    def __init__(self, ctrl: np.ndarray):
        self._ctrl = ctrl  # the pending command, model actuator order

    def observe(self, sim):
        return None

    def act(self, time, observation):
        return self._ctrl


class _EpisodeRecording:
    """The episode's recorder as one rollout sees it: an episode is one rollout per control step,
    and the loop forces a display frame at the end of each rollout (the final instant of a run);
    here that would be a frame every control step, so frames stay on the recorder's own grid
    (the episode's last instant is the log's end keyframe either way)."""

    def __init__(self, recorder):
        self._record = recorder.record

    def record(self, force: bool = False) -> None:
        self._record()


class ArmPhysics(mujoco.Physics):
    """dm_control Physics over an ArmSim whose model holds a task scene (mjsoft.envs.arena)."""

    @classmethod
    def from_sim(cls, sim: ArmSim) -> "ArmPhysics":
        physics = cls(wrapper.MjData(sim.data))
        physics._bind(sim)
        return physics

    def load(self, sim: ArmSim) -> None:
        """Replace the model (a new episode's randomized arm or layout) in place."""
        self.arm = None
        self._reload_from_data(wrapper.MjData(sim.data))
        self._bind(sim)

    def _bind(self, sim: ArmSim) -> None:
        self.arm = sim
        self.recorder = None
        m = sim.model
        self.legacy_step = False
        self._pending = np.array(sim.data.ctrl)
        self._command = _TaskCommand(self._pending)
        self._ids = {kind: {} for kind in ("body", "geom", "site", "actuator", "joint")}
        objs = {"body": mj.mjtObj.mjOBJ_BODY, "geom": mj.mjtObj.mjOBJ_GEOM, "site": mj.mjtObj.mjOBJ_SITE,
                "actuator": mj.mjtObj.mjOBJ_ACTUATOR, "joint": mj.mjtObj.mjOBJ_JOINT}
        for kind, name in (("body", arena.PAD_BODY), ("geom", arena.PAD_GEOM), ("actuator", arena.SUCTION),
                           ("body", arena.OBJECT_BODY), ("geom", arena.OBJECT_GEOM), ("joint", arena.OBJECT_JOINT),
                           ("body", arena.CUP_BODY), ("site", arena.TARGET_SITE), ("geom", arena.FLOOR_GEOM)):
            i = mj.mj_name2id(m, objs[kind], name)
            if i >= 0:
                self._ids[kind][name] = i
        arm = [sim.actuator_index(i, k) for i, seg in enumerate(sim.spec.segments) for k in range(seg.n_actuators)]
        self.arm_actuators = np.array(arm, dtype=np.intp)
        self.ratings = command_bounds(sim).high[self.arm_actuators]

    # --- stepping ---------------------------------------------------------------------------

    def step(self, nstep: int = 1) -> None:
        """Advance `nstep` physics steps holding the current controls, through mjsoft.sim.rollout."""
        self._command.period = nstep * self.arm.model.opt.timestep
        recorder = None if self.recorder is None else _EpisodeRecording(self.recorder)
        rollout(self.arm, self._command, steps=nstep, recorder=recorder)

    def after_reset(self) -> None:
        super().after_reset()
        if getattr(self, "arm", None) is not None:  # dm_control calls this before _bind, too
            self.arm.refresh(force=True)  # the state was set by hand: ArmSim's readings recompute

    # --- what the parts of a scene are ------------------------------------------------------

    def has(self, name: str) -> bool:
        return any(name in ids for ids in self._ids.values())

    def _id(self, kind: str, name: str) -> int:
        try:
            return self._ids[kind][name]
        except KeyError:
            raise KeyError(f"this scene has no {kind} {name!r}") from None

    # --- the arm ----------------------------------------------------------------------------

    def pressures(self) -> np.ndarray:
        """Actual arm actuator pressures (Pa), spec order (segment by segment)."""
        return np.array(self.arm.data.act[self.arm_actuators])

    def set_pressure_fractions(self, fractions) -> None:
        """Command each arm actuator a fraction (0..1) of its rating, spec order."""
        self._pending[self.arm_actuators] = np.asarray(fractions) * self.ratings

    def commanded_pressures(self) -> np.ndarray:
        """The arm's pressure commands (Pa) for the next control period."""
        return np.array(self._pending[self.arm_actuators])

    def curvatures(self) -> np.ndarray:
        """Per-segment curvature as motion capture measures it (1/m), planar signed."""
        return self.arm.curvatures()

    def curvature_vectors(self) -> np.ndarray:
        """(segments, 2): kappa (cos phi, sin phi), continuous through the straight segment."""
        shapes = self.arm.segment_shapes(arc_lengths=False)
        return np.stack([shapes.curvature * np.cos(shapes.bending_plane),
                         shapes.curvature * np.sin(shapes.bending_plane)], axis=-1)

    def tip_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tip position (m, world) and rotation (3x3)."""
        return self.arm.tip_pose()

    def tip_position(self) -> np.ndarray:
        return self.arm.tip_pose()[0]

    def tip_rotation(self) -> np.ndarray:
        return self.arm.tip_pose()[1]

    # --- the gripper ------------------------------------------------------------------------

    def pad_position(self) -> np.ndarray:
        self.arm.refresh()
        return np.array(self.arm.data.xpos[self._id("body", arena.PAD_BODY)])

    def pad_rotation(self) -> np.ndarray:
        self.arm.refresh()
        return np.array(self.arm.data.xmat[self._id("body", arena.PAD_BODY)]).reshape(3, 3)

    def suction(self) -> float:
        """Suction level 0..1 (the adhesion actuator's activation)."""
        return float(self.arm.data.act[self._id("actuator", arena.SUCTION)])

    def set_suction(self, level: float) -> None:
        self._pending[self._id("actuator", arena.SUCTION)] = level

    def pad_touches_object(self) -> bool:
        """Whether the pad and the object are in contact (within the pad's adhesion margin)."""
        self.arm.refresh()
        d = self.arm.data
        pad, obj = self._id("geom", arena.PAD_GEOM), self._id("geom", arena.OBJECT_GEOM)
        if d.ncon == 0:
            return False
        pairs = d.contact.geom[:d.ncon]
        a, b = pairs[:, 0], pairs[:, 1]
        return bool(np.any(((a == pad) & (b == obj)) | ((a == obj) & (b == pad))))

    # --- the object, the cup, the target ----------------------------------------------------

    def object_position(self) -> np.ndarray:
        self.arm.refresh()
        return np.array(self.arm.data.xpos[self._id("body", arena.OBJECT_BODY)])

    def object_quaternion(self) -> np.ndarray:
        self.arm.refresh()
        return np.array(self.arm.data.xquat[self._id("body", arena.OBJECT_BODY)])

    def object_velocity(self) -> np.ndarray:
        """Linear velocity of the object's centre (m/s, world)."""
        j = self._id("joint", arena.OBJECT_JOINT)
        adr = self.arm.model.jnt_dofadr[j]
        return np.array(self.arm.data.qvel[adr:adr + 3])

    def set_object_pose(self, position, quaternion) -> None:
        j = self._id("joint", arena.OBJECT_JOINT)
        adr = self.arm.model.jnt_qposadr[j]
        self.arm.data.qpos[adr:adr + 3] = position
        self.arm.data.qpos[adr + 3:adr + 7] = quaternion

    def cup_position(self) -> np.ndarray:
        """Centre of the cup's floor (world)."""
        return np.array(self.arm.model.body_pos[self._id("body", arena.CUP_BODY)])

    def target_position(self) -> np.ndarray:
        return np.array(self.arm.model.site_pos[self._id("site", arena.TARGET_SITE)])
