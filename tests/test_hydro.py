"""Hydrodynamic loads (issue 6): the physics the experiment relies on, against closed forms, and
a reduced run of the experiment itself (one cell, two trials; the full grid is in
benchmarks/bench_hydro.py)."""

import dataclasses
import importlib.util
import json
import math
import re
import sys
import time

import mujoco
import numpy as np
import pytest
from conftest import ROOT, reference

from mjsoft.build.generator import set_inertial
from mjsoft.build.layout import BodyLayout, Component, arm_layout, total_mass, total_volume
from mjsoft.build.names import BASE_BODY
from mjsoft.cli import main
from mjsoft.experiments.hydro import (
    RIGID_LINK,
    HydroTask,
    RigidArmSim,
    RigidArmSpec,
    StrokeTask,
    TowingTask,
    bending_weights,
    calibrate,
    current_direction,
    load_task,
    match_scale,
    paper_figures,
    rigid_path,
    run_strokes,
    run_towing,
    run_trial,
    static_wrench,
    stroke_command,
    stroke_plane,
    task_from_dict,
    trial_seed,
)
from mjsoft.logs import LogReader
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.arm import MediumSpec, SpecError
from mjsoft.spec.units import GRAVITY

SPATIAL = "spatial-2seg"
STROKES = StrokeTask()


def vacuum(spec):
    return spec.replace(medium=dataclasses.replace(spec.medium, density=0.0, viscosity=0.0))


def without_added_mass(spec):
    return spec.replace(medium=dataclasses.replace(spec.medium, added_mass=False))


def with_current(spec, current):
    return spec.replace(medium=dataclasses.replace(spec.medium, current=tuple(current)))


@pytest.fixture(scope="module")
def calibration():
    return calibrate(reference(SPATIAL), STROKES)


# --- the fluid model -------------------------------------------------------------------------

FREE_SPHERE = """<mujoco><option density="1000" viscosity="0" gravity="0 0 {g}" timestep="0.001"/>
<worldbody><body><freejoint/><geom type="sphere" size="0.05" mass="1" fluidshape="ellipsoid"/></body>
</worldbody></mujoco>"""


def initial_acceleration(model, force):
    data = mujoco.MjData(model)
    data.xfrc_applied[1, 0] = force
    for _ in range(10):
        mujoco.mj_step(model, data)
    return data.qvel[0] / data.time


def test_mujoco_leaves_out_the_added_mass_acceleration_term_and_the_core_puts_it_back():
    # Why the core carries an added mass of its own (mjsoft.build.generator.set_inertial): potential flow
    # says a sphere accelerating in water carries half its displaced water with it,
    # a = F / (m + rho V / 2), but MuJoCo's ellipsoid model applies no -m_A dv/dt term: a = F / m.
    model = mujoco.MjModel.from_xml_string(FREE_SPHERE.format(g=0))
    radius, rho = 0.05, 1000.0
    volume = 4 / 3 * math.pi * radius**3
    assert initial_acceleration(model, 1.0) == pytest.approx(1.0, rel=1e-3)
    # The same sphere laid out as the core lays out a body (a spherical tip payload) and given
    # its inertial by the core's rule accelerates as potential flow says: 21 % less.
    sphere = Component("tip", 1.0, np.zeros(3), np.eye(3) * 0.4 * radius**2, volume, "sphere", (radius,))
    spec = mujoco.MjSpec()
    spec.option.density, spec.option.timestep = rho, 0.001
    spec.option.gravity = [0, 0, 0]
    body = spec.worldbody.add_body()
    body.add_freejoint()
    set_inertial(body, BodyLayout("sphere", 0.0, -1, components=[sphere]), MediumSpec(density=rho), gravity=False)
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0], mass=0.0, density=0.0).fluid_ellipsoid = 1.0
    assert initial_acceleration(spec.compile(), 1.0) == pytest.approx(1.0 / (1.0 + rho * volume / 2), rel=1e-3)


