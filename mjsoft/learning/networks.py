"""The networks of 001 (Tables I-III) as torch modules, and the payload regressor.

    LSTMClassifier   Table I:   lstm30 -> lstm30 -> dense3 (softmax)             11,373 parameters
    FCClassifier     Table II:  200 -> dense512 -> dense256 -> dense64 -> dense3  250,883 parameters
    LoadNetwork      Table III: (s, kappa) -> dense128 -> dense32 -> dense1 (linear)
    SweepRegressor   the LSTM of Table I with a linear dense1 head: a sweep -> a payload mass

001 built its networks in Keras. Keras's LSTM layer has one bias vector per gate and applies its
`activation` to both the cell candidate and the output, with sigmoid gates; torch's nn.LSTM has
two bias vectors (input-to-hidden and hidden-to-hidden) and a fixed tanh. `KerasLSTM` is
therefore written out: z = x W + h U + b with a single b; i, f, o = sigmoid(z_i, z_f, z_o);
c = f c + i act(z_c); h = o act(c). Its parameter count is Keras's, 4 units (inputs + units + 1),
so Table I's 11,373 is reached by the layer 001 used, not by leaving a term out.

Activation. Table I lists ReLU; `activation="relu"` is that layer. Trained here on the
Experiment 1 sweeps it diverges: the cell state of a ReLU LSTM is unbounded, and within a few
epochs the logits grow to 1e4-1e7 and the loss with them (measured with Adam at 1e-3 and
gradient clipping; docs/learning.md). The classifiers therefore use Keras's default, tanh
(`activation="tanh"`), with the same layers, sizes and parameter count.

The classifiers return logits; softmax is applied by the loss (cross-entropy) and by
`probabilities`, which is the same function as Keras's softmax layer.
"""

from __future__ import annotations

import torch
from torch import nn

ACTIVATIONS = ("tanh", "relu")
ACTIVATION = "tanh"  # the classifiers' and the regressor's (module docstring)


def _act(name: str, x: torch.Tensor) -> torch.Tensor:
    return torch.tanh(x) if name == "tanh" else torch.relu(x)


