"""003's LSTM kinematic models of the three-muscle arm: four maps, each a lookback of 10 readings.

    model = train_map("datasets/003", "inverse", Architecture(2, 89, (79, 111, 101)), out="runs/inv")
    model = load_checkpoint("runs/inv")          # a KinematicModel
    model.predict(window)                        # (10, 3) tip positions (m) -> (3,) commands (Pa)

The maps (003 section 4; its tables give each one's inputs and outputs):

    configuration-task   configuration -> tip           003: LSTM inputs 2, NN out 3
    task-configuration   tip -> configuration           003: inputs 3, out 2
    forward              command -> tip                 003: pressure-task, inputs 3, out 3
    inverse              tip -> command                 003: task-pressure, inputs 3, out 3

The configuration (003's theta, the bending direction, and phi, the bending angle) is given to
the networks as the bending vector phi (cos theta, sin theta): the same two numbers, without
theta's jump at 2 pi and its indeterminacy on the straight arm, which a network would have to
learn around. Tips are in the arm frame (m), commands in Pa, every channel normalized with the
training windows' mean and spread.

A window is the 10 readings ending at reading k + lead of one trajectory, and the target is
the output at reading k (mjsoft.experiments.trajectories: reading k is taken before command k
acts): lead 0 for the two configuration maps; -1 for the forward map (the tip at k follows the
commands before it); +1 for the inverse map (command k is the one that takes the tip to reading
k + 1, so the inverse model reads the path up to the next point). Readings before a trajectory's
first are its first (the arm was held there, settled). Inputs are the measured values (003's
noise where a trajectory has it); the test figures compare with the noiseless truth.

The network: `lstm_layers` LSTM layers of `lstm_units` (networks.KerasLSTM, 003's Keras layer;
tanh), then dense ReLU layers of the sizes in `dense`, then a linear output layer; trained by
the one training loop (mjsoft.learning.training.fit: Adam on the MSE, early stopping, resumable).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from mjsoft.datasets import read_npz
from mjsoft.files import check_output_dir
from mjsoft.learning.checkpoint import FORMAT, MODEL_FILE, versions, write_tensors
from mjsoft.learning.data import InputError, Normalization, open_dataset
from mjsoft.learning.metrics import error_summary
from mjsoft.learning.networks import KerasLSTM, count_parameters
from mjsoft.learning.training import STATE_FILE, TrainingOptions, fit

LOOKBACK = 10  # 003: "Lookback 10"
CHANNELS = {"configuration": ("phi cos theta (rad)", "phi sin theta (rad)"),
            "tip": ("x (m)", "y (m)", "z (m)"),
            "command": ("p1 (Pa)", "p2 (Pa)", "p3 (Pa)")}


@dataclass(frozen=True)
class KinematicMap:
    name: str
    inputs: str  # a CHANNELS key
    output: str
    lead: int  # the window ends at reading k + lead; the target is at reading k
    paper: str  # what 003 calls it


MAPS = {m.name: m for m in (
    KinematicMap("configuration-task", "configuration", "tip", 0, "configuration-task kinematics"),
    KinematicMap("task-configuration", "tip", "configuration", 0, "task-configuration (inverse configuration)"),
    KinematicMap("forward", "command", "tip", -1, "pressure-task (forward)"),
    KinematicMap("inverse", "tip", "command", 1, "task-pressure (inverse)"),
)}


def kinematic_map(name: str) -> KinematicMap:
    if name not in MAPS:
        raise InputError(f"--map: one of {', '.join(MAPS)}, got {name!r}")
    return MAPS[name]


@dataclass(frozen=True)
class Architecture:
    """003's search space: 1-4 LSTM layers of 16-128 units (the same in every layer, as 003's
    tables give them), 1-4 dense layers of 8-128 units each."""

    lstm_layers: int = 1
    lstm_units: int = 30
    dense: tuple[int, ...] = (32,)

    def __post_init__(self):
        if not (isinstance(self.lstm_layers, int) and self.lstm_layers >= 1):
            raise InputError(f"lstm_layers: an integer >= 1, got {self.lstm_layers!r}")
        if not (isinstance(self.lstm_units, int) and self.lstm_units >= 1):
            raise InputError(f"lstm_units: an integer >= 1, got {self.lstm_units!r}")
        if not self.dense or not all(isinstance(u, int) and u >= 1 for u in self.dense):
            raise InputError(f"dense: one or more integers >= 1, got {self.dense!r}")
        object.__setattr__(self, "dense", tuple(self.dense))

    def describe(self) -> dict:
        return {"lstm_layers": self.lstm_layers, "lstm_units": self.lstm_units, "dense": list(self.dense)}


class KinematicsNet(nn.Module):
    """LSTM layers -> dense ReLU layers -> linear output. Input (batch, lookback, inputs)."""

    def __init__(self, inputs: int, outputs: int, arch: Architecture):
        super().__init__()
        width = inputs
        self.lstm = nn.ModuleList()
        for i in range(arch.lstm_layers):
            self.lstm.append(KerasLSTM(width, arch.lstm_units, return_sequences=i < arch.lstm_layers - 1))
            width = arch.lstm_units
        layers = []
        for units in arch.dense:
            layers += [nn.Linear(width, units), nn.ReLU()]
            width = units
        layers.append(nn.Linear(width, outputs))
        self.head = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.lstm:
            x = layer(x)
        return self.head(x)


# --- data ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrajectorySet:
    """The trajectories of one split: per channel a list of (points, channels) arrays, measured
    and true (SI; CHANNELS)."""

    measured: dict[str, list[np.ndarray]]
    true: dict[str, list[np.ndarray]]
    ids: np.ndarray
    noisy: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)


def bend_vector(theta, phi) -> np.ndarray:
    """003's (theta, phi) as the bending vector phi (cos theta, sin theta), (..., 2)."""
    theta, phi = np.asarray(theta, dtype=float), np.asarray(phi, dtype=float)
    return np.stack([phi * np.cos(theta), phi * np.sin(theta)], axis=-1)


