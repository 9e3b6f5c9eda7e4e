"""`mjsoft compare`: controllers side by side on a task file, one table, one plot, every run logged."""

import json

import numpy as np
import pytest

from mjsoft.cli import main
from mjsoft.experiments.compare import load_task
from mjsoft.logs import LogReader
from mjsoft.logs.replay import check
from mjsoft.spec.arm import SpecError
from mjsoft.spec.reference import resolve_task_path

TASK = """
name = "tiny"
arm = "80-65-50"
medium = "water"
seed = 3
controllers = ["quasistatic", "curvature-pi"]

[run]
duration = "1.2 s"
measure = "0.4 s"

[[goals]]
curvature = ["0.6 1/m", 0.4, -0.5]

[[goals]]
tip = ["80 mm", 0, "700 mm"]

[[goals]]
curvature = [0.8, 0, 0]
segments = [0]

[options.curvature-pi]
kp = 0.3
"""


@pytest.fixture
def task_file(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TASK)
    return path


def test_compare_prints_a_table_writes_json_a_plot_and_replayable_logs(tmp_path, task_file, capsys):
    out = tmp_path / "run"
    code = main(["compare", str(task_file), "--controllers", "quasistatic,quasistatic:loop=pi,curvature-pi",
                 "--log", str(out), "--json", str(tmp_path / "r.json")])
    assert code == 0
    text = capsys.readouterr().out
    for name in ("quasistatic", "quasistatic:loop=pi", "curvature-pi"):
        assert f"\n{name} " in text
    data = json.loads((tmp_path / "r.json").read_text())
    assert data == json.loads((out / "results.json").read_text())
    assert set(data["controllers"]) == {"quasistatic", "quasistatic:loop=pi", "curvature-pi"}
    assert len(data["runs"]) == 9 and data["medium"] == "water"
    one = next(r for r in data["runs"] if r["segments"] == [0])
    assert one["curvature_error"][1:] == [None, None] and one["curvature_error"][0] is not None
    tip_run = next(r for r in data["runs"] if r["goal"]["kind"] == "tip")
    assert np.allclose(tip_run["tip_goal"], [0.08, 0.0, 0.7], atol=1e-5)  # IK reached the tip goal
    assert (out / "compare.png").stat().st_size > 10_000
    logs = sorted((out / "runs").glob("*.mcap"))
    assert len(logs) == 9
    reader = LogReader(logs[0])
    topics = {c.topic for c in reader.channels()}
    assert {"/control/goal", "/control/command", "/control/sensor", "/control/target", "/control/status"} <= topics
    meta = reader.metadata()["mjsoft.controller"]
    assert json.loads(meta["name"]) in {"quasistatic", "curvature-pi"}
    assert json.loads(meta["hardware"])["capture_rate"] == 120.0
    for log in logs[:: 2]:
        assert check(log).largest == 0.0


def test_the_logged_commands_are_the_controls_and_the_mocap_channel_only_where_used(tmp_path, task_file):
    out = tmp_path / "run"
    assert main(["compare", str(task_file), "--log", str(out)]) == 0
    for log in (out / "runs").glob("goal00-*.mcap"):
        reader = LogReader(log)
        commands = np.array([m.pressure for _, _, m in reader.messages(["/control/command"])])
        states = reader.states()
        # One decision per 8 ms step; a state row's controls are those that produced it (the step before).
        assert np.array_equal(commands[:-1], states.control[1:, :commands.shape[1]])
        mocap = list(reader.messages(["/control/mocap"]))
        assert bool(mocap) == ("curvature-pi" in log.name)


def test_the_shipped_task_loads():
    task = load_task(resolve_task_path("compare-curvature"))
    assert task.arm == "80-65-50" and task.medium == "air"
    assert len(task.goals) == 8 and all(len(g.curvature) == 3 for g in task.goals)
    assert task.options["curvature-pi"] == {"kp": 0.2, "ki": 0.8}


@pytest.mark.parametrize("old,new,message", [
    ('seed = 3', 'seed = 3\ncolour = "red"', "colour: unknown field"),
    ('curvature = ["0.6 1/m", 0.4, -0.5]', 'curvature = [0.6, 0.4]', "goals[0].curvature: expected a list of 3"),
    ('duration = "1.2 s"', 'duration = "1.2 psi"', "run.duration: unit 'psi' is not a time unit"),
    ('measure = "0.4 s"', 'measure = "4 s"', "run.measure: 4 s is longer than run.duration"),
])
def test_bad_task_files_fail_with_one_line_naming_the_field(tmp_path, capsys, old, new, message):
    path = tmp_path / "bad.toml"
    assert old in TASK
    path.write_text(TASK.replace(old, new))
    assert main(["compare", str(path), "--no-log"]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    with pytest.raises(SpecError):
        load_task(path)


@pytest.mark.parametrize("controllers,message", [
    ("nope", "controller 'nope': unknown"),
    ("quasistatic:loop", "not KEY=VALUE"),
    ("curvature-pi:kq=1", "controllers.curvature-pi.kq: unknown"),
    ("quasistatic-load", "model=NAME"),
    ("quasistatic,quasistatic", "names one controller twice"),
])
def test_bad_controllers_fail_before_any_run(tmp_path, task_file, capsys, controllers, message):
    assert main(["compare", str(task_file), "--controllers", controllers, "--log", str(tmp_path / "run")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run" / "runs").exists()
