"""Controllers: checked against the closed-form quasistatic model and the simulator's physics.

The load model here is written from a closed form: the "load" is extra passive stiffness of the
actuators (a segment 30 % stiffer than its spec), for which the pressure a goal needs is exactly
the quasistatic model of the stiffer segment. With gravity off that model matches the simulated
segment to the simulator's discretization (docs/kinematics.md: 0.37 % for 80 mm), so every
reached curvature below has a closed-form expectation.
"""

import dataclasses
import json

import numpy as np
import pytest
from conftest import in_medium, reference

from mjsoft.control import (
    CurvatureFeedback,
    Goal,
    Hardware,
    LoadCalibration,
    Quasistatic,
    QuasistaticLoad,
    Readings,
)
from mjsoft.control.goals import resolve
from mjsoft.control.hardware import MotionCapture
from mjsoft.control.registry import (
    CONTROLLERS,
    LOAD_MODELS,
    Setup,
    make_controller,
    parse_controllers,
    register_load_model,
)
from mjsoft.control.valves import OnOffParams
from mjsoft.experiments.sweeps import NO_NOISE
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import rollout
from mjsoft.spec.arm import SpecError

QUIET = Hardware(noise=NO_NOISE)
STIFFER = 1.3


def stiffer(seg, factor):
    act = dataclasses.replace(seg.actuator, passive_stiffness=seg.actuator.passive_stiffness * factor)
    return dataclasses.replace(seg, actuator=act)


class StiffnessLoad:
    """u for a segment whose actuators are `state` times stiffer than `seg`'s: its quasistatic model."""

    def __init__(self, seg):
        self.seg = seg
        self.calls = 0

    def pressure(self, load_state, kappa):
        self.calls += 1
        return QuasistaticModel.from_segment(stiffer(self.seg, load_state)).p_qs(kappa)


@pytest.fixture(scope="module")
def segment():
    """One 80 mm segment in air without gravity: the nominal spec and the stiffer arm it controls."""
    spec = in_medium(reference("80"), "air").replace(gravity=False)
    return spec, spec.replace(segments=(stiffer(spec.segments[0], STIFFER),))


def reached(spec, controller, duration=5.0):
    sim = ArmSim(spec)
    rollout(sim, controller, duration)
    return sim


def test_quasistatic_alone_reaches_the_goal_on_an_unloaded_segment(segment):
    spec, _ = segment
    sim = reached(spec, Quasistatic(spec, Goal(curvature=(1.5,)), hardware=QUIET, loop="pi"))
    assert sim.curvatures()[0] == pytest.approx(1.5, rel=0.005)  # the simulator's discretization
    assert sim.pressures()[0] == pytest.approx(QuasistaticModel.from_segment(spec.segments[0]).p_qs(1.5), rel=1e-4)


def test_the_tabulated_quasistatic_pressure_is_the_models():
    spec = reference("80-65-50")
    ctl = Quasistatic(spec)
    rng = np.random.default_rng(0)
    for _ in range(20):
        kappa = rng.uniform(-1, 1, 3) * ctl.reach
        exact = [float(m.p_qs(k)) for m, k in zip(ctl.quasistatic, kappa)]
        assert np.allclose(ctl.quasistatic_pressure(kappa), exact, rtol=0, atol=0.35)


def test_on_off_valves_settle_within_their_dead_band(segment):
    spec, _ = segment
    band = OnOffParams().dead_band
    target = float(QuasistaticModel.from_segment(spec.segments[0]).p_qs(-1.0))
    sim = reached(spec, Quasistatic(spec, Goal(curvature=(-1.0,)), hardware=QUIET))
    p = sim.pressures()
    assert abs(p[1] - target) <= band  # actuator 1 bends towards negative curvature
    assert p[0] == pytest.approx(0.0, abs=1e-6)  # the other one vented


def test_load_model_in_the_right_state_reaches_the_goal_and_quasistatic_alone_falls_short(segment):
    spec, loaded = segment
    qs_loaded = QuasistaticModel.from_segment(loaded.segments[0])
    qs = QuasistaticModel.from_segment(spec.segments[0])
    goal = Goal(curvature=(1.5,))
    model = StiffnessLoad(spec.segments[0])
    right = QuasistaticLoad(spec, goal, load_models=[model], calibration=LoadCalibration((STIFFER,), "test"),
                            hardware=QUIET, loop="pi")
    assert reached(loaded, right).curvatures()[0] == pytest.approx(1.5, rel=0.005)
    # Quasistatic alone: the stiffer segment settles where the nominal P_qs takes it (less bent).
    alone = reached(loaded, Quasistatic(spec, goal, hardware=QUIET, loop="pi")).curvatures()[0]
    assert alone == pytest.approx(float(qs_loaded.curvature(qs.p_qs(1.5)).curvature), rel=0.005)
    assert alone < 1.5 - 0.2


