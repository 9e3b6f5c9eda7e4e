"""001 Experiment 1: classify the arm configuration from one calibration sweep of its base segment.

    result = run_classification("experiment1")         # or "experiment1-water", or a task path

1. builds the task's dataset, or reuses a complete one of the same identity (task content, seed,
   mjsoft and MuJoCo versions): DATASET defaults to datasets/TASK-seedS-HASH, HASH the first 8
   hex digits of that identity, so a changed model (another medium, new fluid forces) gets a
   fresh folder by itself;
2. trains the LSTM (Table I) and the fully connected classifier (Table II) on it, or resumes
   them (runs/classify-TASK-HASH/lstm, .../fc);
3. runs `trials` classification trials per configuration: each a fresh sweep of a freshly
   randomized arm (split "trial": seeds disjoint from training and validation, and checked
   against the dataset's arm hashes), logged as MCAP under .../trials/;
4. scores both classifiers on the trials (precision and recall per class and mean, 001 eqs.
   9-10), beside 001's Table IV, and draws the confusion matrices (.../confusion.png).
"""

from __future__ import annotations

import os
import resource
import time
from pathlib import Path

import numpy as np

from mjsoft.datasets import build_dataset, load_task, read_manifest
from mjsoft.datasets.builder import identity, identity_hash
from mjsoft.datasets.jobs import SweepJob
from mjsoft.errors import UsageError
from mjsoft.experiments.trials import run_trials, swept_readings
from mjsoft.learning.classifier import DEFAULT_STITCHED, classifier_options, train_classifier
from mjsoft.learning.metrics import confusion_matrix, precision_recall
from mjsoft.learning.plots import plot_confusions
from mjsoft.learning.training import TrainingOptions
from mjsoft.spec.reference import resolve_task_path

TRIAL_SPLIT = "trial"
ARCHS = ("lstm", "fc")
LABELS = {"lstm": "LSTM (Table I)", "fc": "Fully connected (Table II)"}

# 001 Table IV (precision and recall on 25 trials per configuration) and IV-B (parameters, epochs).
PAPER = {
    "fc": {"parameters": 250883, "epochs": 326,
           "precision": {"mean": 0.9485, "80-65-50": 1.0, "80-65-35": 0.8889, "80-50-35": 0.9565},
           "recall": {"mean": 0.9467, "80-65-50": 1.0, "80-65-35": 0.96, "80-50-35": 0.88}},
    "lstm": {"parameters": 11373, "epochs": 287,
             "precision": {"mean": 0.9733, "80-65-50": 1.0, "80-65-35": 0.96, "80-50-35": 0.96},
             "recall": {"mean": 0.9733, "80-65-50": 1.0, "80-65-35": 0.96, "80-50-35": 0.96}},
}


def default_folders(task_path, seed: int | None = None) -> tuple[Path, Path]:
    """(dataset folder, run folder) for a task: keyed by the dataset identity (module docstring)."""
    task = load_task(resolve_task_path(task_path))
    seed = task.seed if seed is None else seed
    key = identity_hash(identity(task, seed))[:8]
    return Path("datasets") / f"{task.name}-seed{seed}-{key}", Path("runs") / f"classify-{task.name}-{key}"


def experiment_inputs(task_path, seed: int | None, dataset: str | Path | None, trials: int):
    """(task file, task, seed, dataset folder, default run folder) of an Experiment 1 run: the
    task's seed and the dataset identity's folders where none are given."""
    if trials < 1:
        raise UsageError(f"--trials: must be >= 1, got {trials}")
    task_file = resolve_task_path(task_path)
    task = load_task(task_file)
    seed = task.seed if seed is None else seed
    default_dataset, default_out = default_folders(task_file, seed)
    return task_file, task, seed, Path(dataset) if dataset is not None else default_dataset, default_out


def ensure_dataset(task, seed: int, folder: Path, workers: int | None, progress: bool, echo) -> Path:
    """Reuse a complete dataset of this identity in `folder`, or build (resume) it there."""
    ident_hash = identity_hash(identity(task, seed))
    if (folder / "manifest.json").exists():
        m = read_manifest(folder)
        if m.get("status") == "complete" and m.get("identity_hash") == ident_hash and m.get("limit") is None:
            echo(f"dataset: reusing {folder}")
            return folder
    echo(f"dataset: building {folder}")
    build_dataset(task, folder, seed=seed, workers=workers, progress=progress, echo=echo)
    return folder


def trial_jobs(task, seed: int, trials: int) -> list[SweepJob]:
    """`trials` fresh sweeps per configuration, with the task's protocol, spread and noise."""
    jobs = []
    for ci, conf in enumerate(task.configurations):
        segments = conf.sweeps[0]
        for index in range(trials):
            jobs.append(SweepJob(configuration=ci, configuration_name=conf.name, spec=conf.spec, segments=segments,
                                 key=conf.sweep_key(segments), split=TRIAL_SPLIT, index=index, seed=seed,
                                 protocol=task.protocol, variation=task.variation, noise=task.noise,
                                 display_rate=task.log.display_rate, compression=task.log.compression))
    return jobs


