"""Dataset benchmarks: the time to build Experiment 1, and the measurements its task file rests on.

    python benchmarks/bench_datasets.py                 # build tasks/experiment1.toml (2,250 sweeps)
    python benchmarks/bench_datasets.py --limit 50      # a quicker estimate (50 sweeps per config/split)
    python benchmarks/bench_datasets.py --settling      # step responses, settling from rest, ramp lag
    python benchmarks/bench_datasets.py --separability  # can the configurations be told apart?

Target (issue 5): Experiment 1 in 120 s or less on a 2-core machine.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjsoft.datasets import build_dataset, load_task, make_jobs  # noqa: E402
from mjsoft.datasets.jobs import varied_spec  # noqa: E402
from mjsoft.logs import LogWriter  # noqa: E402
from mjsoft.model import arm_mjspec  # noqa: E402
from mjsoft.reference import load_arm  # noqa: E402
from mjsoft.sim import ArmSim  # noqa: E402
from mjsoft.spec import MEDIA, MediumSpec  # noqa: E402
from mjsoft.sweeps import NO_NOISE, SweepProtocol, ramp_tracking_error, run_sweep, step_response  # noqa: E402
from mjsoft.variation import Variation, randomize  # noqa: E402

ARMS = ("80-65-50", "80-65-35", "80-50-35")


def in_medium(name: str, medium: str):
    return load_arm(name).replace(medium=MediumSpec(kind=medium, **MEDIA[medium]))


def build(limit: int | None, workers: int | None, backend: str) -> None:
    task = load_task(ROOT / "tasks/experiment1.toml")
    n = len(make_jobs(task, task.seed, limit))
    out = Path(tempfile.mkdtemp(prefix="bench-experiment1-"))
    try:
        print(f"building {task.name}: {n} sweeps into {out} ({backend} backend)", flush=True)
        wall = time.perf_counter()
        report = build_dataset(task, out / "ds", limit=limit, workers=workers, backend=backend, progress=True)
        wall = time.perf_counter() - wall
        t = report.manifest["timings"]
        size = sum(p.stat().st_size for p in (out / "ds").rglob("*") if p.is_file())
        print(f"wall time: {wall:.1f} s for {n} sweeps ({n / wall:.1f} sweeps/s, {t['workers']} workers; per sweep "
              f"in a worker {t['sweep_wall_mean_s'] * 1000:.0f} ms wall, {t['sweep_cpu_mean_s'] * 1000:.0f} ms CPU); "
              f"dataset {size / 1e6:.0f} MB")
        cpu_bound = n * t["sweep_cpu_mean_s"] / t["workers"]
        print(f"CPU-bound estimate (sweep CPU time x sweeps / workers, i.e. without other load on the machine): "
              f"{cpu_bound:.0f} s; the machine's load average during the build: {_load()}")
        if limit is None:
            print(f"target: 120 s or less -> {'met' if wall <= 120 else 'NOT met'}")
        else:
            print(f"extrapolated to 2,250 sweeps: {wall * 2250 / n:.0f} s (target 120 s)")
    finally:
        shutil.rmtree(out, ignore_errors=True)
    breakdown(task)


def _load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "?"


def breakdown(task) -> None:
    """Where a sweep's time goes, in one process (CPU time, mean of 10 sweeps)."""
    jobs = make_jobs(task, 1, limit=5)[:10]
    c = time.process_time
    parts = dict(model=0.0, log_open_close=0.0, sweep_with_log=0.0, sweep_no_log=0.0, steps_only=0.0)
    tmp = Path(tempfile.mkdtemp(prefix="bench-breakdown-"))
    steps = 0
    for job in jobs:
        t0 = c()
        spec, seq = varied_spec(job)
        mjspec = arm_mjspec(spec)
        model = mjspec.compile()
        xml = mjspec.to_xml()
        t1 = c()
        writer = LogWriter(tmp / "x.mcap", spec=spec, mjcf=xml, command="bench", config=job.config(), seed=0)
        t2 = c()
        run_sweep(spec, job.segments, job.protocol, job.noise, np.random.default_rng(seq), writer=writer,
                  record_every=job.record_every, model=model)
        t3 = c()
        writer.close()
        t4 = c()
        run_sweep(spec, job.segments, job.protocol, job.noise, np.random.default_rng(seq), model=model)
        t5 = c()
        data = mujoco.MjData(model)
        steps = int(round(job.protocol.ramp(1.0).duration / model.opt.timestep))
        mujoco.mj_step(model, data, nstep=steps)
        t6 = c()
        for k, v in zip(parts, (t1 - t0, (t2 - t1) + (t4 - t3), t3 - t2, t5 - t4, t6 - t5)):
            parts[k] += v / len(jobs)
    shutil.rmtree(tmp, ignore_errors=True)
    print(f"one sweep ({steps} steps of {task.configurations[0].spec.simulation.timestep * 1000:g} ms), CPU ms: "
          + ", ".join(f"{k} {v * 1000:.1f}" for k, v in parts.items()))
    print(f"  -> mj_step {parts['steps_only'] / steps * 1e6:.0f} us/step; sampling and noise "
          f"{(parts['sweep_no_log'] - parts['steps_only']) * 1000:.1f} ms; logging "
          f"{(parts['sweep_with_log'] - parts['sweep_no_log'] + parts['log_open_close']) * 1000:.1f} ms")


