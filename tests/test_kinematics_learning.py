"""003's arm, its trajectory datasets, the LSTM kinematic maps, the search, the tracker; 002's networks."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from mjsoft.cli import main
from mjsoft.control.goals import Goal, resolve
from mjsoft.control.hardware import Hardware, MotionCapture
from mjsoft.control.registry import Setup, make_controller
from mjsoft.control.tracking import InverseTracker, TipPath
from mjsoft.datasets import build_dataset, load_task, read_npz
from mjsoft.datasets.trajectories import replay_trajectory
from mjsoft.experiments.trajectories import (
    NO_NOISE,
    TrajectoryNoise,
    TrajectoryProtocol,
    drive_from_pressures,
    muscle_directions,
    pressures_from_drive,
    run_trajectory,
    samples_from_log,
    trajectory_commands,
)
from mjsoft.learning import load_checkpoint
from mjsoft.learning.kinematics import (
    MAPS,
    Architecture,
    MapData,
    bend_vector,
    configuration_from_bend,
    open_trajectories,
    train_map,
    windows,
)
from mjsoft.learning.training import TrainingOptions
from mjsoft.logs import LogWriter
from mjsoft.mechanics.chambers import ChamberStatics
from mjsoft.mechanics.kinematics import PCCArm, world_to_arm
from mjsoft.mechanics.pressure_map import arc_position
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import rollout
from mjsoft.spec.arm import SimulationSpec, SpecError, spec_from_dict, spec_to_dict
from mjsoft.spec.reference import load_arm

ARM = load_arm("003-arm")
TINY_PROTOCOL = TrajectoryProtocol(points=(12, 16), interval=0.1, settle_time=0.2)


def tiny_task(path: Path, extra: str = "") -> Path:
    path.write_text("\n".join([
        'kind = "trajectories"', f'name = "{path.stem}"', 'arm = "003-arm"', "seed = 5",
        "[split]", "train = 3", "validation = 1", "test = 1",
        "[protocol]", "points = [12, 16]", 'interval = "100 ms"', 'settle_time = "0.2 s"',
        "[noise]", "fraction = 0.5", extra]) + "\n")
    return path


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A tiny trajectory dataset, built once."""
    root = tmp_path_factory.mktemp("traj")
    out = root / "ds"
    report = build_dataset(load_task(tiny_task(root / "tiny.toml")), out, workers=1, progress=False,
                           echo=lambda s: None)
    return out, report


# --- the arm ---------------------------------------------------------------------------------------


def test_the_backbone_is_inextensible_no_axial_slide():
    sim = ArmSim(ARM)
    names = [sim.model.joint(j).name for j in range(sim.model.njnt)]
    assert not any(n.endswith("_axial") for n in names)
    assert sum(n.endswith(("_bend_x", "_bend_y")) for n in names) == 2 * (ARM.segments[0].plates - 1)


def test_one_muscle_bends_the_arm_as_the_closed_form_statics():
    """Inextensible: strains -kappa r (pulled muscle), +kappa r / 2 (the two others); the moment balance
    r (P1 - P0) A = kappa [EI + r^2 (P1 A / e0 + P0 A / (2 e0) + 3 k / 2)]."""
    spec = ARM.replace(gravity=False)
    seg = spec.segments[0]
    act, r = seg.actuator, seg.offset
    p1, p0 = 2.5e5, 0.5e5
    a, e0, k = act.effective_area, act.zero_force_strain, act.passive_stiffness
    ei = seg.backbone.bending_stiffness
    closed = r * (p1 - p0) * a / (ei + r * r * (p1 * a / e0 + p0 * a / (2 * e0) + 1.5 * k))
    sim = ArmSim(spec)
    sim.set_pressures([p1, p0, p0])
    sim.run(3.0)
    shapes = sim.segment_shapes()
    assert shapes.curvature[0] == pytest.approx(closed, rel=5e-3)
    assert shapes.arc_length[0] == pytest.approx(seg.length, rel=2e-3)  # it does not shorten
    assert shapes.bending_plane[0] == pytest.approx(seg.actuator_angles()[0], abs=1e-6)  # towards that muscle
    statics = ChamberStatics.from_segment(seg).solve(np.array([p1, p0, p0]))
    assert statics.curvature == pytest.approx(closed, rel=1e-9) and abs(statics.centre_strain) < 1e-15


