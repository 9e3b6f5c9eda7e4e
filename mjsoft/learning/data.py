"""What the networks read: sweeps and points from a dataset folder, their normalization, the checks.

A dataset folder (mjsoft.datasets: manifest.json, train.npz, validation.npz) holds one row per
(sweep, swept segment) with the sensor pressure `u` (Pa, 001's input control pressure) and the
motion-capture curvature `kappa` (1/m) at each of its samples. From it:

    ds = open_dataset("datasets/experiment1-seed2021")
    sweeps = ds.sweeps("train")          # SweepArrays: u, kappa (rows, samples), label, names
    points = ds.points("train", 0.08)    # PointArrays of one segment width: u, kappa, state

Classifiers read whole sweeps of the base segment, labelled by configuration; load models read
the (u, kappa) points of the segments of one width, labelled by load state (the configuration
the segment sits in). `SweepDataset` and `PointDataset` are their torch datasets.

Inputs given at run time (a fresh sweep to classify) are checked by `check_sweep`: finite, the
length the network was trained on, and in SI units: the sweep's peak pressure and curvature
must lie within a factor of `UNIT_TOLERANCE` of the training sweeps' (a sweep in psi peaks
at 12, in Pa at 8.3e4; a curvature in 1/mm is a thousandth of one in 1/m).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from mjsoft.datasets import read_manifest, read_npz
from mjsoft.datasets.task import SPLITS
from mjsoft.errors import UsageError

UNIT_TOLERANCE = 5.0  # a sweep peaking this many times above or below the training sweeps is refused


class InputError(UsageError):
    """A sweep or dataset the model cannot read: NaN, wrong length, wrong units, other inputs."""


@dataclass(frozen=True)
class Normalization:
    """An affine map of the inputs to zero mean and unit spread, with statistics from the training data.

    `mean` and `std` have the shape of one input: (channels,) for points, (samples, channels) for
    sweeps. Sweeps are normalized sample by sample: every sweep follows the same protocol, so
    sample j of every sweep is taken at the same pressure command, and what tells configurations
    (or payloads) apart is a deviation of a few hundredths of 1/m from the mean sweep on a
    curvature that spans 1.7 1/m (docs/datasets.md). Normalized per sample, that deviation is of
    order one in units of the sweep-to-sweep spread; normalized per channel it would be 1 % of
    the input's range.
    """

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def of(cls, x: np.ndarray, per_sample: bool = True) -> "Normalization":
        """From training inputs (rows, samples, channels) (per sample) or (rows, channels)."""
        axes = (0,) if per_sample else tuple(range(x.ndim - 1))
        std = x.std(axis=axes)
        return cls(x.mean(axis=axes), np.where(std > 0, std, 1.0))

    def apply(self, x: np.ndarray) -> np.ndarray:
        return (x - self.mean) / self.std

    def to_dict(self) -> dict:
        return {"mean": np.asarray(self.mean).tolist(), "std": np.asarray(self.std).tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "Normalization":
        return cls(np.asarray(d["mean"], dtype=float), np.asarray(d["std"], dtype=float))


@dataclass(frozen=True)
class SweepArrays:
    """Sweeps of one split: u, kappa (rows, samples) in Pa and 1/m; label: index into `names`."""

    u: np.ndarray
    kappa: np.ndarray
    label: np.ndarray
    names: tuple[str, ...]
    ids: np.ndarray

    @property
    def channels(self) -> np.ndarray:
        """(rows, samples, 2): (u, kappa) per sample, the networks' input before normalization."""
        return np.stack([self.u, self.kappa], axis=-1)


@dataclass(frozen=True)
class PointArrays:
    """(u, kappa) points of the segments of one width; state: index into `states` (configuration names)."""

    u: np.ndarray
    kappa: np.ndarray
    state: np.ndarray
    states: tuple[str, ...]
    width: float


@dataclass(frozen=True)
class DatasetFolder:
    """A built dataset (mjsoft dataset): its manifest and split arrays."""

    path: Path
    manifest: dict

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c["name"] for c in self.manifest["configurations"])

    @property
    def identity_hash(self) -> str:
        return self.manifest["identity_hash"]

    @property
    def medium(self) -> str:
        media = {c["medium"] for c in self.manifest["configurations"]}
        return media.pop() if len(media) == 1 else "mixed"

    def arrays(self, split: str) -> dict[str, np.ndarray]:
        if split not in SPLITS:
            raise InputError(f"--split: must be one of {', '.join(SPLITS)}, got {split!r}")
        return read_npz(self.path / f"{split}.npz")

    def widths(self) -> list[float]:
        """Segment widths (m) of the load cases, in the manifest's order."""
        out = []
        for case in self.manifest["load_cases"]:
            if case["width"] not in out:
                out.append(case["width"])
        return out

    def load_states(self, width: float) -> tuple[str, ...]:
        """Configurations with a load case of this width, in the manifest's order."""
        return tuple(c["configuration"] for c in self.manifest["load_cases"] if _same_width(c["width"], width))

    def classifier_signature(self) -> dict:
        """What a classifier's input depends on: the classes, the arms, the swept segment, the sweep."""
        confs = self.manifest["configurations"]
        protocol = self.manifest["identity"]["protocol"]
        return {"classes": [c["name"] for c in confs], "spec_hashes": [c["spec_hash"] for c in confs],
                "sweeps": [c["sweeps"] for c in confs], "samples": self.manifest["samples_per_sweep"],
                "protocol": protocol}

    def load_signature(self, width: float) -> dict:
        """What a load model of one width depends on: its load states, their arms, the swept actuator."""
        confs = {c["name"]: c for c in self.manifest["configurations"]}
        states = self.load_states(width)
        return {"width": width, "load_states": list(states),
                "spec_hashes": [confs[s]["spec_hash"] for s in states],
                "actuator": self.manifest["identity"]["protocol"]["actuator"]}

    def sweeps(self, split: str, segment: int = 0) -> SweepArrays:
        """The sweeps of `segment` (default the base), labelled by configuration."""
        a = self.arrays(split)
        rows = a["segment"] == segment
        return SweepArrays(u=a["u"][rows], kappa=a["kappa"][rows], label=a["configuration"][rows].astype(np.int64),
                           names=self.names, ids=a["id"][rows])

    def points(self, split: str, width: float) -> PointArrays:
        """Every sample of the segments of `width` (m), flattened, with its load state."""
        states = self.load_states(width)
        if not states:
            known = ", ".join(f"{w * 1000:g} mm" for w in self.widths())
            raise InputError(f"--width: {self.path} has no load case of width {width * 1000:g} mm (it has {known})")
        a = self.arrays(split)
        rows = np.array([_same_width(w, width) for w in a["width"]], dtype=bool)
        names = self.names
        state = np.array([states.index(names[c]) for c in a["configuration"][rows]], dtype=np.int64)
        samples = a["u"].shape[1]
        return PointArrays(u=a["u"][rows].reshape(-1), kappa=a["kappa"][rows].reshape(-1),
                           state=np.repeat(state, samples), states=states, width=width)


