"""The rigid comparison arm (004 4.2): a solid cylinder of the soft arm's envelope and a rigid
manipulator's mass, on a servoed hinge at the mount, moved along the same programmed stroke and
read the same way, through the same rollout loop."""

from __future__ import annotations

import dataclasses
import math
import time

import mujoco
import numpy as np

from mjsoft.build.generator import (
    add_fluid_off_geom,
    add_mounted_base,
    rigid_drag_boxes,
    set_fluid_options,
    set_inertial,
)
from mjsoft.build.layout import BodyLayout, Component, tube_inertia
from mjsoft.experiments.hydro.reading import PeakReading, Trial, static_wrench
from mjsoft.experiments.hydro.task import RigidArmSpec, StrokeTask
from mjsoft.sim.arm_sim import check_stable
from mjsoft.sim.rollout import CommandTable, Hold, rollout
from mjsoft.sim.wrench import Wrench, base_wrench
from mjsoft.spec.arm import ArmSpec, SpecError, pointing_quat
from mjsoft.spec.units import GRAVITY

RIGID_BASE = "rigid_base"
RIGID_LINK = "rigid_link"
RIGID_HINGE = "rigid_hinge"


def rigid_link_layout(rigid: RigidArmSpec) -> BodyLayout:
    """The rigid link as the core lays out a body: one solid cylinder of the arm's mass, its hull.

    So the rigid arm gets its mass, added mass and buoyancy by the core's one rule
    (mjsoft.build.generator.set_inertial), as every body of the soft arm does.
    """
    r, length = rigid.diameter / 2, rigid.length
    solid = Component("body", rigid.mass, np.array([0.0, 0.0, length / 2]), tube_inertia(rigid.mass, r, 0.0, length),
                      math.pi * r**2 * length, "cylinder", (r, length))
    return BodyLayout(RIGID_LINK, 0.0, -1, components=[solid])


def rigid_arm_mjspec(rigid: RigidArmSpec, spec: ArmSpec, strokes: StrokeTask) -> mujoco.MjSpec:
    """A solid cylinder of the given mass hanging from a sprung mount (the arms' base and sensor),
    on a hinge whose rotation moves its tip along the stroke direction, driven by a stiff servo.
    In water it carries its buoyancy and, where `spec.medium.added_mass`, the strip-theory added
    mass, by the same rule as the soft arm's bodies."""
    m = mujoco.MjSpec()
    m.modelname = "rigid-arm"
    m.compiler.degree = False
    opt = m.option
    opt.timestep = rigid.timestep
    # Explicit integration (the link's hinge has no damping for Euler to treat implicitly): the
    # accelerations of the forward pass, which the wrench is read from, are the ones integrated.
    # With implicitfast the stiff servo damping would be integrated implicitly and the reading
    # would belong to a motion other than the one simulated (75 % off at a 30 Hz servo, 2 ms).
    opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    opt.gravity = [0.0, 0.0, -GRAVITY] if spec.gravity else [0.0, 0.0, 0.0]
    set_fluid_options(opt, spec.medium)
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    quat = pointing_quat(spec.base.pointing)
    base = add_mounted_base(m, RIGID_BASE, spec.base.position, quat, rigid.timestep)
    # The base body is the mount flange: light and weightless, it only carries the hinge, and
    # meets no water (mjsoft.build.generator.add_fluid_off_geom).
    base.explicitinertial = True
    base.mass, base.ipos, base.inertia = 1e-4, [0, 0, 0], [1e-9, 1e-9, 1e-9]
    base.gravcomp = 1.0
    base.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.001, 0, 0], mass=0.0, density=0.0,
                  contype=0, conaffinity=0, rgba=[0.3, 0.3, 0.35, 1])
    add_fluid_off_geom(base)

    r, length = rigid.diameter / 2, rigid.length
    link = base.add_body(name=RIGID_LINK, pos=[0, 0, 0])
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.array(quat))
    arm_axis = rot.reshape(3, 3) @ [0, 0, 1]
    # Rotating by +theta about (arm axis x stroke direction) moves the tip towards +direction.
    axis = rot.reshape(3, 3).T @ np.cross(arm_axis, strokes.unit_vector)
    link.add_joint(name=RIGID_HINGE, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(axis))
    layout = rigid_link_layout(rigid)
    boxes = rigid_drag_boxes(layout, spec.medium)
    set_inertial(link, layout, spec.medium, spec.gravity, boxes)
    link.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, length / 2, 0], pos=[0, 0, length / 2],
                  mass=0.0, density=0.0, rgba=[0.5, 0.5, 0.55, 1])
    if boxes:
        add_fluid_off_geom(link)
    link.add_site(name="tip", pos=[0, 0, length])
    # Stiff servo (critically damped at servo_bandwidth about the pivot, for the inertia the link
    # carries, added mass included), with the reference velocity fed forward: the path is followed
    # closely and the wrench is that of the real motion.
    inertia_pivot = link.inertia[0] + link.mass * (length / 2) ** 2
    omega = 2 * math.pi * rigid.servo_bandwidth
    kp, kv = inertia_pivot * omega**2, 2 * inertia_pivot * omega
    pos = m.add_actuator(name="angle", target=RIGID_HINGE, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    pos.gaintype, pos.biastype = mujoco.mjtGain.mjGAIN_FIXED, mujoco.mjtBias.mjBIAS_AFFINE
    pos.gainprm[0], pos.biasprm[:3] = kp, [0.0, -kp, 0.0]
    vel = m.add_actuator(name="rate", target=RIGID_HINGE, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    vel.gaintype, vel.biastype = mujoco.mjtGain.mjGAIN_FIXED, mujoco.mjtBias.mjBIAS_AFFINE
    vel.gainprm[0], vel.biasprm[:3] = kv, [0.0, 0.0, -kv]
    return m


class RigidArmSim:
    """The rigid arm, its servo commands and the same base wrench reading as ArmSim.

    The reading is that of the forward pass of the step just taken, not refreshed to the state
    after it as ArmSim's are: the servo force depends on the command directly (the soft arm's
    actuators only through the pressure, which is state), so a refreshed reading would pair the
    new state with the old command and belong to no motion that is simulated.

    It has what mjsoft.sim.rollout asks of a simulation (model, data, time, check_stable); its
    commands are (hinge angle in rad, hinge rate in rad/s), with no range.
    """

    def __init__(self, rigid: RigidArmSpec, spec: ArmSpec, strokes: StrokeTask):
        self.rigid, self.spec = rigid, spec
        self.model = rigid_arm_mjspec(rigid, spec, strokes).compile()
        m = self.model
        self._base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, RIGID_BASE)
        self._hinge = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, RIGID_HINGE)]
        self._tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tip")
        self.mount = np.array(spec.base.position)
        self.data = mujoco.MjData(m)
        mujoco.mj_forward(m, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def angle(self) -> float:
        return float(self.data.qpos[self._hinge])

    def command(self, angle: float, rate: float) -> None:
        self.data.ctrl[:] = [angle, rate]

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data)

    def check_stable(self, since: float | None = None) -> None:
        check_stable(self.data, since)

    def base_wrench(self) -> Wrench:
        return base_wrench(self.model, self.data, self._base, self.mount)

    def tip_position(self) -> np.ndarray:
        return np.array(self.data.site_xpos[self._tip])

    def hold(self, angle: float, seconds: float) -> None:
        """Put the link at `angle`, at rest, and servo it there for `seconds`."""
        self.data.qpos[self._hinge] = angle
        self.data.qvel[:] = 0.0
        rollout(self, Hold([angle, 0.0]), steps=int(round(seconds / self.model.opt.timestep)))

    def free_swing(self, start: float, seconds: float) -> np.ndarray:
        """Turn the servo off (for good: its gains are zeroed in this model), release the link at
        rest at `start` and return the hinge angle after each step for `seconds`."""
        m, d = self.model, self.data
        m.actuator_gainprm[:] = m.actuator_biasprm[:] = 0.0
        d.qpos[self._hinge], d.qvel[:] = start, 0.0
        mujoco.mj_forward(m, d)
        angles = np.empty(int(round(seconds / m.opt.timestep)))
        for k in range(len(angles)):
            mujoco.mj_step(m, d)
            angles[k] = d.qpos[self._hinge]
        return angles


