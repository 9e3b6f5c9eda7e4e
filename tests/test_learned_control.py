"""The learned models inside the controllers (mjsoft.experiments.learned), reachable states, and
001's Experiments 2 and 3 (mjsoft experiment curvature | end-effector) on tiny models and budgets.

The models are trained here on the smoke dataset (three base-segment sweeps per configuration,
20 samples): enough to exercise every path, never read from outside the test's folders.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mjsoft.control import Goal, LoadCalibration, Readings, Setup, make_controller
from mjsoft.control.registry import LOAD_MODELS
from mjsoft.datasets import build_dataset, load_task
from mjsoft.errors import UsageError
from mjsoft.experiments import learned
from mjsoft.experiments.compare import RunSettings
from mjsoft.learning import load_checkpoint, train_classifier, train_load_model
from mjsoft.learning.classifier import classifier_options
from mjsoft.learning.training import TrainingOptions
from mjsoft.logs.replay import check
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import command_bounds, rollout
from mjsoft.spec.arm import MediumSpec, SpecError
from mjsoft.spec.reference import load_arm

ROOT = Path(__file__).resolve().parent.parent
SHORT = RunSettings(duration=1.0, measure=0.5)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """(models folder, LSTM folder): every kind of load model of the 80 mm segment, and an LSTM."""
    root = tmp_path_factory.mktemp("learned")
    smoke = root / "smoke"
    build_dataset(load_task(ROOT / "tasks" / "smoke.toml"), smoke, progress=False, echo=lambda s: None)
    models = root / "models"
    for kind in ("network", "curve-fit", "surface-fit"):
        train_load_model(smoke, 0.08, kind, models / f"{kind}-80mm",
                         TrainingOptions(epochs=3, batch_size=16, seed=1), progress=False)
    lstm = root / "lstm"
    train_classifier(smoke, "lstm", lstm, classifier_options("lstm", epochs=2, batch_size=8), stitched=2,
                     progress=False)
    return models, lstm


def air(name: str):
    return load_arm(name).replace(medium=MediumSpec.named("air"))


def truth(kind: str, models: Path, **more) -> dict:
    return {"model": kind, "model.dir": str(models), "model.calibration": "truth", **more}


# --- the wiring -----------------------------------------------------------------------------------


def test_the_learned_load_models_are_registered():
    assert {"network", "curve-fit", "surface-fit"} <= set(LOAD_MODELS)


@pytest.mark.parametrize("kind", ["network", "curve-fit", "surface-fit"])
def test_ground_truth_controller_commands_the_models_u(trained, kind):
    models, _ = trained
    spec = air("80-65-35")
    goal = Goal(curvature=(0.9, -0.6, 0.4))
    c = make_controller("quasistatic-load", spec, goal, Setup(options=truth(kind, models)))
    # The 80 mm base has a model and its state is the arm's own configuration; 65 and 35 mm have none.
    assert c.calibration.states == ("80-65-35", None, None) and c.calibration.source == "ground truth"
    c.reset(ArmSim(spec))
    model = load_checkpoint(models / f"{kind}-80mm")
    assert c.feedforward[0] == pytest.approx(float(model.pressure("80-65-35", np.array([0.9]))[0]))
    for i, k in ((1, -0.6), (2, 0.4)):  # P_qs alone, signed to the side it bends
        assert c.feedforward[i] == pytest.approx(np.sign(k) * QuasistaticModel.from_segment(spec.segments[i]).p_qs(
            abs(k)), rel=1e-3)
    assert c.describe()["calibration"]["states"] == ["80-65-35", None, None]


def test_a_state_the_model_lacks_leaves_p_qs(trained):
    models, _ = trained
    spec = air("80-65-50")
    c = make_controller("quasistatic-load", spec, Goal(curvature=(0.5, 0, 0)),
                        Setup(options=truth("curve-fit", models, **{"model.state": "80-99-35"})))
    assert c.calibration.states == (None, None, None)
    plain = make_controller("quasistatic", spec, Goal(curvature=(0.5, 0, 0)))
    sim = ArmSim(spec)
    c.reset(sim), plain.reset(sim)
    assert np.array_equal(c.feedforward, plain.feedforward)


def test_lstm_calibration_runs_one_logged_sweep_per_arm_and_keeps_its_answer(trained, tmp_path):
    models, lstm = trained
    spec = air("80-50-35")
    cache: dict = {}
    options = {"model": "network", "model.dir": str(models), "model.classifier": str(lstm),
               "model.log": str(tmp_path / "cal"), "model.seed": 4}
    first = make_controller("quasistatic-load", spec, Goal(curvature=(0.5, 0.5, 0)), Setup(options=options,
                                                                                          cache=cache))
    again = make_controller("quasistatic-load", spec, Goal(curvature=(1.0, 0, 0)), Setup(options=options,
                                                                                        cache=cache))
    assert again.calibration is first.calibration  # one calibration per arm
    detail = first.calibration.detail
    classes = ("80-65-50", "80-65-35", "80-50-35")
    assert detail["predicted"] in classes and sum(detail["probabilities"].values()) == pytest.approx(1.0)
    # s_hat is every modelled segment's state, whatever it is (kept even when wrong)
    assert first.calibration.states == (detail["predicted"], None, None)
    logs = sorted((tmp_path / "cal").glob("*.mcap"))
    assert len(logs) == 1 and check(logs[0]).largest == 0.0
    # the same seed gives the same sweep and answer
    fresh = learned.calibration_sweep(load_checkpoint(lstm), spec, seed=4)
    assert fresh["probabilities"] == detail["probabilities"]


@pytest.mark.parametrize("options, match", [
    ({"model": "network"}, "model.dir"),
    ({"model": "network", "model.dir": "/nonexistent/models"}, "not a folder"),
    ({"model": "network", "model.dir": "MODELS", "model.calibration": "guess"}, "model.calibration"),
    ({"model": "network", "model.dir": "MODELS"}, "model.classifier"),
    ({"model": "network", "model.dir": "MODELS", "model.classifier": "MODELS/network-80mm"}, "not a classifier"),
    ({"model": "network", "model.dir": "MODELS", "model.colour": "red"}, "unknown option"),
    ({"model": "network", "model.dir": "EMPTY", "model.calibration": "truth"}, "no network load model"),
])
def test_bad_options_fail_in_one_line_naming_the_option(trained, tmp_path, options, match):
    models, _ = trained
    (tmp_path / "empty").mkdir()
    options = {k: v.replace("MODELS", str(models)).replace("EMPTY", str(tmp_path / "empty")) if isinstance(v, str)
               else v for k, v in options.items()}
    with pytest.raises(SpecError, match=match) as info:
        make_controller("quasistatic-load", air("80-65-50"), Goal(curvature=(0.5, 0, 0)), Setup(options=options))
    assert "\n" not in str(info.value)


# --- safety of the learned controllers ------------------------------------------------------------

hostile = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([np.nan, np.inf, -1e308, 1e6]))


@pytest.fixture(scope="module")
def learned_controllers(trained):
    models, _ = trained
    spec = air("80-65-50")
    sim = ArmSim(spec)
    out = []
    for kind in ("network", "curve-fit", "surface-fit"):
        c = make_controller("quasistatic-load", spec, None, Setup(options=truth(kind, models)))
        c.reset(sim)
        out.append(c)
    # a missing calibration: P_qs alone, said
    none = make_controller("quasistatic-load", spec, None, Setup(options=truth("network", models)))
    none.calibration = None
    none.reset(sim)
    out.append(none)
    return spec, sim, out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(goal=st.lists(hostile, min_size=3, max_size=3), pressure=st.lists(hostile, min_size=6, max_size=6),
       time=hostile)
def test_learned_controllers_stay_within_the_ratings(learned_controllers, goal, pressure, time):
    spec, sim, controllers = learned_controllers
    top = command_bounds(sim).high
    readings = Readings(time=time, pressure=np.array(pressure), held=np.array(pressure))
    for c in controllers:
        c.set_goal(Goal(curvature=tuple(goal)))
        for observation in (readings, None, "junk"):
            u = c.act(time, observation)
            assert u.shape == top.shape and np.all(np.isfinite(u)) and np.all((u >= 0) & (u <= top))


def test_missing_calibration_is_said_and_gives_p_qs(learned_controllers):
    spec, sim, controllers = learned_controllers
    c = controllers[-1]
    c.set_goal(Goal(curvature=(0.8, 0.5, 0.2)))
    c.act(0.0, c.observe(sim))
    assert any(r.startswith("calibration: none") for r in c.status)
    plain = make_controller("quasistatic", spec, Goal(curvature=(0.8, 0.5, 0.2)))
    plain.reset(sim)
    assert np.array_equal(c.feedforward, plain.feedforward)


def test_a_learned_controller_runs_through_rollout(trained):
    models, _ = trained
    spec = air("80-65-50")
    c = make_controller("quasistatic-load", spec, Goal(curvature=(9.0, -9.0, 0.3)),
                        Setup(options=truth("network", models)))
    rollout(ArmSim(spec), c, 1.0)  # raises PolicyError on any command outside [0, rating]
    assert any(r.startswith("goal: segment 0 curvature") for r in c.status)  # clipped to reach, said
    assert isinstance(c.calibration, LoadCalibration)


# --- reachable states ----------------------------------------------------------------------------


def test_settled_states_are_seeded_and_are_the_closed_form_on_a_lone_segment():
    from mjsoft.experiments.states import settled_states

    spec = load_arm("80")  # in water: buoyancy carries nearly all of its weight
    states = settled_states(spec, 4, seed=3, duration=6.0, measure=1.0)
    again = settled_states(spec, 4, seed=3, duration=6.0, measure=1.0)
    assert all(np.array_equal(a.kappa, b.kappa) and np.array_equal(a.tip, b.tip) for a, b in zip(states, again))
    qs = QuasistaticModel.from_segment(spec.segments[0])
    for s in states:
        pressed = np.flatnonzero(s.command)
        assert len(pressed) == 1 and s.command[pressed[0]] <= 0.9 * spec.segments[0].actuator.pressure_rating
        expected = qs.curvature(float(s.command[pressed[0]])).curvature
        sign = 1.0 if pressed[0] == 0 else -1.0
        # the simulated segment against the closed form: within 2 % of its reach (its own small weight)
        assert s.kappa[0] == pytest.approx(sign * abs(expected), abs=0.02 * qs.max_curvature)


# --- seeds ------------------------------------------------------------------------------------------


def test_training_seeds_are_refused():
    from mjsoft.experiments.seeds import check_seed, training_seeds

    seeds = training_seeds()
    assert {2021, 2022} <= set(seeds)
    with pytest.raises(UsageError, match="seed of the training data"):
        check_seed(2022)
    check_seed(13)


def test_experiment_arms_are_not_dataset_arms():
    from mjsoft.datasets.jobs import SweepJob, varied_spec
    from mjsoft.experiments.curvature import experiment_arm
    from mjsoft.spec.arm import spec_hash

    task = load_task(ROOT / "tasks" / "experiment2.toml")
    conf = task.configurations[0]
    dataset = {spec_hash(varied_spec(SweepJob(0, conf.name, conf.spec, (0,), conf.sweep_key((0,)), split, i, seed,
                                              task.protocol, task.variation, task.noise, 5.0))[0])
               for split in ("train", "validation") for i in range(3) for seed in (13, task.seed)}
    mine = spec_hash(experiment_arm(conf.name, task.configurations[0].spec.medium.kind, 13, "experiment-curvature",
                                    0))
    assert mine not in dataset
    assert mine == spec_hash(experiment_arm(conf.name, conf.spec.medium.kind, 13, "experiment-curvature", 0))


# --- the experiments --------------------------------------------------------------------------------


def test_experiment_curvature_on_a_tiny_budget(trained, tmp_path, capsys):
    from mjsoft.cli import main

    models, _ = trained
    out = tmp_path / "exp2"
    assert main(["experiment", "curvature", "--models", str(models), "--curvatures", "1", "--duration", "1",
                 "--measure", "0.5", "--out", str(out), "--json", str(tmp_path / "v.json"), "--no-progress"]) == 0
    result = json.loads((tmp_path / "v.json").read_text())
    assert set(result["widths"]) == {"80 mm", "65 mm", "50 mm"} and set(result["paper"]) == set(result["widths"])
    for row in result["widths"].values():
        for method in ("curvature_feedback", "curve_fit", "surface_fit", "network"):
            assert set(row[method]) == {"mean", "std", "max"} and np.isfinite(row[method]["mean"])
    assert len(result["cases"]) == 6 and result["widths"]["80 mm"]["load_cases"][0] == "80-65-50 segment 0"
    assert "Deep Network Control (proposed), 001" in capsys.readouterr().out
    logs = sorted((out / "runs").rglob("*.mcap"))
    assert len(logs) == 6 * 4 and check(logs[0]).largest == 0.0
    # a rerun reads the load cases back instead of running them again
    stamp = {p: p.stat().st_mtime_ns for p in logs}
    assert main(["experiment", "curvature", "--models", str(models), "--curvatures", "1", "--duration", "1",
                 "--measure", "0.5", "--out", str(out), "--no-progress"]) == 0
    assert {p: p.stat().st_mtime_ns for p in logs} == stamp
    assert json.loads((out / "results.json").read_text())["widths"] == result["widths"]
    assert main(["experiment", "curvature", "--models", str(models), "--seed", "2021", "--out",
                 str(tmp_path / "x")]) == 2


def test_experiment_curvature_controls_only_the_segment(trained, tmp_path):
    from mjsoft.experiments.curvature import run_curvature_experiment

    models, _ = trained
    result = run_curvature_experiment(models, out=tmp_path / "e", curvatures=2, cases=[("80-65-50", 0)],
                                      run=RunSettings(duration=6.0, measure=1.0), echo=lambda s: None)
    case = result["cases"][0]
    assert 0 < case["goals"][0] < case["goals"][1] < case["reach"] < case["quasistatic_reach"]
    # the loaded base reaches less than its unloaded bound; the goals are the middles of two halves
    assert case["goals"] == pytest.approx([case["reach"] / 4, 3 * case["reach"] / 4])
    from mjsoft.logs import LogReader

    sim = ArmSim(air("80-65-50"))
    others = [sim.actuator_index(i, k) for i in (1, 2) for k in (0, 1)]
    for path in sorted((tmp_path / "e" / "runs").rglob("*.mcap")):
        ctrl = LogReader(path).arrays("/mujoco/state")["ctrl"]
        assert np.all(ctrl[:, others] == 0) and ctrl[:, sim.actuator_index(0, 0)].max() > 0, path.name


def test_experiment_end_effector_on_a_tiny_budget(trained, tmp_path, capsys):
    from mjsoft.cli import main

    models, lstm = trained
    out = tmp_path / "exp3"
    assert main(["experiment", "end-effector", "--models", str(models), "--classifier", str(lstm), "--states", "1",
                 "--duration", "1", "--measure", "0.5", "--out", str(out), "--json", str(tmp_path / "vi.json"),
                 "--no-progress"]) == 0
    result = json.loads((tmp_path / "vi.json").read_text())
    assert set(result["configurations"]) == {"80-65-50", "80-65-35", "80-50-35"} == set(result["paper"])
    for c in result["configurations"].values():
        assert c["predicted_load_state"] in ("80-65-50", "80-65-35", "80-50-35")
        for method in ("curvature_feedback", "quasistatic", "quasistatic_load"):
            assert {"mean_cm", "std_cm", "max_cm"} <= set(c[method])
            assert {"mean_cm", "std_cm", "max_cm"} == set(c[method]["arc_length"])
        assert c["paired"]["quasistatic_minus_quasistatic_load"]["states"] == 1
        assert Path(c["figure"]).stat().st_size > 0
    assert "Quasistatic Plus Load Model Control, 001" in capsys.readouterr().out
    assert len(sorted((out / "calibration").glob("*.mcap"))) == 3
    logs = sorted((out / "runs").rglob("*.mcap"))
    assert len(logs) == 3 * 3 and check(logs[-1]).largest == 0.0
    assert main(["experiment", "end-effector", "--models", str(models), "--classifier", str(tmp_path), "--out",
                 str(tmp_path / "y")]) == 2
