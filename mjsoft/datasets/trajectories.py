"""Trajectory datasets (003): task files, jobs and array files, built by the one dataset builder.

    kind = "trajectories"              # what makes a task file a trajectory task
    name = "003-trajectories"
    arm = "003-arm"                    # reference arm name, or a spec path relative to this file
    medium = "air"                     # optional: the arm in this medium
    seed = 2024                        # default dataset seed (--seed overrides)

    [split]                            # trajectories per split
    train = 240
    validation = 40
    test = 40

    [protocol]   -> mjsoft.experiments.trajectories.TrajectoryProtocol  (points, interval, pressures, waypoints)
    [noise]      -> mjsoft.experiments.trajectories.TrajectoryNoise     (003's N(0, 0.001) on a fraction)
    [variation]  -> mjsoft.spec.variation.Variation   (per-trajectory spread of the arm; default none:
                                                       003's one arm)
    [log]        display_rate, compression           (each trajectory's MCAP log)

`mjsoft dataset TASK` builds it like a sweep task (mjsoft.datasets.builder: seeded, resumable,
one MCAP log per trajectory). Each split's file holds one row per trajectory, padded with NaN
beyond its `points` readings (rows, max points, ...):

    time (s), command and command_measured (Pa, 3), pressure (Pa, 3: actual), tip and tip_true
    (m, 3: arm frame), theta, phi and theta_true, phi_true (rad: 003's bending direction and
    angle); per row: id, index, points, noisy, spec_hash.

Errors name the file and the field, like spec files.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjsoft.datasets.arrays import write_npz
from mjsoft.datasets.jobs import JobResult, load_logged, run_logged, stable_key
from mjsoft.datasets.task import LogOptions, parse_split
from mjsoft.experiments.log_budget import LogBudget, budget, measure_log_rate
from mjsoft.experiments.trajectories import (
    TrajectoryNoise,
    TrajectoryProtocol,
    TrajectorySamples,
    run_trajectory,
    samples_from_log,
    trajectory_commands,
)
from mjsoft.spec.arm import MEDIA, ArmSpec, MediumSpec, SpecError, from_table, spec_hash
from mjsoft.spec.reference import load_arm
from mjsoft.spec.variation import NO_VARIATION, Variation, randomize

KIND = "trajectories"
SPLITS = ("train", "validation", "test")
ROW_FIELDS = ("time", "command", "command_measured", "pressure", "tip", "tip_true", "theta", "phi", "theta_true",
              "phi_true")
_TOP = ("kind", "name", "description", "arm", "medium", "seed", "split", "protocol", "noise", "variation", "log")


@dataclass(frozen=True)
class TrajectoryTask:
    name: str
    arm: str  # the configuration's name (the arm's, unless the task renames it)
    spec: ArmSpec
    split: dict[str, int]
    protocol: TrajectoryProtocol
    noise: TrajectoryNoise
    variation: Variation
    log: LogOptions
    seed: int = 0
    description: str = ""
    source: str = ""

    def identity(self) -> dict:
        """Everything that decides the trajectories' data."""
        return {"task": self.name, "kind": KIND, "arm": self.arm, "spec_hash": spec_hash(self.spec),
                "split": dict(self.split), "protocol": dataclasses.asdict(self.protocol),
                "noise": dataclasses.asdict(self.noise), "variation": dataclasses.asdict(self.variation),
                "log": dataclasses.asdict(self.log)}


def task_from_dict(data: dict, base: Path = Path("."), source: str = "") -> TrajectoryTask:
    for key in data:
        if key not in _TOP:
            raise SpecError(f"{key}: unknown field (known: {', '.join(_TOP)})")
    if data.get("kind") != KIND:
        raise SpecError(f"kind: a trajectory task says kind = {KIND!r}, got {data.get('kind')!r}")
    name = data.get("name")
    if not isinstance(name, str) or not name or "/" in name:
        raise SpecError("name: missing (a non-empty string without '/')")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"seed: must be an integer >= 0, got {seed!r}")
    arm = data.get("arm")
    if not isinstance(arm, str) or not arm:
        raise SpecError("arm: missing (a reference arm name or a spec path)")
    try:
        spec = load_arm(base / arm if arm.endswith(".toml") else arm)
    except SpecError as exc:
        raise SpecError(f"arm: {exc}") from None
    medium = data.get("medium")
    if medium is not None:
        if medium not in MEDIA:
            raise SpecError(f"medium: must be one of {', '.join(MEDIA)}, got {medium!r}")
        spec = spec.replace(medium=MediumSpec.named(medium))
    split = parse_split(data.get("split", {}), SPLITS, "trajectories")
    protocol = from_table(TrajectoryProtocol, data.get("protocol", {}), "protocol")
    protocol.check(spec)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError(f"description: expected a string, got {description!r}")
    variation = from_table(Variation, data["variation"], "variation") if "variation" in data else NO_VARIATION
    return TrajectoryTask(name=name, arm=spec.name, spec=spec, split=split, protocol=protocol,
                          noise=from_table(TrajectoryNoise, data.get("noise", {}), "noise"), variation=variation,
                          log=from_table(LogOptions, data.get("log", {}), "log"), seed=seed,
                          description=description, source=source)


