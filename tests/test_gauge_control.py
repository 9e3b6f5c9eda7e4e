"""Curvature from strain gauges (mjsoft.control.curvature_sensing) and feedback on it
(mjsoft.control.gauge_feedback): the estimator against the simulator's true curvature, the
controller against motion-capture feedback, the registry's options, the logs."""

import json

import numpy as np
import pytest
from conftest import in_medium, reference

from mjsoft.build.generator import arm_mjcf
from mjsoft.control import CurvatureFeedback, Goal, Readings
from mjsoft.control.curvature_sensing import CalibrationProtocol, calibrate, calibration_sweep
from mjsoft.control.gauge_feedback import GaugeCurvatureFeedback
from mjsoft.control.registry import Setup, make_controller
from mjsoft.experiments.compare import RunSettings, run_controlled
from mjsoft.logs import LogReader, LogWriter
from mjsoft.logs.replay import check
from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.strain_gauges import LIQUID_METAL
from mjsoft.spec.arm import SpecError

IDEAL = LIQUID_METAL.replace(noise=0.0, hysteresis=0.0, drift=0.0, lag=0.0)
NOISE_ONLY = LIQUID_METAL.replace(hysteresis=0.0, drift=0.0, lag=0.0)
PROTOCOL = CalibrationProtocol(ramp_time=6.0)


@pytest.fixture(scope="module")
def air():
    return in_medium(reference("80-65-50"), "air")


@pytest.fixture(scope="module")
def ideal(air):
    return calibrate(air, IDEAL, units_seed=3, seed=1, protocol=PROTOCOL)


def _check_error(spec, cal, seed=2):
    sweep = calibration_sweep(spec, cal.gauge, cal.units(6), seed, PROTOCOL)
    return cal.estimator.curvature(sweep.readings) - sweep.kappa_true, sweep


def test_an_ideal_sensor_gives_the_curvature_to_the_geometry(air, ideal):
    """The sensors' gain and zero errors (units seed 3) and the dR/R0 nonlinearity are calibrated
    out; what is left is the loaded segments' departure from an arc (the gauges read the mean
    curvature, the motion capture an arc through the plates) and the motion capture's noise in
    the fit."""
    error, sweep = _check_error(air, ideal)
    assert np.sqrt(np.mean(error ** 2, axis=0)).max() < 0.005
    # The sweep covers what the loaded arm reaches in air: at least the 40 % of each unloaded reach
    # that the experiments' random states span (mjsoft.experiments.states).
    reach = np.array(PCCArm.from_spec(air).max_curvature)
    assert np.all(np.abs(sweep.kappa_true).max(axis=0) > 0.4 * reach)


def test_the_estimate_of_a_noisy_sensor_is_off_by_its_noise(air, ideal):
    """White noise of sigma strain is gauge_factor sigma of dR/R0 on every gauge: the estimate's error
    is that propagated through the estimator (about sqrt(2) sigma / (2 o) on a segment at +-o, more
    where a side is compressed), in quadrature with the ideal sensor's error."""
    cal = calibrate(air, NOISE_ONLY, units_seed=3, seed=1, protocol=PROTOCOL)
    error, sweep = _check_error(air, cal)
    r, h = sweep.readings, 1e-6
    gradient = np.stack([(cal.estimator.curvature(r + h * np.eye(6)[k]) - cal.estimator.curvature(r)) / h
                         for k in range(6)])  # (gauges, samples, segments)
    propagated = np.mean(np.sum(gradient ** 2, axis=0), axis=0) * (NOISE_ONLY.gauge_factor * NOISE_ONLY.noise) ** 2
    ideal_error, _ = _check_error(air, ideal)
    expected = np.sqrt(propagated + np.mean(ideal_error ** 2, axis=0))
    assert np.allclose(np.sqrt(np.mean(error ** 2, axis=0)), expected, rtol=0.05)
    o = np.array([s.offset for s in air.segments])
    assert np.all(expected > np.sqrt(2) * NOISE_ONLY.noise / (2 * o))


def test_the_calibration_is_seeded(air):
    a = calibrate(air, LIQUID_METAL, units_seed=0, seed=5, protocol=PROTOCOL)
    b = calibrate(air, LIQUID_METAL, units_seed=0, seed=5, protocol=PROTOCOL)
    assert a.estimator.to_json() == b.estimator.to_json()
    assert type(a).from_json(json.loads(json.dumps(a.describe()))).estimator.to_json() == a.estimator.to_json()


