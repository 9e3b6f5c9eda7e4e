"""Issue 18's experiments on tiny budgets: `experiment sensors` (Table VI on strain gauges, the
sensor-quality sweep), `experiment gauges` (001's LSTM on gauge curvature) and the lstm-gauges
calibration of the controller interface."""

import json
from pathlib import Path

import numpy as np
import pytest

from mjsoft.cli import main
from mjsoft.control import Goal
from mjsoft.control.curvature_sensing import CalibrationProtocol
from mjsoft.control.registry import Setup, make_controller, register_load_model
from mjsoft.datasets import build_dataset, load_task, read_npz
from mjsoft.experiments.compare import RunSettings
from mjsoft.experiments.sensors import TARGET, SensorsSettings, plot_sensors, run_sensors, sensors_table, threshold
from mjsoft.learning.classifier import classifier_options
from mjsoft.spec.arm import SpecError
from mjsoft.spec.reference import load_arm

TASKS = Path(__file__).resolve().parent.parent / "tasks"


def test_the_threshold_is_where_the_difference_crosses_the_target():
    assert threshold([0.0, 1.0, 2.0], [0.0, TARGET / 2, 1.5 * TARGET]) == pytest.approx(1.5)
    assert threshold([0.0, 1.0], [0.0, TARGET / 2]) == 1.0  # never crossed: the last level
    assert threshold([0.0, 1.0], [2 * TARGET, 3 * TARGET]) is None  # crossed at once


def test_experiment_sensors_on_a_tiny_budget_resumes(tmp_path):
    settings = SensorsSettings(arms=("80-65-50",), media=("air",), states=2, sweep_states=1,
                               levels={"noise": (0.0, 1e-3, 1e-2)}, run=RunSettings(duration=4.0, measure=1.0),
                               protocol=CalibrationProtocol(rest_time=0.5, ramp_time=2.0))
    out = tmp_path / "sensors"
    result = run_sensors(settings, out, workers=1)
    row, = result["table"]
    assert row["states"] == 2 and row["within_target"] == (row["difference"] <= TARGET)
    assert {e["variant"] for e in result["estimator"]} == {"reference", "ideal"}
    ideal = next(e for e in result["estimator"] if e["variant"] == "ideal")
    reference = next(e for e in result["estimator"] if e["variant"] == "reference")
    # Noise, hysteresis, drift and lag only add to the estimator's own error (the same commands).
    assert np.all(np.array(reference["rms"]) > np.array(ideal["rms"]))
    assert result["sweep"]["noise"]["levels"] == [0.0, 1e-3, 1e-2] and len(result["sweep"]["noise"]["rows"]) == 3
    # A calibration and a check sweep per gauge set (reference, ideal, noise 0 and 0.01), a log per run:
    # both controllers on the table's 2 states, the gauges at noise 0 and 0.01 on the sweep's 1.
    assert len(list((out / "calibration").glob("*.mcap"))) == 4 * 2
    assert len(list((out / "runs").rglob("*.mcap"))) == 2 * 2 + 2
    assert plot_sensors(result, out / "sensors.png").stat().st_size > 0
    assert "80-65-50" in sensors_table(result)
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*.json")}
    again = run_sensors(settings, out, workers=1)  # read back, nothing run again
    assert again["table"] == result["table"] and {p: p.stat().st_mtime_ns for p in stamps} == stamps


def test_experiment_sensors_refuses_an_unknown_arm(capsys):
    assert main(["experiment", "sensors", "--arms", "80-65-51", "--no-progress"]) == 2
    assert "80-65-51" in capsys.readouterr().err


@pytest.fixture(scope="module")
def gauges_run(tmp_path_factory):
    from mjsoft.experiments.gauge_classify import run_gauge_classification

    root = tmp_path_factory.mktemp("gauges")
    dataset = root / "smoke"
    build_dataset(load_task(TASKS / "smoke.toml"), dataset, progress=False, echo=lambda s: None)
    options = classifier_options("lstm", epochs=3, batch_size=8)
    result = run_gauge_classification(TASKS / "smoke.toml", dataset=dataset, out=root / "run", trials=2,
                                      options=options, workers=1, progress=False, echo=lambda s: None)
    return result, dataset, root / "run"


def test_experiment_gauges_trains_on_gauge_curvature(gauges_run):
    result, dataset, run = gauges_run
    source, gauges = read_npz(dataset / "train.npz"), read_npz(run / "dataset" / "train.npz")
    assert np.array_equal(gauges["kappa_mocap"], source["kappa"]) and np.array_equal(gauges["u"], source["u"])
    # The gauges read the same segment as the motion capture, not a copy of it: close, not equal.
    difference = gauges["kappa"] - source["kappa"]
    reach = np.abs(source["kappa"]).max()
    assert 0 < np.sqrt(np.mean(difference ** 2)) < 0.1 * reach
    assert result["classifier"]["parameters"] == 11373
    assert np.array(result["scores"]["lstm-gauges"]["confusion"]).sum() == 6
    assert json.loads((run / "gauges.json").read_text())["arm"] == "80-65-50"
    assert (run / "confusion.png").exists()


class ConstantLoad:
    def pressure(self, load_state, kappa):
        return np.full(np.shape(kappa), 1000.0)


def test_lstm_gauges_is_a_calibration_of_the_controller_interface(gauges_run, tmp_path):
    _, _, run = gauges_run
    register_load_model("test-constant", "a constant u (tests)",
                        lambda spec, options: ([ConstantLoad()] * spec.n_segments, None), replace=True)
    spec = load_arm("80-65-35")
    options = {"model": "test-constant", "calibration": "lstm-gauges", "calibration.run": str(run),
               "calibration.log_dir": str(tmp_path)}
    controller = make_controller("quasistatic-load", spec, Goal(curvature=(0.5, 0.0, 0.0)), Setup(options=options))
    cal = controller.calibration
    assert cal.source == "lstm on strain gauges" and cal.states[-1] is None
    assert cal.states[0] in ("80-65-50", "80-65-35", "80-50-35")
    assert sum(cal.detail["probabilities"].values()) == pytest.approx(1.0)
    assert len(list(tmp_path.glob("calibration-80-65-35-*.mcap"))) == 1
    with pytest.raises(SpecError, match="calibration.run: the folder"):
        make_controller("quasistatic-load", spec, None, Setup(options={"model": "test-constant",
                                                                       "calibration": "lstm-gauges"}))
