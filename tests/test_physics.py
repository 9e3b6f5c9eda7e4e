"""The simulated arm against closed-form physics."""

import dataclasses

import mujoco
import numpy as np
import pytest
from conftest import in_medium, reference

from mjsoft.build.generator import INTEGRATORS, arm_model, set_inertial
from mjsoft.build.layout import BodyLayout, Component, arm_layout, segment_starts, total_mass, tube_inertia
from mjsoft.build.names import BASE_JOINT, actuator_name
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.actuator import free_strain
from mjsoft.spec.units import GRAVITY, PSI


def unloaded(name):
    """Gravity off and no medium: nothing loads the segment but its actuator."""
    spec = reference(name).replace(gravity=False)
    return spec.replace(medium=dataclasses.replace(spec.medium, density=0.0, viscosity=0.0))


def constant_force(sim: ArmSim, segment: int, actuator: int, force: float) -> None:
    """Pull the actuator's tendon with a constant force (N): gain -F, activation 1."""
    a = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator_name(segment, actuator))
    sim.model.actuator_gainprm[a, :3] = [-force, 0.0, 0.0]
    sim.data.act[a] = 1.0
    sim.data.ctrl[a] = 1.0


@pytest.mark.parametrize("name", ["80", "35"])
@pytest.mark.parametrize("force", [1.0, 3.0])
def test_constant_force_gives_constant_closed_form_curvature(name, force):
    spec = unloaded(name)
    seg = spec.segments[0]
    sim = ArmSim(spec)
    constant_force(sim, 0, 0, force)
    sim.settle(speed=1e-6)
    # Closed form: the pulled actuator shortens until its elastomer carries the force, the other
    # carries nothing and keeps its length; the centre line is the mean of the two.
    ea = seg.actuator.passive_stiffness
    e_pulled, e_free = -force / ea, 0.0
    t = 2 * seg.offset
    kappa_closed = (e_free - e_pulled) / (t * (1 + (e_pulled + e_free) / 2))
    kappa = sim.curvatures()[0]
    assert kappa == pytest.approx(kappa_closed, rel=0.03)
    # Constant curvature: every bending joint turns by the same angle, and the plates lie on the circle.
    bends = np.array([sim.data.qpos[sim.model.jnt_qposadr[j]] for j in range(sim.model.njnt)
                      if mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_JOINT, j).endswith("_bend")])
    assert np.ptp(bends) < 0.01 * abs(bends.mean())
    pts = sim.plate_positions(0, frame="segment")[:, [0, 2]]
    centre = circumcentre(pts[0], pts[len(pts) // 2], pts[-1])
    radii = np.linalg.norm(pts - centre, axis=1)
    assert np.ptp(radii) < 1e-6 * radii.mean()
    assert 1 / radii.mean() == pytest.approx(abs(kappa), rel=1e-6)


def circumcentre(a, b, c):
    """Centre of the circle through three 2D points."""
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
    uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
    return np.array([ux, uy])


def test_pressure_reaches_the_free_strain_of_the_characterization():
    spec = unloaded("65")
    seg = spec.segments[0]
    sim = ArmSim(spec)
    sim.set_pressure(0, 0, 12 * PSI)
    sim.run(2.0)
    sim.settle(speed=1e-6)
    strain = sim.tendon_lengths()[0] / seg.length - 1
    assert strain == pytest.approx(free_strain(12 * PSI, seg.actuator), rel=0.005)


def test_full_pressure_shortens_the_segment():
    spec = unloaded("80")
    seg = spec.segments[0]
    sim = ArmSim(spec)
    rest = sim.arc_lengths()[0]
    assert rest == pytest.approx(seg.length, rel=1e-9)
    sim.set_pressure(0, 0, seg.actuator.pressure_rating)
    sim.run(2.0)
    sim.settle(speed=1e-6)
    shortened = sim.arc_lengths()[0]
    # The passive actuator keeps its length, the pressurized one contracts: the centre line
    # shortens by half the contraction.
    expected = seg.length * (1 + free_strain(seg.actuator.pressure_rating, seg.actuator) / 2)
    assert shortened < rest
    assert shortened == pytest.approx(expected, rel=0.01)


def test_pressure_follows_a_first_order_lag():
    spec = unloaded("50")
    sim = ArmSim(spec)
    tau = spec.segments[0].actuator.pressure_lag
    sim.set_pressure(0, 0, 10 * PSI)
    for _ in range(3):
        sim.run(tau)
        assert sim.pressures()[0] == pytest.approx(10 * PSI * (1 - np.exp(-sim.time / tau)), rel=1e-9)


def test_static_base_force_in_air_is_the_weight():
    spec = in_medium(reference("80-65-50"), "air")
    sim = ArmSim(spec)
    sim.settle(speed=1e-6)
    weight = total_mass(spec) * GRAVITY
    force = sim.base_wrench().force
    assert -force[2] == pytest.approx(weight, rel=0.005)
    assert np.hypot(force[0], force[1]) < 1e-6 * weight


def test_base_torque_of_a_bent_arm_is_weight_times_lever():
    spec = in_medium(reference("80-65-50"), "air")
    sim = ArmSim(spec)
    # In air the bent arm has a slow, lightly damped swing (its weight nearly balances the base
    # segment's stiffness); 6 psi settles well within a minute.
    sim.set_pressure(0, 0, 6 * PSI)
    sim.run(3.0)
    sim.settle(speed=1e-5, max_time=120)
    mujoco.mj_forward(sim.model, sim.data)
    base = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "s0_p0")
    com = sim.data.subtree_com[base]
    # Air buoyancy (gravcomp) is uniform enough here to act at the COM.
    net_weight = np.sum((1 - sim.model.body_gravcomp) * sim.model.body_mass) * GRAVITY
    assert net_weight == pytest.approx(total_mass(spec) * GRAVITY, rel=0.002)
    lever = com - np.array(spec.base.position)
    expected = np.cross(lever, [0, 0, -net_weight])
    torque = sim.base_wrench().torque
    assert abs(expected[1]) > 1e-3  # the arm is bent: a real lever
    assert torque == pytest.approx(expected, rel=0.01, abs=1e-6)


def neutral(spec):
    """Every part as dense as the water around it (the bore's air counted in the tube)."""
    segments = []
    for seg in spec.segments:
        act = seg.actuator
        od, bore = act.outer_diameter, act.inner_diameter
        act = dataclasses.replace(act, wall_density=1000.0 * od**2 / (od**2 - bore**2),
                                  sheath_linear_density=0.0, fitting_mass=0.0)
        plate = dataclasses.replace(seg.plate, density=1000.0)
        segments.append(dataclasses.replace(seg, actuator=act, plate=plate))
    return spec.replace(segments=tuple(segments))


def test_neutrally_buoyant_arm_weighs_nothing_in_water():
    spec = neutral(reference("80-65-50"))
    sim = ArmSim(spec)
    m = sim.model
    # Gravity less buoyancy over every body (the drag boxes' weight is carved out of their body's).
    assert np.sum(m.body_mass * (1 - m.body_gravcomp)) == pytest.approx(0.0, abs=1e-12)
    sim.settle(speed=1e-6)
    weight = total_mass(spec) * GRAVITY
    assert abs(sim.base_wrench().force[2]) < 0.01 * weight
    # ...and the same arm in air weighs its full weight.
    dry = ArmSim(in_medium(spec, "air"))
    dry.settle(speed=1e-6)
    assert -dry.base_wrench().force[2] == pytest.approx(weight, rel=0.005)


def drag_force(speed: float) -> float:
    """Steady base force of the held arm in a current across its bending plane."""
    spec = reference("80-65-50")
    # World -y is the arm's y axis: the planar joints cannot move that way, the arm is held rigid.
    spec = spec.replace(medium=dataclasses.replace(spec.medium, current=(0.0, speed, 0.0)))
    sim = ArmSim(spec)
    sim.run(2.0)
    return sim.base_wrench().force[1]


def test_drag_on_the_base_scales_with_speed_squared():
    speeds = np.array([0.1, 0.2, 0.3])
    forces = np.array([drag_force(u) for u in speeds])
    assert np.all(forces > 0)  # the current pushes the arm downstream
    exponent = np.polyfit(np.log(speeds), np.log(forces), 1)[0]
    assert 1.8 <= exponent <= 2.2, exponent


def spec_mass_and_com(spec):
    """Mass and centre of mass of the straight arm, computed from the spec's own numbers."""
    masses, zs = [], []
    for seg, start in zip(spec.segments, segment_starts(spec)):
        a = seg.actuator
        holes = seg.n_actuators * np.pi * (a.outer_diameter / 2) ** 2 * seg.plate.thickness
        plate_vol = (seg.width + 2 * seg.plate.margin) * seg.plate.depth * seg.plate.thickness - holes
        for j in range(seg.plates):
            masses.append(seg.plate.density * plate_vol)
            zs.append(start + j * seg.plate_spacing)
        tube = (a.wall_density * np.pi / 4 * (a.outer_diameter**2 - a.inner_diameter**2)
                + a.sheath_linear_density) * seg.length * seg.n_actuators
        masses += [tube, a.fitting_mass * seg.n_actuators, a.fitting_mass * seg.n_actuators]
        zs += [start + seg.length / 2, start, start + seg.length]
        dead = seg.plate.density * (seg.width + 2 * seg.plate.margin) * seg.plate.depth * seg.dead_length
        masses.append(dead)
        zs.append(start + seg.length + seg.dead_length / 2)
    masses, zs = np.array(masses), np.array(zs)
    return masses.sum(), float(np.sum(masses * zs) / masses.sum())


def without_added_mass(spec):
    return spec.replace(medium=dataclasses.replace(spec.medium, added_mass=False))


@pytest.mark.parametrize("name", ["80-65-50", "80-50-35", "35"])
def test_mass_and_centre_of_mass_match_the_spec(name):
    spec = without_added_mass(reference(name))
    sim = ArmSim(spec)
    mass, com_z = spec_mass_and_com(spec)
    assert sim.model.body_mass.sum() == pytest.approx(mass, rel=1e-9)
    base = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "s0_p0")
    # At the reference pose the arm hangs straight down from the mount.
    expected = np.array(spec.base.position) + np.array([0.0, 0.0, -com_z])
    assert sim.data.subtree_com[base] == pytest.approx(expected, abs=1e-9)


