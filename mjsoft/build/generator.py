"""The one place that turns an ArmSpec into MuJoCo (through mujoco.MjSpec).

What each element stands for:
- plate -> body; neighbouring plates joined by an axial slide and one (planar) or two (spatial)
  bending hinges at the middle of their interval, so a segment bends and shortens;
- actuator -> a fixed tendon over its segment's joints, length change dl = sum(slide - x * bend)
  (x its offset from the centre line: the length of a fibre of a bent continuum, exact to first
  order in each interval), driven by a `general` actuator: force = gain(dl) * pressure, the
  spec's affine characterization, with a first-order lag (dyntype filterexact: the activation is
  the actual pressure);
- the elastomer's passive force -EA e of every actuator, and the body's EI, EA -> joint stiffness
  (EA n / d on the slide, EA sum(x^2) / d on a hinge, + EI / d): the same energy as a spring per
  actuator and interval, since the actuators sit symmetrically about the centre line;
- an inextensible backbone (003's arm) -> no axial slide (the tendons then run over the hinges
  only), the rod's EI / d on the hinges;
- water -> drag boxes: weightless proxy bodies whose inertia box makes MuJoCo's inertia-box fluid
  model give each wetted body its cross-flow drag and skin friction (mjsoft.build.fluid), the tip
  payload MuJoCo's ellipsoid model with a sphere's drag; buoyancy as body gravcomp (the fluid
  models have none) and the strip-theory added mass in each body's mass;
- the base -> a free body with a heavy armature (the mount) held at the mount point by a stiff
  spring and damper on that free joint, so that the spring and damper force is the full base
  wrench, fluid and buoyancy included (a force sensor reads cfrc_int, which leaves them out).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from mjsoft.build.fluid import DragBox, Hull, Medium, body_drag, drag_boxes, sphere_drag
from mjsoft.build.layout import BodyLayout, actuator_xy, arm_layout
from mjsoft.build.names import (
    BASE_JOINT,
    TIP_SITE,
    actuator_name,
    drag_body_name,
    joint_names,
    pressure_tendon_name,
    site_name,
)
from mjsoft.spec.actuator import gain_parameters
from mjsoft.spec.arm import ArmSpec, MediumSpec, SegmentSpec, pointing_quat
from mjsoft.spec.units import GRAVITY

# Arm geoms are contype 2 / conaffinity 1: they never collide with each other, and collide with
# anything a task adds with the default contype 1 / conaffinity 1.
ARM_CONTYPE, ARM_CONAFFINITY = 2, 1

# Inertia (kg on the translations, kg m^2 on the rotations) given to the free base joint: it
# stands for the mount and carriage. Heavy and weightless, it keeps the mount spring's give (the
# spring is as stiff as the step allows: natural frequency 1 / dt) far below a micrometre, and
# the base wrench stays exact because the sensor reading adds the mount's inertial term back
# (mjsoft.sim.wrench.mount_generalized_force).
BASE_ARMATURE = 1000.0

# Mass of a drag box (a proxy body, mjsoft.build.fluid): only the shape of its inertia matters to
# MuJoCo's inertia-box model, so it is light; it is taken out of its body's mass, so the arm's
# mass, centre of mass and inertia are unchanged.
DRAG_BOX_MASS = 1e-6

INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}

ACTUATOR_RGBA = [(0.85, 0.25, 0.2, 1.0), (0.2, 0.4, 0.85, 1.0), (0.25, 0.7, 0.3, 1.0)]
PLATE_RGBA = (0.75, 0.75, 0.72, 1.0)
DEAD_RGBA = (0.45, 0.45, 0.45, 1.0)
BODY_RGBA = (0.9, 0.8, 0.6, 0.6)


# --- building -----------------------------------------------------------------------------------


def arm_mjspec(spec: ArmSpec) -> mujoco.MjSpec:
    """Build the MjSpec of an arm: bodies, joints, tendons, actuators, options."""
    m = mujoco.MjSpec()
    m.modelname = spec.name
    m.compiler.degree = False
    _set_options(m, spec)
    _add_visual_world(m, spec)

    layouts = arm_layout(spec)
    hull = hull_of(spec) if wet(spec.medium) else None
    parent, parent_z = m.worldbody, None
    for lay in layouts:
        if parent_z is None:
            body = add_mounted_base(m, lay.name, spec.base.position, pointing_quat(spec.base.pointing),
                                    spec.simulation.timestep)
        else:
            body = parent.add_body(name=lay.name, pos=[0.0, 0.0, lay.origin_z - parent_z])
            for name, kind, axis, stiffness, damping in joint_values(spec, lay):
                body.add_joint(name=name, type=kind, axis=axis, stiffness=[stiffness, 0.0, 0.0],
                               damping=[damping, 0.0, 0.0])
        boxes = drag_boxes_of(spec, lay, hull) if hull is not None else []
        set_inertial(body, lay, spec.medium, spec.gravity, boxes)
        _add_geoms_and_sites(body, spec, lay, hull)
        parent, parent_z = body, lay.origin_z

    last = layouts[-1]
    parent.add_site(name=TIP_SITE, pos=[0.0, 0.0, spec.rest_length - last.origin_z], size=[0.004, 0, 0],
                    rgba=[1, 0.8, 0, 1])
    _add_tendons_and_actuators(m, spec)
    return m


def add_mounted_base(m: mujoco.MjSpec, name: str, position, quat, timestep: float):
    """A free body at the mount point held there by a stiff spring and damper: the mount and its sensor.

    The free joint's armature stands for the mount and carriage; its spring (as stiff as the time
    step allows, natural frequency 1 / dt) and critical damping hold the base, and their force is
    the full wrench on the mount (fluid and buoyancy included), read by
    mjsoft.sim.wrench.mount_wrench. (A weld equality did the same through the constraint solver,
    at about a fifth of a step's time.) Returns the body, to which the caller adds the arm.
    """
    body = m.worldbody.add_body(name=name, pos=list(position), quat=list(quat))
    base_joint = body.add_freejoint(name=BASE_JOINT)
    base_joint.armature = BASE_ARMATURE
    stiffness = BASE_ARMATURE / timestep**2
    base_joint.stiffness = [stiffness, 0.0, 0.0]
    base_joint.damping = [2.0 * math.sqrt(stiffness * BASE_ARMATURE), 0.0, 0.0]
    return body


def arm_model(spec: ArmSpec) -> mujoco.MjModel:
    """The compiled model of an arm: the same as arm_mjspec(spec).compile(), bit for bit.

    Arms that differ only in the values manufacturing spread changes (mjsoft.spec.variation:
    stiffness, actuator area, masses, damping, lags, actuator offsets) share one MjSpec, built
    once per process: this arm's values are written into it and MuJoCo compiles it, instead of
    building the MjSpec again (mjsoft.build.structure; a dataset builds one arm per sweep).
    """
    from mjsoft.build.structure import shared_structure  # which imports this module

    structure, values = shared_structure(spec)
    return structure.model(values)


def arm_mjcf(spec: ArmSpec) -> str:
    """The MJCF text of an arm, loadable by mujoco.MjModel.from_xml_string (as arm_mjspec's)."""
    from mjsoft.build.structure import shared_structure

    structure, values = shared_structure(spec)
    return structure.mjcf(values)


def arm_model_and_mjcf(spec: ArmSpec) -> tuple[mujoco.MjModel, str]:
    """arm_model and arm_mjcf of an arm, from one compile (a log needs both)."""
    from mjsoft.build.structure import shared_structure

    structure, values = shared_structure(spec)
    return structure.model(values), structure.mjcf(values)


def wet(medium: MediumSpec) -> bool:
    """Whether the medium's drag acts on the arm (MuJoCo's fluid models run)."""
    return medium.fluid_forces and medium.density > 0


def _set_options(m: mujoco.MjSpec, spec: ArmSpec) -> None:
    opt = m.option
    opt.timestep = spec.simulation.timestep
    opt.integrator = INTEGRATORS[spec.simulation.integrator]
    opt.gravity = [0.0, 0.0, -GRAVITY] if spec.gravity else [0.0, 0.0, 0.0]
    set_fluid_options(opt, spec.medium)
    # The arm never touches itself; a task that adds objects turns contact back on.
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    # A diverging run keeps its non-finite state (and its time) for ArmSim.check_stable to report,
    # instead of MuJoCo silently restarting it from qpos0.
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    # nv stays small (tens of dofs): the dense path is the faster one and keeps results identical
    # whatever the machine picks for "auto".
    opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE


def set_fluid_options(opt, medium: MediumSpec) -> None:
    """MuJoCo's medium for the drag boxes and the tip sphere (mjsoft.build.fluid).

    MuJoCo's fluid models run when the density is non-zero; buoyancy and added mass read the
    spec's medium density themselves. Its viscosity only adds Stokes' drag (Re < 10) to every
    body, which the drag coefficients already hold at the arm's Reynolds numbers: it stays zero.
    """
    opt.density = medium.density if wet(medium) else 0.0
    opt.viscosity = 0.0
    opt.wind = list(medium.current)


def _add_visual_world(m: mujoco.MjSpec, spec: ArmSpec) -> None:
    pos = np.array(spec.base.position)
    m.worldbody.add_light(name="key", pos=[0.6, -0.8, pos[2] + 0.8], dir=[-0.5, 0.7, -0.8], diffuse=[0.7, 0.7, 0.7])
    mount_dir = 1.0 if spec.base.pointing == "down" else -1.0
    m.worldbody.add_geom(name="mount", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.06, 0.03, 0.01],
                         pos=list(pos + [0, 0, mount_dir * 0.012]), rgba=[0.3, 0.3, 0.35, 1],
                         contype=0, conaffinity=0)
    length = spec.rest_length
    centre = pos - [0, 0, mount_dir * length / 2]
    m.worldbody.add_camera(name="side", pos=list(centre + [0, -2.2 * length - 0.3, 0]),
                           xyaxes=[1, 0, 0, 0, 0, 1], fovy=45)


def joint_coefficients(seg: SegmentSpec) -> tuple[np.ndarray, np.ndarray]:
    """Per actuator, the change of its length per unit of each joint of an interval (slide, hinges).

    A hinge about y by b shortens a fibre at x by x b, one about x by a lengthens a fibre at y by
    y a: (n_actuators, joints per interval), joint order as mjsoft.build.names.joint_names. Also
    returns the joint stiffness per unit EA / d that the actuators' passive force gives each joint.
    An inextensible segment (a backbone) has no slide: its column is left out.
    """
    xy = actuator_xy(seg)
    ones = np.ones(len(xy))
    if seg.layout == "planar":
        coef = np.stack([ones, -xy[:, 0]], axis=1)
    else:
        coef = np.stack([ones, xy[:, 1], -xy[:, 0]], axis=1)
    if not seg.extensible:
        coef = coef[:, 1:]
    # Energy 1/2 (EA / d) sum_k (coef_k . q)^2 = 1/2 (EA / d) q^T (C^T C) q; C^T C is diagonal for
    # actuators placed symmetrically about the centre line (two at +-x, or three at 120 degrees).
    return coef, np.sum(coef**2, axis=0)


def joint_values(spec: ArmSpec, lay: BodyLayout) -> list[tuple[str, int, list[float], float, float]]:
    """(name, type, axis, stiffness, damping) of the joints between a body and its parent."""
    seg_index = lay.segment
    seg = spec.segments[seg_index]
    index = lay.stations[0].plate  # interval between plates index-1 and index
    names = joint_names(seg_index, index, seg.layout, axial=seg.extensible)
    bends = len(names) - 1 if seg.extensible else len(names)
    d = seg.plate_spacing
    _, per_joint = joint_coefficients(seg)
    # The actuators' elastomer: a spring of stiffness EA / d per actuator and interval, on the
    # joints (exact for the symmetric layouts, see joint_coefficients). Its Kelvin-Voigt damping
    # sits on the joints too, where Euler integrates it implicitly (explicit damping of these
    # light plates limits the step to well under a millisecond).
    k = seg.actuator.passive_stiffness / d
    stiffness = k * per_joint
    damping = stiffness * seg.actuator.damping_time
    slides = 1 if seg.extensible else 0
    if seg.body is not None:
        body_stiffness = np.array([seg.body.axial_stiffness] * slides + [seg.body.bending_stiffness] * bends) / d
        stiffness = stiffness + body_stiffness
        damping = damping + body_stiffness * seg.body.damping_time
    if seg.backbone is not None:
        # An inextensible rod: no slide at all (a stiff one would only shorten the time step).
        rod = seg.backbone.bending_stiffness / d
        stiffness = stiffness + rod
        damping = damping + rod * seg.backbone.damping_time
    axes = [[0, 0, 1]] * slides + ([[0, 1, 0]] if seg.layout == "planar" else [[1, 0, 0], [0, 1, 0]])
    kinds = [mujoco.mjtJoint.mjJNT_SLIDE] * slides + [mujoco.mjtJoint.mjJNT_HINGE] * bends
    return [(name, kind, axis, float(kj), float(cj))
            for name, kind, axis, kj, cj in zip(names, kinds, axes, stiffness, damping)]


def hull_of(spec: ArmSpec) -> Hull:
    """The arm's wetted cylinders (each diameter's whole length along the arm) in its medium."""
    lengths: dict[float, float] = {}
    for seg in spec.segments:
        if seg.body is not None:
            key = round(seg.body.diameter, 9)
            lengths[key] = lengths.get(key, 0.0) + seg.length + seg.dead_length
        else:
            key = round(seg.actuator.outer_diameter, 9)
            lengths[key] = max(lengths.get(key, 0.0), seg.length)
        if seg.backbone is not None:
            key = round(seg.backbone.diameter, 9)
            lengths[key] = max(lengths.get(key, 0.0), seg.length)
    med = spec.medium
    return Hull(Medium(med.density, med.viscosity, med.reference_speed), lengths)


def _wetted(spec: ArmSpec, lay: BodyLayout, comp) -> bool:
    """Components that meet the water, but the tip payload (a sphere geom of its own): plates
    inside an elastomer body are slices of it and meet none."""
    if comp.kind == "tip" or comp.shape == "none":
        return False
    return not (comp.kind == "plate" and _segment_of(spec, lay, comp).body is not None)


def drag_boxes_of(spec: ArmSpec, lay: BodyLayout, hull: Hull) -> list[DragBox]:
    """The drag boxes of one body (mjsoft.build.fluid), centres in the arm frame."""
    wetted = [c for c in lay.components if _wetted(spec, lay, c)]
    round_hull = any(c.kind == "body" for c in wetted)
    return [box for areas in body_drag(wetted, hull) for box in drag_boxes(areas, round_hull)]


def _box_inertia(box: DragBox) -> np.ndarray:
    ax, ay, az = box.size
    local = DRAG_BOX_MASS / 12.0 * np.diag([ay**2 + az**2, ax**2 + az**2, ax**2 + ay**2])
    c, s = math.cos(box.angle), math.sin(box.angle)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return rot @ local @ rot.T


@dataclass(frozen=True)
class Inertial:
    """A body's inertial as MuJoCo takes it: mass, COM (body frame), principal inertia and frame, gravcomp."""

    mass: float
    ipos: np.ndarray
    inertia: np.ndarray
    iquat: np.ndarray
    gravcomp: float


def body_inertial(lay: BodyLayout, medium: MediumSpec, gravity: bool, boxes=()) -> Inertial:
    """The one rule for every body in water (the arms here, the rigid comparison arm of
    mjsoft.experiments.hydro): mass and inertia of the layout's components about their COM; plus, where
    `medium.added_mass`, the strip-theory added mass `lay.added_mass(rho)`; plus buoyancy; less
    the drag boxes' mass and inertia (mjsoft.build.fluid), so that the body and its boxes together
    have the layout's mass, centre of mass and inertia."""
    mass = lay.mass
    if mass <= 0:
        raise ValueError(f"body {lay.name}: has no mass; give its plate or actuator a density")
    rho = medium.density
    # Added mass: MuJoCo's fluid models never apply -m_A dv/dt, so a body would accelerate
    # through water as if through air. The body carries the strip-theory added mass instead, at
    # its COM (translation only: MuJoCo's body mass is a scalar, so the axial added mass of these
    # slender pieces is overstated).
    added = lay.added_mass(rho) if medium.added_mass else 0.0
    # First and second moments about the arm-frame origin: the components, the added mass at
    # their COM, less the boxes (one array operation per body: a dataset lays out an arm a sweep).
    parts = lay.components
    masses = np.array([c.mass for c in parts])
    points = np.array([c.com for c in parts])
    com = masses @ points / mass
    second = (np.sum([c.inertia for c in parts], axis=0) + _point_moment(masses, points)
              + _point_moment(np.array([added]), com[None, :]))
    first = mass * com + added * com
    body_mass = mass + added
    if len(boxes):
        centres = np.array([box.centre for box in boxes], dtype=float)
        box_masses = np.full(len(boxes), DRAG_BOX_MASS)
        body_mass -= box_masses.sum()
        first = first - box_masses @ centres
        second = second - np.sum([_box_inertia(box) for box in boxes], axis=0) - _point_moment(box_masses, centres)
    own_com = first / body_mass
    inertia = second - _point_moment(np.array([body_mass]), own_com[None, :])
    principal, iquat = _principal(inertia)
    # Buoyancy: the medium pushes up with rho V g; gravcomp cancels that share of gravity, and all
    # of the added mass's, so body and boxes weigh (m - rho V) g. It acts at the body's COM rather
    # than the centre of volume; they differ by the plates' offset from the tubes, neglected.
    gravcomp = (rho * lay.volume + added) / body_mass if gravity else 0.0
    return Inertial(body_mass, own_com - [0, 0, lay.origin_z], principal, iquat, gravcomp)


def _point_moment(masses: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Second moment of point masses about the origin: sum m (|r|^2 1 - r r^T)."""
    weighted = points * masses[:, None]
    return np.eye(3) * np.sum(weighted * points) - weighted.T @ points


def _principal(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal moments and frame (w, x, y z) of a 3x3 inertia. The arms' bodies are symmetric:
    their inertia is diagonal to round-off, and keeps the body's axes (a frame that does not
    depend on the values, see arm_model)."""
    off = np.abs(inertia - np.diag(np.diag(inertia))).max()
    if off <= 1e-12 * np.trace(inertia):
        return np.diag(inertia).copy(), np.array([1.0, 0.0, 0.0, 0.0])
    values, vectors = np.linalg.eigh(inertia)
    if np.linalg.det(vectors) < 0:
        vectors[:, 2] = -vectors[:, 2]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, vectors.reshape(9))
    return values, quat


def write_inertial(body, inertial: Inertial) -> None:
    body.explicitinertial = True
    body.mass = inertial.mass
    body.ipos = list(inertial.ipos)
    body.inertia = list(inertial.inertia)
    body.iquat = list(inertial.iquat)
    body.gravcomp = inertial.gravcomp


def set_inertial(body, lay: BodyLayout, medium: MediumSpec, gravity: bool, boxes: list[DragBox] = ()) -> None:
    """Give an MjSpec body the inertial of `body_inertial` and its drag boxes as child bodies."""
    write_inertial(body, body_inertial(lay, medium, gravity, boxes))
    for k, box in enumerate(boxes):
        proxy = body.add_body(name=drag_body_name(lay.name, k), pos=list(np.asarray(box.centre) - [0, 0, lay.origin_z]))
        proxy.explicitinertial = True
        proxy.mass = DRAG_BOX_MASS
        proxy.ipos = [0.0, 0.0, 0.0]
        ax, ay, az = box.size
        proxy.inertia = [DRAG_BOX_MASS / 12.0 * (ay**2 + az**2), DRAG_BOX_MASS / 12.0 * (ax**2 + az**2),
                         DRAG_BOX_MASS / 12.0 * (ax**2 + ay**2)]
        proxy.iquat = [math.cos(box.angle / 2), 0.0, 0.0, math.sin(box.angle / 2)]


def add_fluid_off_geom(body) -> None:
    """A body whose drag comes from its drag boxes must not get MuJoCo's inertia-box drag of its
    own inertia: MuJoCo gives a body the ellipsoid model instead as soon as one of its geoms has
    fluidshape="ellipsoid". This geom is that one, a 10 um sphere with every coefficient zero
    (its potential-flow added mass, which cannot be scaled, is 2e-12 kg)."""
    geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[1e-5, 0, 0], mass=0.0, density=0.0,
                         contype=0, conaffinity=0, group=5, rgba=[0, 0, 0, 0])
    geom.fluid_ellipsoid = 1.0
    geom.fluid_coefs = [0.0, 0.0, 0.0, 0.0, 0.0]


