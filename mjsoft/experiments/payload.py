"""Beyond 001: estimate a tip payload's mass from one calibration sweep (001 V, its future work).

    result = run_payload("experiment1")        # or "experiment1-water"

For every configuration of the task (its protocol, spread and noise):
1. m_max, the payload that halves the tip segment's curvature at full pressure: the arm, in
   its medium, tip segment's actuator 0 at its rating, settled, with the payload bisected until
   the curvature is half the unloaded one (within 0.5 %);
2. sweeps of the base segment with a payload drawn uniformly from [0, m_max] for each sweep
   (splits "payload-train" and "payload-validation", `train` and `validation` of them), and a
   grid of `grid` payloads from 0 to m_max with `per_mass` sweeps each ("payload-grid"); every
   sweep's arm randomized and its noise drawn as in the dataset (mjsoft.experiments.trials), each
   logged as MCAP under RUN/sweeps/, resumable;
3. trains the payload regressor (mjsoft.learning.payload) and reports its error against the
   true mass over the grid: per payload, the mean and the RMS and max absolute error (kg).
The payload is a point mass without volume (no buoyancy), held at the tip (mjsoft.spec TipSpec).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjsoft.datasets import load_task
from mjsoft.datasets.builder import identity, identity_hash
from mjsoft.datasets.jobs import SweepJob, stable_key
from mjsoft.errors import UsageError
from mjsoft.experiments.classify import machine_note
from mjsoft.experiments.trials import run_trials, swept_readings
from mjsoft.learning.metrics import error_summary
from mjsoft.learning.payload import OPTIONS, train_payload_estimator
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.arm import ArmSpec, TipSpec
from mjsoft.spec.reference import resolve_task_path

SPLITS = ("payload-train", "payload-validation", "payload-grid")


def with_payload(spec: ArmSpec, mass: float) -> ArmSpec:
    return spec.replace(tip=TipSpec(mass=mass) if mass > 0 else None)


def tip_curvature(spec: ArmSpec, mass: float) -> float:
    """Settled curvature of the last segment with its actuator 0 at the rating and `mass` at the tip."""
    sim = ArmSim(with_payload(spec, mass))
    sim.reset()
    last = spec.n_segments - 1
    sim.set_pressure(last, 0, spec.segments[last].actuator.pressure_rating)
    sim.settle(max_time=120.0, speed=1e-5)
    return float(sim.curvatures()[last])


def halving_mass(spec: ArmSpec, tolerance: float = 0.005) -> tuple[float, float]:
    """(m_max, unloaded tip curvature): the payload that halves the tip segment's curvature (module notes)."""
    k0 = tip_curvature(spec, 0.0)
    lo, hi = 0.0, 0.01
    while tip_curvature(spec, hi) > k0 / 2:
        lo, hi = hi, 2 * hi
        if hi > 100:
            raise UsageError(f"{spec.name}: no payload up to 100 kg halves the tip segment's curvature")
    while hi - lo > tolerance * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tip_curvature(spec, mid) > k0 / 2 else (lo, mid)
    return 0.5 * (lo + hi), k0


def payload_jobs(task, seed: int, masses: dict[str, float], train: int, validation: int, grid: int,
                 per_mass: int) -> tuple[list[SweepJob], dict[str, float]]:
    """Every payload sweep of the experiment and its payload mass (kg), by job id."""
    jobs, mass_of = [], {}
    for ci, conf in enumerate(task.configurations):
        m_max = masses[conf.name]
        segments = conf.sweeps[0]
        draws = {}
        for split, count in (("payload-train", train), ("payload-validation", validation)):
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(
                stable_key("payload"), stable_key(conf.name), stable_key(split))))
            draws[split] = rng.uniform(0.0, m_max, count)
        draws["payload-grid"] = np.repeat(np.linspace(0.0, m_max, grid), per_mass)
        for split in SPLITS:
            for index, mass in enumerate(draws[split]):
                job = SweepJob(configuration=ci, configuration_name=conf.name, spec=with_payload(conf.spec, mass),
                               segments=segments, key=conf.sweep_key(segments), split=split, index=index, seed=seed,
                               protocol=task.protocol, variation=task.variation, noise=task.noise,
                               display_rate=task.log.display_rate, compression=task.log.compression)
                jobs.append(job)
                mass_of[job.id] = float(mass)
    return jobs, mass_of


def default_run_folder(task_path, seed: int | None = None) -> Path:
    task = load_task(resolve_task_path(task_path))
    seed = task.seed if seed is None else seed
    return Path("runs") / f"payload-{task.name}-{identity_hash(identity(task, seed))[:8]}"


