"""Dataset benchmarks: the time to build Experiment 1, and the measurements its task file rests on.

    python benchmarks/bench_datasets.py                 # build tasks/experiment1.toml (2,250 sweeps)
    python benchmarks/bench_datasets.py --limit 50      # a quicker estimate (50 sweeps per config/split)
    python benchmarks/bench_datasets.py --breakdown     # where one sweep's time goes (CPU)
    python benchmarks/bench_datasets.py --without-recorder   # the same build without the state stream
    python benchmarks/bench_datasets.py --settling      # step responses, settling from rest, ramp lag
    python benchmarks/bench_datasets.py --separability  # can the configurations be told apart?
    python benchmarks/bench_datasets.py --stability     # Euler's stability limit of the arms
    python benchmarks/bench_datasets.py --gauge-separability RUN/dataset   # strain gauges against motion capture

Target: Experiment 1 in 60 s or less on the 2-core development machine (issue 16; issue 5 asked
for 120 s).
"""

from __future__ import annotations

import argparse
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjsoft.build.generator import arm_model_and_mjcf  # noqa: E402
from mjsoft.datasets import build_dataset, load_task, make_jobs, read_npz  # noqa: E402
from mjsoft.datasets.jobs import varied_spec  # noqa: E402
from mjsoft.experiments.sweeps import NO_NOISE, SweepProtocol, ramp_tracking_error, run_sweep, step_response  # noqa: E402
from mjsoft.logs import LogWriter  # noqa: E402
from mjsoft.sim.arm_sim import ArmSim, SimulationUnstable  # noqa: E402
from mjsoft.spec.arm import MediumSpec, SimulationSpec  # noqa: E402
from mjsoft.spec.reference import load_arm  # noqa: E402
from mjsoft.spec.variation import Variation, randomize  # noqa: E402

ARMS = ("80-65-50", "80-65-35", "80-50-35")
TARGET_S = 60.0  # issue 16: Experiment 1 in 60 s or less (issue 5 asked for 120 s)


def in_medium(name: str, medium: str):
    return load_arm(name).replace(medium=MediumSpec.named(medium))


class _NoRecorder:
    """Stands in for mjsoft.logs.Recorder in `--without-recorder`: what the build would cost
    without the state stream and display channels (a measurement only; datasets always log them)."""

    def __init__(self, *args, **kwargs):
        pass

    def record(self, force: bool = False) -> None:
        pass


