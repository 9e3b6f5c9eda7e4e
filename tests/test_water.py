"""The water against slender-body hydrodynamics: the drag of a held arm against the finite-cylinder
reference, the normal force of an inclined cylinder, a trailing arm against the cross-flow
principle, a free decay against Morison's equation. benchmarks/bench_water.py runs the same at
more speeds and arms and prints the figures."""

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from conftest import reference

from mjsoft.build.fluid import (
    ROUND_HULL_SPREAD,
    cross_flow_force,
    cylinder_normal_drag,
    finite_length_factor,
    morison_pendulum,
    rotating_cylinder_drag,
    skin_friction,
    sphere_drag,
    swing_peaks,
)
from mjsoft.build.names import BASE_JOINT
from mjsoft.experiments.hydro import RIGID_HINGE, RIGID_LINK, RigidArmSim, RigidArmSpec, StrokeTask
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.actuator import pressure_force, volume_change
from mjsoft.spec.units import GRAVITY

SPATIAL = "spatial-2seg"


def with_current(spec, current):
    return spec.replace(medium=dataclasses.replace(spec.medium, current=tuple(current)))


def fluid_force(model, data) -> np.ndarray:
    """Total fluid force on the arm (world frame): the fluid's generalized force on the base's
    free-joint translation."""
    adr = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, BASE_JOINT)]
    return np.array(data.qfrc_fluid[adr:adr + 3])


def re(medium, speed, size):
    return medium.density * speed * size / medium.viscosity


def test_finite_cylinder_coefficients_are_whites():
    # The 2D curve fit and the finite-length table as tabulated (White, Fluid Mechanics, Table 7.3).
    assert finite_length_factor(5.0) == pytest.approx(0.74 / 1.20)
    assert finite_length_factor(40.0) == pytest.approx(0.98 / 1.20)
    assert finite_length_factor(1e9) == pytest.approx(1.0, abs=1e-6)
    assert cylinder_normal_drag(1e4, math.inf) == pytest.approx(1 + 10 / 1e4 ** (2 / 3))
    assert sphere_drag(1e4) == pytest.approx(24e-4 + 6 / 101 + 0.4)


@pytest.mark.parametrize("speed", [0.1, 0.3])
def test_held_straight_spatial_arm_drags_as_a_finite_cylinder_and_a_sphere(speed):
    """The straight arm held in a current across it: the drag of a finite cylinder of its hull
    (L/D 7.4, both ends free) and a sphere of its gripper, at the Reynolds numbers of the current
    (the model takes its coefficients at the medium's reference speed): within 20 %."""
    spec = with_current(reference(SPATIAL), (speed, 0.0, 0.0))
    sim = ArmSim(spec)
    force = fluid_force(sim.model, sim.data)
    seg = spec.segments[0]
    d, length = seg.body.diameter, spec.rest_length
    radius = (3 * spec.tip.volume / (4 * math.pi)) ** (1 / 3)
    q = 0.5 * spec.medium.density * speed**2
    reference_drag = q * (cylinder_normal_drag(re(spec.medium, speed, d), length / d) * d * length
                          + sphere_drag(re(spec.medium, speed, 2 * radius)) * math.pi * radius**2)
    assert force[0] == pytest.approx(reference_drag, rel=0.2)
    assert abs(force[1]) < 1e-9 and abs(force[2]) < 1e-9 * force[0]
    # At the reference speed the model is the reference, up to the round hull's +-0.6 %.
    assert force[0] / speed**2 == pytest.approx(
        0.5 * spec.medium.density * (cylinder_normal_drag(re(spec.medium, 0.2, d), length / d) * d * length
                                     + sphere_drag(re(spec.medium, 0.2, 2 * radius)) * math.pi * radius**2),
        rel=ROUND_HULL_SPREAD + 1e-9)


def rigid_tilted(angle: float, speed: float):
    """The rigid link held at `angle` from the vertical in a horizontal current in its tilt plane:
    the fluid force on it (world) and its axis."""
    spec = with_current(reference(SPATIAL), (speed, 0.0, 0.0))
    sim = RigidArmSim(RigidArmSpec(), spec, StrokeTask())
    m, d = sim.model, sim.data
    d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, RIGID_HINGE)]] = angle
    mujoco.mj_forward(m, d)
    link = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, RIGID_LINK)
    axis = d.xmat[link].reshape(3, 3)[:, 2]
    return fluid_force(m, d), axis, spec


