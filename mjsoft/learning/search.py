"""003's hyperparameter search (section 3.3, "Bayesian optimization") through Optuna: seeded, resumable.

    result = search_map(data, out="runs/kinematics/search/inverse", trials=50, seed=0)
    result.best.architecture, result.best.learning_rate

003's search space, one trial one network:

    LSTM layers [1, 4]   LSTM nodes [16, 128] (one count for every layer, as 003's tables give them)
    NN layers   [1, 4]   NN nodes   [8, 128]  (each layer its own)
    learning rate [1e-4, 1e-2], log-uniform

Optuna's TPE sampler (its Bayesian optimization) proposes each trial; a trial trains with the
one training loop (mjsoft.learning.training.fit: Adam, early stopping) for at most
`options.epochs`, reporting its validation loss every epoch, and Optuna's median pruner stops a
trial whose loss is worse than the median of the earlier trials at the same epoch. A trial's
value is its lowest validation loss (the MSE of the normalized outputs).

Reproducible and resumable: the study lives in OUT/study.journal (Optuna's JournalStorage, a
file written as it goes) and each trial's training in OUT/trials/KEY/ (KEY from its parameters:
fit's own resumable state). The sampler of the n-th finished trial is seeded from (seed, n)
alone, and what it proposes depends only on the trials finished before it, so a search stopped
and started again proposes what an uninterrupted one would: a trial the interruption caught
running is marked failed and its parameters are run again (its training resuming where it
stopped), and every later trial follows as before.
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from mjsoft.errors import MissingDependency
from mjsoft.learning.kinematics import Architecture, MapData, fit_map
from mjsoft.learning.training import TrainingOptions

STUDY_FILE = "study.journal"
# 003's table
LSTM_LAYERS, LSTM_UNITS = (1, 4), (16, 128)
DENSE_LAYERS, DENSE_UNITS = (1, 4), (8, 128)
LEARNING_RATE = (1e-4, 1e-2)


def _optuna():
    try:
        import optuna
    except ImportError:
        raise MissingDependency("the hyperparameter search needs Optuna: pip install 'mjsoft[search]'") from None
    optuna.logging.set_verbosity(logging.WARNING)
    return optuna


@dataclass(frozen=True)
class Trial:
    number: int
    state: str  # COMPLETE | PRUNED | FAIL | RUNNING
    value: float | None
    architecture: Architecture | None
    learning_rate: float | None
    epochs: int
    cpu_s: float
    wall_s: float

    def describe(self) -> dict:
        return {"number": self.number, "state": self.state, "value": self.value,
                "architecture": None if self.architecture is None else self.architecture.describe(),
                "learning_rate": self.learning_rate, "epochs": self.epochs, "cpu_s": self.cpu_s,
                "wall_s": self.wall_s}


@dataclass(frozen=True)
class SearchResult:
    best: Trial
    trials: tuple[Trial, ...]
    path: Path

    def describe(self) -> dict:
        finished = [t for t in self.trials if t.state in ("COMPLETE", "PRUNED")]
        return {"best": self.best.describe(), "trials": [t.describe() for t in self.trials],
                "finished": len(finished), "pruned": sum(t.state == "PRUNED" for t in self.trials),
                "cpu_s": float(sum(t.cpu_s for t in self.trials)), "wall_s": float(sum(t.wall_s for t in self.trials)),
                "study": str(self.path / STUDY_FILE)}


def params_architecture(params: dict) -> Architecture:
    return Architecture(int(params["lstm_layers"]), int(params["lstm_units"]),
                        tuple(int(params[f"dense_{i}"]) for i in range(int(params["dense_layers"]))))


def _suggest(trial) -> tuple[Architecture, float]:
    trial.suggest_int("lstm_layers", *LSTM_LAYERS)
    trial.suggest_int("lstm_units", *LSTM_UNITS)
    n = trial.suggest_int("dense_layers", *DENSE_LAYERS)
    for i in range(n):
        trial.suggest_int(f"dense_{i}", *DENSE_UNITS)
    lr = trial.suggest_float("learning_rate", *LEARNING_RATE, log=True)
    return params_architecture(trial.params), lr


def _key(params: dict) -> str:
    return hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()[:12]


def _sampler_seed(seed: int, finished: int) -> int:
    return int(np.random.SeedSequence(seed, spawn_key=(finished,)).generate_state(1)[0])


def _trial(t) -> Trial:
    arch = params_architecture(t.params) if "learning_rate" in t.params else None
    return Trial(number=t.number, state=t.state.name, value=t.value, architecture=arch,
                 learning_rate=t.params.get("learning_rate"), epochs=int(t.user_attrs.get("epochs", 0)),
                 cpu_s=float(t.user_attrs.get("cpu_s", 0.0)), wall_s=float(t.user_attrs.get("wall_s", 0.0)))


def search_map(data: MapData, out: str | Path, trials: int, seed: int = 0,
               options: TrainingOptions = TrainingOptions(epochs=40, patience=8, batch_size=64),
               startup: int = 5, warmup: int = 5, source: dict | None = None, progress: bool = True,
               echo=print) -> SearchResult:
    """Run (or resume) `trials` trials of 003's search on one map's data; see the module docstring.

    `startup`: trials drawn at random before TPE models the others (and before the pruner
    prunes); `warmup`: epochs every trial runs before it may be pruned.
    """
    optuna = _optuna()
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend
    from optuna.trial import TrialState

    if trials < 1:
        raise ValueError(f"trials: must be >= 1, got {trials}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(out / STUDY_FILE)))
    study = optuna.create_study(study_name=data.kmap.name, storage=storage, direction="minimize",
                                load_if_exists=True,
                                pruner=optuna.pruners.MedianPruner(n_startup_trials=startup, n_warmup_steps=warmup))
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING, TrialState.WAITING)):
        if t.state == TrialState.RUNNING:  # caught by an interruption: run its parameters again
            study.tell(t.number, state=TrialState.FAIL)
            if "learning_rate" in t.params:
                study.enqueue_trial(t.params)
            echo(f"search {data.kmap.name}: trial {t.number} was interrupted; its parameters run again")
    source = source or {}

    def finished() -> int:
        return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))

    while (done := finished()) < trials:
        # The sampler of the n-th finished trial, seeded from (seed, n): resuming proposes the same.
        study.sampler = optuna.samplers.TPESampler(seed=_sampler_seed(seed, done), n_startup_trials=startup)
        trial = study.ask()
        arch, lr = _suggest(trial)
        folder = out / "trials" / _key(trial.params)
        spent = {"cpu": 0.0, "wall": 0.0, "epochs": 0}
        clock = [time.process_time(), time.perf_counter()]

        def report(record: dict) -> None:
            now = [time.process_time(), time.perf_counter()]
            spent["cpu"] += now[0] - clock[0]
            spent["wall"] += now[1] - clock[1]
            clock[:] = now
            spent["epochs"] = record["epoch"]
            trial.report(record["validation_loss"], record["epoch"])
            if trial.should_prune():
                raise optuna.TrialPruned()

        echo(f"search {data.kmap.name}: trial {done + 1}/{trials} (#{trial.number}) {arch.describe()} lr {lr:.2e}")
        state, value = TrialState.COMPLETE, None
        try:
            _, result = fit_map(data, arch, replace(options, learning_rate=lr), folder, source, progress,
                                on_epoch=report)
            value = min(h["validation_loss"] for h in result.history)
            if not np.isfinite(value):  # diverged: counted as pruned (a NaN would fail it, and rerun it forever)
                state, value = TrialState.PRUNED, None
        except optuna.TrialPruned:
            state = TrialState.PRUNED
        trial.set_user_attr("cpu_s", spent["cpu"])
        trial.set_user_attr("wall_s", spent["wall"])
        trial.set_user_attr("epochs", spent["epochs"])
        study.tell(trial, value, state=state)
    all_trials = tuple(_trial(t) for t in study.get_trials(deepcopy=False))
    complete = [t for t in all_trials if t.state == "COMPLETE"]
    best = min(complete, key=lambda t: t.value)
    return SearchResult(best=best, trials=all_trials, path=out)


__all__ = ["DENSE_LAYERS", "DENSE_UNITS", "LEARNING_RATE", "LSTM_LAYERS", "LSTM_UNITS", "STUDY_FILE",
           "SearchResult", "Trial", "params_architecture", "search_map"]