def test_rigid_arm_carries_the_strip_added_mass_and_weighs_its_net_weight():
    # The rigid link gets the soft arm's rule: + rho pi r^2 L (a cylinder in cross flow) at its
    # COM, gravcomp raised so that it still weighs (m - rho V) g. Swung from rest about the pivot
    # by a torque tau (servo off, no gravity), it turns at tau / (I_c + (m + m_A) (L/2)^2).
    rigid = RigidArmSpec()
    r, length = rigid.diameter / 2, rigid.length
    volume = math.pi * r**2 * length
    i_c = rigid.mass * (3 * r**2 + length**2) / 12
    for spec, added in ((reference(SPATIAL), 1000.0 * volume), (without_added_mass(reference(SPATIAL)), 0.0)):
        model = rigid_in(spec, rigid).model
        link = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, RIGID_LINK)
        # The link and its drag boxes (mjsoft.build.fluid), whose mass is carved out of the link's.
        parts = [b for b in range(model.nbody) if b == link or model.body_parentid[b] == link]
        assert model.body_subtreemass[link] == pytest.approx(rigid.mass + added, rel=1e-12)
        assert np.sum(model.body_mass[parts] * (1 - model.body_gravcomp[parts])) == pytest.approx(
            rigid.mass - 1000.0 * volume, rel=1e-12)
        model.opt.gravity[:] = 0
        model.actuator_gainprm[:] = model.actuator_biasprm[:] = 0  # servo off
        data = mujoco.MjData(model)
        data.qfrc_applied[model.jnt_dofadr[model.body_jntadr[link]]] = 0.01  # N m
        for _ in range(10):
            mujoco.mj_step(model, data)
        rate = data.qvel[model.jnt_dofadr[model.body_jntadr[link]]]
        assert rate / data.time == pytest.approx(0.01 / (i_c + (rigid.mass + added) * length**2 / 4), rel=2e-3)


def rigid_in(spec, rigid=RigidArmSpec(), strokes=STROKES):
    return RigidArmSim(rigid, spec, strokes)


@pytest.mark.parametrize("current", ["across", "along"])
def test_held_cylinder_in_a_current_feels_the_cross_flow_drag(current):
    # The rigid link held hanging in a current across its axis: 1/2 rho C_n D L U^2, with C_n the
    # finite cylinder's (mjsoft.build.fluid: White's 2D curve at the task's reference speed, times
    # the finite-length factor of L/D = 7.4), pointing downstream, growing as U^2. Its drag comes
    # from two boxes turned 45 degrees (a round hull): along and across the stroke the pair gives
    # 1 +- 0.6 % of the drag areas' mean over directions.
    from mjsoft.build.fluid import ROUND_HULL_SPREAD, cylinder_normal_drag

    rigid = RigidArmSpec()
    d, length = rigid.diameter, rigid.length
    medium = reference(SPATIAL).medium
    c_n = cylinder_normal_drag(medium.density * medium.reference_speed * d / medium.viscosity, length / d)
    direction = current_direction(STROKES, TowingTask(current=current))
    forces = {}
    for u in (0.1, 0.3):
        spec = with_current(reference(SPATIAL), u * direction)
        sim = rigid_in(spec, rigid)
        still = sim.model.opt.wind.copy()
        sim.model.opt.wind[:] = 0
        sim.hold(0.0, 0.5)
        zero = sim.base_wrench().force
        sim.model.opt.wind[:] = still
        for _ in range(500):
            sim.step()
        drag = sim.base_wrench().force - zero
        forces[u] = drag @ direction
        closed = 0.5 * spec.medium.density * c_n * d * length * u**2
        assert forces[u] == pytest.approx(closed, rel=ROUND_HULL_SPREAD + 1e-3)
        assert np.linalg.norm(drag - forces[u] * direction) < 1e-3 * forces[u]  # no lift across the flow
    assert forces[0.3] / forces[0.1] == pytest.approx(9.0, rel=1e-3)


def test_rigid_arm_base_wrench_is_rigid_body_dynamics():
    # No medium: the mount carries m g - m a_com, and r_com x m g - I_pivot theta'' about the hinge.
    spec = vacuum(reference(SPATIAL))
    rigid = RigidArmSpec()
    sim = rigid_in(spec, rigid)
    m, r, length = rigid.mass, rigid.diameter / 2, rigid.length
    inertia = m * (r**2 / 4 + length**2 / 3)
    amplitude, frequency = 0.2, 0.5
    h = sim.model.opt.timestep
    times = h * np.arange(1, int(round(1 / frequency / h)) + 1)
    angles, rates = rigid_path(amplitude, frequency, length, times)
    accels = np.gradient(rates, times)
    sim.hold(float(rigid_path(amplitude, frequency, length, np.zeros(1))[0][0]), 1.0)
    gravity = np.array([0, 0, -GRAVITY])
    axis = np.array([0.0, -1.0, 0.0])  # hanging down, tip towards +x for positive angles
    errors_f, errors_t, peak_f, peak_t = [], [], 0.0, 0.0
    for k in range(len(times)):
        sim.command(float(angles[k]), float(rates[k]))
        sim.step()
        if k < 25:  # the servo takes up the start of the path (its acceleration steps from zero)
            continue
        th, w, a = angles[k], rates[k], accels[k]
        com = length / 2 * np.array([math.sin(th), 0.0, -math.cos(th)])
        acc = length / 2 * np.array([a * math.cos(th) - w**2 * math.sin(th), 0.0,
                                     a * math.sin(th) + w**2 * math.cos(th)])
        force = m * gravity - m * acc
        torque = np.cross(com, m * gravity) - inertia * a * axis
        wrench = sim.base_wrench()
        errors_f.append(np.linalg.norm(wrench.force - force))
        errors_t.append(np.linalg.norm(wrench.torque - torque))
        peak_f = max(peak_f, np.linalg.norm(m * acc))
        peak_t = max(peak_t, abs(inertia * a))
    assert max(errors_f) < 0.01 * peak_f
    assert max(errors_t) < 0.01 * peak_t