def test_the_3_bar_rating_needs_the_override_and_the_rod_must_fit():
    data = spec_to_dict(ARM)
    data["segments"][0]["actuator"].pop("allow_high_rating")
    with pytest.raises(SpecError, match=r"segments\[0\].actuator.pressure_rating: .* above 2 bar"):
        spec_from_dict(data)
    data = spec_to_dict(ARM)
    data["segments"][0]["backbone"]["diameter"] = 0.02
    with pytest.raises(SpecError, match=r"segments\[0\]\.backbone\.diameter: a 0.02 m rod does not fit"):
        spec_from_dict(data)


def test_a_spatial_tip_goal_resolves_to_the_arc_through_it():
    """A tip on 003's arc (its closed form, mjsoft.mechanics.pressure_map) resolves to that arc:
    bending angle phi = 2 atan2(r, z) (the chord bisects the arc) and direction theta = atan2(y, x)."""
    arm = PCCArm.from_spec(ARM, bounded=False)
    theta, phi = 5.6, 0.9
    target = arc_position(theta, phi, ARM.segments[0].length)
    goal = resolve(Goal(tip=tuple(target)), arm)
    assert 2 * math.atan2(math.hypot(target[0], target[1]), target[2]) == pytest.approx(phi, rel=1e-12)
    assert goal.kappa[0] * ARM.segments[0].length == pytest.approx(phi, rel=1e-6)
    assert goal.phi[0] == pytest.approx(theta, abs=1e-6)
    assert not goal.reasons and np.allclose(goal.tip, target, atol=1e-7)
    far = resolve(Goal(tip=(0.06, -0.05, 0.22)), arm)  # off the arc's surface: the nearest, said
    assert "out of reach" in far.reasons[0]


# --- trajectories ----------------------------------------------------------------------------------


def test_drives_put_the_least_pressurized_muscle_at_the_floor_and_invert():
    d = muscle_directions(ARM)
    rng = np.random.default_rng(0)
    drives = rng.uniform(-1, 1, (50, 2)) * 1.0e5
    p = pressures_from_drive(drives, d, 0.5e5, 3e5)
    assert np.allclose(p.min(axis=1), 0.5e5)
    assert np.allclose(drive_from_pressures(p, d), drives)
    # towards muscle 0, only muscle 0 above the floor
    assert np.allclose(pressures_from_drive(1e5 * d[0], d, 0.5e5, 3e5), [1.5e5, 0.5e5, 0.5e5])


def test_a_trajectory_is_seeded_and_its_log_gives_it_back(tmp_path):
    spec = ARM
    cmd = trajectory_commands(spec, TINY_PROTOCOL, 1, np.random.default_rng(3))
    assert cmd.shape == (16, 3) and cmd.min() >= 0.5e5 - 1e-6 and cmd.max() <= 3e5 + 1e-6
    assert np.array_equal(cmd, trajectory_commands(spec, TINY_PROTOCOL, 1, np.random.default_rng(3)))
    noise = TrajectoryNoise(fraction=1.0)
    writer = LogWriter(tmp_path / "t.mcap", spec=spec, mjcf="<mujoco/>", command="test")
    a = run_trajectory(spec, TINY_PROTOCOL, cmd, noise, 7, writer=writer)
    writer.close()
    b = run_trajectory(spec, TINY_PROTOCOL, cmd, noise, 7)
    assert a.equal(b) and a.noisy
    assert samples_from_log(tmp_path / "t.mcap", noise, 7).equal(a)
    # reading k is taken before command k acts: the held command is the one just set
    assert np.array_equal(a.command, cmd)
    assert np.allclose(a.time, 0.2 + 0.1 * np.arange(16))
    # noise of about 1 mm on a noisy trajectory, none on a clean one
    assert 2e-4 < np.std(a.tip - a.tip_true) < 3e-3
    clean = run_trajectory(spec, TINY_PROTOCOL, cmd, NO_NOISE, 7)
    assert np.array_equal(clean.tip, clean.tip_true) and not clean.noisy
    assert np.allclose(a.phi_true, a.curvature_true[:, 0] * a.arc_length_true[:, 0])