# --- jobs -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrajectoryJob:
    configuration_name: str
    spec: ArmSpec  # the nominal arm (medium applied); each trajectory may randomize it
    split: str
    index: int
    seed: int  # dataset seed
    protocol: TrajectoryProtocol
    noise: TrajectoryNoise
    variation: Variation
    display_rate: float
    compression: str = "none"

    @property
    def id(self) -> str:
        return f"{self.configuration_name}/{self.split}/{self.index:05d}"

    @property
    def relpath(self) -> str:
        return f"{self.id}.mcap"

    def seeds(self) -> np.random.SeedSequence:
        """This trajectory's SeedSequence: (dataset seed, configuration, "trajectory", split, index)."""
        return np.random.SeedSequence(self.seed, spawn_key=(stable_key(self.configuration_name),
                                                            stable_key("trajectory"), stable_key(self.split),
                                                            self.index))

    def config(self) -> dict:
        return {"trajectory": self.id, "configuration": self.configuration_name, "split": self.split,
                "index": self.index, "points": self.protocol.points_of(self.index), "dataset_seed": self.seed,
                "seed_spawn_key": list(self.seeds().spawn_key), "protocol": dataclasses.asdict(self.protocol),
                "noise": dataclasses.asdict(self.noise), "variation": dataclasses.asdict(self.variation),
                "display_rate": self.display_rate, "nominal_spec_hash": spec_hash(self.spec)}

    def streams(self) -> tuple[ArmSpec, np.random.Generator, np.random.Generator]:
        """(the trajectory's arm, its path's generator, its noise's generator)."""
        arm_seq, path_seq, noise_seq = self.seeds().spawn(3)
        return (randomize(self.spec, arm_seq, self.variation), np.random.default_rng(path_seq),
                np.random.default_rng(noise_seq))


def make_jobs(task: TrajectoryTask, seed: int, limit: int | None = None) -> list[TrajectoryJob]:
    jobs = []
    for split in SPLITS:
        count = task.split[split] if limit is None else min(task.split[split], limit)
        for index in range(count):
            jobs.append(TrajectoryJob(configuration_name=task.arm, spec=task.spec, split=split, index=index, seed=seed,
                                      protocol=task.protocol, noise=task.noise, variation=task.variation,
                                      display_rate=task.log.display_rate, compression=task.log.compression))
    return jobs


def run_job(job: TrajectoryJob, root: str | None) -> JobResult:
    """Simulate one trajectory and log it (mjsoft.datasets.jobs.run_logged: where the log goes)."""
    spec, path_rng, noise_rng = job.streams()
    commands = trajectory_commands(spec, job.protocol, job.index, path_rng)

    def simulate(writer, model):
        return run_trajectory(spec, job.protocol, commands, job.noise, noise_rng, writer=writer,
                              display_rate=job.display_rate, model=model)

    return run_logged(job, root, spec, simulate)


def load_job(job: TrajectoryJob, root: str) -> JobResult:
    """A trajectory finished by an earlier build, from its log; the noise drawn again from its seed."""
    _, _, noise_rng = job.streams()
    return load_logged(job, root, lambda path: samples_from_log(path, job.noise, noise_rng), "trajectory")


def replay_trajectory(path: str | Path) -> TrajectorySamples:
    """The samples of a dataset trajectory from its log alone (its metadata holds the seed and noise)."""
    import json

    from mjsoft.logs import LogReader

    config = json.loads(LogReader(path).metadata()["mjsoft.run"]["config"])
    seq = np.random.SeedSequence(config["dataset_seed"], spawn_key=tuple(config["seed_spawn_key"]))
    _, _, noise_seq = seq.spawn(3)
    return samples_from_log(path, TrajectoryNoise(**config["noise"]), np.random.default_rng(noise_seq))


# --- the builder's view ---------------------------------------------------------------------------