def test_rigid_arm_held_tilted_reads_its_weight_less_buoyancy_times_lever():
    spec = reference(SPATIAL)
    rigid = RigidArmSpec()
    sim = rigid_in(spec, rigid)
    net = (rigid.mass - spec.medium.density * math.pi * (rigid.diameter / 2) ** 2 * rigid.length) * GRAVITY
    sim.hold(0.3, 1.0)
    wrench = sim.base_wrench()
    # To 10 ppm of the net weight (the mount's spring and damper hold it without an iterative solve).
    assert wrench.force == pytest.approx([0, 0, -net], abs=1e-5 * net)
    # r x F with the centre of buoyancy and mass at L/2 along the tilted link, F = (0, 0, -net).
    assert wrench.torque[1] == pytest.approx(net * rigid.length / 2 * math.sin(sim.angle), rel=1e-4)
    assert sim.tip_position()[0] > 0.05  # a positive angle moves the tip along +x, the stroke direction
    expected = static_wrench(sim.model, sim.data, sim.mount)
    assert wrench.torque == pytest.approx(expected.torque, abs=1e-6)


# --- the soft arm's reading --------------------------------------------------------------------


def test_soft_arm_at_rest_reads_weight_less_buoyancy():
    spec = reference(SPATIAL)
    sim = ArmSim(spec)
    sim.reset()
    sim.settle(speed=1e-7, max_time=60)
    wrench = sim.base_wrench()
    # The arm is lighter than water: hanging, it is squeezed, and its chambers, 15 um shorter, lose
    # 0.05 cm^3 (mjsoft.spec.actuator.volume_change), which the reading counts.
    squeezed = sim.inflation.volumes(sim.measured_lengths() - sim.rest_lengths).sum()
    net = (total_mass(spec) - spec.medium.density * (total_volume(spec) + squeezed)) * GRAVITY
    assert squeezed < 0 and wrench.force == pytest.approx([0, 0, -net], abs=1e-4 * abs(net))
    static = static_wrench(sim.model, sim.data, np.array(spec.base.position))
    lift = sim.inflation_buoyancy()
    assert wrench.force == pytest.approx(static.force + lift.force, abs=1e-4 * abs(net))
    assert wrench.torque == pytest.approx(static.torque + lift.torque, abs=1e-7)


def test_moving_soft_arm_base_wrench_is_its_momentum_change():
    # In vacuum the mount carries M g - dP/dt and r_com x M g - dL/dt (momentum about the mount),
    # whatever the arm does inside: the reading of the moving arm, checked by finite differences.
    # At 0.5 ms. At the spec's 2 ms the vertical force departs from the momentum balance by 5 % of
    # the peak under this fast axial pumping: the reading comes from the forward pass, and Euler
    # integrates the stiff Kelvin-Voigt damping of the plates implicitly (the error scales with
    # step x damping). The strokes' peaks move by up to 1.6 % between 2 and 0.5 ms (bench_hydro.py).
    spec = vacuum(reference(SPATIAL))
    spec = spec.replace(simulation=dataclasses.replace(spec.simulation, timestep=0.0005))
    sim = ArmSim(spec)
    m, d = sim.model, sim.data
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, BASE_BODY)
    mass, gravity, mount = m.body_subtreemass[base], np.array(m.opt.gravity), np.array(spec.base.position)
    plane = stroke_plane(spec, STROKES)
    sim.reset(settle=True)
    h = m.opt.timestep
    momentum, angular, force, torque, com = [], [], [], [], []
    for k in range(int(round(3.0 / h))):
        sim.set_pressures(plane.pressures(45e3 * (1 - math.cos(2 * math.pi * k * h))))
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        c, v = d.subtree_com[base].copy(), d.subtree_linvel[base].copy()
        wrench = sim.base_wrench()
        momentum.append(mass * v)
        angular.append(d.subtree_angmom[base] + mass * np.cross(c - mount, v))
        force.append(wrench.force)
        torque.append(wrench.torque)
        com.append(c)
        sim.step()
    force, torque, com = np.array(force), np.array(torque), np.array(com)
    expected_force = mass * gravity - np.gradient(np.array(momentum), h, axis=0)
    expected_torque = np.cross(com - mount, mass * gravity) - np.gradient(np.array(angular), h, axis=0)
    inner = slice(5, -5)
    peak_force = np.abs(force - mass * gravity)[inner].max()
    assert peak_force > 0.1  # a real motion
    assert np.abs(force - expected_force)[inner].max() < 0.03 * peak_force
    assert np.abs(torque - expected_torque)[inner].max() < 0.03 * np.abs(torque)[inner].max()


