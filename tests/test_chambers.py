"""004's chamber model: eqs. 1-3 and 10-13, the unloaded chamber statics, the angle correction."""

import math

import numpy as np
import pytest

from mjsoft.mechanics.chambers import (
    C10,
    CHAMBER_ANGLES,
    ChamberStatics,
    SpatialArmModel,
    attitude_from_lengths,
    correction_angle,
    lengths_from_attitude,
    mooney_stress,
    statics_spec,
    stretch_for_stress,
)
from mjsoft.mechanics.kinematics import PCCArm, world_to_arm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.reference import load_arm

D = load_arm("spatial-2seg").segments[0].offset  # chamber circle radius of spatial-2seg


def pcc_lengths(kappa, phi, s, d=D):
    """Chamber lengths of a constant-curvature segment: l_j = s (1 - kappa d cos(a_j - phi))."""
    return [s * (1 - kappa * d * math.cos(a - phi)) for a in CHAMBER_ANGLES]


@pytest.mark.parametrize("phi", np.linspace(0.05, 2 * math.pi - 0.05, 13))
def test_eqs_1_to_3_recover_a_constant_curvature_segment(phi):
    kappa, s = 6.0, 0.103
    k, p, theta = attitude_from_lengths(*pcc_lengths(kappa, phi, s), D)
    assert k == pytest.approx(kappa, rel=1e-12)
    assert p == pytest.approx(phi, abs=1e-12)  # every quadrant: eq. 2 through atan2
    assert theta == pytest.approx(kappa * s, rel=1e-12)


def test_eqs_1_to_3_straight_segment():
    k, p, theta = attitude_from_lengths(0.1, 0.1, 0.1, D)
    assert (k, p, theta) == (0.0, 0.0, 0.0)
    k, p, theta = attitude_from_lengths(0.1 + 1e-13, 0.1, 0.1, D)
    assert np.isfinite([k, p, theta]).all() and k < 1e-9


def test_the_chamber_on_the_inside_is_the_shortest():
    # bending towards chamber 1 (at 90 degrees) shortens chamber 1 most
    lengths = pcc_lengths(5.0, math.pi / 2, 0.1)
    assert np.argmin(lengths) == 0
    assert attitude_from_lengths(*lengths, D)[1] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("phi", [0.0, 0.3, math.pi / 6, 1.0, 5 * math.pi / 6, 3.0, 3 * math.pi / 2, 5.0, 6.2])
def test_eqs_10_to_13_invert_eqs_1_to_3_with_the_inner_chamber_at_rest(phi):
    theta, rest = 0.8, 0.1
    (l1, l2, l3), centre = lengths_from_attitude(theta, phi, rest, D)
    k, p, th = attitude_from_lengths(l1, l2, l3, D)
    assert th == pytest.approx(theta, rel=1e-12)
    assert p == pytest.approx(phi % (2 * math.pi), abs=1e-12) or (phi == 0 and p == pytest.approx(0, abs=1e-12))
    assert k == pytest.approx(theta / centre, rel=1e-12)
    # eq. 10: the chamber of the phi sector keeps its initial length and none is shorter
    inside = 0 if math.pi / 6 <= phi < 5 * math.pi / 6 else 1 if 5 * math.pi / 6 <= phi < 3 * math.pi / 2 else 2
    lengths = [l1, l2, l3]
    assert lengths[inside] == pytest.approx(rest, abs=1e-15)
    assert min(lengths) >= rest - 1e-15


# --- the unloaded statics ----------------------------------------------------------------------------


def test_one_chamber_statics_closed_form():
    # Chamber 1 (at +y) at P, the others empty: F = P A (1 - e / e0) with e = e_c - kappa_y d,
    # F = EA e_c and F d = -EI kappa_y  =>  e = F c with c = 1/EA + d^2/EI, F = P A / (1 + P A c / e0).
    seg = load_arm("spatial-2seg").segments[0]
    st = ChamberStatics.from_segment(seg)
    act, body = seg.actuator, seg.body
    p = 70e3
    c = 1 / body.axial_stiffness + D**2 / body.bending_stiffness
    force = p * act.effective_area / (1 + p * act.effective_area * c / act.zero_force_strain)
    state = st.solve([p, 0, 0])
    assert state.centre_strain == pytest.approx(force / body.axial_stiffness, rel=1e-12)
    kappa_n = force * D / body.bending_stiffness  # bending angle per rest length, away from chamber 1
    assert state.theta == pytest.approx(kappa_n * seg.length, rel=1e-9)
    assert state.phi == pytest.approx(3 * math.pi / 2)  # bends away from the extending chamber
    assert state.curvature == pytest.approx(state.theta / state.arc_length, rel=1e-12)


def test_equal_chamber_pressures_only_extend():
    st = ChamberStatics.from_segment(load_arm("spatial-2seg").segments[0])
    state = st.solve([50e3, 50e3, 50e3])
    assert state.curvature < 1e-12 and state.centre_strain > 0
    np.testing.assert_allclose(state.strains, state.centre_strain, rtol=1e-12)


def test_statics_is_vectorized():
    st = ChamberStatics.from_segment(load_arm("spatial-2seg").segments[0])
    p = np.array([[90e3, 0, 0], [0, 30e3, 60e3], [10e3, 0, 5e3]])
    batch = st.solve(p)
    for i in range(3):
        assert batch.curvature[i] == pytest.approx(float(st.solve(p[i]).curvature), rel=1e-12)


# --- the angle correction -----------------------------------------------------------------------------