def build(limit: int | None, workers: int | None, backend: str, without_recorder: bool = False) -> None:
    task = load_task(ROOT / "tasks/experiment1.toml")
    if without_recorder:
        import mjsoft.experiments.sweeps

        # Workers are forked from this process (Linux), so they see the stand-in too.
        mjsoft.experiments.sweeps.Recorder = _NoRecorder
        print("WITHOUT the Recorder: sweep logs hold only the samples (a comparison, not a dataset)")
    n = len(make_jobs(task, task.seed, limit))
    out = Path(tempfile.mkdtemp(prefix="bench-experiment1-"))
    try:
        print(f"building {task.name}: {n} sweeps into {out} ({backend} backend)", flush=True)
        load_before, probe_before = _load(), _step_probe()
        wall = time.perf_counter()
        before = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
        report = build_dataset(task, out / "ds", limit=limit, workers=workers, backend=backend, progress=True)
        after = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
        wall = time.perf_counter() - wall
        cpu = [(a.ru_utime + a.ru_stime) - (b.ru_utime + b.ru_stime) for a, b in zip(after, before)]
        t = report.manifest["timings"]
        size = sum(p.stat().st_size for p in (out / "ds").rglob("*") if p.is_file())
        arrays = sum(p.stat().st_size for p in (out / "ds").glob("*.npz"))
        print(f"wall time: {wall:.1f} s for {n} sweeps ({n / wall:.1f} sweeps/s, {t['workers']} workers; per sweep "
              f"in a worker {t['sweep_wall_mean_s'] * 1000:.0f} ms wall, {t['sweep_cpu_mean_s'] * 1000:.0f} ms CPU); "
              f"dataset {size / 1e6:.0f} MB, of which the array files {arrays / 1e6:.1f} MB")
        print(f"CPU time (user + system): workers {cpu[1]:.1f} s ({cpu[1] / n * 1000:.0f} ms per sweep), the "
              f"builder process {cpu[0]:.1f} s; all of it over {t['workers']} cores: {sum(cpu) / t['workers']:.0f} s")
        cpu_bound = n * t["sweep_cpu_mean_s"] / t["workers"]
        print(f"CPU-bound estimate (sweep CPU time x sweeps / workers, i.e. without other load on the machine): "
              f"{cpu_bound:.0f} s; load average before the build {load_before}, at its end {_load()}")
        print(f"machine speed: one mj_step of 80-65-50 at rest took {probe_before:.1f} us before the build, "
              f"{_step_probe():.1f} us after it (CPU, best of 5 x 2000 steps)")
        if limit is None:
            print(f"target: {TARGET_S:g} s or less -> {'met' if wall <= TARGET_S else 'NOT met'} (CPU-bound "
                  f"estimate {'within' if cpu_bound <= TARGET_S else 'above'} it)")
        else:
            print(f"extrapolated to 2,250 sweeps: {wall * 2250 / n:.0f} s (target {TARGET_S:g} s)")
    finally:
        shutil.rmtree(out, ignore_errors=True)
    if not without_recorder:
        breakdown(task)


def _step_probe() -> float:
    """Microseconds of CPU per mj_step of 80-65-50 underwater from rest: how fast the machine is now."""
    model = ArmSim(load_arm("80-65-50")).model
    data = mujoco.MjData(model)
    best = np.inf
    for _ in range(5):
        start = time.process_time()
        mujoco.mj_step(model, data, nstep=2000)
        best = min(best, time.process_time() - start)
    return best / 2000 * 1e6


def _load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "?"


def breakdown(task, sweeps: int = 10, rounds: int = 3) -> None:
    """Where a sweep's time goes, in one process: CPU time per part, the mean over `sweeps`
    sweeps, the best of `rounds` rounds (other load on the machine only ever adds time)."""
    jobs = make_jobs(task, 1, limit=5)[:sweeps]
    c = time.process_time
    names = ("model", "log_open_close", "sweep_with_log", "sweep_no_log", "steps_only")
    best = dict.fromkeys(names, np.inf)
    tmp = Path(tempfile.mkdtemp(prefix="bench-breakdown-"))
    steps, size = 0, 0
    for _ in range(rounds):
        parts = dict.fromkeys(names, 0.0)
        for job in jobs:
            t0 = c()
            spec, seq = varied_spec(job)
            model, xml = arm_model_and_mjcf(spec)
            t1 = c()
            writer = LogWriter(tmp / "x.mcap", spec=spec, mjcf=xml, command="bench", config=job.config(), seed=0,
                               compression=job.compression)
            t2 = c()
            run_sweep(spec, job.segments, job.protocol, job.noise, np.random.default_rng(seq), writer=writer,
                      display_rate=job.display_rate, model=model)
            t3 = c()
            writer.close()
            t4 = c()
            size = (tmp / "x.mcap").stat().st_size
            run_sweep(spec, job.segments, job.protocol, job.noise, np.random.default_rng(seq), model=model)
            t5 = c()
            # The same commands, without readings, checks or logging: the simulation alone.
            sim = ArmSim(spec, model)
            schedule = job.protocol.ramp(spec.segments[0].actuator.pressure_rating)
            steps = int(round(schedule.duration / model.opt.timestep))
            commands = schedule.commands(np.arange(steps) * model.opt.timestep).tolist()
            index = sim.actuator_index(job.segments[0], job.protocol.actuator)
            ctrl = sim.data.ctrl
            for command in commands:
                ctrl[index] = command
                mujoco.mj_step(model, sim.data)
            t6 = c()
            for k, v in zip(names, (t1 - t0, (t2 - t1) + (t4 - t3), t3 - t2, t5 - t4, t6 - t5)):
                parts[k] += v / len(jobs)
        best = {k: min(best[k], parts[k]) for k in names}
    parts = best
    shutil.rmtree(tmp, ignore_errors=True)
    logging = parts["sweep_with_log"] - parts["sweep_no_log"] + parts["log_open_close"]
    print(f"one sweep ({steps} steps of {task.configurations[0].spec.simulation.timestep * 1000:g} ms), CPU ms: "
          + ", ".join(f"{k} {v * 1000:.1f}" for k, v in parts.items()))
    print(f"  -> mj_step {parts['steps_only'] / steps * 1e6:.1f} us/step; sampling, checks and noise "
          f"{(parts['sweep_no_log'] - parts['steps_only']) * 1000:.1f} ms; logging {logging * 1000:.1f} ms "
          f"({logging / steps * 1e6:.1f} us/step, {logging / parts['steps_only'] * 100:.0f} % of the steps: the "
          f"state of every step, display channels at {jobs[0].display_rate:g} Hz, the samples, open/close)")
    print(f"  -> log {size / 1e3:.0f} kB per sweep ({jobs[0].compression} compression): "
          f"{size * len(make_jobs(task, 1)) / 1e9:.2f} GB for the task's {len(make_jobs(task, 1))} sweeps")