def run_payload(task_path="experiment1", *, out: str | Path | None = None, seed: int | None = None,
                train: int = 150, validation: int = 40, grid: int = 6, per_mass: int = 4,
                workers: int | None = None, options=OPTIONS, masses: dict[str, float] | None = None,
                progress: bool = True, echo=print) -> dict:
    """The experiment (module docstring). `masses` gives m_max per configuration instead of bisecting for it."""
    for name, value, low in (("--train", train, 1), ("--validation", validation, 1), ("--grid", grid, 2),
                             ("--per-mass", per_mass, 1)):
        if value < low:
            raise UsageError(f"{name}: must be >= {low}, got {value}")
    task_file = resolve_task_path(task_path)
    task = load_task(task_file)
    seed = task.seed if seed is None else seed
    out = Path(out) if out is not None else default_run_folder(task_file, seed)
    given, masses, unloaded = masses, {}, {}
    for conf in task.configurations:
        if given is not None:
            masses[conf.name], unloaded[conf.name] = given[conf.name], tip_curvature(conf.spec, 0.0)
            continue
        masses[conf.name], unloaded[conf.name] = halving_mass(conf.spec)
        echo(f"{conf.name}: m_max = {masses[conf.name] * 1000:.1f} g halves the tip curvature "
             f"{unloaded[conf.name]:.3f} 1/m at full pressure")
    jobs, mass_of = payload_jobs(task, seed, masses, train, validation, grid, per_mass)
    results = run_trials(jobs, out / "sweeps", workers, progress, desc="payload sweeps")
    sweeps: dict[tuple[str, str], tuple[list, list, list]] = {}
    excluded = []
    for job in jobs:
        r = results[job.id]
        if r.samples is None:
            excluded.append({"id": job.id, "reason": r.reason})
            continue
        u, kappa = swept_readings(job, r)
        bucket = sweeps.setdefault((job.configuration_name, job.split), ([], [], []))
        bucket[0].append(u), bucket[1].append(kappa), bucket[2].append(mass_of[job.id])
    configurations = {}
    for conf in task.configurations:
        data = {split: tuple(np.array(v) for v in sweeps[(conf.name, split)]) for split in SPLITS}
        source = {"task": task.name, "identity_hash": identity_hash(identity(task, seed)), "m_max": masses[conf.name],
                  "sweeps": {s: len(data[s][2]) for s in SPLITS}}
        estimator, meta = train_payload_estimator(conf.name, data["payload-train"], data["payload-validation"],
                                                  masses[conf.name], out / conf.name, source, options, progress)
        gu, gk, gm = data["payload-grid"]
        predicted = estimator.mass(gu, gk)
        per_mass_rows = []
        for m in np.unique(gm):
            sel = gm == m
            per_mass_rows.append({"mass_kg": float(m), "predicted_mean_kg": float(predicted[sel].mean()),
                                  **{f"{k}_kg" if k != "points" else k: v
                                     for k, v in error_summary(predicted[sel] - m).items()}})
        overall = error_summary(predicted - gm)
        t = meta["training"]
        configurations[conf.name] = {
            "m_max_kg": masses[conf.name], "unloaded_tip_curvature": unloaded[conf.name],
            "grid": per_mass_rows, "rms_kg": overall["rms"], "max_abs_kg": overall["max_abs"],
            "rms_fraction_of_range": overall["rms"] / masses[conf.name],
            "epochs": t["best_epoch"], "epochs_run": t["epochs_run"], "train_seconds": t["train_seconds"],
            "cpu_seconds": t["cpu_seconds"], "parameters": meta["architecture"]["parameters"]}
        echo(f"{conf.name}: RMS error {overall['rms'] * 1000:.2f} g over the grid "
             f"({100 * overall['rms'] / masses[conf.name]:.1f} % of m_max)")
    return {"task": task.name, "medium": task.configurations[0].spec.medium.kind, "run": str(out),
            "sweeps": {"train": train, "validation": validation, "grid": grid, "per_mass": per_mass},
            "configurations": configurations, "excluded": excluded, "machine": machine_note()}


def payload_table(result: dict) -> str:
    lines = [f"{'configuration':14}{'m_max g':>9}{'RMS g':>8}{'max g':>8}{'RMS/m_max':>11}   per payload: mean "
             f"estimate (g) at true (g)"]
    for name, c in result["configurations"].items():
        grid = ", ".join(f"{1000 * r['predicted_mean_kg']:.1f}@{1000 * r['mass_kg']:.1f}" for r in c["grid"])
        lines.append(f"{name:14}{1000 * c['m_max_kg']:9.1f}{1000 * c['rms_kg']:8.2f}{1000 * c['max_abs_kg']:8.2f}"
                     f"{100 * c['rms_fraction_of_range']:10.1f}%   {grid}")
    return "\n".join(lines)