def test_inclined_cylinder_normal_force_grows_as_sin_squared_and_skin_friction_along_it():
    """Cross-flow principle: a cylinder at an angle a to the flow feels 1/2 rho C_n D L U^2 sin^2 a
    normal to its axis, and skin friction 1/2 rho C_f pi D L U^2 cos^2 a along it."""
    rigid = RigidArmSpec()
    speed = 0.2
    normal, axial = {}, {}
    for flow_angle in (30.0, 60.0):
        force, axis, spec = rigid_tilted(math.radians(90.0 - flow_angle), speed)
        along = force @ axis
        normal[flow_angle] = np.linalg.norm(force - along * axis)
        axial[flow_angle] = abs(along)
        d, length = rigid.diameter, rigid.length
        q = 0.5 * spec.medium.density * speed**2
        a = math.radians(flow_angle)
        expected_normal = q * cylinder_normal_drag(re(spec.medium, speed, d), length / d) * d * length * math.sin(a) ** 2
        expected_axial = q * skin_friction(re(spec.medium, speed, length)) * math.pi * d * length * math.cos(a) ** 2
        assert normal[flow_angle] == pytest.approx(expected_normal, rel=ROUND_HULL_SPREAD + 1e-3)
        assert axial[flow_angle] == pytest.approx(expected_axial, rel=1e-3)
    assert normal[30.0] / normal[60.0] == pytest.approx(1 / 3, rel=1e-6)


def test_trailing_arm_feels_the_cross_flow_normal_force_lifting_it():
    """The soft arm trailing in a current: each piece feels its normal drag, which on a piece
    leaning downstream points downstream and up; the arm's vertical fluid force is the sum."""
    speed = 0.3
    spec = with_current(reference(SPATIAL), (speed, 0.0, 0.0))
    sim = ArmSim(spec)
    sim.run(6.0)
    sim.settle(speed=1e-5, max_time=30)
    m, d = sim.model, sim.data
    force = fluid_force(m, d)
    # The cross-flow principle on the simulated shape, piece by piece: each body's length of hull
    # at its own axis, with the finite cylinder's C_n and the skin friction C_f of the whole hull.
    from mjsoft.build.layout import arm_layout

    seg = spec.segments[0]
    dia, hull = seg.body.diameter, spec.rest_length
    c_n = cylinder_normal_drag(re(spec.medium, 0.2, dia), hull / dia)
    c_f = skin_friction(re(spec.medium, 0.2, hull))
    flow = np.array([speed, 0.0, 0.0])
    layout = arm_layout(spec)
    axes = [d.xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, lay.name)].reshape(3, 3)[:, 2] for lay in layout]
    pieces = [sum(c.size[1] for c in lay.components if c.kind in ("body", "dead")) for lay in layout]
    expected = cross_flow_force(axes, pieces, flow, dia, c_n, c_f, spec.medium.density)
    radius = (3 * spec.tip.volume / (4 * math.pi)) ** (1 / 3)
    expected += 0.5 * spec.medium.density * sphere_drag(re(spec.medium, 0.2, 2 * radius)) * math.pi * radius**2 * \
        speed * flow
    assert force[2] > 0  # up: the normal force of pieces leaning downstream
    assert force[2] == pytest.approx(expected[2], rel=0.3)
    assert force[0] == pytest.approx(expected[0], rel=0.02)


def test_morison_pendulum_without_drag_swings_at_its_small_angle_period():
    """The closed form the free decay is checked against: with K = 0 and a small start it is a
    harmonic swing of period 2 pi (I / restoring)^1/2 that keeps its amplitude; with drag it decays."""
    times = np.linspace(0.001, 10.0, 10000)
    swing = morison_pendulum(times, 0.01, inertia=0.02, restoring=0.5, drag_moment=0.0)
    period = 2 * math.pi * math.sqrt(0.02 / 0.5)
    crossings = times[np.flatnonzero(np.diff(np.sign(swing)) != 0)]
    assert np.diff(crossings[::2]).mean() == pytest.approx(period, rel=1e-3)
    assert swing_peaks(swing) == pytest.approx(0.01, rel=1e-4)
    damped = swing_peaks(morison_pendulum(times, 0.5, inertia=0.02, restoring=0.5, drag_moment=0.01))
    assert np.all(np.diff(damped) < 0)