@dataclass(frozen=True)
class GeomValue:
    """A geom of an arm body: what creates it, and its position (which the spread moves)."""

    type: int
    size: list[float]
    pos: np.ndarray
    rgba: tuple
    sphere_drag: float | None = None  # the tip payload's C_D / 2 in MuJoCo's ellipsoid model


def geom_values(spec: ArmSpec, lay: BodyLayout, hull: Hull | None) -> list[GeomValue]:
    """The geoms of a body in order: one per shaped component (body frame)."""
    colours = {"plate": PLATE_RGBA, "body": BODY_RGBA, "backbone": DEAD_RGBA, "dead": DEAD_RGBA, "tip": DEAD_RGBA}
    out = []
    for comp in lay.components:
        if comp.shape == "none":
            continue
        rgba = ACTUATOR_RGBA[comp.actuator % len(ACTUATOR_RGBA)] if comp.kind == "tube" else colours[comp.kind]
        pos = np.array([comp.com[0], comp.com[1], comp.com[2] - lay.origin_z])
        if comp.shape == "box":
            out.append(GeomValue(mujoco.mjtGeom.mjGEOM_BOX, [v / 2 for v in comp.size], pos, rgba))
        elif comp.shape == "sphere":
            drag = None
            if hull is not None and comp.kind == "tip":
                # The tip payload meets the water as a sphere: MuJoCo's ellipsoid model on a sphere
                # is a pure drag rho C_blunt pi R^2 |v| v = 1/2 rho C_D pi R^2 |v| v (no Kutta lift;
                # Magnus lift and spin drag left out: mjsoft.build.fluid).
                drag = sphere_drag(hull.medium.re(2 * comp.size[0])) / 2
            out.append(GeomValue(mujoco.mjtGeom.mjGEOM_SPHERE, [comp.size[0], 0, 0], pos, rgba, drag))
        else:
            radius, length = comp.size
            out.append(GeomValue(mujoco.mjtGeom.mjGEOM_CYLINDER, [radius, length / 2, 0], pos, rgba))
    return out