@pytest.mark.parametrize("edit, message", [
    ("points = [8]", r"protocol.points: whole numbers >= 10"),
    ('interval = "3 ms"', r"protocol.interval: 0.003 s is not a whole number of 003-arm's 0.002 s time steps"),
    ('min_pressure = "4 bar"', r"protocol.max_pressure: 400000 Pa is above|protocol.min_pressure"),
    ("spacing = [5, 2]", r"protocol.spacing: \[low, high\] with low <= high"),
])
def test_trajectory_task_errors_name_the_field(tmp_path, edit, message):
    text = tiny_task(tmp_path / "t.toml").read_text()
    key = edit.split(" = ")[0]
    if f"\n{key} = " in text:  # replace the tiny task's own line rather than repeat the key
        text = "\n".join(edit if line.startswith(f"{key} = ") else line for line in text.split("\n"))
    else:
        text = text.replace('interval = "100 ms"', 'interval = "100 ms"\n' + edit)
    (tmp_path / "t.toml").write_text(text)
    with pytest.raises(SpecError, match=message):
        load_task(tmp_path / "t.toml")


def test_trajectory_task_file_errors(tmp_path):
    path = tiny_task(tmp_path / "t.toml")
    path.write_text(path.read_text().replace('arm = "003-arm"', 'arm = "80-65-50"'))
    with pytest.raises(SpecError, match=r"t.toml: arm: trajectories drive one spatial segment"):
        load_task(path)
    path = tiny_task(tmp_path / "u.toml")
    path.write_text(path.read_text().replace("test = 1", "test = 1\nholdout = 2"))
    with pytest.raises(SpecError, match=r"split.holdout: unknown split"):
        load_task(path)
    path.write_text('kind = "paths"\nname = "x"\n')
    with pytest.raises(SpecError, match=r"kind: must be one of sweeps, trajectories"):
        load_task(path)


def test_a_trajectory_dataset_builds_resumes_and_replays(tiny, tmp_path):
    out, report = tiny
    m = report.manifest
    assert m["status"] == "complete" and m["unit"] == "trajectory"
    assert {k: v["trajectories"] for k, v in m["counts"].items()} == {"train": 3, "validation": 1, "test": 1}
    a = read_npz(out / "train.npz")
    assert a["tip"].shape == (3, 16, 3) and list(a["points"]) == [12, 16, 12]
    assert np.isnan(a["tip"][0, 12:]).all() and np.isfinite(a["tip"][1]).all()
    log = out / "logs" / "003-arm" / "train" / "00001.mcap"
    s = replay_trajectory(log)
    assert np.array_equal(s.tip, a["tip"][1]) and s.noisy == a["noisy"][1]
    # a second build reads every trajectory back from its log: the same bytes
    before = {p: (out / p).read_bytes() for p in ("train.npz", "validation.npz", "test.npz")}
    again = build_dataset(load_task(tiny_task(tmp_path / "tiny.toml")), out, workers=1, progress=False,
                          echo=lambda s: None)
    assert again.loaded == 5 and again.simulated == 0
    assert before == {p: (out / p).read_bytes() for p in before}
    with pytest.raises(SpecError, match="--stitch: Algorithm 1 stitches sweeps"):
        build_dataset(load_task(tiny_task(tmp_path / "tiny.toml")), out, stitch=2, progress=False)


# --- the learned maps ------------------------------------------------------------------------------


def test_windows_end_at_the_lead_and_repeat_the_first_reading():
    x = np.arange(12, dtype=float).reshape(12, 1)
    y = 100 + x
    xi, yi = windows([x], [y], lead=1, lookback=4)
    assert len(xi) == 11  # the last reading has no next one
    assert xi[0, :, 0].tolist() == [0, 0, 0, 1] and yi[0, 0] == 100
    assert xi[5, :, 0].tolist() == [3, 4, 5, 6] and yi[5, 0] == 105
    xf, yf = windows([x], [y], lead=-1, lookback=4)
    assert len(xf) == 11 and xf[0, :, 0].tolist() == [0, 0, 0, 0] and yf[0, 0] == 101
    theta, phi = np.array([0.3, 5.0]), np.array([0.2, 1.1])
    assert np.allclose(configuration_from_bend(bend_vector(theta, phi)), (theta, phi))