def settling() -> None:
    print("step response of the base segment, 0 -> 12 psi commanded (5 % / 2 % band on every segment):")
    for medium in ("air", "water"):
        for arm in ARMS:
            r = step_response(in_medium(arm, medium), segment=0)
            print(f"  {arm:9s} {medium:5s}: settles in {r.settle_5:5.2f} s (5 %), {r.settle_2:5.2f} s (2 %); "
                  f"peak/final {r.overshoot:.3f}; final kappa {np.round(r.final, 3)} 1/m")
    print("settling from the straight reset pose at zero pressure (every plate slower than 0.1 mm/s, checked "
          "every 0.05 s):")
    for medium in ("air", "water"):
        sim = ArmSim(in_medium("80-65-50", medium))
        print(f"  80-65-50 {medium:5s}: {sim.settle(max_time=60.0, check_every=0.05):.2f} s")
    print("what a shorter rest changes (80-65-50; against a 5 s rest; max over the sweep):")
    for medium in ("air", "water"):
        spec = in_medium("80-65-50", medium)
        ref = run_sweep(spec, [0], SweepProtocol(rest_time=5.0, ramp_time=8.0), NO_NOISE, 0)
        for rest in (0.25, 0.5, 1.0):
            s = run_sweep(spec, [0], SweepProtocol(rest_time=rest, ramp_time=8.0), NO_NOISE, 0)
            dk = np.abs(s.curvature_true - ref.curvature_true).max()
            da = np.abs(s.arc_length_true - ref.arc_length_true).max()
            print(f"  {medium:5s} rest {rest:4.2f} s: |d kappa| {dk:.4f} 1/m, |d arc length| {da * 1000:.3f} mm")
    print("curvature lag behind the quasi-static curve on a ramp 0 -> 12 psi (80-65-50, base segment):")
    for medium in ("air", "water"):
        errors = ramp_tracking_error(in_medium("80-65-50", medium), 0, (2, 4, 6, 8, 12, 20, 25, 40))
        print(f"  {medium:5s}: " + "; ".join(f"{t:g} s: rms {e[0]:.4f} max {e[1]:.4f}" for t, e in errors.items()))
    seg = load_arm("80").segments[0]
    z = np.linspace(0.0, seg.length, seg.plates)
    zz = np.stack([np.ones_like(z), z, z * z], axis=1)
    sigma = 2 * 0.15e-3 * np.sqrt(np.linalg.inv(zz.T @ zz)[2, 2])
    print(f"motion-capture curvature noise for 0.15 mm markers on {seg.plates} plates over {seg.length * 1000:g} mm: "
          f"{sigma:.4f} 1/m (the ramp is chosen so that its rms lag stays below this)")


