"""PCC kinematics (002 eq. 3, 004 eqs. 4-9), 003's pressure map, and PCC against the simulator."""

import json
import math

import numpy as np
import pytest

from mjsoft.cli import main
from mjsoft.mechanics.kinematics import (
    PCCArm,
    arc_transform,
    canonical_arc,
    cartesian_curvature,
    dead_transform,
    polar_curvature,
    world_to_arm,
    wrap_angle,
)
from mjsoft.mechanics.pressure_map import arc_position, pressures_to_configuration, pressures_to_position
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.reference import load_arm

# --- one arc ----------------------------------------------------------------------------------------


def eq3_matrix(kappa, s, phi):
    """002 eq. 3 written out entry by entry (an independent transcription of the same transform)."""
    c, sn, ks = math.cos(phi), math.sin(phi), kappa * s
    return np.array([
        [c * c * (math.cos(ks) - 1) + 1, sn * c * (math.cos(ks) - 1), c * math.sin(ks), c * (1 - math.cos(ks)) / kappa],
        [sn * c * (math.cos(ks) - 1), c * c * (1 - math.cos(ks)) + math.cos(ks), sn * math.sin(ks),
         sn * (1 - math.cos(ks)) / kappa],
        [-c * math.sin(ks), -sn * math.sin(ks), math.cos(ks), math.sin(ks) / kappa],
        [0, 0, 0, 1]])


@pytest.mark.parametrize("kappa, s, phi", [(2.0, 0.24, 0.0), (6.3, 0.24, 1.1), (0.7, 0.1, 4.0), (13.0, 0.5, 2.5)])
def test_arc_transform_is_002_eq3(kappa, s, phi):
    np.testing.assert_allclose(arc_transform(kappa, s, phi), eq3_matrix(kappa, s, phi), atol=1e-14)


def test_straight_arc_is_exact_and_smooth_through_zero():
    s = 0.24
    np.testing.assert_array_equal(arc_transform(0.0, s, 1.3), dead_transform(s))
    for tiny in (1e-14, 1e-9, 1e-6, 1e-4):
        t = arc_transform(tiny, s, 0.0)
        assert np.all(np.isfinite(t))
        # series of (1 - cos ks)/k and sin(ks)/k
        ks = tiny * s
        assert t[0, 3] == pytest.approx(s * ks / 2 * (1 - ks**2 / 12), rel=1e-10)
        assert t[2, 3] == pytest.approx(s * (1 - ks**2 / 6), rel=1e-12)


def test_quarter_and_full_circles():
    r = 0.1
    quarter = arc_transform(1 / r, math.pi / 2 * r)
    np.testing.assert_allclose(quarter[:3, 3], [r, 0, r], atol=1e-15)
    np.testing.assert_allclose(quarter[:3, 2], [1, 0, 0], atol=1e-15)  # tangent turned to +x
    full = arc_transform(1 / r, 2 * math.pi * r, 0.7)
    np.testing.assert_allclose(full, np.eye(4), atol=1e-15)


def test_signed_planar_curvature_is_the_opposite_plane():
    np.testing.assert_allclose(arc_transform(-3.0, 0.2, 0.0), arc_transform(3.0, 0.2, math.pi), atol=1e-15)
    k, phi = canonical_arc(-3.0, 0.0)
    assert k == 3.0 and phi == pytest.approx(math.pi)


def test_angles_wrap():
    assert wrap_angle(2 * math.pi) == 0.0
    assert 0.0 <= wrap_angle(-1e-18) < 2 * math.pi
    assert wrap_angle(7 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi / 2) == pytest.approx(1.5 * math.pi)
    k, phi = polar_curvature(cartesian_curvature(2.0, -0.5))
    assert k == pytest.approx(2.0) and phi == pytest.approx(2 * math.pi - 0.5)
    assert polar_curvature(np.zeros(2)) == (0.0, 0.0)
    np.testing.assert_allclose(arc_transform(2.0, 0.3, 0.4), arc_transform(2.0, 0.3, 0.4 + 6 * math.pi), atol=1e-14)


def test_tangent_is_the_derivative_of_the_position():
    k, s, phi, h = 4.0, 0.2, 2.2, 1e-6
    t = arc_transform(k, s, phi)
    dp = (arc_transform(k, s + h, phi)[:3, 3] - arc_transform(k, s - h, phi)[:3, 3]) / (2 * h)
    np.testing.assert_allclose(dp, t[:3, 2], atol=1e-9)
    np.testing.assert_allclose(t[:3, :3] @ t[:3, :3].T, np.eye(3), atol=1e-15)
    assert np.linalg.det(t[:3, :3]) == pytest.approx(1.0)


