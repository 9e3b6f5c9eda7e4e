"""No controller ever commands a pressure outside [0, rating], whatever its input (property tests).

Random and hostile observations (NaN, infinities, huge and negative values, wrong shapes, not
arrays at all, times that are not finite), goals beyond reach or not finite, missing or
wrong-sized calibrations and load models that return garbage: every command must be finite,
one per actuator, within [0, rating]; and a bad input must be said in the status.
"""

import numpy as np
import pytest
from conftest import reference
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mjsoft.control import CurvatureFeedback, Goal, LoadCalibration, Quasistatic, QuasistaticLoad, Readings
from mjsoft.control.curvature_sensing import CalibrationProtocol, calibrate
from mjsoft.control.gauge_feedback import GaugeCurvatureFeedback
from mjsoft.control.safety import bound, safe_command
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import command_bounds, rollout
from mjsoft.sim.strain_gauges import LIQUID_METAL

SPEC = reference("80-65-50")
NU, NSEG = 6, 3
PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

anything = st.floats(allow_nan=True, allow_infinity=True)
hostile = st.one_of(anything, st.sampled_from([np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, -1.0, 1e6]))


def vectors(n):
    """n hostile floats, or the wrong number of them, or not numbers at all."""
    return st.one_of(st.lists(hostile, min_size=n, max_size=n).map(np.array),
                     st.lists(hostile, min_size=0, max_size=n + 3).map(np.array),
                     st.sampled_from([None, "12 psi", [[1.0, 2.0]], {"a": 1}]))


observations = st.one_of(
    st.builds(Readings, time=hostile, pressure=vectors(NU), held=vectors(NU),
              curvature=st.one_of(st.none(), vectors(NSEG)), curvature_time=st.one_of(st.none(), hostile)),
    st.sampled_from([None, 0, "observation", {"pressure": [0.0] * NU}]))
curvature_goals = st.lists(hostile, min_size=NSEG, max_size=NSEG).map(lambda v: Goal(curvature=tuple(v)))


class GarbageLoad:
    def __init__(self, value):
        self.value = value

    def pressure(self, load_state, kappa):
        return self.value


@pytest.fixture(scope="module")
def sim():
    return ArmSim(SPEC)


@pytest.fixture(scope="module")
def gauges():
    """The strain-gauge controllers' calibration: a short sweep (its quality does not matter here)."""
    return calibrate(SPEC, LIQUID_METAL, protocol=CalibrationProtocol(rest_time=0.5, ramp_time=1.0))


@pytest.fixture(scope="module")
def controllers(sim, gauges):
    load = GarbageLoad(np.array([1e9]))
    built = [CurvatureFeedback(SPEC, mode="pi"), CurvatureFeedback(SPEC, mode="on-off"), Quasistatic(SPEC),
             Quasistatic(SPEC, loop="pi"),
             QuasistaticLoad(SPEC, load_models=[load, load, None], calibration=LoadCalibration((0, 1, None), "t")),
             QuasistaticLoad(SPEC, load_models=[load, None, None], calibration=None, loop="pi"),
             QuasistaticLoad(SPEC, load_models=[load, load, load], calibration=LoadCalibration((0,), "wrong size")),
             GaugeCurvatureFeedback(SPEC, calibration=gauges, mode="pi"),
             GaugeCurvatureFeedback(SPEC, calibration=gauges, mode="on-off", loop="pi")]
    for c in built:
        c.set_goal(Goal(curvature=(0.5, 0.5, 0.5)))
        c.reset(sim)
    return built


def assert_safe(u, top):
    assert isinstance(u, np.ndarray) and u.shape == top.shape
    assert np.all(np.isfinite(u)) and np.all(u >= 0.0) and np.all(u <= top)


@PROPERTY
@given(goal=curvature_goals, steps=st.lists(st.tuples(st.one_of(hostile, st.none()), observations), min_size=1,
                                           max_size=6))
