"""Build a dataset: every sweep of a task, logged, then gathered into one array file per split.

    DIR/manifest.json          what this is: identity, seed, versions, counts, timings, exclusions
    DIR/train.npz, validation.npz, train_stitched.npz (with [stitch] train > 0)
    DIR/logs/CONFIG/KEY/SPLIT/INDEX.mcap      one MCAP log per sweep: the source of truth
    DIR/excluded/CONFIG/KEY/SPLIT/INDEX.mcap  sweeps that went unstable (never in the arrays)

A build is resumable: a sweep whose log exists is read back from it, not simulated again, and
logs and arrays only ever appear complete (temporary name, then rename). A folder holding a
dataset of another identity (task content, seed, versions) is refused.
"""

from __future__ import annotations

import datetime as _dt
import fcntl
import hashlib
import json
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjsoft.datasets.arrays import ARM_FIELDS, SAMPLE_FIELDS, stack_rows, write_npz
from mjsoft.datasets.backends import LocalBackend, bind, make_backend
from mjsoft.datasets.jobs import TMP_DIR, JobResult, SweepJob, job_done, load_job, run_job, stable_key, write_log_bytes
from mjsoft.datasets.stitching import stitch_plan
from mjsoft.datasets.task import SPLITS, DatasetTask
from mjsoft.errors import UsageError
from mjsoft.experiments.log_budget import LogBudget, budget, measure_sweep_log_rate
from mjsoft.experiments.sweeps import sample_steps
from mjsoft.files import write_json
from mjsoft.logs.writer import versions
from mjsoft.spec.arm import spec_hash

FORMAT = 1
MANIFEST = "manifest.json"
LOCK = ".lock"


class DatasetError(UsageError):
    """A dataset folder that cannot take this build (another dataset, another build running)."""


@dataclass
class BuildReport:
    out: Path
    manifest: dict
    simulated: int = 0
    loaded: int = 0
    excluded: list[dict] = field(default_factory=list)
    wall_s: float = 0.0


# --- identity and manifest ------------------------------------------------------------------------


def identity(task: DatasetTask, seed: int) -> dict:
    v = versions()
    return {"format": FORMAT, "seed": seed, "mjsoft": v["mjsoft"], "mujoco": v["mujoco"], **task.identity()}


def identity_hash(ident: dict) -> str:
    return hashlib.sha256(json.dumps(ident, sort_keys=True, separators=(",", ":")).encode()).hexdigest()[:16]


def read_manifest(out: str | Path) -> dict:
    path = Path(out) / MANIFEST
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise DatasetError(f"{out}: not a dataset (no {MANIFEST})") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise DatasetError(f"{path}: unreadable manifest ({exc})") from None


def _claim(out: Path, ident: dict, ident_hash: str):
    """Lock the folder and check it is empty or holds this same dataset."""
    if out.exists() and not out.is_dir():
        raise DatasetError(f"--out {out}: is a file, not a folder")
    out.mkdir(parents=True, exist_ok=True)
    lock = open(out / LOCK, "a+")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.close()
        raise DatasetError(f"--out {out}: another build is writing into this folder") from None
    path = out / MANIFEST
    if path.exists():
        old = read_manifest(out)
        if old.get("identity_hash") != ident_hash:
            lock.close()
            raise DatasetError(f"--out {out}: holds another dataset ({_describe(old.get('identity', {}))}); "
                               f"this build is {_describe(ident)}. Give another --out, or delete that folder")
    else:
        others = [p.name for p in out.iterdir() if p.name != LOCK]
        if others:
            lock.close()
            raise DatasetError(f"--out {out}: not empty and not a dataset folder (holds {', '.join(sorted(others)[:3])}"
                               f"{', ...' if len(others) > 3 else ''}); give an empty or new folder")
    return lock


def _describe(ident: dict) -> str:
    return (f"task {ident.get('task', '?')!r}, seed {ident.get('seed', '?')}, mjsoft {ident.get('mjsoft', '?')}, "
            f"mujoco {ident.get('mujoco', '?')}")


# --- jobs -----------------------------------------------------------------------------------------------


