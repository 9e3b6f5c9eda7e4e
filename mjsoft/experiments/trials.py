"""Fresh sweeps outside a dataset's splits: the classification trials and the payload sweeps.

A trial is a dataset sweep job (mjsoft.datasets.jobs.SweepJob) under a split name of its own
("trial", "payload-train", ...): its randomized arm and noise come from the SeedSequence keyed by
(seed, configuration, swept segments, split, index), so streams of another split name never
meet those of the dataset's "train" and "validation" (the key differs). Each runs through
`run_job`, i.e. mjsoft.experiments.sweeps.run_sweep (and so mjsoft.sim.rollout), and is logged
to ROOT/logs/CONFIG/KEY/SPLIT/INDEX.mcap like every dataset sweep; a log already there is read
back instead of simulated again, so an interrupted experiment resumes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjsoft.datasets.backends import LocalBackend, bind
from mjsoft.datasets.builder import actuator_column
from mjsoft.datasets.jobs import JobResult, SweepJob, job_done, load_job, run_job


def run_trials(jobs: list[SweepJob], root: str | Path, workers: int | None = None, progress: bool = True,
               desc: str = "trials") -> dict[str, JobResult]:
    """Run (or read back) every job; results by job id. Unstable sweeps come back with samples None."""
    from tqdm import tqdm

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    done = [j for j in jobs if job_done(j, root)]
    todo = [j for j in jobs if not job_done(j, root)]
    results: dict[str, JobResult] = {}
    with tqdm(total=len(jobs), desc=desc, unit="sweep", disable=not progress, dynamic_ncols=True) as bar:
        for result in LocalBackend(workers).run(bind(load_job, root=str(root)), done):
            results[result.id] = result
            bar.update(1)
        for result in LocalBackend(workers).run(bind(run_job, root=str(root)), todo):
            results[result.id] = result
            bar.update(1)
    return results


def swept_readings(job: SweepJob, result: JobResult) -> tuple[np.ndarray, np.ndarray]:
    """(u, kappa) of the job's first swept segment: sensor pressure of its swept actuator (Pa) and
    its motion-capture curvature (1/m), as the dataset arrays hold them."""
    segment = job.segments[0]
    column = actuator_column(job.spec, segment, job.protocol.actuator)
    return result.samples.sensor[:, column], result.samples.curvature[:, segment]