def test_free_decay_of_a_rigid_pendulum_in_still_water_follows_morison():
    """The rigid link swinging freely on its hinge in still water against Morison's equation for a
    cylinder rotating about its end: (I + I_A) th'' = -(m - rho V) g L/2 sin th - 1/2 rho C_n D L^4 / 4
    |th'| th', with the strip-theory added inertia I_A = rho pi R^2 L^3 / 3. The model carries its
    added mass at the COM (rho pi R^2 L (L/2)^2, 3/4 of the strip value about the pivot), so the
    estimate is given that inertia too and the amplitude after three swings compared within 5 %."""
    rigid = RigidArmSpec()
    spec = reference(SPATIAL)
    sim = RigidArmSim(rigid, spec, StrokeTask())
    start = math.radians(25)
    angles = sim.free_swing(start, 6.0)

    r, length, mass = rigid.diameter / 2, rigid.length, rigid.mass
    rho = spec.medium.density
    volume, added = math.pi * r**2 * length, rho * math.pi * r**2 * length
    inertia = mass * (3 * r**2 + length**2) / 12 + mass * length**2 / 4 + added * length**2 / 4
    c_n = cylinder_normal_drag(re(spec.medium, spec.medium.reference_speed, 2 * r), length / (2 * r))
    times = sim.model.opt.timestep * np.arange(1, len(angles) + 1)
    estimate = morison_pendulum(times, start, inertia, (mass - rho * volume) * GRAVITY * length / 2,
                                rotating_cylinder_drag(rho, c_n, 2 * r, length))

    sim_peaks, est_peaks = swing_peaks(angles), swing_peaks(estimate)
    assert len(sim_peaks) >= 3 and len(est_peaks) >= 3
    assert est_peaks[2] < 0.8 * start  # the drag matters: a real decay
    assert sim_peaks[2] == pytest.approx(est_peaks[2], rel=0.05)


def test_a_mckibben_tube_s_volume_is_the_integral_of_its_force_law():
    # Virtual work: F_P = P dV/dl. The contracting tube gains volume as it shortens, most where its
    # force vanishes (e = -e0); the extending chamber gains its bore times its extension.
    tube = reference("80-65-50").segments[0]
    act, l0 = tube.actuator, tube.length
    e, h = np.linspace(-0.35, 0.1, 10), 1e-7
    slope = (volume_change(e + h, act, l0) - volume_change(e - h, act, l0)) / (2 * h * l0)
    np.testing.assert_allclose(1e4 * slope, pressure_force(e, 1e4, act), rtol=1e-6, atol=1e-12)
    grid = np.linspace(-0.6, 0.0, 601)
    assert grid[np.argmax(volume_change(grid, act, l0))] == pytest.approx(-act.zero_force_strain, abs=1e-3)
    chamber = reference(SPATIAL).segments[0]
    bore = math.pi * chamber.actuator.inner_diameter**2 / 4
    assert volume_change(0.1, chamber.actuator, chamber.length) == pytest.approx(bore * 0.1 * chamber.length)


@pytest.mark.parametrize("arm", [SPATIAL, "80-65-50"])
def test_a_pressurized_arm_weighs_less_by_the_water_its_actuators_displace(arm):
    # One actuator of each segment at its rating, settled: the mount's vertical force changes by
    # rho g of the volume gained, each actuator's from its length measured on the plates
    # (ArmSim.measured_lengths), not from the model's fixed tendon.
    spec = reference(arm)
    sim = ArmSim(spec)
    sim.settle(speed=1e-5, max_time=30)
    rest_force = sim.base_wrench().force[2]
    for i, seg in enumerate(spec.segments):
        sim.set_pressure(i, 0, seg.actuator.pressure_rating)
    sim.run(30.0)  # the slowest swing in water takes about this long to die down
    sim.settle(speed=1e-5, max_time=60)
    # The volume law (tested above) on those lengths.
    gained = sim.inflation.volumes(sim.measured_lengths() - sim.rest_lengths).sum()
    lift = spec.medium.density * GRAVITY * gained
    assert lift > 0.005  # N: the pressurized actuators displace more water (cm^3 of it)
    # The model's actuators follow its chain of plates on hinged half-links, which is longer than
    # the arc through the plates by h theta^2 / 12 per interval of length h bent by theta: 0.2 mm
    # a segment on the spatial arm bent 50 degrees, 5 % of its chambers' gain (1 % on 80-65-50).
    assert sim.base_wrench().force[2] - rest_force == pytest.approx(lift, rel=0.08 if arm == SPATIAL else 0.03)