# --- the stroke ------------------------------------------------------------------------------


def bending_direction(seg, weights):
    angles = np.array(seg.actuator_angles())
    sign = -1.0 if seg.actuator.kind == "extending" else 1.0
    return sign * weights @ np.stack([np.cos(angles), np.sin(angles)], axis=1)


@pytest.mark.parametrize("degrees", [0, 30, 90, 145, 200, 330])
def test_bending_weights_bend_the_spatial_segment_exactly_towards_the_angle(degrees):
    seg = reference(SPATIAL).segments[0]
    w = bending_weights(seg, math.radians(degrees))
    assert w.max() == pytest.approx(1.0) and w.min() >= 0
    moment = bending_direction(seg, w)
    assert math.degrees(math.atan2(moment[1], moment[0])) % 360 == pytest.approx(degrees % 360, abs=1e-9)


def test_bending_weights_of_the_stroke_along_x():
    # Chamber 1 (210 deg) bends towards 30 deg; chamber 0 (90 deg) at half its pressure cancels the y part.
    assert bending_weights(reference(SPATIAL).segments[0], 0.0) == pytest.approx([0.5, 1.0, 0.0])
    planar = reference("80").segments[0]  # contracting: the actuator at +x bends towards +x
    assert bending_weights(planar, 0.0) == pytest.approx([1.0, 0.0])
    with pytest.raises(SpecError, match="strokes.direction"):
        bending_weights(planar, math.pi / 2)


def test_calibrated_pressure_holds_the_tip_at_the_asked_offset(calibration):
    spec = reference(SPATIAL)
    assert calibration.reach > 0.1  # 200 mm end to end is within reach at 90 kPa
    plane = stroke_plane(spec, STROKES)
    for offset in (0.06, -0.045):
        sim = ArmSim(spec)
        sim.reset(settle=True)
        rest = sim.tip_pose()[0]
        sim.set_pressures(plane.pressures(calibration.pressure_for(offset)))
        sim.run(10.0)
        samples = []
        for _ in range(40):
            sim.run(0.05)
            samples.append(sim.tip_pose()[0] - rest)
        moved = np.mean(samples, axis=0)
        assert moved @ plane.direction == pytest.approx(offset, rel=0.03)
        assert abs(moved[1]) < 0.002  # stays in the stroke plane


def test_a_stroke_cell_is_within_004s_limits_and_reproducible(calibration):
    spec = reference(SPATIAL)
    task = load_task().replace(strokes=dataclasses.replace(load_task().strokes, amplitudes=(0.1,),
                                                           frequencies=(0.5,), trials=2, cycles=2))
    commands = {}
    (cell,) = run_strokes(task, spec, calibration, commands=commands)
    assert cell.command is commands[(0.1, 0.5)] and cell.command.mode == "matched"
    forces = [t.force for t in cell.trials]
    assert all(f < 1.0 for f in forces) and all(t.torque < 0.08 for t in cell.trials)
    assert forces[0] != forces[1]  # two seeded variations of the arm
    assert abs(forces[0] - forces[1]) < 0.1 * forces[0]
    for trial in cell.trials:
        assert abs(trial.amplitude - cell.amplitude) < 0.06 * cell.amplitude  # the variations scatter around A
        assert trial.force > 0.01  # the moving arm loads its mount
        assert trial.raw_force > trial.force * 0.5
    again = run_strokes(task.replace(strokes=dataclasses.replace(task.strokes, trials=1)), spec, calibration,
                        commands=commands)
    assert again[0].trials[0] == cell.trials[0]  # same seed, same bits (wall time aside)
    assert cell.paper == (None, None) and paper_figures(0.2, 0.5) == (0.913, 0.084)


# --- matching the command to the amplitude -----------------------------------------------------