def spatial_hull(spec):
    """Body mass and sideways added mass of the spatial arm, from its spec's numbers."""
    mass = added = 0.0
    rho = spec.medium.density
    for seg in spec.segments:
        r, bore = seg.body.diameter / 2, seg.actuator.inner_diameter / 2
        mass += seg.body.density * np.pi * (r**2 * (seg.length + seg.dead_length) - 3 * bore**2 * seg.length)
        added += rho * np.pi * r**2 * (seg.length + seg.dead_length)
    return mass + spec.tip.mass, added + rho * spec.tip.volume / 2


def test_spatial_arm_mass_matches_its_body():
    spec = reference("spatial-2seg")
    mass, added = spatial_hull(spec)
    assert total_mass(spec) == pytest.approx(mass, rel=1e-9)
    assert ArmSim(spec).model.body_mass.sum() == pytest.approx(mass + added, rel=1e-9)
    assert ArmSim(without_added_mass(spec)).model.body_mass.sum() == pytest.approx(mass, rel=1e-9)


def test_planar_arm_carries_the_added_mass_of_its_tubes():
    spec = reference("80-65-50")
    added = sum(seg.n_actuators * 1000.0 * np.pi * (seg.actuator.outer_diameter / 2) ** 2 * seg.length
                for seg in spec.segments)
    assert ArmSim(spec).model.body_mass.sum() == pytest.approx(total_mass(spec) + added, rel=1e-9)