def configuration_from_bend(bend) -> tuple[np.ndarray, np.ndarray]:
    """(theta in [0, 2 pi), phi >= 0) from bending vectors (..., 2)."""
    bend = np.asarray(bend, dtype=float)
    phi = np.hypot(bend[..., 0], bend[..., 1])
    return np.mod(np.arctan2(bend[..., 1], bend[..., 0]), 2 * math.pi), phi


@dataclass(frozen=True)
class TrajectoryFolder:
    """A complete trajectory dataset (mjsoft dataset on a kind = "trajectories" task)."""

    path: Path
    manifest: dict

    @property
    def identity_hash(self) -> str:
        return self.manifest["identity_hash"]

    @property
    def interval(self) -> float:
        return float(self.manifest["interval_s"])

    def split(self, name: str) -> TrajectorySet:
        if name not in self.manifest["split"]:
            raise InputError(f"{self.path}: no split {name!r} (it has {', '.join(self.manifest['split'])})")
        a = read_npz(self.path / f"{name}.npz")
        n = a["points"]
        rows = range(len(n))

        def cut(values):
            return [values[i, :n[i]] for i in rows]

        measured = {"configuration": cut(bend_vector(a["theta"], a["phi"])), "tip": cut(a["tip"]),
                    "command": cut(a["command_measured"])}
        true = {"configuration": cut(bend_vector(a["theta_true"], a["phi_true"])), "tip": cut(a["tip_true"]),
                "command": cut(a["command"])}
        return TrajectorySet(measured, true, a["id"], a["noisy"])

    def source(self) -> dict:
        arm = self.manifest["arm"]
        return {"path": str(self.path), "identity_hash": self.identity_hash, "arm": arm["name"],
                "spec_hash": arm["spec_hash"], "interval_s": self.interval}


def open_trajectories(path: str | Path) -> TrajectoryFolder:
    ds = open_dataset(path)
    if ds.manifest.get("kind") != "trajectories":
        raise InputError(f"{path}: a dataset of sweeps, not of trajectories (build one from a kind = "
                         f"\"trajectories\" task, e.g. `mjsoft dataset 003-trajectories`)")
    return TrajectoryFolder(ds.path, ds.manifest)


def window_series(series: np.ndarray, ends: np.ndarray, lookback: int = LOOKBACK) -> np.ndarray:
    """(len(ends), lookback, channels): the readings ending at each index in `ends`, indices before
    the first clamped to it (the arm was held at its first reading)."""
    index = np.clip(ends[:, None] + np.arange(1 - lookback, 1), 0, None)
    return series[index]