def test_a_wrong_load_state_is_kept_and_its_error_is_the_closed_forms(segment):
    spec, loaded = segment
    model = StiffnessLoad(spec.segments[0])
    wrong = QuasistaticLoad(spec, Goal(curvature=(1.5,)), load_models=[model],
                            calibration=LoadCalibration((1.1,), "test: misclassified"), hardware=QUIET, loop="pi")
    sim = reached(loaded, wrong)
    expected = QuasistaticModel.from_segment(loaded.segments[0]).curvature(model.pressure(1.1, 1.5)).curvature
    assert sim.curvatures()[0] == pytest.approx(float(expected), rel=0.005)
    assert wrong.status == ()  # a wrong state is not a fault the controller can see
    calls = model.calls
    wrong.act(sim.time, wrong.observe(sim))
    assert model.calls == calls  # the load model is asked at the goal, not at every decision


def test_missing_calibration_gives_quasistatic_alone_and_says_so(segment):
    spec, loaded = segment
    goal = Goal(curvature=(1.5,))
    none = QuasistaticLoad(spec, goal, load_models=[StiffnessLoad(spec.segments[0])], calibration=None,
                           hardware=QUIET, loop="pi")
    qs = Quasistatic(spec, goal, hardware=QUIET, loop="pi")
    a, b = reached(loaded, none, 1.0), reached(loaded, qs, 1.0)
    assert np.array_equal(a.pressures(), b.pressures())
    assert any(r.startswith("calibration: none") for r in none.status)


class BrokenLoad:
    def __init__(self, value):
        self.value = value

    def pressure(self, load_state, kappa):
        if self.value == "raise":
            raise RuntimeError("model file missing")
        return np.full(np.shape(kappa), self.value)


@pytest.mark.parametrize("value", [np.nan, np.inf, "raise"])
def test_a_failing_load_model_falls_back_to_quasistatic(segment, value):
    spec, _ = segment
    ctl = QuasistaticLoad(spec, Goal(curvature=(1.0,)), load_models=[BrokenLoad(value)],
                          calibration=LoadCalibration((1,), "test"), hardware=QUIET)
    sim = ArmSim(spec)
    ctl.reset(sim)
    u = ctl.act(0.0, ctl.observe(sim))
    p_qs = float(QuasistaticModel.from_segment(spec.segments[0]).p_qs(1.0))
    assert u[0] == pytest.approx(p_qs + QUIET.supply_margin, abs=0.35)  # the valves inflate towards P_qs
    assert any("load model of segment 0" in r for r in ctl.status)


def test_a_load_model_asking_for_more_than_the_rating_is_clipped(segment):
    spec, _ = segment
    ctl = QuasistaticLoad(spec, Goal(curvature=(1.0,)), load_models=[BrokenLoad(1e9)],
                          calibration=LoadCalibration((1,), "test"), hardware=QUIET)
    sim = ArmSim(spec)
    rollout(sim, ctl, 0.5)
    rating = spec.segments[0].actuator.pressure_rating
    assert 0 < sim.pressures()[0] <= rating


def test_curvature_feedback_brings_a_loaded_arm_to_its_goal_where_quasistatic_falls_short():
    """80-65-50 in air: the segments below load the base (001 III-B: load raises the pressure a
    curvature needs), so P_qs undershoots; feedback on motion capture does not."""
    spec = in_medium(reference("80-65-50"), "air")
    goal = Goal(curvature=(1.0, 0.8, 0.5))
    fb = reached(spec, CurvatureFeedback(spec, goal, seed=1), 12.0)
    assert np.abs(fb.curvatures() - goal.curvature).max() < 0.06
    qs = reached(spec, Quasistatic(spec, goal, seed=1), 6.0)
    assert np.all(qs.curvatures() < np.array(goal.curvature) - 0.1)


def test_a_goal_on_one_segment_leaves_the_others_unpressurized():
    """001's Experiment 2: only the controlled segment is pressurized."""
    spec = in_medium(reference("80-65-50"), "water")
    sim = reached(spec, CurvatureFeedback(spec, Goal(curvature=(1.2, 0.0, 0.0), segments=(0,)), seed=2), 6.0)
    assert abs(sim.curvatures()[0] - 1.2) < 0.05
    assert np.all(sim.pressures()[2:] == 0.0) and sim.pressures()[1] == 0.0


