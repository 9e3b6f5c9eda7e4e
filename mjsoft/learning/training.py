"""The one training loop: Adam, minibatches, early stopping on the validation loss, resumable.

    result = fit(module, loss, epoch_data, validation, options, state_path, identity)

`epoch_data(epoch)` gives that epoch's training tensors (x, y): the classifiers add freshly
stitched sweeps every epoch (Algorithm 1). The validation tensors only decide when to stop and
which weights to keep (those of the epoch with the lowest validation loss, as Keras's
EarlyStopping(restore_best_weights=True)).

Reproducible and resumable, bit for bit on the CPU:
- every random draw of epoch k (the shuffle, dropout, the stitched sweeps) comes from a seed
  derived from (seed, k) alone, not from the state of a generator that ran before;
- after every epoch the whole state (weights, best weights, Adam's moments and step counts, the
  history and the early-stopping counters) is written to `state_path` atomically; a run stopped
  by Ctrl-C or SIGKILL and started again with the same command goes on from the last epoch and
  ends with the weights of an uninterrupted run (tests/test_learning.py kills one to check);
- torch runs on `threads` threads (1 by default: these networks are too small to gain from more,
  and the thread count can change the order of floating-point sums). A state file written for
  another model, dataset or set of options is refused.
"""

from __future__ import annotations

import copy
import hashlib
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import torch

from mjsoft.errors import UsageError
from mjsoft.learning.checkpoint import CheckpointError, read_tensors, write_tensors

STATE_FILE = "training.safetensors"
STATE_FORMAT = 1


