"""One sweep of a dataset as a unit of work: its id, its seed, and the function a worker runs.

Every sweep's randomness comes from its own SeedSequence, keyed by (dataset seed, configuration,
swept segments, split, index) alone, so that splits, --limit, resuming and the backend cannot
change any sweep's data. The arm spread and the sensor noise draw from two children of it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from mjsoft.build.generator import arm_model_and_mjcf
from mjsoft.experiments.sweeps import (
    SensorNoise,
    SweepProtocol,
    SweepSamples,
    run_sweep,
    samples_from_log,
    samples_from_states,
)
from mjsoft.files import write_bytes
from mjsoft.logs import LogReader, LogWriter
from mjsoft.logs.reader import LogError
from mjsoft.sim.arm_sim import SimulationUnstable
from mjsoft.spec.arm import ArmSpec, spec_hash
from mjsoft.spec.variation import Variation, randomize

LOGS_DIR = "logs"
EXCLUDED_DIR = "excluded"
TMP_DIR = "tmp"


def stable_key(text: str) -> int:
    """A 32-bit integer from a name, the same on every machine and Python (unlike hash())."""
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


def sweep_seed(seed: int, configuration: str, key: str, split: str, index: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(seed, spawn_key=(stable_key(configuration), stable_key(key), stable_key(split),
                                                   index))


@dataclass(frozen=True)
class SweepJob:
    configuration: int  # index in the task
    configuration_name: str
    spec: ArmSpec  # nominal arm (medium applied); each sweep randomizes it
    segments: tuple[int, ...]
    key: str
    split: str
    index: int
    seed: int  # dataset seed
    protocol: SweepProtocol
    variation: Variation
    noise: SensorNoise
    display_rate: float  # Hz of simulated time: the Recorder's display channels (the controls: every step)
    compression: str = "zstd"  # of the log's chunks

    @property
    def id(self) -> str:
        return f"{self.configuration_name}/{self.key}/{self.split}/{self.index:05d}"

    @property
    def relpath(self) -> str:
        return f"{self.id}.mcap"

    def config(self) -> dict:
        """What the sweep log's metadata records about how it was made."""
        return {"sweep": self.id, "configuration": self.configuration_name, "segments": list(self.segments),
                "split": self.split, "index": self.index, "dataset_seed": self.seed,
                "seed_spawn_key": list(sweep_seed(self.seed, self.configuration_name, self.key, self.split,
                                                  self.index).spawn_key),
                "protocol": dataclasses.asdict(self.protocol), "variation": dataclasses.asdict(self.variation),
                "noise": dataclasses.asdict(self.noise), "display_rate": self.display_rate,
                "nominal_spec_hash": spec_hash(self.spec)}


@dataclass
class JobResult:
    id: str
    samples: SweepSamples | Any | None  # a sweep's or a trajectory's; None: excluded
    spec_hash: str
    reason: str = ""  # why it was excluded
    wall_s: float = 0.0  # wall time of the sweep in its worker (0 when loaded from its log)
    cpu_s: float = 0.0  # CPU time of the sweep in its worker
    log_bytes: bytes | None = None  # the log itself, when the worker could not write it in place
    loaded: bool = False
    rows: list | None = None  # the array rows made from the samples (filled in by the builder)


def varied_spec(job: SweepJob) -> tuple[ArmSpec, np.random.SeedSequence]:
    arm_seq, noise_seq = sweep_seed(job.seed, job.configuration_name, job.key, job.split, job.index).spawn(2)
    return randomize(job.spec, arm_seq, job.variation), noise_seq


def run_job(job: SweepJob, root: str | None) -> JobResult:
    """Simulate one sweep and log it (run_logged: where the log goes)."""
    spec, noise_seq = varied_spec(job)

    def simulate(writer, model):
        return run_sweep(spec, job.segments, job.protocol, job.noise, np.random.default_rng(noise_seq),
                         writer=writer, display_rate=job.display_rate, model=model)

    return run_logged(job, root, spec, simulate)


