"""Re-simulation, export and rendering of logs, and the `mjsoft replay` command."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import mujoco
import numpy as np
import pytest
from logs_support import demo_log, record_run  # noqa: F401 - demo_log is a fixture

from mjsoft.build.generator import arm_mjcf
from mjsoft.cli import main
from mjsoft.logs import LogReader, LogWriter, Recorder
from mjsoft.logs.export import export
from mjsoft.logs.replay import check
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import PSI


def _writer(path, spec):
    return LogWriter(path, spec=spec, mjcf=arm_mjcf(spec), command="test")


# --- re-simulation -----------------------------------------------------------------------------


def test_check_reproduces_every_state_bit_for_bit(demo_log, tmp_path):
    """Re-simulated from the start and the logged controls, compared at every keyframe: the start,
    one a second (4.8 s: four) and the end; with states="every_step", at every step."""
    for method in ("rollout", "loop"):
        result = check(demo_log[0], method=method)
        assert result.largest == 0.0 and result.worst_row is None, method
        assert result.steps == 600 and result.rows == 601 and result.keyframes == 6 and result.compared == 5
        assert result.model_identical is True
    reasons = [k.reason for k in LogReader(demo_log[0]).inputs().keyframes]
    assert reasons == ["start"] + ["periodic"] * 4 + ["end"]
    every = check(record_run(tmp_path / "every.mcap", states="every_step"))
    assert every.largest == 0.0 and every.compared == 600 and every.rows == 601


def test_check_finds_an_edit_no_step_explains_at_the_next_keyframe(tmp_path):
    """A state changed by hand between two steps (the recorder sees one step's time, so it cannot
    tell): the state stream no longer follows from the controls, and the check says where."""
    spec = load_arm("80-65-50")
    sim = ArmSim(spec)
    writer = _writer(tmp_path / "edited.mcap", spec)
    recorder = Recorder(sim, writer)
    for k in range(300):
        sim.set_pressure(0, 0, 6 * PSI)
        if k == 140:  # t = 1.12 s: between the keyframes at 1 s and 2 s
            sim.data.qvel[12] += 1e-7
        sim.step()
        recorder.record()
    writer.close()
    result = check(writer.path)
    assert result.largest > 0.0 and result.model_identical is True
    assert 1.12 < result.worst_time <= 2.0 + 1e-9  # first seen at the keyframe after the edit


def test_check_across_resets_settling_and_multi_step_records(tmp_path):
    """A settled start, record() after run() of many steps, a reset that sends time back."""
    spec = load_arm("80-65-35")
    sim = ArmSim(spec)
    sim.reset(settle=True)
    writer = _writer(tmp_path / "jumps.mcap", spec)
    recorder = Recorder(sim, writer)
    for k in range(40):
        sim.set_pressure(1, k % 2, 4 * PSI * (k % 5), clip=True)  # up to 16 psi: clamped to the rating
        sim.run(0.04 * (1 + k % 3))  # 5, 10 or 15 steps between records
        recorder.record()
    sim.reset()
    recorder.record()
    for k in range(30):
        sim.set_pressure(0, 0, 6 * PSI)
        sim.step()
        recorder.record()
    writer.close()
    reader = LogReader(writer.path)
    keyframes = reader.states().keyframes
    jumps = [k for k in keyframes if k.reason not in ("periodic", "end")]
    assert [k.reason for k in jumps] == ["start", "time went back"] and keyframes[-1].reason == "end"
    assert jumps[1].row == 40 and jumps[1].time == 0.0
    assert keyframes[0].time > 0  # the settled state, not the reset one
    result = check(reader)
    assert result.largest == 0.0 and result.rows == 71 and result.compared == len(keyframes) - 2
    # Rows of 5-15 steps each: a block is closed by simulated time too, at the first row that
    # reaches 1 s past the block before (so what is not yet written spans less than 1 s).
    blocks = sorted((m.first_row, m.rows, np.array(m.steps)) for _, _, m in reader.messages(["/mujoco/state"]))
    assert len(blocks) > 2 and np.array_equal(np.concatenate([b[2] for b in blocks]), reader.inputs().steps)
    for first, rows, steps in blocks[:-1]:
        assert steps[:-1].sum() * 0.008 < 1.0 <= steps.sum() * 0.008 + 0.004


def test_check_finds_a_model_changed_after_the_log_was_started(tmp_path, capsys):
    """What the check is for: a run that the logged spec does not explain is caught."""
    spec = load_arm("80-65-50")
    sim = ArmSim(spec)
    sim.model.dof_damping[10] *= 1.5  # the run no longer matches its spec
    writer = _writer(tmp_path / "changed.mcap", spec)
    recorder = Recorder(sim, writer)
    for _ in range(200):
        sim.set_pressure(0, 0, 8 * PSI)
        sim.step()
        recorder.record()
    writer.close()
    result = check(writer.path)
    assert result.model_identical is False and result.largest > 1e-9
    assert any("differs" in note for note in result.notes)
    assert main(["replay", str(writer.path), "--check"]) == 1
    out = capsys.readouterr()
    assert "check FAILED" in out.out and "DIFFERS" in out.out


def test_applied_forces_replay_when_logged_as_controls(tmp_path):
    spec = load_arm("80")
    body = 3
    results = {}
    for name, control_spec in (("ctrl", mujoco.mjtState.mjSTATE_CTRL),
                               ("ctrl+xfrc", mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED)):
        sim = ArmSim(spec)
        writer = _writer(tmp_path / f"{name}.mcap", spec)
        recorder = Recorder(sim, writer, control_spec=int(control_spec))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for k in range(160):  # 1.28 s: past the first periodic keyframe
                sim.data.xfrc_applied[body, 0] = 0.05 * np.sin(k / 10)  # a current pushing on one plate
                sim.step()
                recorder.record()
            writer.close()
        results[name] = check(writer.path).largest, [str(w.message) for w in caught]
    assert results["ctrl+xfrc"] == (0.0, [])
    largest, said = results["ctrl"]
    assert largest > 1e-6  # forces outside the logged controls cannot be replayed...
    assert len(said) == 1 and "mjSTATE_XFRC_APPLIED" in said[0] and "control_spec" in said[0]  # ...and it says so


def test_check_is_at_least_as_fast_as_the_simulation(demo_log):
    """Re-simulation runs the same mj_step in C (mujoco.rollout), with no Python per step.

    CPU time, best of five of each, so that other work on the machine does not decide it; the
    margin only guards against a regression to per-step Python work (several times slower).
    benchmarks/bench_logs.py measures the ratio itself.
    """
    import time

    spec = load_arm("80-65-50")
    controls = LogReader(demo_log[0]).states().control
    sim_times, check_times = [], []
    for _ in range(5):
        sim = ArmSim(spec)
        start = time.process_time()
        for row in controls[1:]:
            sim.data.ctrl[:] = row
            sim.step()
        sim_times.append(time.process_time() - start)
        check_times.append(check(demo_log[0]).cpu)
    assert min(check_times) <= 1.5 * min(sim_times), (sim_times, check_times)


# --- export ------------------------------------------------------------------------------------


def test_npz_export_holds_the_chosen_window(demo_log, tmp_path):
    path, live = demo_log
    out, counts = export(LogReader(path), tmp_path / "run.npz", ["/segments", "/mujoco/state"], start=1.0, end=2.0)
    data = np.load(out)
    t = data["segments/time"]
    assert t.min() >= 1.0 - 1e-9 and t.max() <= 2.0 + 1e-9 and counts["/segments"] == len(t) == 11
    assert data["segments/curvature"].shape == (11, 3)
    steps = data["mujoco/state/time"]
    assert len(steps) == 126 and steps[0] == pytest.approx(1.0) and steps[-1] == pytest.approx(2.0)
    np.testing.assert_array_equal(data["mujoco/state/qpos"][0], live[steps[0]]["qpos"])
    assert "80-65-50" in str(data["meta/spec.toml"]) and json.loads(str(data["meta/run"]))["seed"] == "7"


def test_parquet_export_joins_topics_on_time(demo_log, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet", reason="Parquet export is the optional extra mjsoft[parquet]")
    path, _ = demo_log
    reader = LogReader(path)
    out, _ = export(reader, tmp_path / "run.parquet", ["/segments", "/base/wrench", "/mujoco/state"])
    table = pq.read_table(out).to_pydict()
    assert len(table["time"]) == 601  # frames fall on recorded steps: the union is the steps
    curvature = np.array(table["segments/curvature/0"], dtype=float)
    sampled = ~np.isnan(curvature)
    assert sampled.sum() == len(reader.arrays("/segments")["time"])
    np.testing.assert_array_equal(curvature[sampled], reader.arrays("/segments")["curvature"][:, 0])
    assert not np.isnan(np.array(table["mujoco/state/qpos/0"], dtype=float)).any()
    meta = pq.read_schema(out).metadata
    assert b"mjsoft.spec.toml" in meta


def test_export_errors_name_the_option(demo_log, tmp_path, capsys):
    assert main(["replay", str(demo_log[0]), "--export", str(tmp_path / "x.csv")]) == 2
    assert "--export" in capsys.readouterr().err
    assert main(["replay", str(demo_log[0]), "--export", str(tmp_path / "x.npz"), "--topics", "/nope"]) == 2
    assert "--topics: /nope not in the log" in capsys.readouterr().err


# --- rendering ---------------------------------------------------------------------------------


def _rendering_available() -> str | None:
    """Why rendering cannot be tested here, or None."""
    try:
        import av  # noqa: F401
    except ImportError:
        return "PyAV is not installed (pip install 'mjsoft[video]')"
    from mjsoft.errors import MissingDependency
    from mjsoft.logs.render import open_gl_context

    try:
        _, context = open_gl_context(32, 32)
        context.free()
    except MissingDependency as exc:
        return str(exc)
    return None


def test_video_of_a_log(demo_log, tmp_path):
    reason = _rendering_available()
    if reason:
        pytest.skip(f"no offscreen rendering: {reason}")
    import av

    from mjsoft.logs.render import View, render_video

    out, frames, _ = render_video(demo_log[0], tmp_path / "run.mp4", speed=4.0, fps=5, start=0.0, end=4.0,
                                  view=View(width=96, height=64))
    assert frames == 6  # 4 s of the run at x4 speed is 1 s of video at 5 fps: frames 0..5
    with av.open(str(out)) as container:
        decoded = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(decoded) == 6 and decoded[0].shape == (64, 96, 3)
    assert np.abs(decoded[-1].astype(int) - decoded[0].astype(int)).mean() > 0.5  # the arm moved


def test_video_without_pyav_says_what_to_install(demo_log, tmp_path, monkeypatch, capsys):
    import builtins

    real_import = builtins.__import__

    def no_av(name, *args, **kwargs):
        if name == "av":
            raise ImportError("No module named 'av'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_av)
    assert main(["replay", str(demo_log[0]), "--video", str(tmp_path / "x.mp4")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'mjsoft[video]'" in err


# --- the command ----------------------------------------------------------------------------


def test_info_lists_duration_channels_arm_seed_versions(demo_log, capsys):
    assert main(["replay", str(demo_log[0])]) == 0
    out = capsys.readouterr().out
    for text in ("finished log", "arm 80-65-50", "seed 7", "mujoco " + mujoco.__version__, "duration 4.800 s",
                 "601 steps recorded at 8 ms (euler)", "/mujoco/state", "mjsoft.v1.MjStateBlock",
                 "foxglove.SceneUpdate", "log format 3", "full states at keyframes (every 1 s"):
        assert text in out, text


def test_demo_log_opens_with_its_scene_and_checks_to_zero(tmp_path, capsys):
    log = tmp_path / "demo.mcap"
    assert main(["demo", "--ramp", "1.0", "--hold", "0.2", "--rows", "2", "--log", str(log)]) == 0
    capsys.readouterr()
    reader = LogReader(log)
    assert {"/scene/arm", "/tf", "/scene/actuators"} <= {c.topic for c in reader.channels()}
    assert main(["replay", str(log), "--check"]) == 0
    # 276 steps (2.2 s): compared at the keyframes of 1 s and 2 s and at the end.
    assert [k.reason for k in reader.inputs().keyframes] == ["start", "periodic", "periodic", "end"]
    assert "largest deviation from the 3 logged states: 0 (bit for bit" in capsys.readouterr().out


def test_video_without_a_gl_backend_says_what_to_install(demo_log, tmp_path):
    """glfw without a display stands for a machine with neither EGL nor OSMesa."""
    import os
    import subprocess
    import sys

    pytest.importorskip("av", reason="the GL error is only reached with PyAV installed")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MUJOCO_GL"] = "glfw"
    env["PYTHONPATH"] = str(Path(__file__).resolve().parent.parent)
    code = "import sys; from mjsoft.cli import main; sys.exit(main(sys.argv[1:]))"
    result = subprocess.run([sys.executable, "-c", code, "replay", str(demo_log[0]), "--video",
                             str(tmp_path / "x.mp4")], capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 2, result.stderr
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("mjsoft replay: error: no OpenGL backend") and "apt-get install" in last
    assert "Traceback" not in result.stderr


def test_osmesa_video_renders_or_says_what_to_install_without_a_traceback(demo_log, tmp_path):
    """MUJOCO_GL=osmesa: with libOSMesa a video, without it one line; never mujoco.osmesa's
    "Exception ignored in GLContext.__del__" traceback (its __init__ fails half-way without the library)."""
    import os
    import subprocess
    import sys

    pytest.importorskip("av", reason="the OpenGL backend is only reached with PyAV installed")
    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYTHONPATH": str(Path(__file__).resolve().parent.parent)}
    env.pop("PYOPENGL_PLATFORM", None)
    out = tmp_path / "osmesa.mp4"
    code = "import sys; from mjsoft.cli import main; sys.exit(main(sys.argv[1:]))"
    result = subprocess.run([sys.executable, "-c", code, "replay", str(demo_log[0]), "--video", str(out),
                             "--size", "32x32", "--fps", "2", "--end", "1"], capture_output=True, text=True, env=env,
                            timeout=300)
    assert "Traceback" not in result.stderr and "Exception ignored" not in result.stderr, result.stderr
    if result.returncode == 0:
        assert out.stat().st_size > 0 and "(OpenGL: osmesa)" in result.stdout
    else:
        last = result.stderr.strip().splitlines()[-1]
        assert result.returncode == 2 and "osmesa: libOSMesa was not found" in last and "libosmesa6" in last


def test_derived_channels_at_every_step(demo_log, tmp_path):
    """Recomputed from the states: commands exact at every step, and the live readings of each
    frame are those of the state stamped with it (ArmSim refreshes MuJoCo's positions after mj_step)."""
    from mjsoft.logs.derive import derive

    path, live = demo_log
    reader = LogReader(path)
    derived = derive(reader)
    times = derived["/segments"]["time"]
    assert len(times) == 601
    np.testing.assert_array_equal(derived["/actuators/command"]["pressure"], [live[t]["ctrl"] for t in times])
    logged = reader.arrays("/segments")
    wrench = reader.arrays("/base/wrench")
    for k, t in enumerate(logged["time"][1:], start=1):
        row = int(np.searchsorted(times, t))
        assert times[row] == t
        np.testing.assert_allclose(logged["curvature"][k], derived["/segments"]["curvature"][row], atol=1e-12)
        np.testing.assert_allclose(wrench["force.z"][k], derived["/base/wrench"]["force.z"][row], rtol=1e-12)
    out, counts = export(reader, tmp_path / "derived.npz", ["/segments"], derived=True)
    data = np.load(out)
    assert counts["/derived/segments"] == 601 and data["derived/segments/curvature"].shape == (601, 3)