def test_mooney_stress_and_its_inverse():
    assert mooney_stress(1.0) == 0.0
    lam = np.linspace(0.7, 2.0, 27)
    np.testing.assert_allclose(stretch_for_stress(mooney_stress(lam)), lam, rtol=1e-12)
    # small strain: sigma ~ 4 (lambda - 1) * 2 C10
    assert mooney_stress(1.0001) == pytest.approx(8 * C10 * 1e-4, rel=1e-3)
    # 004 eq. 18 by hand at a stretch of 1.5, with 004's constants in MPa (C10 0.11, C01 0.02):
    # (1.5^4 - 1) / 1.5^3 = 1.2037037; (1.5 - 1/1.5)^2 = 0.6944444; 2 C10 + C01 0.694 = 0.2338889 MPa.
    assert mooney_stress(1.5) == pytest.approx(1.2037037037 * 0.2338888889e6, rel=1e-9)
    assert mooney_stress(1.5, c10=0.0) == pytest.approx(1.2037037037 * 0.02e6 * 0.6944444444, rel=1e-9)


def test_correction_angle_by_hand():
    moment, diameter, length = 0.05, 0.034, 0.025
    sigma = 12 * moment / diameter**3
    lam = stretch_for_stress(sigma)
    assert mooney_stress(lam) == pytest.approx(sigma, rel=1e-12)
    assert correction_angle(moment, diameter, length) == pytest.approx(math.atan(2 * length * (lam - 1) / diameter))
    assert correction_angle(0.0, diameter, length) == 0.0
    angles = correction_angle(np.linspace(0, 0.2, 20), diameter, length)
    assert np.all(np.diff(angles) > 0)


def test_load_moment_is_eq14_for_a_tip_load():
    # Without gravity on the arm itself, the moment about the base of a tip load F is F times the
    # horizontal distance of the tip (004 eq. 14, second term).
    spec = load_arm("spatial-2seg").replace(gravity=False)
    model = SpatialArmModel.from_spec(spec)
    pose = model.pose([[90e3, 0, 0], [0, 0, 0]], correction=True, tip_load=0.5)
    x, y = pose.tip_position[:2]
    assert pose.moment[0] == pytest.approx(0.5 * math.hypot(x, y), rel=1e-9)
    assert pose.alpha[0] == pytest.approx(correction_angle(pose.moment[0], 0.034, 0.025), rel=1e-9)
    # the correction turns the tip back towards the vertical (arm +z, where gravity points)
    straight = model.pose([[90e3, 0, 0], [0, 0, 0]], correction=False)
    assert math.hypot(x, y) < math.hypot(*straight.tip_position[:2])
    # a straight arm with a tip load carries no moment and needs no correction
    hanging = model.pose(np.zeros((2, 3)), correction=True, tip_load=5.0)
    assert np.all(hanging.alpha == 0) and hanging.tip_position == pytest.approx([0, 0, spec.rest_length])


# --- against the simulator ------------------------------------------------------------------------------


PRESSURE_SETS = [[[90e3, 0, 0], [0, 0, 0]], [[30e3, 60e3, 0], [0, 0, 45e3]], [[0, 0, 90e3], [90e3, 0, 0]]]


def test_eqs_1_to_3_on_the_simulated_chamber_lengths_give_the_simulated_tip():
    spec = statics_spec(load_arm("spatial-2seg").replace(gravity=False))
    sim = ArmSim(spec)
    arm = PCCArm.from_spec(spec, bounded=False)
    for pressures in PRESSURE_SETS:
        sim.set_pressures(np.ravel(pressures))
        sim.settle(max_time=60)
        lengths = sim.tendon_lengths().reshape(2, 3)
        kappa, phi, theta = attitude_from_lengths(lengths[:, 0], lengths[:, 1], lengths[:, 2], D)
        tip = world_to_arm(spec, sim.tip_pose()[0])
        model_tip = arm.tip_position(kappa, phi, lengths=theta / kappa)
        assert np.linalg.norm(model_tip - tip) < 0.002 + 0.01 * spec.rest_length


def test_chamber_statics_against_the_unloaded_simulation():
    # The chamber tendons pass through the hinge planes at the chamber radius, so their moment
    # arm about each hinge stays r at any bend (a plate-to-plate chord would lose
    # (d/2) sin(b/2): 9 % at 90 kPa). What is left is the discretization of the arc.
    spec = statics_spec(load_arm("spatial-2seg").replace(gravity=False))
    sim = ArmSim(spec)
    st = ChamberStatics.from_segment(spec.segments[0])
    for p in (10e3, 50e3, 90e3):
        sim.set_pressures([p, 0, 0, 0, 0, 0])
        sim.settle(max_time=60)
        want = float(st.solve([p, 0, 0]).curvature)
        assert sim.curvatures()[0] == pytest.approx(want, rel=0.015), p


def test_angle_correction_moves_the_model_towards_the_loaded_simulation():
    # Chamber lengths identified on the unloaded sim (004's pressure-length identification), then
    # PCC with and without the angle correction against the sim with gravity, underwater.
    base = statics_spec(load_arm("spatial-2seg"))
    unloaded, loaded = ArmSim(base.replace(gravity=False)), ArmSim(base)
    model = SpatialArmModel.from_spec(base)
    for pressures in PRESSURE_SETS[:2]:
        errors = []
        for sim in (unloaded, loaded):
            sim.set_pressures(np.ravel(pressures))
            sim.settle(max_time=60)
        lengths = unloaded.tendon_lengths().reshape(2, 3)
        kappa, phi, theta = attitude_from_lengths(lengths[:, 0], lengths[:, 1], lengths[:, 2], D)
        tip = world_to_arm(base, loaded.tip_pose()[0])
        for correction in (False, True):
            pose = model.pose_from_attitudes(kappa, phi, theta / kappa, correction=correction)
            errors.append(np.linalg.norm(pose.tip_position - tip))
        assert errors[1] < errors[0]
