"""The trained networks' forward passes in numpy, for use at run time.

A controller or a calibration routine calls a model on one sweep or one arm state at a time;
torch spends tens of microseconds per operation on such small inputs (a sweep through the
LSTM is 200 recurrent steps: about 20 ms), numpy about one. These functions compute exactly
the torch modules' eval-mode forward (dropout off) from their weights; tests compare the two.
"""

from __future__ import annotations

import numpy as np
from scipy.special import expit


class StackedLSTM:
    """Two networks.KerasLSTM layers (the first returning sequences), last hidden state out.

    Evaluated pipelined: iteration t advances layer 1 to step t and layer 2 to step t - 1, so
    both recurrences share one matrix product per iteration, [h1, h2] @ M with M = [[U1, W2],
    [0, U2]], and every elementwise operation acts on both layers at once: 101 iterations of ten
    numpy calls for a 100-sample sweep instead of 200 of nine. Gate columns are regrouped as
    (i1 i2 f1 f2 o1 o2 c1 c2) so each gate of both layers is one contiguous block.
    """

    def __init__(self, first: tuple, second: tuple, activation: str = "tanh"):
        (w1, u1, b1), (w2, u2, b2) = first, second
        self.activation = activation
        n = u1.shape[0]
        self.n = n
        cols1 = self._columns(n, 0)
        cols2 = self._columns(n, 1)
        self.matrix = np.zeros((2 * n, 8 * n), dtype=u1.dtype)
        self.matrix[:n, cols1] = u1
        self.matrix[:n, cols2] = w2
        self.matrix[n:, cols2] = u2
        self.w1, self.b1, self.cols1, self.cols2, self.b2 = w1, b1, cols1, cols2, b2

    @staticmethod
    def _columns(n: int, layer: int) -> np.ndarray:
        """Where the torch gate blocks (i, f, o, c) of one layer go in the regrouped layout."""
        return np.concatenate([np.arange(n) + (2 * g + layer) * n for g in range(4)])

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """x (batch, time, inputs) -> layer 2's last hidden state (batch, units)."""
        n, batch, steps = self.n, x.shape[0], x.shape[1]
        drive = np.zeros((steps + 1, batch, 8 * self.n), dtype=self.matrix.dtype)
        drive[:steps, :, self.cols1] = np.matmul(x, self.w1).transpose(1, 0, 2) + self.b1
        drive[:, :, self.cols2] += self.b2
        h = np.zeros((batch, 2 * n), dtype=self.matrix.dtype)
        c = np.zeros_like(h)
        z = np.empty((batch, 8 * n), dtype=self.matrix.dtype)
        act = np.tanh if self.activation == "tanh" else _relu
        for t in range(steps + 1):
            np.matmul(h, self.matrix, out=z)
            z += drive[t]
            expit(z[:, :6 * n], out=z[:, :6 * n])
            act(z[:, 6 * n:], out=z[:, 6 * n:])
            c *= z[:, 2 * n:4 * n]
            c += z[:, :2 * n] * z[:, 6 * n:]
            act(c, out=h)
            h *= z[:, 4 * n:6 * n]
            if t == 0:  # layer 2 starts one iteration late
                c[:, n:] = 0
                h[:, n:] = 0
        return h[:, n:].copy()


def _relu(x, out):
    return np.maximum(x, 0, out=out)


def dense_stack(x: np.ndarray, layers: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """ReLU between layers, linear last: x @ W.T + b per (W, b) as torch.nn.Linear stores them."""
    for i, (w, b) in enumerate(layers):
        x = x @ w.T + b
        if i < len(layers) - 1:
            x = np.maximum(x, 0)
    return x


def softmax(z: np.ndarray) -> np.ndarray:
    z = z - z.max(axis=-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def linear_layers(state: dict, prefix: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """The (weight, bias) pairs of the nn.Linear modules under `prefix` in a state dict, in order."""
    keys = sorted({k[:-len(".weight")] for k in state if k.startswith(prefix) and k.endswith(".weight")},
                  key=lambda k: [int(p) if p.isdigit() else p for p in k.split(".")])
    return [(_np(state[f"{k}.weight"]), _np(state[f"{k}.bias"])) for k in keys]


def _np(t) -> np.ndarray:
    return t.detach().cpu().numpy().copy() if hasattr(t, "detach") else np.asarray(t)


def lstm_weights(state: dict, prefix: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return _np(state[f"{prefix}.kernel"]), _np(state[f"{prefix}.recurrent_kernel"]), _np(state[f"{prefix}.bias"])