def test_the_arm_accelerates_sideways_as_if_carrying_the_water_it_displaces():
    """Free the spatial arm in weightless water and push it sideways with a uniform field.

    MuJoCo's fluid model alone would let it accelerate at F / m; the water it must set moving,
    rho pi R^2 per length of hull (a cylinder in cross flow) plus half the tip sphere's
    displaced volume, makes it F / (m + m_A).
    """
    spec = reference("spatial-2seg").replace(gravity=False)
    mass, added = spatial_hull(spec)
    for with_added, expected in ((True, mass + added), (False, mass)):
        arm = spec if with_added else without_added_mass(spec)
        sim = ArmSim(arm)
        m = sim.model
        free_the_mount(m)
        sim.reset()
        # A uniform field pushes each body in proportion to its own (physical) mass: 1 m/s^2 worth.
        physical = 0.0
        for lay in arm_layout(arm):
            sim.data.xfrc_applied[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, lay.name), 0] = lay.mass
            physical += lay.mass
        sim.step(10)  # 20 ms from rest: drag (quadratic in the tiny speed) stays negligible
        mujoco.mj_forward(m, sim.data)  # velocities of the bodies at the new state
        mujoco.mj_subtreeVel(m, sim.data)
        com_acc = sim.data.subtree_linvel[1, 0] / sim.time
        # Net force over the total inertia the arm carries.
        assert com_acc == pytest.approx(physical / expected, rel=0.01)