def site_values(spec: ArmSpec, lay: BodyLayout) -> list[tuple[str, np.ndarray, float, tuple]]:
    """(name, position in the body frame, size, rgba) of a body's sites: plate centres (motion
    capture) and the actuators' routing points on each plate (drawn in the logs' scene)."""
    out = []
    for st in lay.stations:
        seg = spec.segments[st.segment]
        z = st.z - lay.origin_z
        out.append((site_name(st.segment, st.plate), np.array([0.0, 0.0, z]), 0.003, (1, 1, 1, 1)))
        for k, (x, y) in enumerate(actuator_xy(seg)):
            out.append((site_name(st.segment, st.plate, k), np.array([x, y, z]), 0.002,
                        ACTUATOR_RGBA[k % len(ACTUATOR_RGBA)]))
    return out


def _add_geoms_and_sites(body, spec: ArmSpec, lay: BodyLayout, hull: Hull | None) -> None:
    common = dict(contype=ARM_CONTYPE, conaffinity=ARM_CONAFFINITY, mass=0.0, density=0.0)
    geoms = geom_values(spec, lay, hull)
    for g in geoms:
        geom = body.add_geom(type=g.type, size=g.size, pos=list(g.pos), rgba=g.rgba, **common)
        if g.sphere_drag is not None:
            geom.fluid_ellipsoid = 1.0
            geom.fluid_coefs = [g.sphere_drag, 0.0, 0.0, 0.0, 0.0]
    if hull is not None and not any(g.sphere_drag is not None for g in geoms):
        add_fluid_off_geom(body)
    for name, pos, size, rgba in site_values(spec, lay):
        body.add_site(name=name, pos=list(pos), size=[size, 0, 0], rgba=rgba)