def make_jobs(task: DatasetTask, seed: int, limit: int | None = None) -> list[SweepJob]:
    """Every sweep of the task, in the order its rows are written."""
    jobs = []
    for ci, conf in enumerate(task.configurations):
        for segs in conf.sweeps:
            key = conf.sweep_key(segs)
            for split in SPLITS:
                count = task.split[split] if limit is None else min(task.split[split], limit)
                for index in range(count):
                    jobs.append(SweepJob(configuration=ci, configuration_name=conf.name, spec=conf.spec,
                                         segments=segs, key=key, split=split, index=index, seed=seed,
                                         protocol=task.protocol, variation=task.variation, noise=task.noise,
                                         display_rate=task.log.display_rate,
                                         compression=task.log.compression))
    return jobs


def planned_logs(task: DatasetTask, jobs: list[SweepJob]) -> LogBudget:
    """One log per sweep, and about how many bytes (each configuration's and swept segments' log
    size measured by two short probe sweeps of its nominal arm: mjsoft.experiments.log_budget)."""
    rates, logs = {}, []
    for job in jobs:
        key = (job.configuration, job.segments)
        if key not in rates:
            rates[key] = measure_sweep_log_rate(job.spec, job.segments, job.protocol, job.noise,
                                                display_rate=job.display_rate, compression=job.compression,
                                                config=job.config())
        rating = job.spec.segments[job.segments[0]].actuator.pressure_rating
        logs.append((rates[key], job.protocol.ramp(rating).duration))
    return budget(logs)


def load_cases(task: DatasetTask) -> list[dict]:
    cases = []
    for ci, conf in enumerate(task.configurations):
        for segs in conf.sweeps:
            for s in segs:
                entry = {"configuration": conf.name, "segment": s, "width": conf.spec.segments[s].width}
                if entry not in cases:
                    cases.append(entry)
    return cases


# --- what a kind of dataset gives the build ---------------------------------------------------------


class SweepKind:
    """Pressure sweeps (DatasetTask): rows per (sweep, swept segment), Algorithm 1 stitching.

    A kind of dataset gives the build: `unit` (what one job is, for messages), `check` (before
    any work), `jobs`, `planned`, the functions `run` and `load` a worker calls, `rows` (a
    result's array rows), `manifest` (what the manifest says of the task) and `write_arrays`
    (the split files; returns files, counts and further manifest entries).
    """

    unit, units = "sweep", "sweeps"
    run = staticmethod(run_job)
    load = staticmethod(load_job)

    def __init__(self, task: DatasetTask):
        self.task = task
        self.cases = load_cases(task)
        self.max_segments = max(c.spec.n_segments for c in task.configurations)

    def check(self, stitch: int | None) -> None:
        task = self.task
        for conf in task.configurations:  # fail on a protocol that cannot sweep or sample before any work
            for segs in conf.sweeps:
                task.protocol.check(conf.spec, segs)
                rating = conf.spec.segments[segs[0]].actuator.pressure_rating
                sample_steps(task.protocol.ramp(rating), conf.spec.simulation.timestep, task.protocol.samples)

    def jobs(self, seed: int, limit: int | None) -> list[SweepJob]:
        return make_jobs(self.task, seed, limit)

    def planned(self, jobs: list[SweepJob]) -> LogBudget:
        return planned_logs(self.task, jobs)

    def rows(self, job: SweepJob, result: JobResult) -> list[dict]:
        return _rows(self.task, job, result, self.cases, self.max_segments)

    def manifest(self, seed: int) -> dict:
        return _sweep_manifest(self.task)

    def write_arrays(self, jobs, results, out: Path, seed: int, limit: int | None, stitch: int | None):
        stitch_count = self.task.stitch.train if stitch is None else stitch
        if limit is not None:
            stitch_count = min(stitch_count, limit)
        files, counts = _write_arrays(self.task, jobs, results, out, seed, stitch_count)
        return files, counts, {"stitch": {"train": stitch_count, "pieces": list(self.task.stitch.pieces)}}


def dataset_kind(task):
    """The kind of dataset a task builds (a sweep task or a trajectory task)."""
    from mjsoft.datasets.trajectories import TrajectoryKind, TrajectoryTask

    return TrajectoryKind(task) if isinstance(task, TrajectoryTask) else SweepKind(task)