def test_match_scale_finds_the_root_of_a_stiffening_response_in_few_steps():
    # An affine, saturating stroke against scale (what drag and the transient give the arm): the
    # root is known in closed form, 0.05 = 0.08 s + 0.014 - 0.01 s^2 at s = 0.4655...
    target, tol = 0.05, 0.02

    def stroke(s):
        return 0.08 * s + 0.014 - 0.01 * s**2

    root = (0.08 - math.sqrt(0.08**2 - 4 * 0.01 * (0.05 - 0.014))) / (2 * 0.01)
    m = match_scale(stroke, target, top=3.0, tolerance=tol, iterations=8)
    assert m.converged and m.reachable and len(m.tried) <= 4
    assert m.tried[0][0] == 1.0  # starts from the static command
    assert abs(m.achieved - target) <= tol * target and m.achieved == stroke(m.scale)
    assert m.scale == pytest.approx(root, rel=0.05)
    assert match_scale(stroke, target, top=3.0, tolerance=tol, iterations=8) == m  # deterministic
    # Capped by the rating: short at the cap, the cap is kept and flagged; at most `iterations` runs.
    capped = match_scale(stroke, 0.2, top=1.5, tolerance=tol, iterations=8)
    assert not capped.reachable and capped.scale == 1.5 and capped.achieved == pytest.approx(stroke(1.5))
    assert len(capped.tried) <= 3
    below_one = match_scale(stroke, 0.2, top=0.8, tolerance=tol, iterations=8)  # the static command is out of reach
    assert below_one.tried == ((0.8, stroke(0.8)),) and not below_one.reachable
    assert len(match_scale(lambda s: 0.05 * s**0.01, target / 2, 100.0, 1e-6, 3).tried) == 3


def test_a_matched_cell_reaches_the_amplitude_on_the_nominal_arm(calibration):
    # 50 mm at 0.3 Hz is the cell the static command misses most (driven at 0.74 of the first
    # mode, it overshoots); matched, the nominal arm's stroke is A within 2 %, and the seeded
    # variations scatter around it.
    spec = reference(SPATIAL)
    strokes = load_task().strokes
    assert strokes.amplitude_mode == "matched" and strokes.match_tolerance == 0.02
    command = stroke_command(spec, calibration, strokes, 0.05, 0.3)
    assert command.converged and command.reachable and command.flag == ""
    static_scale, static_stroke = command.tried[0]
    assert static_scale == 1.0 and static_stroke > 1.3 * 0.05  # what matching is for
    assert abs(command.nominal_amplitude - 0.05) <= 0.02 * 0.05
    assert 0.3 < command.scale < 0.8 and len(command.tried) <= 5
    rerun = run_trial(spec, calibration, strokes, 0.05, 0.3, scale=command.scale)
    assert rerun.amplitude == command.nominal_amplitude  # the command is the whole of it, bit for bit
    assert rerun == command.nominal_trial
    # The command's peak pressure is the static pressure of scale x A/2, reached through the lag.
    assert rerun.peak_pressure <= calibration.pressure_for(command.scale * 0.025) * (1 + 1e-9)
    task = load_task().replace(strokes=dataclasses.replace(strokes, amplitudes=(0.05,), frequencies=(0.3,), trials=2))
    (cell,) = run_strokes(task, spec, calibration, commands={(0.05, 0.3): command})
    assert cell.stat("amplitude")[0] == pytest.approx(0.05, rel=0.04)
    assert all(t.amplitude != command.nominal_amplitude for t in cell.trials)  # varied arms


def test_amplitude_beyond_reach_is_driven_at_the_rating_and_flagged(calibration):
    spec = reference(SPATIAL)
    strokes = dataclasses.replace(load_task().strokes, cycles=1)
    far = 2.4 * calibration.reach  # end to end, beyond the static reach at the rating
    command = stroke_command(spec, calibration, strokes, far, 0.5)
    assert not command.reachable and "beyond reach" in command.flag
    assert command.scale == pytest.approx(calibration.reach / (far / 2))  # the command's peak is the rating
    assert command.nominal_amplitude < far
    static = stroke_command(spec, calibration, dataclasses.replace(strokes, amplitude_mode="static"), 0.1, 0.5)
    assert static.scale == 1.0 and static.tried == () and static.nominal_amplitude is None and static.flag == ""


def test_trial_seeds_come_from_the_cell_not_its_place_in_the_grid():
    task = HydroTask()
    a = trial_seed(task, 0, (0.1, 0.5), 2)
    assert np.array_equal(np.random.default_rng(a).random(3), np.random.default_rng(trial_seed(task, 0, (0.1, 0.5), 2)).random(3))
    others = [trial_seed(task, 0, (0.1, 0.4), 2), trial_seed(task, 0, (0.1, 0.5), 3), trial_seed(task, 1, (0.1, 0.5), 2),
              trial_seed(task.replace(seed=7), 0, (0.1, 0.5), 2)]
    draws = {tuple(np.random.default_rng(s).random(3)) for s in [a, *others]}
    assert len(draws) == 5


