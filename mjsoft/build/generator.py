"""The one place that turns an ArmSpec into MuJoCo (through mujoco.MjSpec).

What each element stands for:
- plate -> body; neighbouring plates joined by an axial slide and one (planar) or two (spatial)
  bending hinges at the middle of their interval, so a segment bends and shortens;
- actuator -> a spatial tendon through its segment's plate sites (the "pressure tendon") driven
  by a `general` actuator: force = gain(length) * pressure, the spec's affine characterization,
  with a first-order lag (dyntype filterexact: the activation is the actual pressure);
- the elastomer's passive force -> one short spring tendon per actuator and plate interval,
  so every interval has its own stiffness (a single spring over the whole segment would leave
  zig-zag modes with no stiffness at all);
- the elastomer body of the spatial arm -> joint stiffness (EI/d, EA/d);
- an inextensible backbone (003's arm) -> no axial slide, its EI/d on the hinges;
- water -> MuJoCo's ellipsoid fluid model on every geom, plus buoyancy as body gravcomp
  (rho_medium * displaced volume / mass; the fluid model has no buoyancy of its own);
- the base -> a free body with a heavy armature (the mount) held to the world by a weld, so that
  the weld's constraint force is the full base wrench, fluid and buoyancy included (a force
  sensor reads cfrc_int, which leaves them out).
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjsoft.build.layout import BodyLayout, actuator_xy, arm_layout
from mjsoft.build.names import (
    BASE_JOINT,
    BASE_WELD,
    TIP_SITE,
    actuator_name,
    hinge_site_name,
    joint_names,
    piece_tendon_name,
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
# stands for the mount and carriage. Heavy and weightless, it keeps the weld's give (which
# grows with the time step) far below a micrometre, and the base wrench stays exact because
# the sensor reading adds the mount's inertial term back (see ArmSim.base_wrench).
BASE_ARMATURE = 1000.0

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
    mjbodies = {}
    parent, parent_z = m.worldbody, None
    for lay in layouts:
        if parent_z is None:
            body = add_welded_base(m, lay.name, spec.base.position, pointing_quat(spec.base.pointing),
                                   spec.simulation.timestep)
        else:
            body = parent.add_body(name=lay.name, pos=[0.0, 0.0, lay.origin_z - parent_z])
            _add_joints(body, spec, lay)
        set_inertial(body, lay, spec.medium, spec.gravity)
        _add_geoms_and_sites(body, spec, lay)
        mjbodies[lay.name] = body
        parent, parent_z = body, lay.origin_z

    last = layouts[-1]
    parent.add_site(name=TIP_SITE, pos=[0.0, 0.0, spec.rest_length - last.origin_z], size=[0.004, 0, 0],
                    rgba=[1, 0.8, 0, 1])
    _add_tendons_and_actuators(m, spec)
    return m


def add_welded_base(m: mujoco.MjSpec, name: str, position, quat, timestep: float):
    """A free body at the mount point held to the world by a stiff weld: the mount and its sensor.

    The weld's force is the full wrench on the mount (fluid and buoyancy included), read by
    mjsoft.sim.wrench.weld_wrench; the free joint's armature stands for the mount and carriage.
    Returns the body, to which the caller adds the arm.
    """
    body = m.worldbody.add_body(name=name, pos=list(position), quat=list(quat))
    base_joint = body.add_freejoint(name=BASE_JOINT)
    base_joint.armature = BASE_ARMATURE
    weld = m.add_equality(name=BASE_WELD, type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
                          name1=name, name2="world", solref=[max(0.005, 2.0 * timestep), 1.0])
    # Anchor at the mount point (body2 = world coordinates); zero relative quaternion means "the
    # pose at qpos0"; torquescale 1 m weighs rotation and translation alike.
    weld.data[:] = 0.0
    weld.data[0:3] = list(position)
    weld.data[10] = 1.0
    return body


def arm_model(spec: ArmSpec) -> mujoco.MjModel:
    return arm_mjspec(spec).compile()


def arm_mjcf(spec: ArmSpec) -> str:
    """The MJCF text of an arm, loadable by mujoco.MjModel.from_xml_string."""
    m = arm_mjspec(spec)
    m.compile()
    return m.to_xml()


def _set_options(m: mujoco.MjSpec, spec: ArmSpec) -> None:
    opt = m.option
    opt.timestep = spec.simulation.timestep
    opt.integrator = INTEGRATORS[spec.simulation.integrator]
    opt.gravity = [0.0, 0.0, -GRAVITY] if spec.gravity else [0.0, 0.0, 0.0]
    # MuJoCo's fluid model runs when either is non-zero; buoyancy and added mass read the spec's
    # medium density themselves.
    opt.density = spec.medium.density if spec.medium.fluid_forces else 0.0
    opt.viscosity = spec.medium.viscosity if spec.medium.fluid_forces else 0.0
    opt.wind = list(spec.medium.current)
    # The arm never touches itself; a task that adds objects turns contact back on.
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    # A diverging run keeps its non-finite state (and its time) for ArmSim.check_stable to report,
    # instead of MuJoCo silently restarting it from qpos0.
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    # nv stays small (tens of dofs): the dense path is the faster one and keeps results identical
    # whatever the machine picks for "auto".
    opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE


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


def _add_joints(body, spec: ArmSpec, lay: BodyLayout) -> None:
    seg_index = lay.segment
    seg = spec.segments[seg_index]
    index = lay.stations[0].plate  # interval between plates index-1 and index
    names = joint_names(seg_index, index, seg.layout, axial=seg.extensible)
    d = seg.plate_spacing
    xy = actuator_xy(seg)
    # The actuators' viscous damping sits on the joints rather than on the spring tendons: joint
    # damping is integrated implicitly even by Euler, tendon damping is not, and explicit damping
    # of these light plates limits the time step to well under a millisecond. For the interval's
    # pieces (damping c each at (x_k, y_k)) the equivalent joint damping is c * n on the slide
    # and c * sum(y_k^2), c * sum(x_k^2) on the hinges about x and y.
    c = seg.actuator.passive_stiffness / d * seg.actuator.damping_time
    damp_axial = c * len(xy)
    damp_bend_x, damp_bend_y = c * float(np.sum(xy[:, 1] ** 2)), c * float(np.sum(xy[:, 0] ** 2))
    stiff_axial = stiff_bend = 0.0
    if seg.body is not None:
        stiff_axial = seg.body.axial_stiffness / d
        stiff_bend = seg.body.bending_stiffness / d
        damp_axial += stiff_axial * seg.body.damping_time
        damp_bend_x += stiff_bend * seg.body.damping_time
        damp_bend_y += stiff_bend * seg.body.damping_time
    if seg.backbone is not None:
        # An inextensible rod: no slide at all (a stiff one would only shorten the time step).
        rod = seg.backbone.bending_stiffness / d
        stiff_bend += rod
        damp_bend_x += rod * seg.backbone.damping_time
        damp_bend_y += rod * seg.backbone.damping_time
    else:
        body.add_joint(name=names[0], type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
                       stiffness=stiff_axial, damping=damp_axial)
    if seg.layout == "planar":
        bends = [([0, 1, 0], damp_bend_y)]
    else:
        bends = [([1, 0, 0], damp_bend_x), ([0, 1, 0], damp_bend_y)]
    for name, (axis, damping) in zip(names[-len(bends):], bends):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                       stiffness=stiff_bend, damping=damping)


def set_inertial(body, lay: BodyLayout, medium: MediumSpec, gravity: bool) -> None:
    """Give an MjSpec body the mass, inertia, added mass and buoyancy of its layout.

    The one rule for every body in water (the arms here, the rigid comparison arm of
    mjsoft.experiments.hydro): mass and inertia of the layout's components about their COM; plus, where
    `medium.added_mass`, the strip-theory added mass `lay.added_mass(rho)`; plus buoyancy.
    """
    mass = lay.mass
    if mass <= 0:
        raise ValueError(f"body {lay.name}: has no mass; give its plate or actuator a density")
    com = lay.com()
    inertia = lay.inertia_about_com()
    rho = medium.density
    # Added mass: MuJoCo's ellipsoid fluid model applies only the velocity terms of the added-mass
    # force, never -m_A dv/dt, so a body accelerates through water as if through air. The body
    # carries the strip-theory added mass instead, at its COM (translation only: MuJoCo's body
    # mass is a scalar, so the axial added mass of these slender pieces is overstated).
    added = lay.added_mass(rho) if medium.added_mass else 0.0
    body.explicitinertial = True
    body.mass = mass + added
    body.ipos = list(com - [0, 0, lay.origin_z])
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    # Buoyancy: the medium pushes up with rho V g; gravcomp cancels that share of gravity, and all
    # of the added mass's, so the body weighs (m - rho V) g. It acts at the COM rather than the
    # centre of volume; they differ by the plates' offset from the tubes, which is neglected.
    if gravity:
        body.gravcomp = (rho * lay.volume + added) / (mass + added)


def _add_geoms_and_sites(body, spec: ArmSpec, lay: BodyLayout) -> None:
    def rel(z):
        return z - lay.origin_z

    common = dict(contype=ARM_CONTYPE, conaffinity=ARM_CONAFFINITY, mass=0.0, density=0.0)
    colours = {"plate": PLATE_RGBA, "body": BODY_RGBA, "backbone": DEAD_RGBA, "dead": DEAD_RGBA, "tip": DEAD_RGBA}
    for comp in lay.components:
        if comp.shape == "none":
            continue
        rgba = ACTUATOR_RGBA[comp.actuator % len(ACTUATOR_RGBA)] if comp.kind == "tube" else colours[comp.kind]
        pos = [comp.com[0], comp.com[1], rel(comp.com[2])]
        if comp.shape == "box":
            size = [v / 2 for v in comp.size]
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=size, pos=pos, rgba=rgba, **common)
        elif comp.shape == "sphere":
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[comp.size[0], 0, 0], pos=pos,
                                 rgba=rgba, **common)
        else:
            radius, length = comp.size
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, length / 2, 0], pos=pos,
                                 rgba=rgba, **common)
        # fluidshape="ellipsoid" with the default coefficients; plates inside an elastomer body
        # are slices of it and meet no water of their own (as thin discs they would add Kutta lift).
        if not (comp.kind == "plate" and _segment_of(spec, lay, comp).body is not None):
            geom.fluid_ellipsoid = 1.0

    if lay.segment >= 0:
        # The actuator also passes through the hinge plane at its offset: the tendon then keeps its
        # moment arm about the hinge (a chord from plate to plate would cut inside it by
        # (d/2) sin(b/2) at a bend b), as the continuous actuator does.
        seg = spec.segments[lay.segment]
        for k, (x, y) in enumerate(actuator_xy(seg)):
            body.add_site(name=hinge_site_name(lay.segment, lay.stations[0].plate, k), pos=[x, y, 0.0],
                          size=[0.0015, 0, 0], rgba=ACTUATOR_RGBA[k % len(ACTUATOR_RGBA)])
    for st in lay.stations:
        seg = spec.segments[st.segment]
        body.add_site(name=site_name(st.segment, st.plate), pos=[0, 0, rel(st.z)], size=[0.003, 0, 0],
                      rgba=[1, 1, 1, 1])
        for k, (x, y) in enumerate(actuator_xy(seg)):
            body.add_site(name=site_name(st.segment, st.plate, k), pos=[x, y, rel(st.z)], size=[0.002, 0, 0],
                          rgba=ACTUATOR_RGBA[k % len(ACTUATOR_RGBA)])


def _segment_of(spec: ArmSpec, lay: BodyLayout, comp) -> SegmentSpec:
    """The segment a plate component belongs to (a junction body holds plates of two segments)."""
    station = min(lay.stations, key=lambda st: abs(st.z - comp.com[2]))
    return spec.segments[station.segment]


def _add_tendons_and_actuators(m: mujoco.MjSpec, spec: ArmSpec) -> None:
    for i, seg in enumerate(spec.segments):
        act = seg.actuator
        d = seg.plate_spacing
        for k in range(seg.n_actuators):
            rgba = ACTUATOR_RGBA[k % len(ACTUATOR_RGBA)]
            tendon = m.add_tendon(name=pressure_tendon_name(i, k), width=0.0015, rgba=list(rgba))
            for j in range(seg.plates):
                if j > 0:
                    tendon.wrap_site(hinge_site_name(i, j, k))
                tendon.wrap_site(site_name(i, j, k))
            piece_stiffness = act.passive_stiffness / d
            for j in range(seg.plates - 1):
                piece = m.add_tendon(name=piece_tendon_name(i, k, j), stiffness=piece_stiffness,
                                     springlength=[d, d], width=0.0005, rgba=[0, 0, 0, 0])
                piece.wrap_site(site_name(i, j, k))
                piece.wrap_site(hinge_site_name(i, j + 1, k))
                piece.wrap_site(site_name(i, j + 1, k))
            actuator = m.add_actuator(name=actuator_name(i, k), target=pressure_tendon_name(i, k),
                                      trntype=mujoco.mjtTrn.mjTRN_TENDON)
            actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
            actuator.dynprm[0] = act.pressure_lag
            actuator.gaintype = mujoco.mjtGain.mjGAIN_AFFINE
            gain = gain_parameters(act, seg.length)
            actuator.gainprm[:3] = gain
            actuator.biastype = mujoco.mjtBias.mjBIAS_NONE
            actuator.ctrllimited = True
            actuator.ctrlrange = [0.0, act.pressure_rating]