# --- the chain -------------------------------------------------------------------------------------


def test_two_equal_segments_without_spacer_are_one_arc():
    arm = PCCArm((0.1, 0.15), (0.0, 0.0), spatial=True)
    np.testing.assert_allclose(arm.forward([3.0, 3.0], [0.8, 0.8]), arc_transform(3.0, 0.25, 0.8), atol=1e-15)


def test_dead_sections_are_straight_along_the_end_tangent():
    spec = load_arm("80-65-50")
    arm = PCCArm.from_spec(spec)
    assert arm.tip_position(np.zeros(3)) == pytest.approx([0, 0, spec.rest_length])
    k = np.array([2.0, -1.0, 3.0])
    frames = arm.frames(k)
    a0 = arc_transform(k[0], 0.24)
    np.testing.assert_allclose(frames[0, :3, 3], a0[:3, 3] + 0.008 * a0[:3, 2], atol=1e-15)
    manual = np.eye(4)
    for ki, seg in zip(k, spec.segments):
        manual = manual @ arc_transform(ki, seg.length) @ dead_transform(seg.dead_length)
    np.testing.assert_allclose(arm.forward(k), manual, atol=1e-15)


def test_batches_match_single_configurations():
    arm = PCCArm.from_spec(load_arm("spatial-2seg"))
    rng = np.random.default_rng(4)
    k, phi = rng.uniform(0, 6, (5, 2)), rng.uniform(0, 7, (5, 2))
    batch = arm.forward(k, phi)
    for i in range(5):
        np.testing.assert_allclose(batch[i], arm.forward(k[i], phi[i]), atol=1e-15)


def test_backbone_runs_from_base_to_tip_at_even_arc_spacing():
    arm = PCCArm.from_spec(load_arm("80-65-50"))
    k = np.array([2.5, -3.0, 4.0])
    pts = arm.backbone(k, per_segment=7)
    assert pts.shape == (1 + 3 * 6 + 2, 3)  # base, 6 new points per arc, two spacer ends
    np.testing.assert_allclose(pts[0], 0.0)
    np.testing.assert_allclose(pts[-1], arm.tip_position(k), atol=1e-15)
    chords = np.linalg.norm(np.diff(pts[:7], axis=0), axis=1)  # first arc: equal chords
    np.testing.assert_allclose(chords, chords[0], rtol=1e-12)
    np.testing.assert_allclose(chords[0], 2 * math.sin(2.5 * 0.04 / 2) / 2.5, rtol=1e-12)


def test_planar_poses_are_the_frames_in_two_dimensions():
    arm = PCCArm.from_spec(load_arm("80-65-50"))
    rng = np.random.default_rng(4)
    k = np.r_[rng.uniform(-3, 3, (50, 3)), np.zeros((1, 3)), np.full((1, 3), 1e-14)]
    poses = arm.planar_poses(k)
    assert poses.shape == (52, 7, 3)
    frames = arm.frames(k)
    np.testing.assert_allclose(poses[:, 2::2, :2], frames[..., [0, 2], 3], atol=1e-15)
    np.testing.assert_allclose(np.sin(poses[:, 2::2, 2]), frames[..., 0, 2], atol=1e-15)  # tangent x
    np.testing.assert_allclose(np.cos(poses[:, 2::2, 2]), frames[..., 2, 2], atol=1e-15)
    # the end of each arc, before its dead section
    arc_ends = frames[..., [0, 2], 3] - frames[..., [0, 2], 2] * np.asarray(arm.dead_lengths)[:, None]
    np.testing.assert_allclose(poses[:, 1::2, :2], arc_ends, atol=1e-15)
    np.testing.assert_allclose(poses[:, 0], 0.0)
    with pytest.raises(ValueError, match="spatial"):
        PCCArm.from_spec(load_arm("spatial-2seg")).planar_poses(np.zeros(2))


def test_planar_arm_refuses_a_bending_plane():
    arm = PCCArm.from_spec(load_arm("80"))
    with pytest.raises(ValueError, match="planar"):
        arm.forward([1.0], [0.5])


# --- Jacobian, inverse kinematics, workspace ------------------------------------------------------------


def numeric_jacobian(f, q, h=1e-6):
    return np.stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(len(q))], -1)