def test_towing_drag_points_downstream(calibration):
    spec = reference(SPATIAL)
    task = load_task().replace(towing=TowingTask(speeds=(0.2,), trials=1),
                               strokes=dataclasses.replace(load_task().strokes, cycles=1))
    (cell,) = run_towing(task, spec, calibration)
    mean = np.array(cell.trials[0].mean_force)
    drag = cell.drag()[0]
    assert drag > 0.1
    # The stroke is symmetric across the current: no mean force along the stroke. (There is a
    # mean vertical force, downward: the hull's short, fat ellipsoids act as tilted plates once
    # the arm trails; see docs/hydrodynamics.md.)
    assert abs(mean[0]) < 0.1 * drag


def test_added_mass_slows_the_arms_first_bending_mode_as_rayleigh_says():
    # Heavier in its inertia, not in its weight: the statics stay and the stiffness too, so the
    # period grows as the square root of the modal mass. Rayleigh's quotient with the static bent
    # shape u_i of each body's COM as the trial mode: T_A / T = sqrt(sum (m_i + a_i) u_i^2 /
    # sum m_i u_i^2). (Not sqrt((m + m_A) / m) = 1.42: the 58 g gripper at the tip, where the mode
    # moves most, carries only 26 g of added mass.)
    spec = reference(SPATIAL)
    plane = stroke_plane(spec, STROKES)

    def swing(arm):
        """Static tip offset and COM displacements at 30 kPa, then the free swing's period."""
        sim = ArmSim(arm)
        sim.reset(settle=True)
        rest, rest_com = sim.tip_pose()[0], sim.data.xipos.copy()
        sim.set_pressures(plane.pressures(30e3))
        sim.run(10.0)
        tips, coms = [], []
        for _ in range(60):  # average out what is left of the ringing
            sim.run(0.05)
            tips.append((sim.tip_pose()[0] - rest) @ plane.direction)
            coms.append(sim.data.xipos.copy())
        sim.set_pressures(plane.pressures(0.0))
        offsets = []
        for _ in range(1500):
            sim.step()
            offsets.append((sim.tip_pose()[0] - rest) @ plane.direction)
        crossings = np.flatnonzero(np.diff(np.sign(offsets)))
        period = 2 * np.mean(np.diff(crossings[:5])) * sim.model.opt.timestep
        return np.mean(tips), np.mean(coms, axis=0) - rest_com, period

    still, shape, period = swing(without_added_mass(spec))
    still_am, _, period_am = swing(spec)
    assert still_am == pytest.approx(still, rel=0.02)
    layouts = arm_layout(spec)
    model = ArmSim(spec).model
    bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, lay.name) for lay in layouts]
    mass = np.array([lay.mass for lay in layouts])
    added = np.array([lay.added_mass(spec.medium.density) for lay in layouts])
    u2 = np.sum(shape[bodies] ** 2, axis=1)
    rayleigh = math.sqrt(np.sum((mass + added) * u2) / np.sum(mass * u2))
    assert rayleigh > 1.2
    assert period_am / period == pytest.approx(rayleigh, rel=0.03)


# --- the task file and the command line ------------------------------------------------------


def test_task_file_loads_with_units():
    task = load_task(ROOT / "tasks" / "hydro.toml")
    assert task.strokes.amplitudes == pytest.approx((0.05, 0.10, 0.15, 0.20))
    assert task.strokes.frequencies == pytest.approx((0.3, 0.4, 0.5))
    assert task.strokes.trials == 5 and isinstance(task.strokes.trials, int)
    assert task.towing.speeds == pytest.approx((0.0, 0.1, 0.2, 0.3))
    assert task.towing.amplitude == pytest.approx(0.12)
    assert task.rigid.mass == pytest.approx(1.17)
    assert task.variation.mass == 0.0
    assert task.strokes.amplitude_mode == "matched" and isinstance(task.strokes.match_iterations, int)


def test_the_tasks_added_mass_switches_the_cores_for_the_arm():
    spec = reference(SPATIAL)
    assert spec.medium.added_mass  # the core's default
    task = load_task()
    assert task.added_mass is None and task.arm_spec(spec) is spec  # the arm's own setting holds
    off = task_from_dict({"added_mass": False}).arm_spec(spec)
    assert not off.medium.added_mass
    assert ArmSim(off).model.body_mass.sum() == pytest.approx(total_mass(spec), rel=1e-9)
    assert HydroTask(added_mass=True).arm_spec(off).medium.added_mass