def settling() -> None:
    print("step response of the base segment, 0 -> 12 psi commanded (5 % / 2 % band on every segment):")
    for medium in ("air", "water"):
        for arm in ARMS:
            r = step_response(in_medium(arm, medium), segment=0)
            print(f"  {arm:9s} {medium:5s}: settles in {r.settle_5:5.2f} s (5 %), {r.settle_2:5.2f} s (2 %); "
                  f"peak/final {r.overshoot:.3f}; final kappa {np.round(r.final, 3)} 1/m")
    print("settling from the straight reset pose at zero pressure (every plate slower than 0.1 mm/s):")
    for medium in ("air", "water"):
        sim = ArmSim(in_medium("80-65-50", medium))
        print(f"  80-65-50 {medium:5s}: {sim.settle(max_time=60.0):.2f} s")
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
        errors = ramp_tracking_error(in_medium("80-65-50", medium), 0, (2, 4, 8, 12, 20, 40))
        print(f"  {medium:5s}: " + "; ".join(f"{t:g} s: rms {e[0]:.4f} max {e[1]:.4f}" for t, e in errors.items()))
    seg = load_arm("80").segments[0]
    z = np.linspace(0.0, seg.length, seg.plates)
    zz = np.stack([np.ones_like(z), z, z * z], axis=1)
    sigma = 2 * 0.15e-3 * np.sqrt(np.linalg.inv(zz.T @ zz)[2, 2])
    print(f"motion-capture curvature noise for 0.15 mm markers on {seg.plates} plates over {seg.length * 1000:g} mm: "
          f"{sigma:.4f} 1/m (the ramp is chosen so that its rms lag stays below this)")


def separability(n: int = 30) -> None:
    """Leave-one-out accuracy of a linear discriminant on whole (u, kappa) curves, per medium and spread."""
    print(f"configurations told apart by a linear classifier on the base-segment curves ({n} sweeps per arm):")
    for medium, ramp in (("air", 8.0), ("water", 20.0)):
        for rel in (0.01, 0.02, 0.10):
            variation = Variation(stiffness=rel, area=rel, mass=rel, damping=0.2, lag=0.2, offset=0.0003)
            task = load_task(ROOT / "tasks/experiment1.toml")
            protocol = dataclasses.replace(task.protocol, ramp_time=ramp)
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
    args = p.parse_args()
    if args.settling:
        settling()
    if args.separability:
        separability()
    if not (args.settling or args.separability):
        build(args.limit, args.workers, args.backend)


if __name__ == "__main__":
    main()