def free_the_mount(model):
    """Let the base go: no mount spring, damper or inertia on its free joint."""
    joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, BASE_JOINT)
    dofs = slice(model.jnt_dofadr[joint], model.jnt_dofadr[joint] + 6)
    model.jnt_stiffness[joint] = 0.0
    model.dof_damping[dofs] = 0.0
    model.dof_armature[dofs] = 0.0


@pytest.mark.parametrize("added_mass", [True, False])
def test_set_inertial_gives_any_body_its_added_mass_and_buoyancy(added_mass):
    """The one rule, on a free solid cylinder (r 20 mm, L 200 mm, 0.5 kg) laid out as the core lays
    out a body: in water it weighs (m - rho V) g, and pushed sideways by F it accelerates at
    F / (m + rho pi r^2 L), or F / m with medium.added_mass off."""
    r, length, mass, rho = 0.02, 0.2, 0.5, 1000.0
    volume = np.pi * r**2 * length
    lay = BodyLayout("cylinder", 0.0, -1, components=[Component(
        "body", mass, np.array([0.0, 0.0, length / 2]), tube_inertia(mass, r, 0.0, length), volume,
        "cylinder", (r, length))])
    medium = dataclasses.replace(reference("spatial-2seg").medium, density=rho, viscosity=0.0,
                                 added_mass=added_mass)
    spec = mujoco.MjSpec()
    spec.option.gravity = [0, 0, -GRAVITY]
    body = spec.worldbody.add_body(name="cylinder")
    body.add_freejoint()
    set_inertial(body, lay, medium, gravity=True)
    model = spec.compile()
    expected = mass + (rho * volume if added_mass else 0.0)
    assert model.body_mass[1] == pytest.approx(expected, rel=1e-12)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    # At rest, released: weight less buoyancy, all that gravity and gravcomp leave on the body,
    # accelerates the mass it carries.
    assert data.qacc[2] * expected == pytest.approx(-(mass - rho * volume) * GRAVITY, rel=1e-9)
    model.opt.gravity[:] = 0
    data.xfrc_applied[1, 0] = 1.0  # N, sideways
    mujoco.mj_forward(model, data)
    assert data.qacc[0] == pytest.approx(1.0 / expected, rel=1e-9)


def test_air_drag_is_negligible_so_air_leaves_it_out():
    """Air keeps buoyancy and added mass but, by default, not MuJoCo's drag and lift: on a
    quasi-static sweep they move the base curvature by far less than motion capture resolves."""
    spec = in_medium(reference("80-65-50"), "air")
    assert not spec.medium.fluid_forces and arm_model(spec).opt.density == 0.0
    with_drag = spec.replace(medium=dataclasses.replace(spec.medium, fluid_forces=True))
    curves = []
    for arm in (spec, with_drag):
        sim = ArmSim(arm)
        curve = []
        for k in range(1, 501):  # 0 -> 12 psi in 4 s
            sim.set_pressure(0, 0, min(k / 500, 1.0) * 12 * PSI)
            sim.step()
            if k % 25 == 0:
                curve.append(sim.curvatures()[0])
        curves.append(np.array(curve))
    assert np.max(np.abs(curves[0] - curves[1])) < 1e-3  # motion-capture noise: about 2e-2 1/m


