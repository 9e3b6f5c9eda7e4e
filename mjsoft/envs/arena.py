"""The task scenes: an arm, a tank, a suction gripper, an object and a cup, as one MjSpec.

The arm's own MjSpec (mjsoft.build.generator.arm_mjspec, the one place a spec becomes MuJoCo)
is the parent: it keeps the arm's element names (so ArmSim and the logs find them) and its
options (time step, integrator, medium). Everything a task adds is built as its own small
MjSpec and attached with MjSpec attachment under a prefix:

    gripper/   a suction pad attached at the arm's tip site, driven by MuJoCo's `adhesion`
               actuator (the pad pulls on what it touches; contact and friction do the rest)
    tank/      floor and walls (boxes, so a viewer of the log's scene draws them)
    object/    a shell-sized free body on the floor
    cup/       a ring of wall pieces on a base plate
    target/    a marker site (reach)

Contact is turned back on (the bare arm model has it off). Arm geoms are contype 2 /
conaffinity 1 and the task's are 1 / 1, so the arm touches the scene and never itself.
Bodies in the water get the same added mass and buoyancy rule as the arm's
(mjsoft.build.generator.set_inertial): mass + m_A, gravcomp (rho V + m_A) / (m + m_A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from mjsoft.build.generator import arm_mjspec
from mjsoft.build.names import TIP_SITE
from mjsoft.logs.render import add_backdrop
from mjsoft.spec.arm import ArmSpec, quantity

GRIPPER, TANK, OBJECT, CUP, TARGET = "gripper/", "tank/", "object/", "cup/", "target/"
PAD_BODY, PAD_GEOM, SUCTION = GRIPPER + "pad", GRIPPER + "pad", GRIPPER + "suction"
OBJECT_BODY, OBJECT_GEOM, OBJECT_JOINT = OBJECT + "shell", OBJECT + "shell", OBJECT + "free"
CUP_BODY, TARGET_SITE, FLOOR_GEOM = CUP + "cup", TARGET + "target", TANK + "floor"

SCENE_RGBA = {"floor": (0.55, 0.5, 0.42, 1.0), "wall": (0.6, 0.7, 0.75, 0.25), "cup": (0.85, 0.85, 0.9, 1.0),
              "object": (0.95, 0.55, 0.35, 1.0), "pad": (0.15, 0.15, 0.18, 1.0), "target": (0.1, 0.9, 0.2, 0.6)}


@dataclass(frozen=True)
class GripperSpec:
    """A soft suction pad at the tip, beyond the tip payload (the spec's `tip`, 004's gripper lump).

    The adhesion actuator pulls the pad onto whatever it touches with up to `suction_force`; the
    vacuum builds and decays with the first-order lag `suction_lag` (its activation is the
    suction level, 0..1). Friction between pad and object then carries the object sideways.
    """

    radius: float = quantity("length", ">0", 0.014, doc="pad radius")
    half_height: float = quantity("length", ">0", 0.004, doc="pad half thickness")
    suction_force: float = quantity("force", ">0", 1.0, doc="adhesion force at full suction")
    suction_lag: float = quantity("time", ">0", 0.15, doc="vacuum build-up and release time constant")
    friction: float = quantity("", ">0", 1.2, doc="sliding friction of the soft pad")


@dataclass(frozen=True)
class ObjectSpec:
    """A shell-sized object: a flattened ellipsoid, a little denser than water."""

    radius: float = quantity("length", ">0", 0.02, doc="half width (40 mm across)")
    half_height: float = quantity("length", ">0", 0.01, doc="half height")
    density: float = quantity("density", ">0", 1200.0)
    friction: float = quantity("", ">0", 0.8)

    @property
    def volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.radius**2 * self.half_height

    @property
    def mass(self) -> float:
        return self.density * self.volume


@dataclass(frozen=True)
class CupSpec:
    """A cup on the floor: a base plate and a ring of wall pieces."""

    inner_radius: float = quantity("length", ">0", 0.032)
    wall_height: float = quantity("length", ">0", 0.018)
    wall_thickness: float = quantity("length", ">0", 0.004)
    pieces: int = 12


@dataclass(frozen=True)
class TankSpec:
    """A tank in world coordinates: floor top at `floor_height`, walls `half_size` from the centre."""

    floor_height: float = quantity("length", "", 0.285, doc="world z of the floor's top")
    half_size: float = quantity("length", ">0", 0.25, doc="half width of the square tank")
    wall_height: float = quantity("length", ">0", 0.45)
    thickness: float = quantity("length", ">0", 0.01)


@dataclass(frozen=True)
class Layout:
    """Where an episode puts things (world frame, m); None leaves a part out."""

    object_xy: tuple[float, float] | None = None
    object_yaw: float = 0.0
    cup_xy: tuple[float, float] | None = None
    target: tuple[float, float, float] | None = None


def pad_offset(spec: ArmSpec, gripper: GripperSpec) -> float:
    """Distance along the tip axis from the tip site to the pad's centre (past the tip payload)."""
    payload = 0.0
    if spec.tip is not None and spec.tip.volume > 0:
        payload = 2.0 * (3.0 * spec.tip.volume / (4.0 * math.pi)) ** (1.0 / 3.0)
    return payload + gripper.half_height


def _in_water(body, spec: ArmSpec, mass: float, volume: float, added: float) -> None:
    """Mass, added mass and buoyancy of a rigid task body (the arm's rule, set_inertial)."""
    rho = spec.medium.density
    added = added if spec.medium.added_mass else 0.0
    body.mass = mass + added
    if spec.gravity:
        body.gravcomp = (rho * volume + added) / (mass + added)