def _segment_of(spec: ArmSpec, lay: BodyLayout, comp) -> SegmentSpec:
    """The segment a plate component belongs to (a junction body holds plates of two segments)."""
    station = min(lay.stations, key=lambda st: abs(st.z - comp.com[2]))
    return spec.segments[station.segment]


def _add_tendons_and_actuators(m: mujoco.MjSpec, spec: ArmSpec) -> None:
    for i, seg in enumerate(spec.segments):
        act = seg.actuator
        coef, _ = joint_coefficients(seg)
        for k in range(seg.n_actuators):
            rgba = ACTUATOR_RGBA[k % len(ACTUATOR_RGBA)]
            tendon = m.add_tendon(name=pressure_tendon_name(i, k), rgba=list(rgba))
            for j in range(1, seg.plates):
                for name, c in zip(joint_names(i, j, seg.layout, axial=seg.extensible), coef[k]):
                    tendon.wrap_joint(name, float(c))
            actuator = m.add_actuator(name=actuator_name(i, k), target=pressure_tendon_name(i, k),
                                      trntype=mujoco.mjtTrn.mjTRN_TENDON)
            actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
            actuator.dynprm[0] = act.pressure_lag
            actuator.gaintype = mujoco.mjtGain.mjGAIN_AFFINE
            actuator.gainprm[:3] = gain_parameters(act, seg.length)
            actuator.biastype = mujoco.mjtBias.mjBIAS_NONE
            actuator.ctrllimited = True
            actuator.ctrlrange = [0.0, act.pressure_rating]


def rigid_drag_boxes(lay: BodyLayout, medium: MediumSpec) -> list[DragBox]:
    """The drag boxes of a lone rigid body of round hull (each cylinder is the whole of its own
    hull), e.g. the rigid comparison arm of mjsoft.experiments.hydro; none out of the water."""
    if not wet(medium):
        return []
    lengths = {round(2 * c.size[0], 9): c.size[1] for c in lay.components if c.shape == "cylinder"}
    hull = Hull(Medium(medium.density, medium.viscosity, medium.reference_speed), lengths)
    return [box for areas in body_drag(lay.components, hull) for box in drag_boxes(areas, round_hull=True)]