def windows(inputs: list[np.ndarray], outputs: list[np.ndarray], lead: int,
            lookback: int = LOOKBACK) -> tuple[np.ndarray, np.ndarray]:
    """Every (window, target) of the trajectories: targets at readings k whose window end
    k + lead lies within the trajectory."""
    xs, ys = [], []
    for x, y in zip(inputs, outputs):
        k = np.arange(max(0, -lead), len(x) - max(0, lead))
        xs.append(window_series(x, k + lead, lookback))
        ys.append(y[k])
    return np.concatenate(xs), np.concatenate(ys)


@dataclass(frozen=True)
class MapData:
    """One map's training, validation and test windows (SI), and the normalization of inputs and outputs."""

    kmap: KinematicMap
    x: np.ndarray
    y: np.ndarray
    x_val: np.ndarray
    y_val: np.ndarray
    x_test: np.ndarray
    y_test: np.ndarray  # the noiseless truth
    x_norm: Normalization
    y_norm: Normalization

    @classmethod
    def of(cls, folder: TrajectoryFolder, kmap: KinematicMap, lookback: int = LOOKBACK) -> "MapData":
        train, val = folder.split("train"), folder.split("validation")
        test = folder.split("test") if folder.manifest["split"].get("test") else val
        x, y = windows(train.measured[kmap.inputs], train.measured[kmap.output], kmap.lead, lookback)
        xv, yv = windows(val.measured[kmap.inputs], val.measured[kmap.output], kmap.lead, lookback)
        xt, yt = windows(test.measured[kmap.inputs], test.true[kmap.output], kmap.lead, lookback)
        return cls(kmap, x, y, xv, yv, xt, yt, Normalization.of(x, per_sample=False),
                   Normalization.of(y, per_sample=False))

    def tensors(self, split: str) -> tuple[torch.Tensor, torch.Tensor]:
        x, y = {"train": (self.x, self.y), "validation": (self.x_val, self.y_val),
                "test": (self.x_test, self.y_test)}[split]
        return (torch.as_tensor(self.x_norm.apply(x), dtype=torch.float32),
                torch.as_tensor(self.y_norm.apply(y), dtype=torch.float32))


# --- the trained model ---------------------------------------------------------------------------


class KinematicModel:
    """A trained map: SI windows in, SI outputs out, on the CPU."""

    kind = "kinematics"

    def __init__(self, module: KinematicsNet, meta: dict, path: Path | None = None):
        self.module = module.eval()
        self.meta, self.path = meta, path
        arch = meta["architecture"]
        self.kmap = MAPS[arch["map"]]
        self.lookback, self.lead = int(arch["lookback"]), int(arch["lead"])
        self.x_norm = Normalization.from_dict(meta["normalization"]["input"])
        self.y_norm = Normalization.from_dict(meta["normalization"]["output"])
        self.interval = float(meta["dataset"]["interval_s"])
        self.arm = meta["dataset"]["arm"]

    @classmethod
    def from_checkpoint(cls, tensors: dict, meta: dict, path: Path, device: str = "cpu") -> "KinematicModel":
        arch = meta["architecture"]
        module = KinematicsNet(len(CHANNELS[arch["inputs"]]), len(CHANNELS[arch["output"]]),
                               Architecture(arch["lstm_layers"], arch["lstm_units"], tuple(arch["dense"])))
        module.load_state_dict(tensors)
        return cls(module.to(device), meta, path)

    def predict(self, window) -> np.ndarray:
        """One window (lookback, inputs) -> (outputs,), or many (n, lookback, inputs) -> (n, outputs); SI."""
        x = np.asarray(window, dtype=float)
        single = x.ndim == 2
        channels = len(CHANNELS[self.kmap.inputs])
        if x.shape[-2:] != (self.lookback, channels) or not np.all(np.isfinite(x)):
            raise InputError(f"{self.kmap.name} model: needs finite windows of ({self.lookback}, {channels}) "
                             f"{self.kmap.inputs} readings, got shape {x.shape}")
        with torch.no_grad():
            z = self.module(torch.as_tensor(self.x_norm.apply(x[None] if single else x), dtype=torch.float32))
        y = z.numpy().astype(np.float64) * self.y_norm.std + self.y_norm.mean
        return y[0] if single else y


def build_module(kmap: KinematicMap, arch: Architecture, seed: int) -> KinematicsNet:
    torch.manual_seed(seed)
    return KinematicsNet(len(CHANNELS[kmap.inputs]), len(CHANNELS[kmap.output]), arch)