def gripper_mjspec(spec: ArmSpec, gripper: GripperSpec) -> mujoco.MjSpec:
    g = mujoco.MjSpec()
    # The pad adds no mass of its own: the spec's tip payload is the gripper's mass and volume.
    pad = g.worldbody.add_body(name="pad", pos=[0.0, 0.0, pad_offset(spec, gripper)])
    pad.add_geom(name="pad", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[gripper.radius, gripper.half_height, 0],
                 mass=0.0, density=0.0, rgba=list(SCENE_RGBA["pad"]), friction=[gripper.friction, 0.005, 0.0001],
                 # The adhesion acts once the pad is within the margin (gap 0: no contact force before
                 # touching), as a suction cup draws in what it is pressed against.
                 margin=0.003, gap=0.003)
    act = g.add_actuator(name="suction", target="pad", trntype=mujoco.mjtTrn.mjTRN_BODY)
    act.set_to_adhesion(gain=gripper.suction_force)
    act.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
    act.dynprm[0] = gripper.suction_lag
    act.ctrllimited, act.ctrlrange = True, [0.0, 1.0]
    return g


def tank_mjspec(tank: TankSpec) -> mujoco.MjSpec:
    t = mujoco.MjSpec()
    w, h, th = tank.half_size, tank.wall_height, tank.thickness
    z0 = tank.floor_height
    t.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_BOX, size=[w, w, th / 2],
                         pos=[0, 0, z0 - th / 2], rgba=list(SCENE_RGBA["floor"]))
    for k, (x, y, sx, sy) in enumerate([(w, 0, th / 2, w), (-w, 0, th / 2, w), (0, w, w, th / 2), (0, -w, w, th / 2)]):
        t.worldbody.add_geom(name=f"wall{k}", type=mujoco.mjtGeom.mjGEOM_BOX, size=[sx, sy, h / 2],
                             pos=[x, y, z0 + h / 2], rgba=list(SCENE_RGBA["wall"]))
    return t


def object_mjspec(spec: ArmSpec, obj: ObjectSpec, tank: TankSpec, xy, yaw: float) -> mujoco.MjSpec:
    o = mujoco.MjSpec()
    quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    body = o.worldbody.add_body(name="shell", pos=[xy[0], xy[1], tank.floor_height + obj.half_height + 1e-4],
                                quat=quat)
    body.add_freejoint(name="free")
    geom = body.add_geom(name="shell", type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
                         size=[obj.radius, obj.radius, obj.half_height], rgba=list(SCENE_RGBA["object"]),
                         friction=[obj.friction, 0.005, 0.0001], density=obj.density)
    geom.fluid_ellipsoid = 1.0
    a, c = obj.radius, obj.half_height
    body.explicitinertial = True
    body.ipos, body.iquat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]  # unset, they follow body pos when attached
    inertia = obj.mass / 5.0 * np.array([a * a + c * c, a * a + c * c, 2 * a * a])
    body.inertia = list(inertia)
    # Added mass of a sphere of the same volume (rho V / 2), isotropic at the COM: MuJoCo's body
    # mass is a scalar (a flat disc's is larger broadside than edgewise).
    _in_water(body, spec, obj.mass, obj.volume, 0.5 * spec.medium.density * obj.volume)
    return o


def cup_mjspec(cup: CupSpec, tank: TankSpec, xy) -> mujoco.MjSpec:
    c = mujoco.MjSpec()
    body = c.worldbody.add_body(name="cup", pos=[xy[0], xy[1], tank.floor_height])
    r, h, th, n = cup.inner_radius, cup.wall_height, cup.wall_thickness, cup.pieces
    rgba = list(SCENE_RGBA["cup"])
    body.add_geom(name="base", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r + th, 0.001, 0], pos=[0, 0, 0.001],
                  rgba=rgba)
    half_chord = (r + th) * math.tan(math.pi / n)
    for k in range(n):
        angle = 2 * math.pi * k / n
        body.add_geom(name=f"wall{k}", type=mujoco.mjtGeom.mjGEOM_BOX, size=[th / 2, half_chord, h / 2],
                      pos=[(r + th / 2) * math.cos(angle), (r + th / 2) * math.sin(angle), h / 2],
                      quat=[math.cos(angle / 2), 0, 0, math.sin(angle / 2)], rgba=rgba)
    return c


def target_mjspec(position) -> mujoco.MjSpec:
    t = mujoco.MjSpec()
    t.worldbody.add_site(name="target", pos=list(position), size=[0.01, 0, 0], rgba=list(SCENE_RGBA["target"]))
    return t


def task_mjspec(spec: ArmSpec, layout: Layout, *, gripper: GripperSpec | None = None, tank: TankSpec | None = None,
                obj: ObjectSpec = ObjectSpec(), cup: CupSpec = CupSpec()) -> mujoco.MjSpec:
    """The arm of `spec` with the parts of a task attached, contact on."""
    m = arm_mjspec(spec)
    m.modelname = f"{spec.name}-task"
    if gripper is not None:
        m.attach(gripper_mjspec(spec, gripper), site=m.site(TIP_SITE), prefix=GRIPPER)
    parts = []
    if tank is not None:
        parts.append((tank_mjspec(tank), TANK))
        if layout.object_xy is not None:
            parts.append((object_mjspec(spec, obj, tank, layout.object_xy, layout.object_yaw), OBJECT))
        if layout.cup_xy is not None:
            parts.append((cup_mjspec(cup, tank, layout.cup_xy), CUP))
    if layout.target is not None:
        parts.append((target_mjspec(layout.target), TARGET))
    for child, prefix in parts:
        m.attach(child, frame=m.worldbody.add_frame(), prefix=prefix)
    m.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    add_backdrop(m, spec.medium.kind, 1280, 960)
    return m