def run_logged(job, root: str | None, spec: ArmSpec, simulate) -> JobResult:
    """Run `simulate(writer, model)` on `spec` for one job of a dataset (a sweep, a trajectory), logged.

    With a dataset `root`, the log lands in root/logs/ID.mcap (or root/excluded/ID.mcap when the
    run went unstable), through a temporary name unique to this process and an atomic rename.
    Without one (a remote worker), the log's bytes come back in the result for the caller to write.
    The job gives `id`, `relpath`, `config()`, `seed` and `compression`.
    """
    start, cpu = time.perf_counter(), time.process_time()
    # The configuration's structure is built once per worker; each run's arm only writes its values in.
    model, mjcf = arm_model_and_mjcf(spec)
    tmpdir = Path(root) / TMP_DIR if root is not None else Path(tempfile.mkdtemp(prefix="mjsoft-sweep-"))
    tmpdir.mkdir(parents=True, exist_ok=True)
    tmp = tmpdir / f"{job.id.replace('/', '__')}.{os.getpid()}.mcap"
    writer = LogWriter(tmp, spec=spec, mjcf=mjcf, command="dataset", config=job.config(), seed=job.seed,
                       compression=job.compression)
    samples, reason = None, ""
    # MuJoCo's warning text goes into the exclusion reason, not to the terminal and MUJOCO_LOG.TXT.
    warnings: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(warnings.append)
    try:
        samples = simulate(writer, model)
    except SimulationUnstable as exc:
        reason = str(exc) + (f" ({warnings[0]})" if warnings else "")
    except BaseException:
        writer.abandon()
        raise
    finally:
        mujoco.set_mju_user_warning(previous)
    # An unstable run's log is kept (for a look at what went wrong) but never among the data.
    writer.close(summary={"sweep": job.id, "excluded": bool(reason), "reason": reason})
    result = JobResult(id=job.id, samples=samples, spec_hash=spec_hash(spec), reason=reason)
    if root is None:
        result.log_bytes = tmp.read_bytes()
        tmp.unlink()
        os.rmdir(tmpdir)
    else:
        place_log(tmp, Path(root), job.relpath, excluded=bool(reason))
    result.wall_s, result.cpu_s = time.perf_counter() - start, time.process_time() - cpu  # the log's writing too
    return result


def place_log(src: Path, root: Path, relpath: str, excluded: bool) -> Path:
    final = root / (EXCLUDED_DIR if excluded else LOGS_DIR) / relpath
    final.parent.mkdir(parents=True, exist_ok=True)
    os.replace(src, final)
    return final


def write_log_bytes(data: bytes, root: Path, relpath: str, excluded: bool) -> Path:
    """A log received from a remote worker, written where place_log puts a local one."""
    return write_bytes(root / (EXCLUDED_DIR if excluded else LOGS_DIR) / relpath, data)


def load_job(job: SweepJob, root: str) -> JobResult:
    """A sweep finished by an earlier run, read back from its log (the source of truth)."""
    return load_logged(job, root, samples_from_log, "sweep")


def load_logged(job, root: str, read, what: str) -> JobResult:
    """A job finished by an earlier run, its samples `read(path)` back from its log; an excluded
    one with the reason its log gives."""
    try:
        return _load_logged(job, Path(root), read)
    except Exception as exc:  # a log damaged after it was written (they are only ever renamed complete)
        path = job_log(job, Path(root))
        detail = str(exc).removeprefix(f"{path}: ") if isinstance(exc, LogError) else f"{type(exc).__name__}: {exc}"
        raise LogError(f"{path}: unreadable {what} log ({detail}); delete it and build again to simulate "
                       f"that {what} anew") from None


def job_log(job, root: Path) -> Path:
    """Where a finished job's log is: logs/, or excluded/ for one that went unstable."""
    path = root / LOGS_DIR / job.relpath
    return path if path.exists() else root / EXCLUDED_DIR / job.relpath


def _load_logged(job, root: Path, read) -> JobResult:
    # The samples are read back from the log's sample topics (any log format: they are the arrays,
    # bit for bit), not re-simulated: resuming a build costs a read per job, not a simulation.
    path = root / LOGS_DIR / job.relpath
    if path.exists():
        run = LogReader(path).metadata().get("mjsoft.run", {})
        return JobResult(id=job.id, samples=read(path), spec_hash=run.get("spec_hash", ""), loaded=True)
    path = root / EXCLUDED_DIR / job.relpath
    summary = LogReader(path).metadata().get("mjsoft.summary", {})
    reason = json.loads(summary.get("reason", '"unstable (no reason logged)"'))
    run = LogReader(path).metadata().get("mjsoft.run", {})
    return JobResult(id=job.id, samples=None, spec_hash=run.get("spec_hash", ""), reason=reason, loaded=True)


def job_done(job, root: Path) -> bool:
    return (root / LOGS_DIR / job.relpath).exists() or (root / EXCLUDED_DIR / job.relpath).exists()


def replay_sweep(path: str | Path) -> SweepSamples:
    """The samples of a dataset sweep, made again from its log alone: its state stream (the run
    re-simulated from its keyframes and controls), attached spec and metadata (protocol, noise
    bounds, the seed's spawn key, from which the noise draws are made again). Equal to the logged
    samples bit for bit; together with `mjsoft replay --check` (the re-simulation compared with the
    logged keyframes) this shows that the log is enough to reproduce the sweep.
    """
    reader = LogReader(path)
    config = json.loads(reader.metadata()["mjsoft.run"]["config"])
    seq = np.random.SeedSequence(config["dataset_seed"], spawn_key=tuple(config["seed_spawn_key"]))
    _, noise_seq = seq.spawn(2)
    return samples_from_states(reader, config["segments"], SweepProtocol(**config["protocol"]),
                               SensorNoise(**config["noise"]), np.random.default_rng(noise_seq))