@pytest.mark.parametrize("data, message", [
    ({"strokes": {"amplitudes": ["-5 mm"]}}, r"strokes.amplitudes\[0\]: must be > 0"),
    ({"strokes": {"trials": 2.5}}, "strokes.trials: must be a whole number"),
    ({"strokes": {"profile": "square"}}, "strokes.profile: must be one of cosine, step"),
    ({"strokes": {"amplitudes": ["5 psi"]}}, r"strokes.amplitudes\[0\]: unit 'psi' is not a length unit"),
    ({"strokes": {"amplitude": ["5 mm"]}}, "strokes.amplitude: unknown field .did you mean 'amplitudes'"),
    ({"towng": {}}, "towng: unknown field .did you mean 'towing'"),
    ({"seed": "one"}, "seed: expected a whole number"),
    ({"added_mass": "strip"}, "added_mass: expected true or false"),
    ({"strokes": {"amplitude_mode": "closed"}}, "strokes.amplitude_mode: must be one of matched, static"),
    ({"strokes": {"match_tolerance": 1.5}}, "strokes.match_tolerance: must be between 0 and 1"),
    ({"strokes": {"match_iterations": 0}}, "strokes.match_iterations: must be a whole number >= 1"),
])
def test_bad_task_fields_name_themselves(data, message):
    with pytest.raises(SpecError, match=message):
        task_from_dict(data)


