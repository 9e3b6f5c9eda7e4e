"""Experiment seeds kept apart from the training data's.

A dataset sweep draws its arm and noise from SeedSequence(dataset seed, (configuration, swept
segments, split, index)) (mjsoft.datasets.jobs); an experiment draws from SeedSequence(seed,
(stable_key(EXPERIMENT), ...)), a key no dataset uses, and refuses a seed that any shipped
dataset task or the datasets behind its models were built with, so that the arms it controls
are never those a model was trained or validated on.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np

from mjsoft.datasets.jobs import stable_key
from mjsoft.errors import UsageError
from mjsoft.spec.reference import TASKS_DIR


def training_seeds(datasets: Iterable[str | Path] = ()) -> dict[int, str]:
    """Seed -> where it comes from: every shipped dataset task's seed, and each dataset's own (its manifest)."""
    from mjsoft.datasets import load_task
    from mjsoft.spec.arm import SpecError

    out: dict[int, str] = {}
    for path in sorted(TASKS_DIR.glob("*.toml")):
        try:
            task = load_task(path)
        except (SpecError, OSError, KeyError, TypeError):
            continue  # not a dataset task (the compare tasks)
        out.setdefault(int(task.seed), f"tasks/{path.name}")
    for folder in datasets:
        manifest = Path(folder) / "manifest.json"
        try:
            seed = json.loads(manifest.read_text())["seed"]
        except (OSError, ValueError, KeyError):
            continue
        out.setdefault(int(seed), str(folder))
    return out


def model_datasets(models) -> list[str]:
    """The dataset folders the checkpoints' metadata name."""
    return sorted({m.meta["dataset"]["path"] for m in models if m is not None and "dataset" in m.meta})


def check_seed(seed: int, datasets: Iterable[str | Path] = (), flag: str = "--seed") -> None:
    used = training_seeds(datasets)
    if seed in used:
        raise UsageError(f"{flag}: {seed} is the seed of the training data in {used[seed]}; give another, so that "
                         f"the experiment's arms are fresh")


def experiment_seed(seed: int, experiment: str, *key: str | int) -> np.random.SeedSequence:
    """The SeedSequence of one part of an experiment (names become stable integers)."""
    parts = tuple(stable_key(k) if isinstance(k, str) else int(k) for k in key)
    return np.random.SeedSequence(seed, spawn_key=(stable_key(experiment),) + parts)


__all__ = ["check_seed", "experiment_seed", "model_datasets", "training_seeds"]
