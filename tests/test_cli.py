"""The command line: clear one-line errors, no tracebacks, and the demo."""

import os
import subprocess
import sys

import mujoco
import pytest
from conftest import MODELS

from mjsoft.cli import main
from mjsoft.logs import LogReader

INVALID_EDITS = [
    ('width = "80 mm"', 'width = "-80 mm"', "segments[0].width: must be > 0 m, got -0.08"),
    ('width = "80 mm"', 'width = "80 psi"', "segments[0].width: unit 'psi' is not a length unit"),
    ("plates = 6", "plates = 0", "segments[0].plates: must be an integer >= 2, got 0"),
    ('layout = "planar"', 'layout = "flat"', "segments[0].layout: must be one of planar, spatial"),
    ('pressure_rating = "12 psi"', 'pressure_rating = "-12 psi"', "actuator.pressure_rating: must be > 0 Pa"),
    ('pressure_rating = "12 psi"', 'pressure_rating = "12 bar"', "actuator.pressure_rating: 1.2e+06 Pa (12 bar) is above 2 bar"),
    ('timestep = "8 ms"', 'timestep = "0 ms"', "simulation.timestep: must be > 0 s, got 0"),
    ('integrator = "euler"', 'integrator = "leapfrog"', "simulation.integrator: must be one of"),
    ("zero_force_strain = 0.30", "zero_force_strain = 3", "zero_force_strain: must be between 0 and 1"),
    ('kind = "water"', 'kind = "honey"', "medium.kind: must be one of water, air"),
    ("gravity = true", "gravity = 1", "gravity: expected true or false"),
    ("plates = 6", "plates = 6\ncolour = 'red'", "segments[0].colour: unknown field"),
    ('name = "80"', "name = ", "not valid TOML"),
]


@pytest.mark.parametrize("old,new,message", INVALID_EDITS)
@pytest.mark.parametrize("command", ["spec", "build"])
def test_invalid_spec_fields_exit_non_zero_with_one_line(tmp_path, capsys, old, new, message, command):
    text = (MODELS / "80.toml").read_text()
    assert old in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(old, new, 1))
    args = [command, str(bad)] + (["-o", str(tmp_path / "out.xml")] if command == "build" else [])
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out.xml").exists()


def test_cli_error_is_one_line_in_a_real_process(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((MODELS / "80.toml").read_text().replace('width = "80 mm"', 'width = "-80 mm"'))
    proc = subprocess.run([sys.executable, "-m", "mjsoft.cli", "build", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().endswith("segments[0].width: must be > 0 m, got -0.08")
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1


def test_build_writes_loadable_mjcf(tmp_path, capsys):
    out = tmp_path / "arm.xml"
    assert main(["build", "80-65-35", "-o", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 6


def test_unknown_reference_arm(capsys):
    assert main(["spec", "90-70-50"]) == 2
    assert "neither a spec file nor a reference arm" in capsys.readouterr().err


def test_spec_summary_and_fields(capsys):
    assert main(["spec", "80-65-50"]) == 0
    out = capsys.readouterr().out
    assert "3 segment(s)" in out and "net weight in water" in out
    assert main(["spec", "--fields"]) == 0
    assert "segments[].actuator.pressure_rating" in capsys.readouterr().out


def test_demo_prints_the_sweep_and_writes_a_log(tmp_path, capsys):
    log = tmp_path / "demo.mcap"
    assert main(["demo", "--ramp", "2", "--hold", "0.5", "--rows", "2", "--log", str(log)]) == 0
    out = capsys.readouterr().out
    assert "k0 1/m" in out and "Fz N" in out and "peak |curvature|" in out
    assert log.exists() and not log.with_name(log.name + ".partial").exists()
    reader = LogReader(log)
    run = reader.metadata()["mjsoft.run"]
    assert run["command"] == "demo" and run["arm"] == "80-65-50"
    assert b"[[segments]]" in reader.attachment("spec.toml")
    topics = {topic for topic, _, _ in reader.messages()}
    assert {"/segments", "/base/wrench", "/mujoco/state", "/actuators/command"} <= topics


def test_demo_no_log_writes_nothing(tmp_cwd, capsys):
    assert main(["demo", "--ramp", "1", "--hold", "0", "--rows", "1", "--no-log"]) == 0
    assert not (tmp_cwd / "logs").exists()


def test_demo_rejects_a_segment_the_arm_does_not_have(capsys):
    assert main(["demo", "--segment", "5", "--no-log"]) == 2
    assert "--segment: 80-65-50 has segments 0..2, got 5" in capsys.readouterr().err


@pytest.mark.parametrize("args, message", [
    (["qs", "80", "--curvature", "abc"], "mjsoft qs: error: --curvature: cannot read 'abc' as a curvature (1/m)"),
    (["qs", "80", "--pressure", "abc"], "mjsoft qs: error: --pressure: cannot read 'abc' as a pressure"),
    (["qs", "80", "--curvature", "inf"], "mjsoft qs: error: --curvature: must be a finite curvature (1/m), got 'inf'"),
    (["qs", "80", "--segment", "-1", "--pressure", "1psi"], "mjsoft qs: error: --segment: must be >= 0, got -1"),
    (["demo", "--rows", "0"], "mjsoft demo: error: --rows: must be >= 1, got 0"),
    (["demo", "--ramp", "-2"], "mjsoft demo: error: --ramp: must be > 0, got -2"),
    (["fk", "80", "--curvature", "x"], "mjsoft fk: error: --curvature: cannot read 'x' as a curvature (1/m)"),
    (["fk", "80", "--curvature", "1", "--points", "1"], "mjsoft fk: error: --points: must be >= 2, got 1"),
    (["dataset", "smoke", "--workers", "0"], "mjsoft dataset: error: --workers: must be >= 1, got 0"),
    (["dataset", "smoke", "--seed", "1.5"], "mjsoft dataset: error: --seed: expected a whole number, got '1.5'"),
    (["replay", "x.mcap", "--tolerance", "-1"], "mjsoft replay: error: --tolerance: must be >= 0, got -1"),
    (["replay", "x.mcap", "--fps", "0"], "mjsoft replay: error: --fps: must be > 0, got 0"),
    (["plot", "sweeps", "x", "--max", "0"], "mjsoft plot sweeps: error: --max: must be >= 1, got 0"),
])
def test_bad_numbers_in_flags_are_the_same_one_line_as_bad_values(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.strip() == message and err.count("\n") == 1 and "usage:" not in err


def test_output_paths_are_checked_before_anything_is_simulated(tmp_path, capsys):
    folder = tmp_path / "folder.mcap"
    folder.mkdir()
    assert main(["demo", "--log", str(folder)]) == 2
    assert f"--log: {folder}: is a folder; give a file name" in capsys.readouterr().err
    readonly = tmp_path / "readonly"
    readonly.mkdir()
    readonly.chmod(0o555)
    try:
        if not os.access(readonly, os.W_OK):  # root writes anywhere; the check is then moot
            assert main(["demo", "--log", str(readonly / "demo.mcap")]) == 2
            assert "permission denied" in capsys.readouterr().err
    finally:
        readonly.chmod(0o755)
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    assert main(["dataset", "smoke", "--out", str(a_file)]) == 2
    assert f"--out: {a_file}: is a file, not a folder" in capsys.readouterr().err
    assert main(["replay", str(MODELS / "80.toml"), "--export", str(tmp_path)]) == 2
    assert f"--export: {tmp_path}: is a folder" in capsys.readouterr().err
    assert not list(tmp_path.rglob("*.partial")) and not list(tmp_path.rglob("*.tmp"))