def stability(timesteps=(0.04, 0.06, 0.08, 0.1, 0.12, 0.15, 0.2, 0.3)) -> None:
    """Euler's stability limit: the spectral radius of the step map (mjd_transitionFD) at the
    settled state under full pressure, and what a sweep at that step does (diverge, or not)."""
    print("Euler step map at full pressure on the base segment (air): spectral radius | a sweep (rest 1 s, "
          "ramp 12 s, hold 4 s) at that step: final base curvature, or where it diverged")
    for arm in ("80", "80-65-50"):
        spec = in_medium(arm, "air")
        sim = ArmSim(spec)
        sim.reset(settle=True)
        sim.set_pressure(0, 0, spec.segments[0].actuator.pressure_rating)
        sim.settle(max_time=200.0, speed=1e-7)
        m, d = sim.model, sim.data
        for dt in timesteps:
            m.opt.timestep = dt
            a = np.zeros((2 * m.nv + m.na, 2 * m.nv + m.na))
            mujoco.mjd_transitionFD(m, d, 1e-7, 1, a, None, None, None)
            radius = np.max(np.abs(np.linalg.eigvals(a)))
            run = spec.replace(simulation=SimulationSpec(timestep=dt, integrator="euler"))
            previous = mujoco.get_mju_user_warning()
            mujoco.set_mju_user_warning(lambda text: None)
            try:
                s = run_sweep(run, [0], SweepProtocol(rest_time=1.0, ramp_time=12.0, hold_time=4.0, samples=20))
                outcome = f"final curvature {s.curvature_true[-1, 0]:.4f} 1/m"
            except SimulationUnstable as exc:
                outcome = f"unstable: {exc}"
            finally:
                mujoco.set_mju_user_warning(previous)
            print(f"  {arm:9s} dt {dt * 1000:5.0f} ms: radius {radius:6.3f} | {outcome}")


def separability(n: int = 30) -> None:
    """Leave-one-out accuracy of a linear discriminant on whole (u, kappa) curves, per medium and spread."""
    print(f"configurations told apart by a linear classifier on the base-segment curves ({n} sweeps per arm):")
    for medium, task_file in (("air", "experiment1.toml"), ("water", "experiment1-water.toml")):
        task = load_task(ROOT / "tasks" / task_file)  # its protocol (ramp) and noise
        protocol, ramp = task.protocol, task.protocol.ramp_time
        for rel in (0.01, 0.02, 0.10):
            variation = Variation(stiffness=rel, area=rel, mass=rel, damping=0.2, lag=0.2, offset=0.0003)
            x, y, level = [], [], []
            for c, arm in enumerate(ARMS):
                spec = in_medium(arm, medium)
                for i in range(n):
                    arm_seq, noise_seq = np.random.SeedSequence(11, spawn_key=(c, i)).spawn(2)
                    s = run_sweep(randomize(spec, arm_seq, variation), [0], protocol,
                                  task.noise, np.random.default_rng(noise_seq))
                    x.append(np.concatenate([s.sensor[:, 0] / 6894.757, s.curvature[:, 0]]))
                    y.append(c)
                    level.append(s.curvature[:, 0].mean())
            x, y, level = np.array(x), np.array(y), np.array(level)
            spread = np.sqrt(np.mean([level[y == c].var(ddof=1) for c in range(3)]))
            means = [level[y == c].mean() for c in range(3)]
            gaps = [abs(means[a] - means[b]) / spread for a, b in ((0, 1), (0, 2), (1, 2))]
            print(f"  {medium:5s} ramp {ramp:g} s, spread {rel * 100:g} %: accuracy {_lda_loo(x, y):.3f}; "
                  f"mean-curvature gaps / sweep spread " + ", ".join(f"{g:.1f}" for g in gaps))