def _row(job: TrajectoryJob, result: JobResult) -> dict:
    s: TrajectorySamples = result.samples
    return {"id": job.id, "index": job.index, "points": len(s.time), "noisy": s.noisy, "spec_hash": result.spec_hash,
            "time": s.time, "command": s.command, "command_measured": s.command_measured, "pressure": s.pressure,
            "tip": s.tip, "tip_true": s.tip_true, "theta": s.theta, "phi": s.phi, "theta_true": s.theta_true,
            "phi_true": s.phi_true}


def stack_rows(rows: list[dict], max_points: int) -> dict[str, np.ndarray]:
    """Rows -> the split file's arrays, each trajectory padded with NaN to `max_points` readings."""
    out = {}
    for name in ROW_FIELDS:
        shape = rows[0][name].shape[1:] if rows else ((3,) if name in ("command", "command_measured", "pressure",
                                                                       "tip", "tip_true") else ())
        block = np.full((len(rows), max_points) + shape, np.nan)
        for i, r in enumerate(rows):
            block[i, :len(r[name])] = r[name]
        out[name] = block
    out["id"] = np.array([r["id"] for r in rows], dtype=str) if rows else np.zeros(0, dtype="<U1")
    out["index"] = np.array([r["index"] for r in rows], dtype=np.int32)
    out["points"] = np.array([r["points"] for r in rows], dtype=np.int32)
    out["noisy"] = np.array([r["noisy"] for r in rows], dtype=bool)
    out["spec_hash"] = np.array([r["spec_hash"] for r in rows], dtype="<U16")
    return out


class TrajectoryKind:
    """What a trajectory task gives the builder (mjsoft.datasets.builder.SweepKind says what each is)."""

    unit, units = "trajectory", "trajectories"
    run = staticmethod(run_job)
    load = staticmethod(load_job)

    def __init__(self, task: TrajectoryTask):
        self.task = task

    def check(self, stitch: int | None) -> None:
        if stitch:
            raise SpecError("--stitch: Algorithm 1 stitches sweeps; a trajectory task has none")
        self.task.protocol.check(self.task.spec)

    def jobs(self, seed: int, limit: int | None) -> list[TrajectoryJob]:
        return make_jobs(self.task, seed, limit)

    def planned(self, jobs: list[TrajectoryJob]) -> LogBudget:
        p = self.task.protocol
        rate = measure_log_rate(self.task.spec, display_rate=self.task.log.display_rate,
                                compression=self.task.log.compression)
        return budget([(rate, p.settle_time + (p.points_of(j.index) - 1) * p.interval) for j in jobs])

    def rows(self, job: TrajectoryJob, result: JobResult) -> list[dict]:
        return [_row(job, result)]

    def manifest(self, seed: int) -> dict:
        task, spec = self.task, self.task.spec
        return {"unit": self.unit, "units": self.units, "kind": KIND, "split": dict(task.split),
                "arm": {"name": task.arm, "spec_hash": spec_hash(spec), "medium": spec.medium.kind,
                        "timestep": spec.simulation.timestep},
                "points_per_trajectory": list(task.protocol.points), "interval_s": task.protocol.interval,
                "seeds": "each trajectory: numpy SeedSequence(seed, spawn_key=(k(arm), k('trajectory'), k(split), "
                         "index)), k = first 4 bytes of SHA-256 (little endian); child 0 randomizes the arm, "
                         "child 1 draws the path, child 2 the noise (its first draw: noisy or not)"}

    def write_arrays(self, jobs, results, out: Path, seed: int, limit: int | None, stitch: int | None):
        max_points = max(self.task.protocol.points)
        files, counts = {}, {}
        for split in SPLITS:
            split_jobs = [j for j in jobs if j.split == split]
            rows = [r for j in split_jobs for r in (results[j.id].rows or [])]
            arrays = stack_rows(rows, max_points)
            name = f"{split}.npz"
            write_npz(out / name, arrays)
            files[split] = {"path": name, "sha256": hashlib.sha256((out / name).read_bytes()).hexdigest(),
                            "rows": len(rows)}
            counts[split] = {"trajectories": len(rows), "excluded": len(split_jobs) - len(rows),
                             "points": int(sum(r["points"] for r in rows)),
                             "noisy": int(sum(r["noisy"] for r in rows))}
        return files, counts, {}


__all__ = ["KIND", "ROW_FIELDS", "SPLITS", "TrajectoryJob", "TrajectoryKind", "TrajectoryTask", "load_job",
           "make_jobs", "replay_trajectory", "run_job", "stack_rows", "task_from_dict"]