def fit_map(data: MapData, arch: Architecture, options: TrainingOptions, out: Path, source: dict,
            progress: bool = True, on_epoch=None):
    """Train one network on `data` in `out` (resumable); (module, FitResult)."""
    module = build_module(data.kmap, arch, options.seed)
    out.mkdir(parents=True, exist_ok=True)
    x, y = data.tensors("train")
    identity = {"kind": "kinematics", "map": data.kmap.name, "architecture": arch.describe(),
                "lookback": int(data.x.shape[1]), "source": source}
    result = fit(module, nn.functional.mse_loss, lambda epoch: (x, y), data.tensors("validation"), options,
                 out / STATE_FILE, identity, progress=progress, desc=data.kmap.name, on_epoch=on_epoch)
    return module, result


def evaluate(model: KinematicModel, data: MapData) -> dict:
    """Test figures in SI against the noiseless truth: per output RMS, mean and max |error|, and
    for tips the Euclidean error; for configurations theta and phi apart."""
    pred = model.predict(data.x_test)
    err = pred - data.y_test
    out = {"points": int(len(err)), "rms": np.sqrt(np.mean(err ** 2, axis=0)).tolist()}
    if data.kmap.output == "tip":
        out["distance_m"] = error_summary(np.linalg.norm(err, axis=1))
    elif data.kmap.output == "configuration":
        theta_p, phi_p = configuration_from_bend(pred)
        theta_t, phi_t = configuration_from_bend(data.y_test)
        out["phi_rad"] = error_summary(phi_p - phi_t)
        # theta is undefined on the straight arm: only where the true bend exceeds 0.1 rad
        bent = phi_t > 0.1
        dtheta = np.angle(np.exp(1j * (theta_p - theta_t)))[bent]
        out["theta_rad"] = error_summary(dtheta) if len(dtheta) else None
        out["bend_rad"] = error_summary(np.linalg.norm(err, axis=1))
    else:
        out["pressure_pa"] = error_summary(err)
    return out


def train_map(dataset: str | Path, map_name: str, arch: Architecture, out: str | Path,
              options: TrainingOptions = TrainingOptions(epochs=300, patience=30, batch_size=64),
              progress: bool = True, data: MapData | None = None) -> tuple[KinematicModel, dict]:
    """Train (or resume) one map on a trajectory dataset; write OUT/model.safetensors and
    OUT/learning_curve.png. Returns the model and its metadata (test figures under "metrics")."""
    out = check_output_dir(out, "--out")
    folder = open_trajectories(dataset)
    kmap = kinematic_map(map_name)
    data = data if data is not None else MapData.of(folder, kmap)
    module, result = fit_map(data, arch, options, out, folder.source(), progress)
    meta = {"format": FORMAT, "kind": "kinematics", "versions": versions(),
            "architecture": {"map": kmap.name, "inputs": kmap.inputs, "output": kmap.output,
                             "lookback": int(data.x.shape[1]), "lead": kmap.lead, **arch.describe(),
                             "parameters": count_parameters(module), "input_channels": list(CHANNELS[kmap.inputs]),
                             "output_channels": list(CHANNELS[kmap.output])},
            "training": {**asdict(options), "epochs_run": result.epochs_run, "best_epoch": result.best_epoch,
                         "train_seconds": result.wall_s, "cpu_seconds": result.cpu_s, "history": result.history,
                         "windows": int(len(data.x)), "validation_windows": int(len(data.x_val))},
            "dataset": folder.source(),
            "normalization": {"per": "channel", "input": data.x_norm.to_dict(), "output": data.y_norm.to_dict()}}
    model = KinematicModel(module, meta, out / MODEL_FILE)
    meta["metrics"] = {"test": evaluate(model, data)}
    write_tensors(out / MODEL_FILE, module.state_dict(), meta)
    from mjsoft.learning.plots import plot_learning_curve

    plot_learning_curve(result.history, out / "learning_curve.png", f"{kmap.name} ({kmap.paper})", result.best_epoch)
    return model, meta


__all__ = ["Architecture", "CHANNELS", "KinematicMap", "KinematicModel", "KinematicsNet", "LOOKBACK", "MAPS",
           "MapData", "TrajectoryFolder", "bend_vector", "configuration_from_bend", "evaluate", "fit_map",
           "kinematic_map", "open_trajectories", "train_map", "window_series", "windows"]