# --- the build ------------------------------------------------------------------------------------------


def build_dataset(task, out: str | Path, *, seed: int | None = None, backend: str = "local",
                  address: str | None = None, workers: int | None = None, limit: int | None = None,
                  stitch: int | None = None, progress: bool = True, echo=print) -> BuildReport:
    """Build (or resume) the dataset of `task` (a sweep or a trajectory task) in `out`. See the
    module docstring for the layout."""
    if limit is not None and limit < 1:
        raise UsageError(f"--limit: must be >= 1, got {limit}")
    if stitch is not None and stitch < 0:
        raise UsageError(f"--stitch: must be >= 0, got {stitch}")
    seed = task.seed if seed is None else seed
    if seed < 0:
        raise UsageError(f"--seed: must be >= 0, got {seed}")
    kind = dataset_kind(task)
    unit, units = kind.unit, kind.units
    out = Path(out)
    started = time.perf_counter()
    started_utc = _dt.datetime.now(_dt.timezone.utc).isoformat()
    ident = identity(task, seed)
    ident_hash = identity_hash(ident)
    kind.check(stitch)
    lock = _claim(out, ident, ident_hash)
    try:
        shutil.rmtree(out / TMP_DIR, ignore_errors=True)  # partial files of an interrupted build
        base = {**_manifest_base(task, seed, ident, ident_hash, limit), **kind.manifest(seed)}
        # Until this build finishes, the folder's arrays (if any) are about to be replaced.
        write_json(out / MANIFEST, {**base, "status": "building"}, sort_keys=True, default=str)

        jobs = kind.jobs(seed, limit)
        done = [j for j in jobs if job_done(j, out)]
        todo = [j for j in jobs if not job_done(j, out)]
        if done:
            echo(f"resuming in {out}: {len(done)} of {len(jobs)} {units} already logged, {len(todo)} to simulate")
        if todo:
            echo(f"{len(todo)} {units} to simulate: {kind.planned(todo)} into {out / 'logs'}")
        results: dict[str, JobResult] = {}
        bar = _progress(len(jobs), progress, unit, units)
        excluded = []

        def warn(line: str) -> None:  # above the progress bar, on stderr with the other notes
            bar.write(line, file=sys.stderr)

        by_id = {j.id: j for j in jobs}

        def take(result: JobResult):
            # Keep only the rows that go into the arrays (a sweep's: a tenth of its samples).
            if result.samples is not None:
                result.rows = kind.rows(by_id[result.id], result)
                result.samples = None
            results[result.id] = result
            if result.rows is None:
                excluded.append({"id": result.id, "reason": result.reason})
                if not result.loaded:
                    bar.write(f"excluded {result.id}: {result.reason}")
            bar.update(1)

        runner = None
        try:
            if done:
                loader = LocalBackend(workers)
                for result in loader.run(bind(kind.load, root=str(out)), done, warn=warn):
                    take(result)
            if todo:
                runner = make_backend(backend, address, workers)
                if runner.writes_logs:
                    fn = bind(kind.run, root=str(out))
                else:
                    fn = bind(kind.run, root=None)
                for result in runner.run(fn, todo, warn=warn):
                    if result.log_bytes is not None:
                        write_log_bytes(result.log_bytes, out, f"{result.id}.mcap", excluded=result.samples is None)
                        result.log_bytes = None
                    take(result)
        except KeyboardInterrupt:
            bar.close()
            finished = sum(1 for j in jobs if job_done(j, out))
            echo(f"interrupted: {finished} of {len(jobs)} {units} are logged in {out}; "
                 f"run the same command again to resume")
            raise
        finally:
            bar.close()
            if runner is not None and hasattr(runner, "close"):
                runner.close()

        files, counts, extra = kind.write_arrays(jobs, results, out, seed, limit, stitch)
        simulated = [r for r in results.values() if not r.loaded]
        wall = time.perf_counter() - started
        excluded.sort(key=lambda e: e["id"])
        manifest = {
            **base, "status": "complete", "files": files, "counts": counts, "excluded": excluded, **extra,
            "timings": {"started_utc": started_utc, "finished_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(),
                        "wall_s": round(wall, 3), "simulated": len(simulated), "loaded": len(results) - len(simulated),
                        f"{unit}_wall_mean_s": _mean([r.wall_s for r in simulated]),
                        f"{unit}_cpu_mean_s": _mean([r.cpu_s for r in simulated]),
                        "backend": backend if todo else None,
                        "workers": runner.workers if runner is not None else None},
        }
        write_json(out / MANIFEST, manifest, sort_keys=True, default=str)
        return BuildReport(out=out, manifest=manifest, simulated=len(simulated),
                           loaded=len(results) - len(simulated), excluded=excluded, wall_s=wall)
    finally:
        lock.close()


