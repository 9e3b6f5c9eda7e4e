"""The load-state classifier of 001 (section III-A, Experiment 1): one base-segment sweep -> its arm.

    clf = load_checkpoint("runs/classify/lstm")      # a Classifier, on the CPU
    clf.classify(u, kappa)                           # -> "80-65-35" (u in Pa, kappa in 1/m, 100 samples)
    clf.probabilities(u, kappa)                      # -> (3,) softmax, in the order of clf.classes
    clf.classify_index(u, kappa)                     # -> 1, the index into clf.classes

u is the base segment's sensor pressure and kappa its motion-capture curvature at each sample of
one calibration sweep (the datasets' `u` and `kappa`); (sweeps, samples) arrays give one answer
per sweep. The load state of every segment follows from the configuration (001 III-A). A sweep
with NaN, the wrong number of samples or in the wrong units is refused (mjsoft.learning.data).

Training (`train_classifier`, `mjsoft train classifier`): Adam, up to 500 epochs, early stopping
on the validation loss; every epoch sees the recorded training sweeps plus `stitched` sweeps
per class made anew by Algorithm 1 (mjsoft.datasets.stitch) from that class's training sweeps.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from mjsoft.datasets import stitch
from mjsoft.errors import UsageError
from mjsoft.files import check_output_dir
from mjsoft.learning import inference
from mjsoft.learning.checkpoint import FORMAT, MODEL_FILE, versions, write_tensors
from mjsoft.learning.data import Normalization, SweepDataset, check_sweep, open_dataset, sweep_peaks
from mjsoft.learning.metrics import confusion_matrix, precision_recall
from mjsoft.learning.networks import ARCHITECTURES, count_parameters
from mjsoft.learning.training import STATE_FILE, TrainingOptions, epoch_seed, fit

DEFAULT_STITCHED = 100  # Algorithm 1 sweeps per class and epoch
# Per architecture: the LSTM's cost is in its 100-step recurrence, so it takes larger batches.
DEFAULTS = {"lstm": {"batch_size": 128, "patience": 20}, "fc": {"batch_size": 64, "patience": 20}}


def classifier_options(arch: str, **changes) -> TrainingOptions:
    """The training options of a classifier: 001's (Adam, up to 500 epochs) with this arch's batch
    size and patience; `changes` (seed, epochs, ...) override them (None: keep the default)."""
    if arch not in DEFAULTS:
        raise UsageError(f"--arch: must be one of {', '.join(DEFAULTS)}, got {arch!r}")
    given = {k: v for k, v in changes.items() if v is not None}
    return TrainingOptions(**{**DEFAULTS[arch], **given})


class Classifier:
    """A trained classifier (see the module docstring). `module` is the torch network."""

    def __init__(self, module: torch.nn.Module, meta: dict, path: Path | None = None):
        self.module = module.eval()
        self.meta = meta
        self.path = path
        arch = meta["architecture"]
        self.arch: str = arch["arch"]
        self.classes: tuple[str, ...] = tuple(arch["classes"])
        self.samples: int = arch["samples"]
        self.parameters: int = arch["parameters"]
        self.normalization = Normalization.from_dict(meta["normalization"])
        self.peaks = tuple(meta["normalization"]["peaks"])
        state = module.state_dict()
        if self.arch == "lstm":
            self._lstm = inference.StackedLSTM(inference.lstm_weights(state, "lstm1"),
                                               inference.lstm_weights(state, "lstm2"), module.lstm1.activation)
            self._head = inference.linear_layers(state, "dense")
        else:
            self._head = inference.linear_layers(state, "net")

    @classmethod
    def from_checkpoint(cls, tensors: dict, meta: dict, path: Path, device: str = "cpu") -> "Classifier":
        arch = meta["architecture"]
        module = build_module(arch["arch"], len(arch["classes"]), arch["samples"])
        module.load_state_dict(tensors)
        return cls(module.to(device), meta, path)

    def logits(self, u, kappa, where: str = "sweep") -> np.ndarray:
        u, kappa = check_sweep(u, kappa, self.samples, self.peaks, where)
        x = self.normalization.apply(np.stack([u, kappa], axis=-1)).astype(np.float32)
        single = x.ndim == 2
        if single:
            x = x[None]
        if self.arch == "lstm":
            z = inference.dense_stack(self._lstm(x), self._head)
        else:
            z = inference.dense_stack(x.reshape(x.shape[0], -1), self._head)
        return z[0] if single else z

    def probabilities(self, u, kappa) -> np.ndarray:
        """Softmax over the classes, (classes,) for one sweep or (sweeps, classes)."""
        return inference.softmax(self.logits(u, kappa).astype(np.float64))

    def classify_index(self, u, kappa):
        """Index into `classes` of the most probable class (an array for several sweeps)."""
        idx = np.argmax(self.logits(u, kappa), axis=-1)
        return int(idx) if np.ndim(idx) == 0 else idx

    def classify(self, u, kappa):
        """The configuration name ("80-65-50", ...) of one sweep, or a list of them for several."""
        idx = self.classify_index(u, kappa)
        return self.classes[idx] if isinstance(idx, int) else [self.classes[i] for i in idx]


def build_module(arch: str, classes: int, samples: int) -> torch.nn.Module:
    if arch == "lstm":
        return ARCHITECTURES["lstm"](classes=classes)
    if arch == "fc":
        return ARCHITECTURES["fc"](classes=classes, samples=samples)
    raise UsageError(f"--arch: must be one of {', '.join(ARCHITECTURES)}, got {arch!r}")


def train_classifier(dataset: str | Path, arch: str, out: str | Path, options: TrainingOptions | None = None,
                     stitched: int = DEFAULT_STITCHED, progress: bool = True) -> tuple[Classifier, dict]:
    """Train (or resume training) a classifier on a dataset; write OUT/model.safetensors.

    Returns the classifier and a summary (parameters, epochs, best epoch, wall and CPU seconds,
    validation precision and recall).
    """
    if arch not in ARCHITECTURES:
        raise UsageError(f"--arch: must be one of {', '.join(ARCHITECTURES)}, got {arch!r}")
    if stitched < 0:
        raise UsageError(f"--stitched: must be >= 0, got {stitched}")
    options = options or classifier_options(arch)
    out = check_output_dir(out, "--out")
    ds = open_dataset(dataset)
    train, val = ds.sweeps("train"), ds.sweeps("validation")
    if len(train.label) == 0 or len(val.label) == 0:
        raise UsageError(f"{ds.path}: a classifier needs training and validation sweeps of segment 0")
    classes = len(train.names)
    samples = train.u.shape[1]
    channels = train.channels
    norm = Normalization.of(channels)
    peaks = sweep_peaks(train.u, train.kappa)
    by_class = [channels[train.label == c] for c in range(classes)]
    recorded, validation = SweepDataset(channels, train.label, norm), SweepDataset(val.channels, val.label, norm)
    x_rec, y_rec, x_val, y_val = recorded.x, recorded.y, validation.x, validation.y

    def epoch_data(epoch: int):
        if stitched == 0:
            return x_rec, y_rec
        rng = np.random.default_rng(epoch_seed(options.seed, epoch, "stitch"))
        parts = [stitch(members, stitched, rng)[0] for members in by_class if len(members)]
        labels = np.concatenate([np.full(stitched, c) for c, m in enumerate(by_class) if len(m)])
        x = torch.as_tensor(norm.apply(np.concatenate(parts)), dtype=torch.float32)
        return torch.cat([x_rec, x]), torch.cat([y_rec, torch.as_tensor(labels)])

    def accuracy(module) -> dict:
        with torch.no_grad():
            pred = module(x_val).argmax(-1)
        return {"validation_accuracy": float((pred == y_val).float().mean())}

    torch.manual_seed(options.seed)
    module = build_module(arch, classes, samples)
    identity = {"kind": "classifier", "arch": arch, "dataset": ds.identity_hash, "stitched": stitched,
                "signature": ds.classifier_signature(), "normalization": "per sample"}
    out.mkdir(parents=True, exist_ok=True)
    result = fit(module, torch.nn.functional.cross_entropy, epoch_data, (x_val, y_val), options,
                 out / STATE_FILE, identity, progress=progress, desc=f"{arch} classifier", metrics=accuracy)
    meta = {
        "format": FORMAT, "kind": "classifier", "versions": versions(),
        "architecture": {"arch": arch, "classes": list(train.names), "samples": samples,
                         "activation": getattr(getattr(module, "lstm1", None), "activation", "relu"),
                         "inputs": ["u (Pa)", "kappa (1/m)"], "parameters": count_parameters(module)},
        "training": {**asdict(options), "stitched_per_class_and_epoch": stitched, "epochs_run": result.epochs_run,
                     "best_epoch": result.best_epoch, "stopped_early": result.stopped_early,
                     "resumed_from": result.resumed_from,
                     "train_seconds": result.wall_s, "cpu_seconds": result.cpu_s, "history": result.history,
                     "recorded_sweeps": int(len(train.label)), "validation_sweeps": int(len(val.label))},
        "dataset": {"path": str(ds.path), "identity_hash": ds.identity_hash, "medium": ds.medium,
                    "signature": ds.classifier_signature()},
        "normalization": {"per": "sample", **norm.to_dict(), "peaks": list(peaks)},
    }
    classifier = Classifier(module, meta, out / MODEL_FILE)
    pred = classifier.classify_index(val.u, val.kappa)
    meta["metrics"] = {"validation": precision_recall(confusion_matrix(val.label, pred, classes), train.names)}
    tensors = module.state_dict()
    write_tensors(out / MODEL_FILE, tensors, meta)
    from mjsoft.learning.plots import plot_learning_curve

    plot_learning_curve(result.history, out / "learning_curve.png", f"{arch} classifier", result.best_epoch)
    return classifier, summary(meta)


def summary(meta: dict) -> dict:
    t = meta["training"]
    return {"parameters": meta["architecture"]["parameters"], "epochs": t["best_epoch"], "epochs_run": t["epochs_run"],
            "train_seconds": t["train_seconds"], "cpu_seconds": t["cpu_seconds"], "threads": t["threads"]}
