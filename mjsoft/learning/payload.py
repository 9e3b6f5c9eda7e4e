"""Beyond 001 (its own future work, section V): a continuous load. One calibration sweep -> the
mass of a payload at the tip.

    est = load_checkpoint("runs/payload-experiment1-XXXX/80-65-50")   # a PayloadEstimator
    est.mass(u, kappa)              # kg, for one base-segment sweep (Pa, 1/m) of that configuration

The network is the LSTM of Table I with a linear dense1 head (networks.SweepRegressor), one per
configuration: the configuration is taken as known (from the arm's assembly, or from an unloaded
calibration sweep and the classifier), because a payload and a heavier distal segment load the
base segment alike. Its target is the mass over the configuration's payload range (0 .. m_max),
its loss the mean squared error; Adam with early stopping on the validation loss, no stitching
(a stitched sweep would mix pieces of different payloads).
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from mjsoft.files import check_output_dir
from mjsoft.learning import inference
from mjsoft.learning.checkpoint import FORMAT, MODEL_FILE, versions, write_tensors
from mjsoft.learning.data import Normalization, check_sweep, sweep_peaks
from mjsoft.learning.metrics import error_summary
from mjsoft.learning.networks import SweepRegressor, count_parameters
from mjsoft.learning.training import STATE_FILE, TrainingOptions, fit

OPTIONS = TrainingOptions(epochs=300, patience=25, batch_size=32)


class PayloadEstimator:
    """A trained payload regressor of one configuration (module docstring)."""

    kind = "payload"

    def __init__(self, module: SweepRegressor, meta: dict, path: Path | None = None):
        self.module = module.eval()
        self.meta = meta
        self.path = path
        arch = meta["architecture"]
        self.configuration: str = arch["configuration"]
        self.samples: int = arch["samples"]
        self.mass_range: float = arch["mass_range"]
        self.normalization = Normalization.from_dict(meta["normalization"])
        self.peaks = tuple(meta["normalization"]["peaks"])
        state = module.state_dict()
        self._lstm = inference.StackedLSTM(inference.lstm_weights(state, "lstm1"),
                                           inference.lstm_weights(state, "lstm2"), module.lstm1.activation)
        self._head = inference.linear_layers(state, "dense")

    @classmethod
    def from_checkpoint(cls, tensors: dict, meta: dict, path: Path, device: str = "cpu") -> "PayloadEstimator":
        module = SweepRegressor()
        module.load_state_dict(tensors)
        return cls(module.to(device), meta, path)

    def mass(self, u, kappa, where: str = "sweep"):
        """Payload mass (kg) of one sweep, or an array for (sweeps, samples) inputs."""
        u, kappa = check_sweep(u, kappa, self.samples, self.peaks, where)
        x = self.normalization.apply(np.stack([u, kappa], axis=-1)).astype(np.float32)
        single = x.ndim == 2
        out = inference.dense_stack(self._lstm(x[None] if single else x), self._head)[:, 0] * self.mass_range
        return float(out[0]) if single else out.astype(np.float64)


def train_payload_estimator(configuration: str, train: tuple[np.ndarray, np.ndarray, np.ndarray],
                            validation: tuple[np.ndarray, np.ndarray, np.ndarray], mass_range: float, out: str | Path,
                            source: dict, options: TrainingOptions = OPTIONS,
                            progress: bool = True) -> tuple[PayloadEstimator, dict]:
    """Train on (u, kappa, mass) sweeps of one configuration; write OUT/model.safetensors.

    `source` identifies the sweeps (what the resumable training checks on a second run).
    """
    out = check_output_dir(out, "--out")
    u, kappa, mass = (np.asarray(a, dtype=float) for a in train)
    vu, vk, vm = (np.asarray(a, dtype=float) for a in validation)
    channels = np.stack([u, kappa], axis=-1)
    norm = Normalization.of(channels)
    peaks = sweep_peaks(u, kappa)
    x = torch.as_tensor(norm.apply(channels), dtype=torch.float32)
    y = torch.as_tensor(mass / mass_range, dtype=torch.float32)
    xv = torch.as_tensor(norm.apply(np.stack([vu, vk], axis=-1)), dtype=torch.float32)
    yv = torch.as_tensor(vm / mass_range, dtype=torch.float32)
    torch.manual_seed(options.seed)
    module = SweepRegressor()
    out.mkdir(parents=True, exist_ok=True)
    identity = {"kind": "payload", "configuration": configuration, "mass_range": mass_range, "source": source,
                "normalization": "per sample"}
    result = fit(module, torch.nn.functional.mse_loss, lambda epoch: (x, y), (xv, yv), options, out / STATE_FILE,
                 identity, progress=progress, desc=f"payload {configuration}")
    meta = {"format": FORMAT, "kind": "payload", "versions": versions(),
            "architecture": {"arch": "lstm-regressor", "configuration": configuration, "samples": int(u.shape[1]),
                             "mass_range": mass_range, "parameters": count_parameters(module),
                             "inputs": ["u (Pa)", "kappa (1/m)"], "output": "payload mass (kg)"},
            "training": {**asdict(options), "epochs_run": result.epochs_run, "best_epoch": result.best_epoch,
                         "train_seconds": result.wall_s, "cpu_seconds": result.cpu_s, "history": result.history,
                         "sweeps": int(len(mass)), "validation_sweeps": int(len(vm))},
            "dataset": {"source": source},
            "normalization": {"per": "sample", **norm.to_dict(), "peaks": list(peaks)}}
    estimator = PayloadEstimator(module, meta, out / MODEL_FILE)
    meta["metrics"] = {"validation_kg": error_summary(estimator.mass(vu, vk) - vm)}
    write_tensors(out / MODEL_FILE, module.state_dict(), meta)
    from mjsoft.learning.plots import plot_learning_curve

    plot_learning_curve(result.history, out / "learning_curve.png", f"payload, {configuration}", result.best_epoch)
    return estimator, meta