def _act_slope(name: str, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """d act / dx at x, given y = act(x)."""
    return 1 - y * y if name == "tanh" else (x > 0).to(x.dtype)


class KerasLSTM(nn.Module):
    """One LSTM layer as Keras computes it: one bias per gate, `activation` on candidate and output.

    Gate order in the weights: input, forget, output, cell (Keras's is input, forget, cell,
    output: the three sigmoid gates are kept together here so one sigmoid covers them). Forget-gate
    bias starts at 1 (Keras's unit_forget_bias); kernel Glorot-uniform, recurrent kernel
    orthogonal (Keras's defaults).
    """

    def __init__(self, inputs: int, units: int, activation: str = ACTIVATION, return_sequences: bool = False):
        super().__init__()
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation: one of {', '.join(ACTIVATIONS)}, got {activation!r}")
        self.inputs, self.units, self.activation, self.return_sequences = inputs, units, activation, return_sequences
        self.kernel = nn.Parameter(torch.empty(inputs, 4 * units))
        self.recurrent_kernel = nn.Parameter(torch.empty(units, 4 * units))
        self.bias = nn.Parameter(torch.empty(4 * units))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        nn.init.xavier_uniform_(self.kernel)
        # Orthogonal over the whole (units, 4 units) matrix, as Keras: each gate's block then has
        # a gain near 1/2 (orthogonal blocks of gain 1 start a ReLU recurrence at logits of 1e3).
        nn.init.orthogonal_(self.recurrent_kernel)
        with torch.no_grad():
            self.bias.zero_()
            self.bias[self.units:2 * self.units] = 1.0

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x (batch, time, inputs) -> (batch, time, units) with return_sequences, else (batch, units)."""
        h = _KerasLSTMFunction.apply(x, self.kernel, self.recurrent_kernel, self.bias, self.activation)
        return h if self.return_sequences else h[:, -1]


class _KerasLSTMFunction(torch.autograd.Function):
    """The KerasLSTM recurrence with its backward pass written out.

    Autograd through a Python loop over 100 steps spends most of its time on bookkeeping (one
    weight-gradient product per step, one graph node per operation); here the backward pass
    loops only for the hidden-state gradient and forms every weight gradient in one product over
    all steps. `tests/test_learning.py` checks it against autograd (torch.autograd.gradcheck).
    """

    @staticmethod
    def forward(ctx, x, kernel, recurrent, bias, activation="tanh"):
        batch = x.shape[0]
        n = recurrent.shape[0]
        # time-major and contiguous, so that each step reads one block; every step's input
        # projection in one product
        z_in = torch.matmul(x.transpose(0, 1), kernel) + bias  # (time, batch, 4n)
        h = x.new_zeros(batch, n)
        c = x.new_zeros(batch, n)
        hs, cs, gates, cands = [], [], [], []
        for z_t in z_in:
            z = torch.addmm(z_t, h, recurrent)
            g = torch.sigmoid(z[:, :3 * n])  # input, forget, output
            cand = z[:, 3 * n:]
            c = g[:, n:2 * n] * c + g[:, :n] * _act(activation, cand)
            h = g[:, 2 * n:] * _act(activation, c)
            hs.append(h), cs.append(c), gates.append(g), cands.append(cand)
        hs = torch.stack(hs)
        ctx.activation = activation
        ctx.save_for_backward(x, kernel, recurrent, hs, torch.stack(cs), torch.stack(gates), torch.stack(cands))
        return hs.transpose(0, 1)

    @staticmethod
    def backward(ctx, grad_h):
        x, kernel, recurrent, hs, cs, gates, cands = ctx.saved_tensors
        act = ctx.activation
        steps, batch, n = hs.shape
        grad_h = grad_h.transpose(0, 1)  # (time, batch, n)
        dh = x.new_zeros(batch, n)
        dc = x.new_zeros(batch, n)
        zero = x.new_zeros(batch, n)
        rec_t = recurrent.t()
        dzs = []
        for t in range(steps - 1, -1, -1):
            g, c, cand = gates[t], cs[t], cands[t]
            act_c, act_cand = _act(act, c), _act(act, cand)
            dh = dh + grad_h[t]
            dc = dc + dh * g[:, 2 * n:] * _act_slope(act, c, act_c)
            d_sig = torch.cat((dc * act_cand, dc * (cs[t - 1] if t > 0 else zero), dh * act_c), dim=1)
            dz = torch.cat((d_sig * g * (1 - g), dc * g[:, :n] * _act_slope(act, cand, act_cand)), dim=1)
            dc = dc * g[:, n:2 * n]
            dh = dz @ rec_t
            dzs.append(dz)
        dz = torch.stack(dzs[::-1])  # (time, batch, 4n)
        flat_dz = dz.reshape(steps * batch, 4 * n)
        h_prev = torch.cat((hs.new_zeros(1, batch, n), hs[:-1]), dim=0).reshape(steps * batch, n)
        grad_recurrent = h_prev.t() @ flat_dz  # every step's weight gradient in one product
        grad_kernel = x.transpose(0, 1).reshape(steps * batch, -1).t() @ flat_dz
        grad_x = (dz @ kernel.t()).transpose(0, 1) if ctx.needs_input_grad[0] else None
        return grad_x, grad_kernel, grad_recurrent, flat_dz.sum(0), None


def keras_lstm_reference(x, kernel, recurrent, bias, activation="tanh"):
    """The same recurrence through autograd, step by step: what the written-out backward is checked against."""
    n = recurrent.shape[0]
    h = x.new_zeros(x.shape[0], n)
    c = x.new_zeros(x.shape[0], n)
    out = []
    for t in range(x.shape[1]):
        z = x[:, t] @ kernel + bias + h @ recurrent
        g = torch.sigmoid(z[:, :3 * n])
        c = g[:, n:2 * n] * c + g[:, :n] * _act(activation, z[:, 3 * n:])
        h = g[:, 2 * n:] * _act(activation, c)
        out.append(h)
    return torch.stack(out, dim=1)


class LSTMClassifier(nn.Module):
    """Table I: lstm30 -> lstm30 -> dense3 (softmax). Input (batch, 100, 2): (u, kappa)."""

    def __init__(self, classes: int = 3, units: int = 30, inputs: int = 2, activation: str = ACTIVATION):
        super().__init__()
        self.lstm1 = KerasLSTM(inputs, units, activation, return_sequences=True)
        self.lstm2 = KerasLSTM(units, units, activation)
        self.dense = nn.Linear(units, classes)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.dense(self.lstm2(self.lstm1(x)))


class FCClassifier(nn.Module):
    """Table II: 200 inputs -> dense512 -> dense256 -> dense64 (ReLU, 20 % dropout) -> dense3 (softmax).

    Input (batch, samples, 2) flattened sample by sample: u_1, kappa_1, u_2, kappa_2, ...
    """

    def __init__(self, classes: int = 3, samples: int = 100, inputs: int = 2, dropout: float = 0.2):
        super().__init__()
        layers, width = [], samples * inputs
        for units in (512, 256, 64):
            layers += [nn.Linear(width, units), nn.ReLU(), nn.Dropout(dropout)]
            width = units
        layers.append(nn.Linear(width, classes))
        self.net = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x.flatten(1))


class LoadNetwork(nn.Module):
    """Table III: x = (one-hot load state, kappa) -> dense128 -> dense32 (ReLU, 10 % dropout) -> dense1."""

    def __init__(self, states: int, dropout: float = 0.1):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(states + 1, 128), nn.ReLU(), nn.Dropout(dropout),
                                 nn.Linear(128, 32), nn.ReLU(), nn.Dropout(dropout), nn.Linear(32, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)[..., 0]


class SweepRegressor(nn.Module):
    """The LSTM of Table I with a linear dense1 head: one sweep -> one number (a payload mass)."""

    def __init__(self, units: int = 30, inputs: int = 2, activation: str = ACTIVATION):
        super().__init__()
        self.lstm1 = KerasLSTM(inputs, units, activation, return_sequences=True)
        self.lstm2 = KerasLSTM(units, units, activation)
        self.dense = nn.Linear(units, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.dense(self.lstm2(self.lstm1(x)))[..., 0]


def count_parameters(module: nn.Module) -> int:
    """Trainable parameters (Keras's `trainable_params`)."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad)


ARCHITECTURES = {"lstm": LSTMClassifier, "fc": FCClassifier}