def _mean(values) -> float | None:
    return round(float(np.mean(values)), 5) if values else None


def _progress(total: int, enabled: bool, unit: str = "sweep", units: str = "sweeps"):
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc=units, disable=not enabled, dynamic_ncols=True,
                smoothing=0.05)


def _manifest_base(task, seed: int, ident: dict, ident_hash: str, limit) -> dict:
    """What every dataset's manifest says: identity, seed, limit, the task, versions."""
    return {"format": FORMAT, "identity": ident, "identity_hash": ident_hash, "seed": seed, "limit": limit,
            "task": {"name": task.name, "source": task.source, "description": task.description},
            "versions": versions()}


def _sweep_manifest(task: DatasetTask) -> dict:
    p = task.protocol
    configurations = []
    for conf in task.configurations:
        dt = conf.spec.simulation.timestep
        ramp = p.ramp(conf.spec.segments[conf.sweeps[0][0]].actuator.pressure_rating)
        total, steps = sample_steps(ramp, dt, p.samples)
        configurations.append({
            "name": conf.name, "arm": conf.spec.name, "spec_hash": spec_hash(conf.spec),
            "medium": conf.spec.medium.kind, "segments": conf.spec.n_segments,
            "widths": [s.width for s in conf.spec.segments], "sweeps": [conf.sweep_key(s) for s in conf.sweeps],
            "timestep": dt, "steps_per_sweep": total, "sample_interval_s": float(np.mean(np.diff(steps)) * dt)})
    return {
        "configurations": configurations, "load_cases": load_cases(task),
        "split": dict(task.split), "samples_per_sweep": p.samples,
        "seeds": "each sweep: numpy SeedSequence(seed, spawn_key=(k(configuration), k(swept segments key), "
                 "k(split), index)), k = first 4 bytes of SHA-256 (little endian); child 0 randomizes the arm "
                 "(mjsoft.spec.variation.randomize), child 1 draws the sensor noise",
        "max_segments": max(c.spec.n_segments for c in task.configurations),
    }


def _rows(task: DatasetTask, job: SweepJob, result: JobResult, cases: list[dict], max_segments: int) -> list[dict]:
    s = result.samples
    spec = job.spec
    n = s.time.shape[0]
    arm = np.full((n, max_segments), np.nan)
    arm_true = np.full((n, max_segments), np.nan)
    arm[:, :spec.n_segments] = s.curvature
    arm_true[:, :spec.n_segments] = s.curvature_true
    rows = []
    for seg in job.segments:
        col = actuator_column(spec, seg, task.protocol.actuator)
        case = cases.index({"configuration": job.configuration_name, "segment": seg,
                            "width": spec.segments[seg].width})
        rows.append({"id": job.id, "configuration": job.configuration, "segment": seg,
                     "width": spec.segments[seg].width, "load_case": case, "index": job.index,
                     "spec_hash": result.spec_hash, "time": s.time, "command": s.command[:, col],
                     "pressure": s.pressure[:, col], "u": s.sensor[:, col], "kappa": s.curvature[:, seg],
                     "kappa_true": s.curvature_true[:, seg], "arc_length": s.arc_length[:, seg],
                     "bending_plane": s.bending_plane[:, seg], "kappa_arm": arm, "kappa_arm_true": arm_true})
    return rows


