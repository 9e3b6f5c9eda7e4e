"""Dataset builds: task files, determinism, backends, resume, exclusions, Algorithm 1, plots."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import default_sigint

from mjsoft.cli import main
from mjsoft.datasets import build_dataset, load_task, make_jobs, read_npz, stitch, stitch_plan, task_from_dict
from mjsoft.datasets.backends import MAX_RETRIES, LocalBackend, WorkerLost
from mjsoft.datasets.builder import DatasetError
from mjsoft.datasets.jobs import run_job, varied_spec
from mjsoft.datasets.stitching import piece_lengths
from mjsoft.experiments.sweeps import run_sweep, samples_from_log
from mjsoft.logs import LogReader
from mjsoft.spec.arm import SimulationSpec, SpecError, save_spec, spec_hash
from mjsoft.spec.reference import load_arm

ROOT = Path(__file__).resolve().parent.parent
TASKS = ROOT / "tasks"
ARRAY_FILES = ("train.npz", "validation.npz", "train_stitched.npz")


def write_task(path: Path, train=2, validation=1, ramp="2 s", samples=20, configs=("80-65-50", "80-65-35", "80-50-35"),
               extra="", stitch=0) -> Path:
    lines = [f'name = "{path.stem}"', 'medium = "air"', "seed = 3", "[split]", f"train = {train}",
             f"validation = {validation}"]
    for c in configs:
        lines += ["[[configurations]]", f'arm = "{c}"', "segments = [0]"]
    lines += ["[protocol]", 'rest_time = "0.5 s"', f'ramp_time = "{ramp}"', f"samples = {samples}",
              "[log]", 'display_rate = "5 Hz"', "[stitch]", f"train = {stitch}", extra]
    path.write_text("\n".join(lines) + "\n")
    return path


def array_bytes(out: Path) -> dict[str, bytes]:
    return {name: (out / name).read_bytes() for name in ARRAY_FILES if (out / name).exists()}


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The shipped smoke task, built once (local pool)."""
    out = tmp_path_factory.mktemp("smoke") / "ds"
    report = build_dataset(load_task(TASKS / "smoke.toml"), out, progress=False, echo=lambda s: None)
    return out, report


# --- task files -------------------------------------------------------------------------------------


def test_reference_tasks_hold_001s_counts():
    e1 = load_task(TASKS / "experiment1.toml")
    jobs = make_jobs(e1, e1.seed)
    assert len(jobs) == 2250 and e1.protocol.samples == 100
    assert {c.name for c in e1.configurations} == {"80-65-50", "80-65-35", "80-50-35"}
    assert all(c.spec.medium.kind == "air" for c in e1.configurations)
    e2 = load_task(TASKS / "experiment2.toml")
    cases = {(c.name, s) for c in e2.configurations for (s,) in c.sweeps}
    widths = sorted(c.spec.segments[s].width for c in e2.configurations for (s,) in c.sweeps)
    assert len(cases) == 6 and widths == [0.05, 0.065, 0.065, 0.08, 0.08, 0.08]
    points = {k: e2.split[k] * e2.protocol.samples for k in e2.split}
    assert points == {"train": 1000, "validation": 200}