def test_cli_hydro_writes_the_table_json_plot_and_logs(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["experiment", "hydro", "--amplitudes", "200mm", "--frequencies", "0.5", "--trials", "1",
                 "--cycles", "1", "--speeds", "0.1", "--log", str(out), "--json", str(tmp_path / "h.json"),
                 "--log-every", "100"])
    assert code == 0
    captured = capsys.readouterr()
    # Said before the run: how many logs and about how many bytes; and so it was.
    said = re.search(r"writes (\d+) logs, about ([\d.]+) MB", captured.err)
    assert said and captured.err.index(said.group(0)) < captured.err.index("calibrating")
    written = sum(p.stat().st_size for p in out.glob("*.mcap"))
    assert int(said.group(1)) == 2 and float(said.group(2)) * 1e6 == pytest.approx(written, rel=0.25)
    text = captured.out
    assert "0.913" in text and "0.084" in text  # 004's figures beside the simulated cell
    assert "added mass on" in text
    assert "no wake picture" in text
    data = json.loads((tmp_path / "h.json").read_text())
    assert data == json.loads((out / "results.json").read_text())
    (stroke,) = data["strokes"]
    assert set(stroke) == {"amplitude_m", "frequency_hz", "force_n_mean", "force_n_std", "torque_nm_mean",
                           "torque_nm_std", "paper_force_n", "paper_torque_nm"}
    assert stroke["paper_force_n"] == 0.913 and stroke["paper_torque_nm"] == 0.084
    assert 0 < stroke["force_n_mean"] < 1 and stroke["force_n_std"] == 0.0
    (detail,) = data["stroke_details"]
    assert detail["amplitude_mode"] == "matched" and detail["matched"] and detail["reachable"]
    assert abs(detail["nominal_achieved_amplitude_m"] - 0.2) <= 0.02 * 0.2
    assert detail["match_trials"][-1]["scale"] == detail["command_scale"]
    (tow,) = data["towing"]
    assert tow["speed_m_s"] == 0.1 and tow["drag_n_mean"] > 0
    assert data["towing_command"]["amplitude_m"] == 0.12 and data["towing_command"]["matched"]
    assert len(data["rigid"]) == 1 and data["rigid"][0]["force_n"] > stroke["force_n_mean"]
    if importlib.util.find_spec("matplotlib") is not None:
        assert (out / "strokes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    else:
        assert "plot skipped" in captured.err
    logs = sorted(out.glob("*.mcap"))
    assert [p.name for p in logs] == ["stroke-f500mHz-A200mm-t0.mcap", "towing-100mmps-t0.mcap"]
    reader = LogReader(logs[0])
    run = reader.metadata()["mjsoft.run"]
    config = json.loads(run["config"])
    assert config["amplitude_m"] == 0.2 and config["command_scale"] == detail["command_scale"]
    wrenches = list(reader.messages(["/base/wrench"]))
    assert len(wrenches) > 10


QUICK = ["--amplitudes", "50mm", "--frequencies", "0.5", "--trials", "1", "--cycles", "1", "--no-towing",
         "--no-rigid", "--amplitude-mode", "static"]


@pytest.fixture
def quick_task(tmp_path):
    """A task whose calibration is short (3 levels), for the command-line tests."""
    path = tmp_path / "quick.toml"
    path.write_text("calibration_levels = 3\n")
    return ["--task", str(path)]


def test_cli_hydro_static_mode_without_logs_writes_only_the_json(tmp_cwd, capsys, quick_task):
    code = main(["experiment", "hydro", *quick_task, *QUICK, "--no-log", "--no-added-mass",
                 "--json", str(tmp_cwd / "h.json")])
    assert code == 0
    out = capsys.readouterr().out
    assert "added mass off" in out and "static amplitude" in out
    assert sorted(p.name for p in tmp_cwd.iterdir()) == ["h.json", "quick.toml"]  # no logs/, no run directory
    data = json.loads((tmp_cwd / "h.json").read_text())
    assert data["towing"] == [] and data["towing_command"] is None
    (detail,) = data["stroke_details"]
    assert detail["amplitude_mode"] == "static" and detail["command_scale"] == 1.0 and detail["match_trials"] == []


def test_without_matplotlib_the_plot_is_skipped_and_asking_for_it_fails_up_front(tmp_path, capsys, monkeypatch,
                                                                                    quick_task):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # `import matplotlib` raises ImportError
    with pytest.raises(ImportError):
        import matplotlib  # noqa: F401
    out = tmp_path / "run"
    assert main(["experiment", "hydro", *quick_task, *QUICK, "--log", str(out)]) == 0
    assert "plot skipped: matplotlib" in capsys.readouterr().err
    assert (out / "results.json").exists() and not (out / "strokes.png").exists()
    started = time.process_time()  # CPU time: a loaded machine stretches the wall time of the refusal too
    assert main(["experiment", "hydro", *quick_task, *QUICK, "--no-log", "--plot", str(tmp_path / "p.png")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "mjsoft experiment: error: --plot: needs matplotlib, a dependency of mjsoft (pip install matplotlib)"
    assert time.process_time() - started < 1.0  # refused before the calibration (CPU seconds) started


@pytest.mark.parametrize("args, message", [
    (["--amplitudes=-5mm"], r"strokes.amplitudes\[0\]: must be > 0"),
    (["--amplitudes", "5psi"], "--amplitudes: unit 'psi' is not a length unit"),
    (["--task", "missing.toml"], "missing.toml: no such task file"),
    (["--task", "no-such-task"], "no-such-task: neither a task file nor a shipped task"),
    (["--task", "smoke"], "smoke.toml: is a dataset task file .* give it to `mjsoft dataset`"),
    (["--arm", "no-such-arm"], "no-such-arm: neither a spec file nor a reference arm"),
])
def test_cli_hydro_bad_input_is_one_line_and_exit_2(args, message, capsys):
    assert main(["experiment", "hydro", "--no-log", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith("mjsoft experiment: error:")
    assert re.search(message, err)


@pytest.mark.parametrize("args, message", [
    (["--trials", "0"], "--trials: must be >= 1, got 0"),
    (["--seed", "-1"], "--seed: must be >= 0, got -1"),
    (["--cycles", "two"], "--cycles: expected a whole number, got 'two'"),
    (["--log-every", "0"], "--log-every: must be >= 1, got 0"),
])
def test_cli_hydro_bad_flags_are_one_line_and_exit_2(args, message, capsys):
    assert main(["experiment", "hydro", "--no-log", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"mjsoft experiment hydro: error: {message}"


def test_an_empty_task_file_is_an_error_not_every_default(tmp_path, capsys):
    empty = tmp_path / "empty.toml"
    empty.write_text("# nothing yet\n")
    started = time.process_time()  # CPU: the machine's load stretches wall time
    assert main(["experiment", "hydro", "--task", str(empty), "--no-log"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"mjsoft experiment: error: {empty}: holds no fields") and len(err.splitlines()) == 1
    assert time.process_time() - started < 1.0


def test_a_shipped_task_is_found_by_name():
    assert load_task("hydro") == load_task(ROOT / "tasks" / "hydro.toml")


@pytest.mark.parametrize("flag", ["--json", "--plot", "--log"])
def test_unwritable_outputs_fail_before_anything_is_simulated(tmp_path, capsys, flag):
    folder = tmp_path / "a-folder"
    (folder / "results.json").mkdir(parents=True)  # for --log: the run directory's results.json is a folder
    target = tmp_path / "a-file" if flag == "--log" else folder
    if flag == "--log":
        target.write_text("not a folder")
    started = time.process_time()  # CPU: the machine's load stretches wall time
    assert main(["experiment", "hydro", "--no-towing", flag, str(target)] + ([] if flag == "--log" else ["--no-log"])) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{flag}: {target}" in err, err
    assert time.process_time() - started < 1.0
    assert main(["experiment", "hydro", "--no-towing", "--log", str(folder)]) == 2
    assert "results.json: is a folder" in capsys.readouterr().err
    assert not list(tmp_path.rglob("*.tmp")) and not list(tmp_path.rglob("*.partial"))