def gauge_separability(folder: Path) -> None:
    """A gauge dataset (mjsoft experiment gauges' RUN/dataset): the same linear discriminant, fitted on
    the train split and scored on the validation split, on (u, kappa) curves with kappa from the
    strain gauges and with the motion capture's (kappa_mocap) and the simulator's (kappa_true)."""
    train, validation = read_npz(folder / "train.npz"), read_npz(folder / "validation.npz")
    print(f"{folder}: linear discriminant, train -> validation ({len(train['u'])} -> {len(validation['u'])} sweeps)")
    for source in ("kappa", "kappa_mocap", "kappa_true"):
        def curves(a):
            return np.concatenate([a["u"] / 6894.757, a[source]], axis=1)
        accuracy = _lda_fit_score(curves(train), train["configuration"], curves(validation), validation["configuration"])
        print(f"  {source if source != 'kappa' else 'kappa (gauges)':14s}: accuracy {accuracy:.3f}")


def _lda_fit_score(x, y, xv, yv, components=10, reg=1e-3) -> float:
    classes = np.unique(y)
    mu = x.mean(0)
    _, _, vt = np.linalg.svd(x - mu, full_matrices=False)
    p = vt[:components]
    z, zv = (x - mu) @ p.T, (xv - mu) @ p.T
    means = np.array([z[y == c].mean(0) for c in classes])
    w = sum(np.cov((z[y == c] - means[k]).T) for k, c in enumerate(classes)) / len(classes) + reg * np.eye(components)
    wi = np.linalg.inv(w)
    d = np.stack([np.einsum("ij,jk,ik->i", zv - m, wi, zv - m) for m in means], axis=1)
    return float(np.mean(classes[np.argmin(d, axis=1)] == yv))


def _lda_loo(x, y, components=10, reg=1e-3) -> float:
    hits = 0
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        xt, yt = x[keep], y[keep]
        mu = xt.mean(0)
        _, _, vt = np.linalg.svd(xt - mu, full_matrices=False)
        p = vt[:components]
        z, zi = (xt - mu) @ p.T, (x[i] - mu) @ p.T
        means = np.array([z[yt == c].mean(0) for c in range(3)])
        w = sum(np.cov((z[yt == c] - means[c]).T) for c in range(3)) / 3 + reg * np.eye(components)
        wi = np.linalg.inv(w)
        hits += int(np.argmin([(zi - m) @ wi @ (zi - m) for m in means]) == y[i])
    return hits / len(y)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--limit", type=int, help="only N sweeps per configuration and split")
    p.add_argument("--workers", type=int)
    p.add_argument("--backend", default="local", choices=("local", "ray"))
    p.add_argument("--settling", action="store_true")
    p.add_argument("--separability", action="store_true")
    p.add_argument("--gauge-separability", type=Path, metavar="DIR",
                   help="a gauge dataset (RUN/dataset of mjsoft experiment gauges): gauges against motion capture")
    p.add_argument("--breakdown", action="store_true", help="only where one sweep's time goes")
    p.add_argument("--stability", action="store_true", help="Euler's stability limit of the arms")
    p.add_argument("--without-recorder", action="store_true",
                   help="for comparison: the build without the state stream and display channels")
    args = p.parse_args()
    if args.breakdown:
        breakdown(load_task(ROOT / "tasks/experiment1.toml"))
        return
    if args.stability:
        stability()
    if args.settling:
        settling()
    if args.separability:
        separability()
    if args.gauge_separability:
        gauge_separability(args.gauge_separability)
    if not (args.settling or args.separability or args.stability or args.gauge_separability):
        build(args.limit, args.workers, args.backend, args.without_recorder)


if __name__ == "__main__":
    main()