@dataclass(frozen=True)
class TrainingOptions:
    """Optimizer and stopping rule. Defaults: 001's Adam; epochs per model (500 classifiers, 200 load models)."""

    epochs: int = 500
    patience: int = 30  # epochs without a better validation loss before stopping
    batch_size: int = 64
    learning_rate: float = 1e-3
    seed: int = 0
    threads: int = 1
    clip_norm: float = 1.0  # gradient norm clip (0: none); ReLU recurrences can otherwise blow up
    # Keras's ReduceLROnPlateau: after every `reduce_lr_after` epochs without a better validation
    # loss, the step size times `reduce_lr_factor` (0: never). SGD noise at a fixed step keeps
    # the weights jittering around the optimum; the load networks use it.
    reduce_lr_after: int = 0
    reduce_lr_factor: float = 0.5
    # Which weights the run ends with: "best" (the epoch of lowest validation loss, Keras's
    # restore_best_weights=True) or "last" (Keras's default). With a small, noisy validation split
    # and a decaying step, the last weights are the converged ones and the best a lucky dip.
    keep: str = "best"

    def __post_init__(self):
        for name in ("epochs", "batch_size", "threads"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise UsageError(f"--{name.replace('_', '-')}: must be an integer >= 1, got {value!r}")
        if isinstance(self.patience, bool) or not isinstance(self.patience, int) or self.patience < 1:
            raise UsageError(f"--patience: must be an integer >= 1, got {self.patience!r}")
        if not self.learning_rate > 0:
            raise UsageError(f"--learning-rate: must be > 0, got {self.learning_rate!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise UsageError(f"--seed: must be an integer >= 0, got {self.seed!r}")
        if not self.clip_norm >= 0:
            raise UsageError(f"clip_norm: must be >= 0, got {self.clip_norm!r}")
        if self.keep not in ("best", "last"):
            raise UsageError(f"keep: 'best' or 'last', got {self.keep!r}")
        if self.reduce_lr_after < 0 or not 0 < self.reduce_lr_factor <= 1:
            raise UsageError(f"reduce_lr_after >= 0 and reduce_lr_factor in (0, 1], got {self.reduce_lr_after!r}, "
                             f"{self.reduce_lr_factor!r}")

    def identity(self) -> dict:
        """What a resumed run must share with the one it resumes (the schedule only when it is on, so
        that states written before the schedule existed still resume)."""
        d = asdict(self)
        if not self.reduce_lr_after:
            d.pop("reduce_lr_after"), d.pop("reduce_lr_factor")
        if self.keep == "best":
            d.pop("keep")
        return d


@dataclass
class FitResult:
    history: list[dict]  # per epoch: epoch, train_loss, validation_loss (and any extra metrics)
    best_epoch: int  # 1-based epoch whose weights were kept: "epochs to convergence"
    epochs_run: int
    wall_s: float  # training time (summed over resumed runs)
    cpu_s: float  # CPU time of the training process (likewise)
    resumed_from: int = 0  # epochs already done when this call started
    stopped_early: bool = False
    threads: int = 1
    extra: dict = field(default_factory=dict)


def epoch_seed(seed: int, epoch: int, stream: str) -> int:
    """A 63-bit seed for one random stream of one epoch, from (seed, epoch) alone."""
    key = int.from_bytes(hashlib.sha256(stream.encode()).digest()[:4], "little")
    return int(np.random.SeedSequence(seed, spawn_key=(key, epoch)).generate_state(2, np.uint64)[0] >> np.uint64(1))


def identity_hash(identity: dict) -> str:
    return hashlib.sha256(json.dumps(identity, sort_keys=True, default=str).encode()).hexdigest()[:16]


def fit(module: torch.nn.Module, loss: Callable, epoch_data: Callable[[int], tuple[torch.Tensor, torch.Tensor]],
        validation: tuple[torch.Tensor, torch.Tensor], options: TrainingOptions, state_path: str | Path,
        identity: dict, progress: bool = True, desc: str = "training",
        metrics: Callable[[torch.nn.Module], dict] | None = None,
        on_epoch: Callable[[dict], None] | None = None) -> FitResult:
    """Train `module` in place; at the end it holds the best weights. See the module docstring.

    `on_epoch(record)` is called after each epoch's state is saved, with that epoch's history
    record (a hyperparameter search reports it, and may stop the run by raising: the saved state
    then ends with that epoch).
    """
    state_path = Path(state_path)
    ident = identity_hash({"identity": identity, "options": options.identity()})
    previous_threads = torch.get_num_threads()
    torch.set_num_threads(options.threads)
    try:
        return _fit(module, loss, epoch_data, validation, options, state_path, ident, progress, desc, metrics,
                    on_epoch)
    finally:
        torch.set_num_threads(previous_threads)


def _fit(module, loss, epoch_data, validation, options, state_path, ident, progress, desc, metrics,
         on_epoch=None) -> FitResult:
    optimizer = torch.optim.Adam(module.parameters(), lr=options.learning_rate)
    history: list[dict] = []
    best_state = copy.deepcopy(module.state_dict())
    best_loss, best_epoch, bad, epoch, done = float("inf"), 0, 0, 0, False
    wall, cpu = 0.0, 0.0
    if state_path.exists():
        saved = _load_state(state_path, ident, module, optimizer)
        history, best_state = saved["history"], saved["best"]
        best_loss, best_epoch, bad, epoch = saved["best_loss"], saved["best_epoch"], saved["bad"], saved["epoch"]
        wall, cpu, done = saved["wall_s"], saved["cpu_s"], saved["done"]
    resumed_from = epoch
    x_val, y_val = validation

    from tqdm import tqdm

    bar = tqdm(total=options.epochs, initial=epoch, desc=desc, unit="epoch", disable=not progress or done,
               dynamic_ncols=True, leave=True)
    try:
        while not done:
            start, start_cpu = time.perf_counter(), time.process_time()
            epoch += 1
            x, y = epoch_data(epoch)
            torch.manual_seed(epoch_seed(options.seed, epoch, "dropout"))
            order = torch.randperm(x.shape[0], generator=torch.Generator().manual_seed(
                epoch_seed(options.seed, epoch, "shuffle")))
            module.train()
            total, count = 0.0, 0
            for first in range(0, x.shape[0], options.batch_size):
                batch = order[first:first + options.batch_size]
                optimizer.zero_grad(set_to_none=True)
                value = loss(module(x[batch]), y[batch])
                value.backward()
                if options.clip_norm > 0:
                    torch.nn.utils.clip_grad_norm_(module.parameters(), options.clip_norm)
                optimizer.step()
                total += float(value.detach()) * len(batch)
                count += len(batch)
            val_loss = evaluate_loss(module, loss, x_val, y_val)
            record = {"epoch": epoch, "train_loss": total / max(count, 1), "validation_loss": val_loss}
            if metrics is not None:
                record.update(metrics(module))
            history.append(record)
            if val_loss < best_loss:
                best_loss, best_epoch, bad = val_loss, epoch, 0
                best_state = copy.deepcopy(module.state_dict())
            else:
                bad += 1
                if options.reduce_lr_after and bad % options.reduce_lr_after == 0:
                    for group in optimizer.param_groups:
                        group["lr"] *= options.reduce_lr_factor
            done = bad >= options.patience or epoch >= options.epochs
            wall += time.perf_counter() - start
            cpu += time.process_time() - start_cpu
            _save_state(state_path, ident, module, optimizer, best_state, history, best_loss, best_epoch, bad,
                        epoch, wall, cpu, done)
            bar.update(1)
            bar.set_postfix_str(f"loss {record['train_loss']:.4g} val {val_loss:.4g} best {best_epoch}")
            if on_epoch is not None:
                on_epoch(record)
    finally:
        bar.close()
    if options.keep == "best":
        module.load_state_dict(best_state)
    else:
        best_epoch = epoch
    module.eval()
    return FitResult(history=history, best_epoch=best_epoch, epochs_run=epoch, wall_s=wall, cpu_s=cpu,
                     resumed_from=resumed_from, stopped_early=epoch < options.epochs, threads=options.threads)


def evaluate_loss(module: torch.nn.Module, loss: Callable, x: torch.Tensor, y: torch.Tensor,
                  batch: int = 1024) -> float:
    module.eval()
    total = 0.0
    with torch.no_grad():
        for first in range(0, x.shape[0], batch):
            total += float(loss(module(x[first:first + batch]), y[first:first + batch])) * len(y[first:first + batch])
    return total / max(x.shape[0], 1)


# --- the state file ------------------------------------------------------------------------------------


def _save_state(path, ident, module, optimizer, best_state, history, best_loss, best_epoch, bad, epoch, wall, cpu,
                done) -> None:
    tensors = {f"model.{k}": v for k, v in module.state_dict().items()}
    tensors.update({f"best.{k}": v for k, v in best_state.items()})
    opt = optimizer.state_dict()
    for index, state in opt["state"].items():
        for key, value in state.items():
            tensors[f"optim.{index}.{key}"] = torch.as_tensor(value)
    meta = {"format": STATE_FORMAT, "identity_hash": ident, "epoch": epoch, "best_epoch": best_epoch,
            "best_loss": best_loss, "bad": bad, "done": done, "wall_s": wall, "cpu_s": cpu, "history": history,
            "param_groups": opt["param_groups"]}
    # No fsync per epoch: the rename is atomic, and a killed process loses nothing it wrote.
    write_tensors(path, tensors, meta, fsync=done)


def _load_state(path, ident, module, optimizer) -> dict:
    tensors, meta = read_tensors(path)
    if meta.get("format") != STATE_FORMAT or meta.get("identity_hash") != ident:
        raise CheckpointError(f"--out {path.parent}: holds the training of another model, dataset or options "
                              f"({path.name}); give another --out, or delete {path} to start over")
    module.load_state_dict({k[len("model."):]: v for k, v in tensors.items() if k.startswith("model.")})
    best = {k[len("best."):]: v for k, v in tensors.items() if k.startswith("best.")}
    state: dict[int, dict] = {}
    for key, value in tensors.items():
        if key.startswith("optim."):
            _, index, name = key.split(".", 2)
            state.setdefault(int(index), {})[name] = value
    if state:
        optimizer.load_state_dict({"state": state, "param_groups": meta["param_groups"]})
    return {**meta, "best": best}