@pytest.mark.parametrize("kappa", [[1.0, -2.0, 3.0], [0.0, 0.0, 0.0], [1e-9, 4.0, -1e-7]])
def test_planar_jacobian_matches_finite_differences(kappa):
    arm = PCCArm.from_spec(load_arm("80-65-50"))
    q = np.array(kappa)
    np.testing.assert_allclose(arm.jacobian(q), numeric_jacobian(arm.tip_position, q), atol=1e-9)


@pytest.mark.parametrize("kappa, phi", [([3.0, 5.0], [1.0, 4.0]), ([0.0, 2.0], [0.3, 5.9])])
def test_spatial_jacobian_matches_finite_differences(kappa, phi):
    arm = PCCArm.from_spec(load_arm("spatial-2seg"))
    q = np.r_[kappa, phi]
    num = numeric_jacobian(lambda x: arm.tip_position(x[:2], x[2:]), q)
    jac = arm.jacobian(np.array(kappa), np.array(phi))
    np.testing.assert_allclose(jac, num, atol=1e-9)
    if kappa[0] == 0:
        np.testing.assert_allclose(jac[:, 2], 0.0, atol=1e-15)  # phi of a straight segment does nothing


@pytest.mark.parametrize("name", ["80-65-50", "spatial-2seg"])
def test_inverse_kinematics_reaches_sampled_targets_within_bounds(name):
    arm = PCCArm.from_spec(load_arm(name))
    ws = arm.sample_workspace(6, seed=11)
    for target in ws.tip:
        res = arm.inverse(target, seed=1)
        assert res.success and res.error < 1e-6
        np.testing.assert_allclose(arm.tip_position(res.kappa, res.phi if arm.spatial else None), target, atol=1e-6)
        assert np.all(np.abs(res.kappa) <= np.array(arm.max_curvature) * (1 + 1e-9))
        assert np.all((res.phi >= 0) & (res.phi < 2 * math.pi))


def test_inverse_kinematics_flags_unreachable_targets():
    arm = PCCArm.from_spec(load_arm("80-65-50"))
    res = arm.inverse([0.0, 0.0, arm.rest_length + 0.05], restarts=2)
    assert not res.success
    assert res.error == pytest.approx(0.05, abs=1e-6)  # the closest reachable point is the straight arm
    far_side = arm.inverse([0.6, 0.0, 0.1], restarts=2)  # beyond what the rated curvatures bend to
    assert not far_side.success and np.all(np.abs(far_side.kappa) <= np.array(arm.max_curvature) * (1 + 1e-9))


def test_workspace_sampling_is_seeded_and_bounded():
    arm = PCCArm.from_spec(load_arm("spatial-2seg"))
    a, b = arm.sample_workspace(500, seed=3), arm.sample_workspace(500, seed=3)
    np.testing.assert_array_equal(a.tip, b.tip)
    assert np.all(a.kappa <= np.array(arm.max_curvature))
    assert np.all(np.linalg.norm(a.tip, axis=1) <= arm.rest_length + 1e-12)
    assert not np.array_equal(a.tip, arm.sample_workspace(500, seed=4).tip)


# --- 003's pressure map -----------------------------------------------------------------------------------

MAP = dict(area=5e-4, radius=0.02, stiffness=2.0)


def test_equal_pressures_bend_nothing():
    theta, phi = pressures_to_configuration(1e5, 1e5, 1e5, **MAP)
    assert phi == 0.0 and theta == 0.0
    np.testing.assert_array_equal(arc_position(theta, phi), [0.0, 0.0, 0.25])
    np.testing.assert_allclose(pressures_to_position(3e4, 3e4, 3e4, **MAP), [0, 0, 0.25], atol=0)


def test_pressure_map_closed_form_properties():
    ar, k = MAP["area"] * MAP["radius"], MAP["stiffness"]
    # one actuator: phi = A r p / K, and theta = pi (atan2(0, -2 A r p1 / 2))
    theta, phi = pressures_to_configuration(1e5, 0.0, 0.0, **MAP)
    assert phi == pytest.approx(ar * 1e5 / k) and theta == pytest.approx(math.pi)
    # adding the same pressure to all three changes nothing
    t2, p2 = pressures_to_configuration(1.3e5, 0.3e5, 0.3e5, **MAP)
    assert float(t2) == pytest.approx(float(theta)) and float(p2) == pytest.approx(float(phi))
    # actuators 2 and 3 alone: atan2(-sqrt(3), 1) wraps to 300 degrees, atan2(sqrt(3), 1) is 60,
    # 120 degrees either side of actuator 1's 180; theta always in [0, 2 pi)
    t_2, _ = pressures_to_configuration(0.0, 1e5, 0.0, **MAP)
    t_3, _ = pressures_to_configuration(0.0, 0.0, 1e5, **MAP)
    assert t_2 == pytest.approx(5 * math.pi / 3) and t_3 == pytest.approx(math.pi / 3)
    rng = np.random.default_rng(0)
    t, _ = pressures_to_configuration(*rng.uniform(0, 3e5, (3, 1000)), **MAP)
    assert np.all((t >= 0) & (t < 2 * math.pi))