def test_same_seed_same_commands_other_seed_other_readings():
    spec = in_medium(reference("80-65-50"), "water")
    goal = Goal(curvature=(0.5, 0.5, 0.5))

    def commands(seed):
        sim, out = ArmSim(spec), []
        ctl = CurvatureFeedback(spec, goal, seed=seed)
        ctl.reset(sim)
        for _ in range(60):
            r = ctl.observe(sim)
            out.append(np.r_[ctl.act(sim.time, r), r.pressure])
            sim.set_pressures(out[-1][:sim.n_actuators])
            sim.step()
        return np.array(out)

    a, b, c = commands(4), commands(4), commands(5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_motion_capture_delivers_frames_after_the_latency():
    spec = reference("80")
    sim = ArmSim(spec)
    hw = Hardware(capture_rate=50.0, capture_latency=0.05)
    mocap = MotionCapture(sim, hw, np.random.default_rng(0))
    seen = []
    for _ in range(40):
        seen.append((sim.time, mocap.observe(sim.time)))
        sim.step()
    for t, frame in seen:
        if t < 0.05 - 1e-9:
            assert frame is None
        else:
            captured = frame[0]
            assert captured <= t - 0.05 + 1e-9 and captured > t - 0.05 - 1 / 50 - 0.008 - 1e-9
    # Captured at the first step at or after each instant of the 50 Hz grid.
    captures = np.array(sorted({f[0] for _, f in seen if f is not None}))
    grid = np.arange(len(captures)) / 50
    assert np.all((captures >= grid - 1e-9) & (captures < grid + 0.008 - 1e-9))


def test_tip_goals_go_through_inverse_kinematics():
    spec = reference("80-65-50")
    ctl = Quasistatic(spec)
    target = ctl.arm.tip_position(np.array([1.0, -0.5, 0.8]))
    resolved = ctl.set_goal(Goal(tip=tuple(target)))
    assert resolved.reasons == ()
    assert np.linalg.norm(ctl.arm.tip_position(resolved.kappa) - target) < 1e-6
    far = ctl.set_goal(Goal(tip=(0.0, 0.0, 2.0)))
    assert far.kappa is not None and "out of reach" in far.reasons[0]


def test_goals_beyond_reach_are_clipped_and_malformed_ones_hold():
    spec = reference("80-65-50")
    arm = Quasistatic(spec).arm
    r = resolve(Goal(curvature=(10.0, 0.0, -10.0)), arm)
    assert r.kappa[0] == pytest.approx(arm.max_curvature[0]) and r.kappa[2] == pytest.approx(-arm.max_curvature[2])
    assert len(r.reasons) == 2
    for bad in [(np.nan, 0.0, 0.0), (1.0, 2.0)]:
        assert resolve(Goal(curvature=bad), arm).kappa is None


def test_controllers_run_outside_rollout_on_observations():
    spec = reference("80-65-50")
    sim = ArmSim(spec)
    ctl = make_controller("curvature-pi", spec, Goal(curvature=(0.3, 0.0, 0.0)))
    ctl.reset(sim)
    for _ in range(10):
        u = ctl.act(sim.time, ctl.observe(sim))
        sim.set_pressures(u)
        sim.step()
    assert isinstance(ctl.observe(sim), Readings)
    assert ctl.describe()["name"] == "curvature-pi"


def test_registry_options_and_errors():
    spec = reference("80-65-50")
    assert {"curvature-pi", "curvature-onoff", "quasistatic", "quasistatic-load"} <= set(CONTROLLERS)
    assert parse_controllers("quasistatic:loop=pi:loop.kp=0.8,curvature-pi") == [
        ("quasistatic", {"loop": "pi", "loop.kp": 0.8}), ("curvature-pi", {})]
    ctl = make_controller("curvature-onoff", spec, None, Setup(options={"dead_band": "0.03 1/m", "loop": "pi"}))
    assert ctl.params.dead_band == pytest.approx(0.03) and ctl.loop_kind == "pi"
    with pytest.raises(SpecError, match="unknown"):
        make_controller("no-such", spec)
    with pytest.raises(SpecError, match="controllers.curvature-pi.kq"):
        make_controller("curvature-pi", spec, None, Setup(options={"kq": 1}))
    with pytest.raises(SpecError, match="loop"):
        make_controller("quasistatic", spec, None, Setup(options={"loop": "bang"}))
    with pytest.raises(SpecError, match="model=NAME"):
        make_controller("quasistatic-load", spec)
    with pytest.raises(SpecError, match="not KEY=VALUE"):
        parse_controllers("quasistatic:pi")


def test_quasistatic_load_from_the_registry_calibrates_once_per_arm(segment, monkeypatch):
    spec, loaded = segment
    monkeypatch.setattr("mjsoft.control.registry.LOAD_MODELS", dict(LOAD_MODELS))
    arms = []

    def calibrate(arm_spec):
        arms.append(arm_spec.name)
        return LoadCalibration((STIFFER,), "test")

    register_load_model("stiffness", "closed form (test)",
                        lambda arm_spec, options: ([StiffnessLoad(arm_spec.segments[0])], calibrate))
    setup = Setup(options={"model": "stiffness"})
    a = make_controller("quasistatic-load", spec, Goal(curvature=(1.0,)), setup)
    make_controller("quasistatic-load", spec, Goal(curvature=(0.5,)), setup)
    assert arms == [spec.name]
    assert a.calibration.states == (STIFFER,)
    assert json.dumps(a.describe(), default=str)