def rigid_path(amplitude: float, frequency: float, length: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hinge angle and rate that move the rigid tip along the programmed cosine stroke.

    The tip's offset along the stroke is L sin(theta) = -A/2 cos(2 pi f t): the same end points A
    apart, the same timing, as a rigid manipulator's planned point-to-point motion.
    """
    omega = 2 * math.pi * frequency
    offset = -amplitude / 2 * np.cos(omega * t)
    speed = amplitude / 2 * omega * np.sin(omega * t)
    angle = np.arcsin(offset / length)
    return angle, speed / (length * np.cos(angle))


def run_rigid_trial(rigid: RigidArmSpec, spec: ArmSpec, strokes: StrokeTask, amplitude: float,
                    frequency: float) -> Trial:
    """The rigid arm on the programmed stroke (zeroed hanging at rest, held at the start, then
    `strokes.cycles` cycles), read the same way as the soft arm."""
    wall = time.perf_counter()
    if amplitude / 2 >= rigid.length:
        raise SpecError(f"rigid.length: a {rigid.length:g} m arm cannot reach {amplitude / 2:g} m either side")
    sim = RigidArmSim(rigid, spec, strokes)
    sim.hold(0.0, 1.0)
    zero = sim.base_wrench()
    h = sim.model.opt.timestep
    times = h * np.arange(1, int(round(strokes.cycles / frequency / h)) + 1)
    angles, rates = rigid_path(amplitude, frequency, rigid.length, times)
    sim.hold(float(rigid_path(amplitude, frequency, rigid.length, np.zeros(1))[0][0]), 1.0)
    reading = PeakReading(zero)
    direction = strokes.unit_vector
    offsets = np.empty(len(times))

    def read(k: int) -> None:  # after step k: the forward pass of that step (see RigidArmSim)
        reading.add(sim.base_wrench(), static_wrench(sim.model, sim.data, sim.mount))
        offsets[k] = direction @ (sim.tip_position() - sim.mount)

    rollout(sim, CommandTable(np.stack([angles, rates], axis=1), [0, 1], 2, h), steps=len(times),
            sample_at=range(1, len(times) + 1), on_sample=read)
    return dataclasses.replace(reading.trial(float(np.ptp(offsets)), 0.0), wall_time=time.perf_counter() - wall)