def test_every_command_is_within_the_ratings(controllers, sim, goal, steps):
    top = command_bounds(sim).high
    for controller in controllers:
        controller.set_goal(goal)
        for time, observation in steps:
            assert_safe(controller.act(time, observation), top)


@PROPERTY
@given(pressure=st.lists(hostile, min_size=NU, max_size=NU), goal=curvature_goals)
def test_bad_inputs_are_said(controllers, sim, pressure, goal):
    p = np.array(pressure)
    readings = Readings(time=1.0, pressure=p, held=np.zeros(NU), curvature=np.zeros(NSEG), curvature_time=1.0)
    for controller in controllers:
        resolved = controller.set_goal(goal)
        controller.act(1.0, readings)
        if not np.all(np.isfinite(p)):
            assert any(r.startswith("observation: pressure sensors") for r in controller.status)
        if resolved.kappa is None or resolved.reasons:
            assert any(r.startswith("goal:") for r in controller.status)


@settings(max_examples=10, deadline=None)  # inverse kinematics of an unreachable tip takes its restarts
@given(tip=st.lists(st.one_of(st.floats(-2, 2), st.sampled_from([np.nan, np.inf])), min_size=3, max_size=3))
def test_tip_goals_anywhere_give_safe_commands(controllers, sim, tip):
    controller = controllers[2]
    controller.set_goal(Goal(tip=tuple(tip)))
    assert_safe(controller.act(0.0, controller.observe(sim)), command_bounds(sim).high)


@PROPERTY
@given(command=vectors(NU), held=vectors(NU), last=vectors(NU))
def test_bound_and_the_safe_command(sim, command, held, last):
    top = command_bounds(sim).high
    fallback = safe_command(top, held, last)
    assert_safe(fallback, top)
    u, reasons = bound(command, top, lambda: fallback)
    assert_safe(u, top)
    v = command if isinstance(command, np.ndarray) and command.shape == top.shape else None
    if v is not None and np.all((v >= 0) & (v <= top)):
        assert np.array_equal(u, v) and reasons == []  # a good command passes untouched
    elif v is None or not np.all((v >= -1e-6) & (v <= top + 1e-6)):  # NaN fails too
        assert reasons


def corrupt(r: Readings) -> Readings:
    """Sensors that go bad part way through a run: NaN, then infinite, then absurd readings."""
    bad = {0: None, 1: np.nan, 2: np.inf, 3: -1e9}[int(r.time / 0.5) % 4]
    if bad is None:
        return r
    return Readings(time=r.time, pressure=np.full(NU, bad), held=r.held,
                    curvature=None if r.curvature is None else np.full(NSEG, bad), curvature_time=r.curvature_time)


class FailingFeedback(CurvatureFeedback):
    def observe(self, sim):
        return corrupt(super().observe(sim))


class FailingQuasistatic(Quasistatic):
    def observe(self, sim):
        return corrupt(super().observe(sim))


class FailingGauges(GaugeCurvatureFeedback):
    def observe(self, sim):
        return corrupt(super().observe(sim))


FAILING = {"curvature-pi": lambda gauges: FailingFeedback(SPEC, Goal(curvature=(1.0, 1.0, 1.0))),
           "quasistatic-pi": lambda gauges: FailingQuasistatic(SPEC, Goal(curvature=(9.0, -9.0, 9.0)), loop="pi"),
           "gauges-pi": lambda gauges: FailingGauges(SPEC, Goal(curvature=(1.0, -1.0, 1.0)), calibration=gauges)}


@pytest.mark.parametrize("name", FAILING)
def test_a_run_with_failing_sensors_never_trips_the_rollout_bounds(name, request):
    controller = FAILING[name](request.getfixturevalue("gauges") if name.startswith("gauges") else None)
    sim = ArmSim(SPEC)
    rollout(sim, controller, 3.0)  # raises PolicyError on any command outside [0, rating]
    reasons = [r for _, status in controller.events for r in status]
    assert any(r.startswith("observation: pressure sensors") for r in reasons)
    assert controller.status == controller.events[-1][1]