def _same_width(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9


def open_dataset(path: str | Path) -> DatasetFolder:
    """A complete dataset folder; a missing, unfinished or foreign one is a one-line error."""
    path = Path(path)
    if not path.is_dir():
        raise InputError(f"{path}: no such dataset folder (build one with `mjsoft dataset TASK --out {path}`)")
    manifest = read_manifest(path)
    if manifest.get("status") != "complete":
        raise InputError(f"{path}: the dataset is not complete (status {manifest.get('status')!r}); run its "
                         f"`mjsoft dataset` command again to finish it")
    return DatasetFolder(path=path, manifest=manifest)


def check_signature(expected: dict, found: dict, what: str, where: str) -> None:
    """Refuse, in one line, data whose inputs differ from what a model was trained on."""
    for key in expected:
        if expected[key] != found.get(key):
            raise InputError(f"{where}: its {key} ({_short(found.get(key))}) differ from those the {what} was "
                             f"trained on ({_short(expected[key])})")


def _short(value) -> str:
    text = str(value)
    return text if len(text) <= 80 else text[:77] + "..."


def check_sweep(u, kappa, samples: int, peaks: tuple[float, float], where: str = "sweep") -> tuple[np.ndarray,
                                                                                                  np.ndarray]:
    """u (Pa) and kappa (1/m) of one sweep (samples,) or many (n, samples), checked; as float64 arrays.

    `peaks` are the training sweeps' typical peak |u| and |kappa|; a sweep whose peak is more than
    UNIT_TOLERANCE times away from them is taken to be in other units and refused.
    """
    u = np.asarray(u, dtype=float)
    kappa = np.asarray(kappa, dtype=float)
    if u.shape != kappa.shape:
        raise InputError(f"{where}: u has shape {u.shape}, kappa {kappa.shape}; give one value of each per sample")
    if u.ndim not in (1, 2) or u.shape[-1] != samples:
        raise InputError(f"{where}: {u.shape[-1] if u.ndim else 0} samples per sweep, the model reads {samples} "
                         f"(give arrays of shape ({samples},) or (sweeps, {samples}))")
    for name, values in (("u", u), ("kappa", kappa)):
        bad = ~np.isfinite(values)
        if bad.any():
            first = np.argwhere(bad)[0]
            raise InputError(f"{where}: {name} is not finite at sample {int(first[-1])} ({values[tuple(first)]})")
    for name, values, peak, unit in (("u", u, peaks[0], "Pa"), ("kappa", kappa, peaks[1], "1/m")):
        top = np.abs(values).max(axis=-1)
        low, high = peak / UNIT_TOLERANCE, peak * UNIT_TOLERANCE
        off = (top < low) | (top > high)
        if off.any():
            raise InputError(f"{where}: {name} peaks at {float(top[off].flat[0]):.4g}; the model was trained on sweeps "
                             f"peaking near {peak:.4g} {unit}: give {name} in {unit}")
    return u, kappa


def sweep_peaks(u: np.ndarray, kappa: np.ndarray) -> tuple[float, float]:
    """Typical peak |u| and |kappa| of a set of sweeps (the median over sweeps)."""
    return float(np.median(np.abs(u).max(axis=1))), float(np.median(np.abs(kappa).max(axis=1)))


class SweepDataset(torch.utils.data.Dataset):
    """Normalized sweeps (samples, 2) and their labels, as float32 tensors (classifier training)."""

    def __init__(self, channels: np.ndarray, target: np.ndarray, normalization: Normalization):
        self.x = torch.as_tensor(normalization.apply(channels), dtype=torch.float32)
        self.y = torch.as_tensor(target)

    def __len__(self) -> int:
        return self.x.shape[0]

    def __getitem__(self, i):
        return self.x[i], self.y[i]


class PointDataset(torch.utils.data.Dataset):
    """Load-model inputs (one-hot load state, scaled kappa) and scaled P_load targets, float32."""

    def __init__(self, inputs: np.ndarray, target: np.ndarray):
        self.x = torch.as_tensor(inputs, dtype=torch.float32)
        self.y = torch.as_tensor(target, dtype=torch.float32)

    def __len__(self) -> int:
        return self.x.shape[0]

    def __getitem__(self, i):
        return self.x[i], self.y[i]