def test_a_tiny_map_trains_checkpoints_and_predicts_as_its_module(tiny, tmp_path):
    out, _ = tiny
    opts = TrainingOptions(epochs=2, patience=5, batch_size=16)
    model, meta = train_map(out, "inverse", Architecture(1, 8, (8,)), tmp_path / "inv", opts, progress=False)
    loaded = load_checkpoint(tmp_path / "inv")
    data = MapData.of(open_trajectories(out), MAPS["inverse"])
    assert np.allclose(loaded.predict(data.x_test), model.predict(data.x_test))
    assert loaded.predict(data.x_test[0]).shape == (3,) and loaded.lead == 1 and loaded.interval == 0.1
    assert meta["metrics"]["test"]["points"] == len(data.x_test) and (tmp_path / "inv" / "learning_curve.png").exists()
    with torch.no_grad():
        z = loaded.module(torch.as_tensor(loaded.x_norm.apply(data.x_test[:3]), dtype=torch.float32)).numpy()
    assert np.allclose(loaded.predict(data.x_test[:3]), z * loaded.y_norm.std + loaded.y_norm.mean, rtol=1e-5)
    for name in MAPS:
        d = MapData.of(open_trajectories(out), MAPS[name])
        assert d.x.shape[1:] == (10, {"configuration": 2, "tip": 3, "command": 3}[MAPS[name].inputs])


def test_the_search_is_seeded_resumable_and_within_003s_ranges(tiny, tmp_path):
    pytest.importorskip("optuna", reason="the search is an optional extra: pip install 'mjsoft[search]'")
    from mjsoft.learning.search import search_map

    out, _ = tiny
    data = MapData.of(open_trajectories(out), MAPS["forward"])
    opts = TrainingOptions(epochs=2, patience=5, batch_size=32)
    quiet = dict(options=opts, startup=2, progress=False, echo=lambda s: None)
    first = search_map(data, tmp_path / "a", trials=2, seed=3, **quiet)
    other = search_map(data, tmp_path / "b", trials=3, seed=3, **quiet)
    assert [t.architecture for t in other.trials[:2]] == [t.architecture for t in first.trials]
    more = search_map(data, tmp_path / "a", trials=3, seed=3, **quiet)  # resumed: one more trial
    assert [(t.architecture, t.learning_rate) for t in more.trials] == \
        [(t.architecture, t.learning_rate) for t in other.trials]
    for t in more.trials:
        a = t.architecture
        assert 1 <= a.lstm_layers <= 4 and 16 <= a.lstm_units <= 128 and 1 <= len(a.dense) <= 4
        assert all(8 <= u <= 128 for u in a.dense) and 1e-4 <= t.learning_rate <= 1e-2
    # a trial caught running by an interruption is run again with its parameters
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    study = optuna.load_study(study_name="forward", storage=JournalStorage(JournalFileBackend(
        str(tmp_path / "a" / "study.journal"))))
    cut = study.ask({"lstm_layers": optuna.distributions.IntDistribution(1, 4)})
    resumed = search_map(data, tmp_path / "a", trials=4, seed=3, **quiet)
    states = {t.number: t.state for t in resumed.trials}
    assert states[cut.number] == "FAIL" and sum(s == "COMPLETE" or s == "PRUNED" for s in states.values()) == 4


# --- the tracker -----------------------------------------------------------------------------------


class Recording:
    """A stand-in inverse model: records the windows it is given, answers a fixed command."""

    lookback, lead, interval, arm, kind = 10, 1, 0.1, "003-arm", "kinematics"

    def __init__(self, command=(1.0e5, 0.5e5, 0.5e5)):
        self.command, self.windows = np.array(command), []

    def predict(self, window):
        self.windows.append(np.array(window))
        return self.command


def test_the_tracker_decides_on_the_models_grid_with_the_path_one_point_ahead():
    points = np.stack([np.full(6, 0.01) * np.arange(6), np.zeros(6), np.full(6, 0.24)], axis=-1)
    model = Recording()
    tracker = InverseTracker(ARM, model, TipPath(points, 0.1, start=0.2))
    sim = ArmSim(ARM)
    rollout(sim, tracker, tracker.duration)
    # one decision before the path (the first point held), then one per point
    assert len(model.windows) == 1 + len(points)
    assert np.allclose(model.windows[0], points[0])  # k = -1: the whole window at the first point
    for k in range(len(points)):
        expected = points[np.clip(np.arange(k + 1 - 9, k + 2), 0, len(points) - 1)]
        assert np.allclose(model.windows[k + 1], expected)
    assert np.allclose(sim.data.ctrl, model.command)