def test_task_errors_name_the_file_and_field(tmp_path):
    bad = write_task(tmp_path / "bad.toml", extra='bogus = 1')
    with pytest.raises(SpecError, match=r"bad.toml: stitch.bogus: unknown field"):
        load_task(bad)
    with pytest.raises(SpecError, match=r"configurations\[0\].segments: 80-65-50 has segments 0..2, got 5"):
        task_from_dict({"name": "x", "split": {"train": 1}, "configurations": [{"arm": "80-65-50", "segments": [5]}]})
    with pytest.raises(SpecError, match=r"split.test: unknown split"):
        task_from_dict({"name": "x", "split": {"test": 1}, "configurations": [{"arm": "80"}]})
    with pytest.raises(SpecError, match=r"variation.stiffness: must be in \[0, 1\)"):
        task_from_dict({"name": "x", "split": {"train": 1}, "configurations": [{"arm": "80"}],
                        "variation": {"stiffness": 2.0}})
    assert main(["dataset", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2


@pytest.mark.parametrize("peak, shown", [("12 bar", "1.2e+06 Pa (174 psi)"), ("13 psi", "89631.8 Pa (13 psi)")])
def test_a_peak_above_the_rating_is_refused_naming_the_field(tmp_path, capsys, peak, shown):
    # The actuators are rated 12 psi: a peak above it would be commanded and silently saturate.
    task = write_task(tmp_path / "high.toml")
    task.write_text(task.read_text().replace("[protocol]\n", f'[protocol]\npeak = "{peak}"\n'))
    assert main(["dataset", str(task), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"mjsoft dataset: error: {task}: protocol.peak: {shown} is above the 82737.1 Pa (12 psi) "
                   f"rating of segment 0 of 80-65-50")
    assert not (tmp_path / "o").exists()


def test_a_shipped_task_is_built_by_name_from_any_folder_saying_what_it_will_write(tmp_cwd, capsys):
    assert main(["dataset", "smoke", "--out", "ds", "--limit", "1", "--no-progress"]) == 0
    manifest = json.loads((tmp_cwd / "ds" / "manifest.json").read_text())
    assert manifest["task"]["name"] == "smoke" and manifest["counts"]["train"]["sweeps"] == 3
    said = re.search(r"^6 sweeps to simulate: 6 logs, about ([\d.]+) (kB|MB)", capsys.readouterr().err, re.M)
    written = sum(p.stat().st_size for p in (tmp_cwd / "ds" / "logs").rglob("*.mcap"))
    # The probe sweeps run the task's own ramp, samples and noise, compressed as the build's logs.
    assert said and float(said.group(1)) * {"kB": 1e3, "MB": 1e6}[said.group(2)] == pytest.approx(written, rel=0.1)


# --- seeds, determinism, backends ----------------------------------------------------------------------


def test_same_seed_same_bytes_and_limit_is_a_prefix(smoke, tmp_path):
    out, report = smoke
    again = tmp_path / "again"
    build_dataset(load_task(TASKS / "smoke.toml"), again, progress=False, echo=lambda s: None, workers=1)
    assert array_bytes(again) == array_bytes(out)  # pool vs in-process, two runs
    other = tmp_path / "other"
    build_dataset(load_task(TASKS / "smoke.toml"), other, seed=2, progress=False, echo=lambda s: None)
    assert read_npz(other / "train.npz")["u"].tobytes() != read_npz(out / "train.npz")["u"].tobytes()
    # --limit 1 keeps sweep 0 of every configuration and split, bit for bit: a sweep's seed depends
    # on its own id only.
    limited = tmp_path / "limited"
    build_dataset(load_task(TASKS / "smoke.toml"), limited, limit=1, progress=False, echo=lambda s: None)
    small, full = read_npz(limited / "train.npz"), read_npz(out / "train.npz")
    rows = np.flatnonzero(full["index"] == 0)
    assert small["id"].tolist() == full["id"][rows].tolist()
    for name in ("u", "kappa", "kappa_true", "kappa_arm", "time", "spec_hash"):
        assert np.array_equal(small[name], full[name][rows])
    # ...and a build without --limit into that folder adds the rest: the same dataset as a clean build.
    build_dataset(load_task(TASKS / "smoke.toml"), limited, progress=False, echo=lambda s: None)
    assert array_bytes(limited) == array_bytes(out)


def test_ray_backend_gives_the_same_dataset(smoke, tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'mjsoft[ray]'")
    out, _ = smoke
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        report = build_dataset(load_task(TASKS / "smoke.toml"), tmp_path / "ray", backend="ray",
                               progress=False, echo=lambda s: None)
    finally:
        ray.shutdown()
    assert report.simulated == 9
    assert array_bytes(tmp_path / "ray") == array_bytes(out)
    # The logs the driver wrote for the Ray workers hold the same samples as the local ones.
    a = LogReader(out / "logs/80-65-35/s0/train/00001.mcap")
    b = LogReader(tmp_path / "ray/logs/80-65-35/s0/train/00001.mcap")
    assert [m.SerializeToString() for _, _, m in a.messages()] == [m.SerializeToString() for _, _, m in b.messages()]


# --- what a dataset holds ------------------------------------------------------------------------------


def test_manifest_arrays_and_logs_agree(smoke):
    out, report = smoke
    m = json.loads((out / "manifest.json").read_text())
    assert m["status"] == "complete" and m["seed"] == 1 and m["counts"]["train"]["sweeps"] == 6
    assert m["counts"]["validation"]["points"] == 3 * 20
    assert m["versions"]["mujoco"] and m["timings"]["wall_s"] > 0 and m["timings"]["simulated"] == 9
    assert [c["spec_hash"] for c in m["configurations"]] == [spec_hash(c.spec) for c in
                                                              load_task(TASKS / "smoke.toml").configurations]
    train = read_npz(out / "train.npz")
    assert train["u"].shape == (6, 20) and train["kappa_arm"].shape == (6, 20, 3)
    for name in ("train", "validation"):
        import hashlib
        assert m["files"][name]["sha256"] == hashlib.sha256((out / f"{name}.npz").read_bytes()).hexdigest()
    # Each row's spec hash is that of the randomized spec attached to its log.
    row = 3
    log = LogReader(out / "logs" / f"{train['id'][row]}.mcap")
    assert log.metadata()["mjsoft.run"]["spec_hash"] == train["spec_hash"][row]
    assert b"name = " in log.attachment("spec.toml")
    assert len(list(log.messages(["/mujoco/state"]))) > 1
    assert np.all(train["kappa_true"][:, -1] > 1.0)  # the base segment bent


def test_configurations_differ_by_more_than_the_noise():
    """Base-segment curves of the three arms, with Experiment 1's spread and sensor noise."""
    task = load_task(TASKS / "experiment1.toml")
    per_config = []
    for conf in task.configurations:
        jobs = [j for j in make_jobs(task, 11, limit=6) if j.configuration_name == conf.name and j.split == "train"]
        means = []
        for job in jobs:
            spec, noise_seq = varied_spec(job)
            s = run_sweep(spec, job.segments, job.protocol, job.noise, np.random.default_rng(noise_seq))
            means.append(s.curvature[:, 0].mean())  # the curve's level, at the same pressure schedule
        per_config.append(np.array(means))
    spread = np.sqrt(np.mean([m.var(ddof=1) for m in per_config]))  # sweep to sweep: spread + noise
    for a in range(3):
        for b in range(a + 1, 3):
            gap = abs(per_config[a].mean() - per_config[b].mean())
            assert gap > 1.0 * spread, (task.configurations[a].name, task.configurations[b].name, gap, spread)


# --- Algorithm 1 --------------------------------------------------------------------------------------


def test_stitched_pieces_have_algorithm1_lengths_and_boundaries():
    rng = np.random.default_rng(5)
    recorded = np.arange(7 * 100, dtype=float).reshape(7, 100)  # every value names its sweep and sample
    out, plan = stitch(recorded, 200, rng)
    assert piece_lengths(100) == [20, 30, 40]
    lengths = []
    for i in range(200):
        used = plan.source[i] >= 0
        starts, ends = plan.start[i][used], plan.end[i][used]
        assert starts[0] == 0 and ends[-1] == 100 and np.array_equal(starts[1:], ends[:-1])
        sizes = ends - starts
        assert set(sizes[:-1].tolist()) <= {20, 30, 40} and 1 <= sizes[-1] <= 40
        lengths.extend(sizes[:-1].tolist())
        for src, a, b in zip(plan.source[i][used], starts, ends):
            assert np.array_equal(out[i, a:b], recorded[src, a:b])
    assert set(lengths) == {20, 30, 40}
    assert set(plan.source[plan.source >= 0].tolist()) == set(range(7))
    # The same draws stitch any other field of the same sweeps consistently.
    again = stitch_plan(7, 100, 200, np.random.default_rng(5))
    assert np.array_equal(again.source, plan.source) and np.array_equal(again.apply(-recorded), -out)


def test_stitched_training_file_is_made_from_training_rows(smoke):
    out, _ = smoke
    train, st = read_npz(out / "train.npz"), read_npz(out / "train_stitched.npz")
    assert st["u"].shape == (9, 20)  # 3 per load case
    for i in range(9):
        for src, a, b in zip(st["source"][i], st["piece_start"][i], st["piece_end"][i]):
            if src < 0:
                break
            assert train["load_case"][src] == st["load_case"][i]
            assert np.array_equal(st["kappa"][i, a:b], train["kappa"][src, a:b])
            assert np.array_equal(st["u"][i, a:b], train["u"][src, a:b])


# --- safety ------------------------------------------------------------------------------------------


def test_unstable_sweeps_are_excluded_reported_and_not_redone(tmp_path, capsys):
    # One configuration is the plain 80 mm segment; the other is the same segment integrated with
    # RK4 at the same 8 ms step. RK4 is explicit in the joint damping, and the Kelvin-Voigt damping
    # of the light plates (c/m ~ 4,200 1/s on the axial slides) puts z = -c/m dt ~ -33 far outside
    # its stability region (|z| < 2.8): the step amplifies that mode ~5e4-fold, so every sweep of it
    # diverges within its first few steps, whatever the seed draws.
    spec = load_arm("80")
    save_spec(spec, tmp_path / "steady.toml")
    save_spec(spec.replace(name="80-wobbly", simulation=SimulationSpec(timestep=0.008, integrator="rk4")),
              tmp_path / "wobbly.toml")
    task = write_task(tmp_path / "wobbly-task.toml", train=2, validation=1, configs=("steady.toml", "wobbly.toml"))
    out = tmp_path / "ds"
    assert main(["dataset", str(task), "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    m = json.loads((out / "manifest.json").read_text())
    excluded = [e["id"] for e in m["excluded"]]
    assert len(excluded) == 3 and all("wobbly" in sweep for sweep in excluded), excluded
    for sweep in excluded:
        assert f"excluded {sweep}: MuJoCo warning mjWARN_BADQACC between t = 0.000 and 0.248 s" in printed
        assert "Nan, Inf or huge value in" in printed  # MuJoCo's own message, in the reason
        assert (out / "excluded" / f"{sweep}.mcap").exists() and not (out / "logs" / f"{sweep}.mcap").exists()
    ids = read_npz(out / "train.npz")["id"].tolist() + read_npz(out / "validation.npz")["id"].tolist()
    assert len(ids) == 6 - len(excluded) and not set(ids) & set(excluded)
    before = array_bytes(out)
    report = build_dataset(load_task(task), out, progress=False, echo=lambda s: None)
    assert report.simulated == 0 and report.loaded == 6 and [e["id"] for e in report.excluded] == excluded
    assert array_bytes(out) == before


def test_a_folder_holding_another_dataset_is_refused(smoke, tmp_path, capsys):
    out, _ = smoke
    assert main(["dataset", str(TASKS / "smoke.toml"), "--out", str(out), "--seed", "2", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "holds another dataset" in err and "seed 1" in err and "seed 2" in err and len(err.splitlines()) == 1
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "readme.txt").write_text("mine")
    with pytest.raises(DatasetError, match="not empty and not a dataset folder"):
        build_dataset(load_task(TASKS / "smoke.toml"), tmp_path / "notes", progress=False)


def _start_build(task: Path, out: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    code = "import sys; from mjsoft.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen([sys.executable, "-c", code, "dataset", str(task), "--out", str(out), "--no-progress",
                             "--workers", "2"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=default_sigint)


@pytest.mark.parametrize("how", ["SIGKILL", "SIGINT"])
def test_an_interrupted_build_resumes_to_the_same_bytes(tmp_path, how):
    # Sweeps long enough (10 s ramps) that the signal lands well before the last of the 48 is
    # done, on a loaded machine too (4 s ramps were not, twice, in full runs at a load of 14).
    task = write_task(tmp_path / "resume.toml", train=12, validation=4, ramp="10 s", samples=20, stitch=2)
    out = tmp_path / "interrupted"
    proc = _start_build(task, out)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list((out / "logs").rglob("*.mcap"))) < 6:
        time.sleep(0.005)
    if how == "SIGKILL":
        os.kill(proc.pid, signal.SIGKILL)  # the parent only: its workers must not outlive it
    else:
        os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C: the whole process group
    _, err = proc.communicate(timeout=60)
    logged = len(list((out / "logs").rglob("*.mcap")))
    assert 6 <= logged < 48, "the build was not interrupted mid-way"
    assert json.loads((out / "manifest.json").read_text())["status"] == "building"
    if how == "SIGINT":
        assert proc.returncode == 130 and b"run the same command again to resume" in err
    time.sleep(0.2)
    assert len(list((out / "logs").rglob("*.mcap"))) == logged, "a worker outlived the build"
    assert not any((out / "logs").rglob("*.partial"))
    report = build_dataset(load_task(task), out, progress=False, echo=lambda s: None)
    assert report.loaded == logged and report.simulated == 48 - logged
    clean = tmp_path / "clean"
    build_dataset(load_task(task), clean, progress=False, echo=lambda s: None)
    assert array_bytes(out) == array_bytes(clean) and len(array_bytes(out)) == 3


def test_a_killed_worker_s_sweep_is_retried_and_the_build_finishes(tmp_path):
    # SIGKILL of one pool worker from outside, mid-sweep, as the kernel's out-of-memory killer
    # does: the sweeps it held run again on a fresh worker, the build says so in one line and
    # finishes, and the retried sweep's data are those of an undisturbed run.
    task = write_task(tmp_path / "lost.toml", train=6, validation=0, ramp="25 s", samples=20,
                      configs=("80-65-50",))
    out = tmp_path / "lost"
    proc = _start_build(task, out)
    deadline, victim = time.monotonic() + 60, None
    while time.monotonic() < deadline and victim is None:
        # A running sweep's log: tmp/CONFIG__KEY__SPLIT__INDEX.PID.mcap.partial (mjsoft.datasets.jobs).
        victim = next((p for p in (out / "tmp").glob("*.mcap.partial")), None) if (out / "tmp").exists() else None
        time.sleep(0.002)
    assert victim is not None, "no sweep started"
    sweep, pid = victim.name.split(".")[0].replace("__", "/"), int(victim.name.split(".")[1])
    os.kill(pid, signal.SIGKILL)
    _, err = proc.communicate(timeout=300)
    err = err.decode()
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "BrokenProcessPool" not in err
    warnings = [line for line in err.splitlines() if line.startswith("warning: a worker died")]
    assert len(warnings) == 1 and sweep in warnings[0].split(":")[1], err  # among the sweeps that were running
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "complete" and manifest["counts"]["train"]["sweeps"] == 6
    assert manifest["excluded"] == []
    (job,) = [j for j in make_jobs(load_task(task), 3) if j.id == sweep]
    again = run_job(job, root=None)
    assert again.samples.equal(samples_from_log(out / "logs" / job.relpath))


def _kill_own_worker_on_poison(job: str) -> str:
    if job == "poison":
        os.kill(os.getpid(), signal.SIGKILL)
    return job.upper()


def test_a_job_that_always_kills_its_worker_is_given_up_after_the_retries(capsys):
    warnings = []
    results = []
    with pytest.raises(WorkerLost, match=f"poison: its worker died {MAX_RETRIES + 1} times"):
        for result in LocalBackend(2).run(_kill_own_worker_on_poison, ["a", "poison", "b", "c"], warn=warnings.append):
            results.append(result)
    assert len(warnings) == MAX_RETRIES + 1 and all(w.startswith("warning: a worker died") for w in warnings)
    assert all("poison" in w.split(":")[1] for w in warnings)
    assert f"retry {MAX_RETRIES} of at most {MAX_RETRIES}" in warnings[MAX_RETRIES - 1]
    assert warnings[-1].endswith("given up: poison")
    assert sorted(results) == ["A", "B", "C"]  # every other job ran, once, before the error


# --- plots -------------------------------------------------------------------------------------------


def test_plot_sweeps_writes_a_png(smoke, tmp_path, capsys):
    out, _ = smoke
    png = tmp_path / "sweeps.png"
    assert main(["plot", "sweeps", str(out), "-o", str(png)]) == 0
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert main(["plot", "sweeps", str(tmp_path)]) == 2  # not a dataset: one-line error
    assert "not a dataset" in capsys.readouterr().err


def test_a_sweep_log_is_enough_to_replay_it(smoke, capsys):
    from mjsoft.datasets.jobs import replay_sweep
    from mjsoft.experiments.sweeps import samples_from_log

    out, _ = smoke
    log = out / "logs/80-50-35/s0/validation/00000.mcap"
    # The state stream (the controls of every step) re-simulates from the attached spec to the
    # logged keyframes (2.5 s: those of 1 s, 2 s and the end)...
    assert main(["replay", str(log), "--check"]) == 0
    printed = capsys.readouterr().out
    assert "re-simulated 312 steps (313 recorded rows)" in printed
    assert "largest deviation from the 3 logged states: 0 (bit for bit" in printed
    assert "identical to the one that ran" in printed
    # ...and the samples, noise included, follow from the state stream and the logged seed.
    assert replay_sweep(log).equal(samples_from_log(log))
    reader = LogReader(log)
    topics = {c.topic for c in reader.channels()}
    assert {"/mujoco/state", "/mujoco/keyframe", "/segments", "/tf", "/sweep/mocap"} <= topics
    assert len(reader.arrays("/segments")["time"]) == 14  # display channels at 5 Hz over 2.5 s, and the last step


def test_all_segments_swept_together_give_one_row_per_segment(tmp_path):
    data = {"name": "together", "medium": "air", "split": {"train": 1, "validation": 1},
            "configurations": [{"arm": "80-65-50", "segments": "all"}],
            "protocol": {"rest_time": "0.5 s", "ramp_time": "2 s", "samples": 20}}
    report = build_dataset(task_from_dict(data), tmp_path / "ds", progress=False, echo=lambda s: None)
    train = read_npz(tmp_path / "ds/train.npz")
    assert train["segment"].tolist() == [0, 1, 2] and len(set(train["id"].tolist())) == 1
    assert train["width"].tolist() == [0.08, 0.065, 0.05]
    assert np.all(train["command"][:, -1] > 0) and np.all(train["kappa_true"][:, -1] > 0.5)
    assert [c["segment"] for c in report.manifest["load_cases"]] == [0, 1, 2]
    assert np.array_equal(train["kappa_arm"][0], train["kappa_arm"][2])  # one sweep, the same arm


def test_a_damaged_log_is_named_not_a_traceback(smoke, tmp_path, capsys):
    import shutil

    out, _ = smoke
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    log = copy / "logs/80-65-50/s0/train/00001.mcap"
    log.write_bytes(log.read_bytes()[:5000])
    assert main(["dataset", str(TASKS / "smoke.toml"), "--out", str(copy), "--no-progress"]) == 2
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]  # after the "resuming" note: the one-line error
    assert last.startswith("mjsoft dataset: error: ") and "80-65-50/s0/train/00001.mcap: unreadable sweep log" in last
    (tmp_path / "afile").write_text("x")
    assert main(["dataset", str(TASKS / "smoke.toml"), "--out", str(tmp_path / "afile"), "--no-progress"]) == 2