def run_classification(task_path="experiment1", *, dataset: str | Path | None = None, out: str | Path | None = None,
                       trials: int = 25, seed: int | None = None, training_seed: int = 0, workers: int | None = None,
                       stitched: int = DEFAULT_STITCHED, options: dict[str, TrainingOptions] | None = None,
                       progress: bool = True, echo=print) -> dict:
    """Experiment 1 (module docstring). Returns the JSON-able result (see `result_json`)."""
    task_file, task, seed, dataset, default_out = experiment_inputs(task_path, seed, dataset, trials)
    out = Path(out) if out is not None else default_out
    ensure_dataset(task, seed, dataset, workers, progress, echo)

    classifiers, summaries = {}, {}
    for arch in ARCHS:
        opts = (options or {}).get(arch) or classifier_options(arch, seed=training_seed)
        classifier, info = train_classifier(dataset, arch, out / arch, opts, stitched, progress=progress)
        classifiers[arch], summaries[arch] = classifier, info
        echo(f"{arch}: {info['parameters']:,} parameters, best epoch {info['epochs']} of {info['epochs_run']}, "
             f"{info['train_seconds']:.1f} s ({info['cpu_seconds']:.1f} s CPU)")

    jobs = trial_jobs(task, seed, trials)
    results = run_trials(jobs, out / "trials", workers, progress, desc="trials")
    trained_arms = _dataset_arm_hashes(dataset)
    labels, u, kappa, excluded = [], [], [], []
    for job in jobs:
        r = results[job.id]
        if r.samples is None:
            excluded.append({"id": job.id, "reason": r.reason})
            continue
        if r.spec_hash in trained_arms:
            raise UsageError(f"trial {job.id}: its arm (spec hash {r.spec_hash}) is also in the dataset; the trial "
                             f"seeds must be disjoint from training and validation")
        a, b = swept_readings(job, r)
        labels.append(job.configuration), u.append(a), kappa.append(b)
    labels, u, kappa = np.array(labels), np.array(u), np.array(kappa)
    names = classifiers["lstm"].classes
    scores, matrices, timings = {}, {}, {}
    for arch, clf in classifiers.items():
        start = time.perf_counter()
        predicted = np.array([clf.classify_index(u[i], kappa[i]) for i in range(len(labels))])
        timings[arch] = (time.perf_counter() - start) / max(len(labels), 1)
        matrices[arch] = confusion_matrix(labels, predicted, len(names))
        scores[arch] = precision_recall(matrices[arch], names)
    plot_confusions({LABELS[a]: matrices[a] for a in ARCHS}, names, out / "confusion.png",
                    f"{task.name}: {trials} trials per configuration ({task.configurations[0].spec.medium.kind})")
    return result_json(task, dataset, out, trials, summaries, scores, timings, excluded)


def _dataset_arm_hashes(dataset: Path) -> set[str]:
    from mjsoft.datasets import read_npz

    hashes = set()
    for split in ("train", "validation"):
        hashes.update(str(h) for h in read_npz(dataset / f"{split}.npz")["spec_hash"])
    return hashes


def result_json(task, dataset, out, trials, summaries, scores, timings, excluded) -> dict:
    classifiers = {}
    for arch in ARCHS:
        s = scores[arch]
        classifiers[arch] = {**summaries[arch], "precision": s["precision"], "recall": s["recall"],
                             "accuracy": s["accuracy"], "confusion": s["confusion"],
                             "classify_seconds_per_sweep": timings[arch]}
    return {"task": task.name, "medium": task.configurations[0].spec.medium.kind, "dataset": str(dataset),
            "run": str(out), "classifiers": classifiers, "trials_per_configuration": trials,
            "excluded_trials": excluded, "paper": PAPER, "machine": machine_note()}


def machine_note() -> dict:
    """How loaded the machine was when the figures were taken (timings depend on it)."""
    load = os.getloadavg()
    return {"cpus": os.cpu_count(), "load_average_1_5_15": [round(v, 2) for v in load],
            "max_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)}


def table_iv(result: dict) -> str:
    """Table IV of this run beside 001's, as text."""
    names = [k for k in result["classifiers"]["lstm"]["precision"] if k != "mean"]
    head = f"{'':36}" + "".join(f"{'P ' + n:>12}" for n in ["mean"] + names) + \
        "".join(f"{'R ' + n:>12}" for n in ["mean"] + names) + f"{'params':>10}{'epochs':>8}{'train s':>9}"
    lines = [head]
    for arch in ARCHS:
        for who, row in (("mjsoft", result["classifiers"][arch]), ("001", result["paper"][arch])):
            cells = "".join(f"{100 * row['precision'][n]:11.2f}%" for n in ["mean"] + names)
            cells += "".join(f"{100 * row['recall'][n]:11.2f}%" for n in ["mean"] + names)
            train = f"{row['train_seconds']:9.1f}" if "train_seconds" in row else f"{'':>9}"
            lines.append(f"{LABELS[arch] + ', ' + who:36}{cells}{row['parameters']:>10,}{row['epochs']:>8}{train}")
    return "\n".join(lines)