def actuator_column(spec, segment: int, actuator: int) -> int:
    """Model actuator index of (segment, actuator): the model orders actuators segment by segment."""
    return sum(s.n_actuators for s in spec.segments[:segment]) + actuator


def _write_arrays(task, jobs, results, out: Path, seed: int, stitch_count: int):
    samples = task.protocol.samples
    max_segments = max(c.spec.n_segments for c in task.configurations)
    files, counts = {}, {}
    by_split = {split: [] for split in SPLITS}
    for job in jobs:
        result = results[job.id]
        if result.rows is not None:
            by_split[job.split].extend(result.rows)
    for split in SPLITS:
        arrays = stack_rows(by_split[split], samples, max_segments)
        files[split] = _write(out, f"{split}.npz", arrays)
        split_jobs = [j for j in jobs if j.split == split]
        counts[split] = {"sweeps": sum(1 for j in split_jobs if results[j.id].rows is not None),
                         "excluded": sum(1 for j in split_jobs if results[j.id].rows is None),
                         "rows": len(by_split[split]), "points": len(by_split[split]) * samples}
    stitched_path = out / "train_stitched.npz"
    if stitch_count > 0:
        arrays = _stitched(task, by_split["train"], stitch_count, seed, samples, max_segments)
        files["train_stitched"] = _write(out, "train_stitched.npz", arrays)
        counts["train_stitched"] = {"rows": int(arrays["configuration"].shape[0])}
    elif stitched_path.exists():
        stitched_path.unlink()
    return files, counts


def _write(out: Path, name: str, arrays: dict) -> dict:
    write_npz(out / name, arrays)
    digest = hashlib.sha256((out / name).read_bytes()).hexdigest()
    return {"path": name, "sha256": digest, "rows": int(arrays["configuration"].shape[0])}


def _stitched(task, train_rows: list[dict], count: int, seed: int, samples: int, max_segments: int) -> dict:
    """Algorithm 1 per load case, from that load case's recorded training rows."""
    out = {name: [] for name in SAMPLE_FIELDS + ARM_FIELDS}
    meta = {k: [] for k in ("configuration", "segment", "width", "load_case", "source", "piece_start", "piece_end")}
    cases = sorted({r["load_case"] for r in train_rows})
    for case in cases:
        members = [i for i, r in enumerate(train_rows) if r["load_case"] == case]
        first = train_rows[members[0]]
        name = task.configurations[first["configuration"]].name
        rng = np.random.default_rng(np.random.SeedSequence(
            seed, spawn_key=(stable_key("stitch"), stable_key(name), int(first["segment"]))))
        plan = stitch_plan(len(members), samples, count, rng, task.stitch.pieces)
        for name in out:
            out[name].append(plan.apply(np.stack([train_rows[i][name] for i in members])))
        meta["source"].append(np.where(plan.source >= 0, np.array(members)[np.maximum(plan.source, 0)], -1))
        meta["piece_start"].append(plan.start)
        meta["piece_end"].append(plan.end)
        for k in ("configuration", "segment", "width", "load_case"):
            meta[k].append(np.full(count, first[k]))
    if not cases:
        arrays = {name: np.zeros((0, samples)) for name in SAMPLE_FIELDS}
        arrays.update({name: np.zeros((0, samples, max_segments)) for name in ARM_FIELDS})
        arrays.update({k: np.zeros(0, np.int16) for k in ("configuration", "segment", "load_case")},
                      width=np.zeros(0), source=np.zeros((0, 1), np.int64), piece_start=np.zeros((0, 1), np.int64),
                      piece_end=np.zeros((0, 1), np.int64))
        return arrays
    arrays = {name: np.concatenate(v) for name, v in out.items()}
    slots = max(a.shape[1] for a in meta["source"])
    for k in ("source", "piece_start", "piece_end"):
        arrays[k] = np.concatenate([np.pad(a, ((0, 0), (0, slots - a.shape[1])), constant_values=-1)
                                    for a in meta[k]]).astype(np.int64)
    for k, dtype in (("configuration", np.int16), ("segment", np.int16), ("load_case", np.int16),
                     ("width", np.float64)):
        arrays[k] = np.concatenate(meta[k]).astype(dtype)
    return arrays