def test_arc_map_is_003s_formula_and_pcc():
    theta, phi, length = 2.0, 1.2, 0.25
    x = -math.cos(theta) * math.cos(phi) * length / phi + math.cos(theta) * length / phi
    y = -math.sin(theta) * math.cos(phi) * length / phi + math.sin(theta) * length / phi
    z = math.sin(phi) * length / phi
    np.testing.assert_allclose(arc_position(theta, phi, length), [x, y, z], atol=1e-15)
    np.testing.assert_allclose(arc_position(theta, phi, length), arc_transform(phi / length, length, theta)[:3, 3],
                               atol=1e-15)
    assert np.all(np.isfinite(arc_position(0.3, 1e-300)))
    np.testing.assert_allclose(arc_position(0.3, 1e-9), [0, 0, 0.25], atol=1e-9)


# --- against the simulator --------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["80-65-50", "80-50-35", "35"])
def test_pcc_tip_matches_the_unloaded_simulation(name):
    # PCC from what the mocap measures (each segment's fitted curvature and arc length) and the
    # spacers, against the sim's tip site, in the arm frame: within 2 mm + 1 % of the arm length.
    spec = load_arm(name).replace(gravity=False)
    arm = PCCArm.from_spec(spec)
    sim = ArmSim(spec)
    rng = np.random.default_rng(7)
    tolerance = 0.002 + 0.01 * spec.rest_length
    rest_errors, measured_errors = [], []
    for _ in range(3):
        for i, seg in enumerate(spec.segments):
            side = int(rng.integers(2))
            sim.set_pressure(i, side, rng.uniform(0.3, 1.0) * seg.actuator.pressure_rating)
            sim.set_pressure(i, 1 - side, 0.0)
        sim.settle()
        shape = sim.segment_shapes()
        tip = world_to_arm(spec, sim.tip_pose()[0])
        measured = np.linalg.norm(arm.tip_position(shape.curvature, lengths=shape.arc_length) - tip)
        rest = np.linalg.norm(arm.tip_position(shape.curvature) - tip)
        assert measured < tolerance
        measured_errors.append(measured)
        rest_errors.append(rest)
    # the segments shorten as they bend: with rest lengths the tip is off by much more
    assert min(rest_errors) > 3 * max(measured_errors)


# --- the command line --------------------------------------------------------------------------------------


def test_cli_fk_json_is_the_library(capsys):
    assert main(["fk", "80-65-50", "--curvature", "2", "-1.5", "3", "--points", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    arm = PCCArm.from_spec(load_arm("80-65-50"))
    t = arm.forward([2, -1.5, 3])
    np.testing.assert_allclose(out["tip_position"], t[:3, 3])
    np.testing.assert_allclose(out["tip_rotation"], t[:3, :3])
    assert len(out["points"]) == 1 + 3 * 4 + 2
    assert main(["fk", "spatial-2seg", "--curvature", "5", "3", "--phi", "90deg", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["tip_position"], PCCArm.from_spec(load_arm("spatial-2seg")).tip_position(
        [5, 3], [math.pi / 2, 0]))
    assert main(["fk", "80", "--curvature", "2", "--frame", "world"]) == 0
    assert "tip position" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["fk", "80", "--curvature", "1", "2"], "--curvature: 80 has 1 segment(s), got 2"),
    (["fk", "80", "--curvature", "1", "--phi", "0.5"], "--phi: 80 is planar"),
    (["fk", "spatial-2seg", "--curvature", "1", "-2"], "--curvature: spatial curvatures are >= 0"),
    (["fk", "spatial-2seg", "--curvature", "1", "2", "--phi", "1 psi", "0"], "--phi: unit 'psi'"),
])
def test_cli_fk_errors_are_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