def test_gauge_feedback_on_ideal_sensors_lands_where_motion_capture_feedback_does():
    """Without gravity every segment is an arc, whose side lengths give its curvature exactly (to the
    plate chain's theta / (2 tan(theta / 2)), calibrated out): ideal gauges then steer to the goal
    as motion capture does, and land where it does. What is left of the curvature error is the
    estimator's, fitted on a motion-capture sweep: its check RMS is 0.005-0.010 1/m (the test
    above), the motion capture's own per-frame noise 0.021 1/m, and the baseline's reached error
    here about 0.01 1/m. (Under a load a segment's curvature varies along it: the gauges read its
    mean, the turning angle over its length, and the motion capture fits an arc to its plates; the
    two differ, docs/sensors.md.)"""
    spec = reference("80-65-50").replace(gravity=False)
    ideal = calibrate(spec, IDEAL, units_seed=3, seed=1, protocol=PROTOCOL)
    goal = Goal(curvature=(0.8, -0.6, 0.5))
    settings = RunSettings(duration=10.0)
    mocap = run_controlled(spec, CurvatureFeedback(spec, goal, seed=4), settings)
    gauges = run_controlled(spec, GaugeCurvatureFeedback(spec, goal, calibration=ideal, seed=4), settings)
    assert np.abs(gauges.curvature_error).max() < 0.02
    assert np.abs(mocap.curvature_error).max() < 0.02
    assert np.linalg.norm(gauges.tip - mocap.tip) < 0.002
    assert gauges.status == ()


def test_gauge_feedback_is_seeded_and_its_log_replays(air, ideal, tmp_path):
    goal = Goal(curvature=(0.5, 0.3, -0.4))
    cal = calibrate(air, LIQUID_METAL, units_seed=1, seed=1, protocol=PROTOCOL)
    settings = RunSettings(duration=3.0, measure=1.0)
    writer = LogWriter(tmp_path / "g.mcap", spec=air, mjcf=arm_mjcf(air), command="test")
    first = run_controlled(air, GaugeCurvatureFeedback(air, goal, calibration=cal, seed=9), settings, writer=writer)
    writer.close()
    again = run_controlled(air, GaugeCurvatureFeedback(air, goal, calibration=cal, seed=9), settings)
    other = run_controlled(air, GaugeCurvatureFeedback(air, goal, calibration=cal, seed=10), settings)
    assert np.array_equal(first.kappa, again.kappa) and not np.array_equal(first.kappa, other.kappa)
    reader = LogReader(tmp_path / "g.mcap")
    topics = {c.topic for c in reader.channels() if c.count}
    assert {"/control/gauges", "/control/curvature"} <= topics and "/control/mocap" not in topics
    readings = np.array([m.reading for _, _, m in reader.messages(["/control/gauges"])])
    assert readings.shape[1] == 6 and np.all(np.isfinite(readings))
    assert json.loads(reader.metadata()["mjsoft.controller"]["curvature_sensor"]) == "strain-gauge"
    assert check(tmp_path / "g.mcap").largest == 0.0


def test_a_bad_gauge_estimate_holds_the_drive(air, ideal):
    controller = GaugeCurvatureFeedback(air, Goal(curvature=(0.5, 0.0, 0.0)), calibration=ideal)
    controller.reset(ArmSim(air))
    good = controller.observe(None)
    bad = Readings(time=good.time, pressure=good.pressure, held=good.held, curvature=np.array([np.nan, 0.0, 0.0]),
                   curvature_time=good.time)
    u = controller.act(good.time, bad)
    assert np.all(np.isfinite(u)) and "strain-gauge curvature of segments [0] not finite" in " ".join(controller.status)


def test_the_registry_builds_gauge_controllers_from_options(air):
    cache = {}
    goal = Goal(curvature=(0.3, 0.0, 0.0))
    options = {"gauge": "carbon-elastomer", "gauge.noise": 0.002, "units": 2, "calibration.ramp_time": "4 s",
               "kp": 0.3}
    a = make_controller("gauges-pi", air, goal, Setup(options=dict(options), cache=cache))
    b = make_controller("gauges-pi", air, goal, Setup(options=dict(options), cache=cache))
    assert a.calibration is b.calibration and len(cache) == 1  # calibrated once per arm
    assert a.calibration.gauge.noise == 0.002 and a.calibration.gauge.gauge_factor == 10.0
    assert a.calibration.units_seed == 2 and a.calibration.protocol.ramp_time == 4.0 and a.params.kp == 0.3
    assert make_controller("gauges-onoff", air, goal, Setup(cache=cache)).name == "gauges-onoff"


@pytest.mark.parametrize("options,message", [
    ({"gauge.nois": 0.001}, "controllers.gauges-pi.gauge.nois: unknown field"),
    ({"gauge": "copper"}, "gauge: must be one of liquid-metal, carbon-elastomer"),
    ({"units": -1}, "controllers.gauges-pi.units: the seed"),
    ({"calibration.ramp_time": "2 psi"}, "controllers.gauges-pi.calibration.ramp_time: unit 'psi'"),
    ({"kq": 1}, "controllers.gauges-pi.kq: unknown field"),
])
def test_bad_gauge_options_are_refused_naming_them(air, options, message):
    with pytest.raises(SpecError, match=message):
        make_controller("gauges-pi", air, Goal(curvature=(0.3, 0.0, 0.0)), Setup(options=options))