# --- energy --------------------------------------------------------------------------------------


def released_energy(name: str, seconds: float, damping: float = 1.0, timestep: float | None = None,
                    integrator: str = "euler", pressure: float = 1.0) -> np.ndarray:
    """Mechanical energy (elastic + kinetic) of an arm as built for water (its added mass included)
    with the drag and gravity switched off, released at rest from the bend of its first actuator
    at `pressure` times its rating (reached with the nominal damping), with `damping` times the
    nominal damping of its joints from then on (the mount's stays); every 0.25 s, the release first."""
    spec = reference(name)
    if timestep is not None:
        spec = spec.replace(simulation=dataclasses.replace(spec.simulation, timestep=timestep))
    sim = ArmSim(spec)
    m, d = sim.model, sim.data
    m.opt.density, m.opt.gravity[:] = 0.0, 0.0
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    sim.set_pressure(0, 0, pressure * spec.segments[0].actuator.pressure_rating)
    d.act[0] = d.ctrl[0]
    sim.run(5.0)
    arm = slice(6, m.nv)  # all but the mount's dofs
    m.dof_damping[arm] *= damping
    m.opt.integrator = INTEGRATORS[integrator]
    d.ctrl[:] = d.act[:] = d.qvel[:] = 0.0
    energy = []
    for _ in range(int(round(seconds / 0.25)) + 1):
        mujoco.mj_forward(m, d)
        energy.append(d.energy.sum())
        sim.run(0.25)
    return np.array(energy)


@pytest.mark.parametrize("name", ["80-65-50", "spatial-2seg"])
def test_with_its_damping_a_released_arm_loses_energy_at_every_instant(name):
    energy = released_energy(name, 5.0)
    assert np.all(np.diff(energy) < 0)
    assert energy[-1] < 0.1 * energy[0]


def test_an_undamped_arm_gains_energy_only_from_eulers_step():
    """Where an undamped arm's energy gain comes from: not the model (RK4 keeps its energy to
    1 %: the joints' springs and the mount are conservative; a weld or spring tendons are no
    longer there to blame), but Euler's step, which treats the velocity terms of the chain's
    dynamics explicitly: the gain vanishes with the step, about three times smaller at half the
    step (between first and second order). Released from half its rating the spatial arm gains
    about 2 % of that energy per second at its 2 ms step; the nominal damping takes out 98 % in
    the same ten seconds. (Without its added mass, as in air, its stiffest
    modes are beyond Euler's explicit limit for springs at 2 ms, and only damping keeps it stable.)"""
    gain = {}
    for dt in (0.002, 0.001):
        energy = released_energy("spatial-2seg", 10.0, damping=0.0, timestep=dt, pressure=0.5)
        gain[dt] = energy[-1] / energy[0] - 1
    assert 0.0 < gain[0.002] < 0.3
    assert gain[0.002] / gain[0.001] > 2.0
    kept = released_energy("spatial-2seg", 10.0, damping=0.0, timestep=0.0005, integrator="rk4", pressure=0.5)
    assert kept[-1] / kept[0] == pytest.approx(1.0, abs=0.01)
    damped = released_energy("spatial-2seg", 10.0, pressure=0.5)
    assert damped[-1] < 0.02 * damped[0]


def test_the_planar_arm_keeps_stable_at_its_step_with_a_tenth_of_its_damping():
    """80-65-50 at 8 ms is stable only through its damping: its stiff axial modes are beyond
    Euler's explicit limit for springs (omega dt > 2; the damping is integrated implicitly). With
    a tenth of the nominal damping it still loses energy at every instant (at 2 % it diverges)."""
    energy = released_energy("80-65-50", 20.0, damping=0.1)
    assert np.all(np.isfinite(energy)) and np.all(np.diff(energy) < 0)
