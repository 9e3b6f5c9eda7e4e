"""002's small networks (section IV, Table IV): (r, phi) -> (x, y) of a two-link PCC manipulator.

002 draws 5000 radii r uniformly with the links' length fixed, takes each link's bending angle
phi = s / r (eqs. 1-2: theta = kappa s, kappa = 1 / r) and the end effector's X and Y from the
transform of eq. 3; the network reads (r, phi) and gives (X, Y). Here:

- the manipulator is mjsoft.mechanics.kinematics's planar PCCArm of two links of length `link`
  (65 mm: 002's single chamber at rest, Table II), both bent with the drawn radius (one r per
  sample, as 002 draws them); X is the tip's lateral coordinate and Y its coordinate along the
  straight arm (PCC's x and z: the bending plane);
- r is uniform in [`r_min`, `r_max`] (0.04-1 m: each link bends by 3.7-93 degrees; 002 gives no
  range), seeded;
- the network: two hidden ReLU layers of 4 or 8 nodes, a linear output of 2; L2 regularization
  of the weights with lambda = 0.001 (002's regularizer, Keras's `kernel_regularizer=l2`),
  Adam at 0.001 (002's alpha), 500 epochs (002's), minibatches of 32 (Keras's default), the
  weights of the last epoch (Keras's default), through the one training loop
  (mjsoft.learning.training.fit);
- inputs standardized, outputs scaled to [0, 1] over the training split (min-max, the usual
  Keras preprocessing; 002 says neither): MSE and MAE on the test split are given in those
  scaled units, the ones 002's magnitudes suggest, and in metres.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch
from torch import nn

from mjsoft.learning.training import STATE_FILE, TrainingOptions, fit
from mjsoft.mechanics.kinematics import PCCArm

SAMPLES = 5000  # 002
LINK = 0.065  # m: 002's single chamber at rest (Table II, X at t = 0)
R_RANGE = (0.04, 1.0)  # m
L2 = 1e-3  # 002's lambda
OPTIONS = TrainingOptions(epochs=500, patience=500, batch_size=32, learning_rate=1e-3, keep="last")
SPLITS = {"80-10-10": (0.8, 0.1, 0.1), "60-20-20": (0.6, 0.2, 0.2)}  # train, validation, test


@dataclass(frozen=True)
class PCCData:
    """(r, phi) inputs (n, 2) and (X, Y) tips (n, 2), SI."""

    inputs: np.ndarray
    tips: np.ndarray


def make_data(seed: int = 0, samples: int = SAMPLES, link: float = LINK,
              r_range: tuple[float, float] = R_RANGE) -> PCCData:
    """002's dataset from the project's PCC kinematics (module docstring), seeded."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(*r_range, size=samples)
    kappa = 1.0 / r
    arm = PCCArm((link, link), (0.0, 0.0))
    tip = arm.tip_position(np.stack([kappa, kappa], axis=-1))
    return PCCData(np.stack([r, link * kappa], axis=-1), np.stack([tip[:, 0], tip[:, 2]], axis=-1))


def split_indices(n: int, fractions: tuple[float, float, float], seed: int) -> tuple[np.ndarray, ...]:
    """Shuffled (train, validation, test) indices in the given fractions."""
    order = np.random.default_rng(seed).permutation(n)
    a = int(round(fractions[0] * n))
    b = a + int(round(fractions[1] * n))
    return order[:a], order[a:b], order[b:]


class PCCNetwork(nn.Module):
    """2 -> hidden ReLU -> hidden ReLU -> 2 (linear)."""

    def __init__(self, hidden: int):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(2, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                                 nn.Linear(hidden, 2))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


def _l2_loss(module: nn.Module, l2: float):
    weights = [m.weight for m in module.modules() if isinstance(m, nn.Linear)]

    def loss(prediction, target):
        return nn.functional.mse_loss(prediction, target) + l2 * sum((w * w).sum() for w in weights)
    return loss


def train_network(data: PCCData, hidden: int, split: str, out: str | Path, seed: int = 0,
                  options: TrainingOptions = OPTIONS, progress: bool = True) -> dict:
    """Train one of 002's networks on one split (resumable in OUT); its test MSE and MAE, scaled and in m."""
    train, val, test = split_indices(len(data.inputs), SPLITS[split], seed)
    x_mean, x_std = data.inputs[train].mean(0), data.inputs[train].std(0)
    y_low, y_high = data.tips[train].min(0), data.tips[train].max(0)

    def scaled(rows):
        return (torch.as_tensor((data.inputs[rows] - x_mean) / x_std, dtype=torch.float32),
                torch.as_tensor((data.tips[rows] - y_low) / (y_high - y_low), dtype=torch.float32))

    x, y = scaled(train)
    torch.manual_seed(seed)
    module = PCCNetwork(hidden)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    identity = {"kind": "pcc-network", "hidden": hidden, "split": split, "seed": seed, "samples": len(data.inputs),
                "inputs": float(data.inputs.sum()), "l2": L2}
    result = fit(module, _l2_loss(module, L2), lambda epoch: (x, y), scaled(val),
                 replace(options, seed=seed), out / STATE_FILE, identity,
                 progress=progress, desc=f"{hidden} nodes, {split}")
    xt, yt = scaled(test)
    with torch.no_grad():
        pred = module(xt).numpy().astype(np.float64)
    err = pred - yt.numpy()
    err_m = err * (y_high - y_low)
    return {"hidden": hidden, "split": split, "mse": float(np.mean(err ** 2)), "mae": float(np.mean(np.abs(err))),
            "mse_m2": float(np.mean(err_m ** 2)), "mae_m": float(np.mean(np.abs(err_m))),
            "test_points": int(len(test)), "train_points": int(len(train)), "epochs": result.epochs_run,
            "train_seconds": result.wall_s, "cpu_seconds": result.cpu_s}


__all__ = ["L2", "LINK", "OPTIONS", "PCCData", "PCCNetwork", "R_RANGE", "SAMPLES", "SPLITS", "make_data",
           "split_indices", "train_network"]