def test_tip_feedback_moves_the_path_offset_towards_the_error():
    tip = (0.0, 0.0, 0.25)  # where the straight arm's tip is
    goal = (0.0, 0.0, 0.24)
    model = Recording(command=(0.5e5, 0.5e5, 0.5e5))  # keeps the arm straight: the error stays
    tracker = InverseTracker(ARM, model, goal=Goal(tip=goal), feedback="tip", gain=0.5, limit=0.004, seed=1)
    sim = ArmSim(ARM.replace(gravity=False))
    rollout(sim, tracker, 2.0)
    assert tracker.correction[2] == pytest.approx(-0.004)  # error -10 mm in z, offset bounded at the limit
    assert abs(tracker.correction[0]) < 1e-3 and model.windows[-1][:, 2] == pytest.approx(goal[2] - 0.004)
    assert np.allclose(world_to_arm(ARM, sim.tip_pose()[0]), tip, atol=1e-3)


def test_the_tip_marker_leaves_the_plate_markers_draws_alone():
    sims = [ArmSim(ARM), ArmSim(ARM)]
    plain = MotionCapture(sims[0], Hardware(), np.random.default_rng(4))
    tipped = MotionCapture(sims[1], Hardware(), np.random.default_rng(4), tip=True)
    for t in (0.0, 0.01, 0.05, 0.1):
        a, b = plain.observe(t), tipped.observe(t)
        assert (a is None and b is None) or np.array_equal(a[1], b[1])
    assert plain.tip is None and np.allclose(tipped.tip, (0, 0, 0.25), atol=1e-3)


def test_the_learned_controller_is_registered_and_names_its_missing_model():
    with pytest.raises(SpecError, match=r"controllers.lstm-inverse.model: give model=DIR"):
        make_controller("lstm-inverse", ARM, None, Setup())
    with pytest.raises(SpecError, match=r"controllers.lstm-inverse.bogus: unknown option"):
        make_controller("lstm-inverse", ARM, None, Setup(options={"model": "x", "bogus": 1}))


# --- 002 -------------------------------------------------------------------------------------------


def test_002s_data_are_two_equal_arcs_in_closed_form():
    from mjsoft.learning.pcc_networks import LINK, make_data

    d = make_data(seed=2, samples=200)
    r, phi = d.inputs[:, 0], d.inputs[:, 1]
    assert np.allclose(phi, LINK / r)
    # two links of one radius: one arc of length 2 s, x = r (1 - cos(2 s / r)), y = r sin(2 s / r)
    assert np.allclose(d.tips[:, 0], r * (1 - np.cos(2 * phi)))
    assert np.allclose(d.tips[:, 1], r * np.sin(2 * phi))
    assert np.array_equal(make_data(seed=2, samples=200).inputs, d.inputs)


def test_002s_network_trains_on_a_split_and_reports_scaled_and_si_errors(tmp_path):
    from mjsoft.learning.pcc_networks import OPTIONS, make_data, train_network

    d = make_data(seed=0, samples=300)
    opts = dataclasses.replace(OPTIONS, epochs=3, patience=3)
    a = train_network(d, 4, "60-20-20", tmp_path / "a", options=opts, progress=False)
    b = train_network(d, 4, "60-20-20", tmp_path / "b", options=opts, progress=False)
    assert a["mse"] == b["mse"] and a["test_points"] == 60 and a["train_points"] == 180
    assert a["mae_m"] > 0 and a["mse"] >= 0 and a["epochs"] == 3


def test_the_experiment_commands_explain_themselves(capsys):
    for name in ("kinematics", "pcc-networks"):
        with pytest.raises(SystemExit) as exit_:
            main(["experiment", name, "--help"])
        assert exit_.value.code == 0
        assert "--json" in capsys.readouterr().out
    assert main(["experiment", "kinematics", "--trials", "0"]) == 2
    assert "--trials: must be >= 1" in capsys.readouterr().err


def test_the_committed_trajectory_task_is_003s():
    task = load_task("003-trajectories")
    assert task.protocol.points == (40, 80) and task.noise.fraction == 0.3
    assert task.protocol.min_pressure == 0.5e5 and task.spec.segments[0].actuator.pressure_rating == 3e5
    assert task.noise.tip == 1e-3 and task.noise.angle == 1e-3 and task.noise.pressure == 100.0
    assert json.dumps(task.identity())  # JSON-able
    assert task.spec.simulation == SimulationSpec(timestep=0.002, integrator="euler")
