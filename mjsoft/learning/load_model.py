"""Load models of 001 (eqs. 2, 7, 8; Experiment 2): the pressure a loaded segment needs for a curvature.

    model = load_checkpoint("runs/load-80mm")          # a LoadModel of one segment width, on the CPU
    model.width                                        # 0.08 (m)
    model.load_states                                  # ("80-65-50", "80-65-35", "80-50-35")
    model.pressure("80-65-35", kappa)                  # u = P_qs(kappa, t) + P_load(s, kappa), Pa
    model.pressure(1, kappa)                           # the same: an index into model.load_states
    model.load_pressure("80-65-35", kappa)             # P_load alone, Pa
    model.quasistatic(kappa)                           # P_qs alone, Pa

    arm = ArmLoadModel(load_arm("80-65-35"), [m80, m65])   # a whole arm's feed-forward
    arm.pressure("80-65-35", [k0, k1, k2])             # u of every segment, Pa (..., segments)

**Load state.** A segment's load state is the configuration it sits in (001 III-A: each
configuration gives each segment its own load), named as the dataset names configurations
("80-65-50", "80-65-35", "80-50-35"), or given as an integer index into `load_states` (the
configurations that have a segment of this width with a load case, in the dataset's order: for
001's arms 80 mm: all three; 65 mm: 80-65-50, 80-65-35; 50 mm: 80-50-35).

**Curvature and sign.** kappa is the segment's centre-line curvature (1/m), vectorized over any
shape. As `QuasistaticModel.pressure`, the sign picks the actuator (kappa >= 0: actuator 0) and
the pressure is the same for +-kappa: a planar arm hanging straight down is mirror symmetric.
The datasets sweep actuator 0, so the models are fitted on |kappa|.

**Output.** u in Pa, clipped to [0, rating] (001 IV-B: the quasistatic model is a lower bound,
and the rating an upper bound, so the command is always safe); `clip=False` gives the model's
value as is (NaN past the quasistatic table's end, three times the rated pressure).

**P_qs** is the project's quasistatic model (mjsoft.mechanics.quasistatic) of the segment's
nominal spec, tabulated once on 4,097 curvatures and interpolated linearly (`QuasistaticTable`:
within 0.01 Pa of the closed form over the reachable range, tested; the Newton solver costs
about 0.5 ms of CPU per call, the table microseconds: benchmarks/bench_learning.py).

**Kinds** (one checkpoint per width; P_load is what each learns, the target u - P_qs(|kappa|, t)):
- "network": Table III, x = (s one-hot over load_states, |kappa| / kappa_scale) -> dense128 ->
  dense32 (ReLU, 10 % dropout) -> dense1 linear, the output scaled back to Pa. One-hot because a
  load state is a category: an integer code would impose an order and spacing the loads do not
  have. Adam for 200 epochs, the step size halved after every 10 epochs without a better
  validation loss, the last weights kept (NETWORK_OPTIONS says why).
- "curve-fit": 001's individual curve fit, a 6th-order polynomial in |kappa| per load state
  (least squares, on a [-1, 1] window of the training curvatures).
- "surface-fit": 001's single surface fit, one polynomial of total degree 6 in (s, |kappa|),
  s the load state's index mapped onto [-1, 1]; the degree in s is capped at (states - 1), since
  the data hold only that many distinct values of s.
At run time every kind is evaluated in numpy (mjsoft.learning.inference): one call for a
three-segment arm costs tens of microseconds.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Sequence

import numpy as np
import torch

from mjsoft.errors import UsageError
from mjsoft.files import check_output_dir
from mjsoft.learning import inference
from mjsoft.learning.checkpoint import FORMAT, MODEL_FILE, CheckpointError, versions, write_tensors
from mjsoft.learning.data import DatasetFolder, InputError, PointDataset, open_dataset
from mjsoft.learning.metrics import error_summary
from mjsoft.learning.networks import LoadNetwork, count_parameters
from mjsoft.learning.training import STATE_FILE, TrainingOptions, fit
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.spec.arm import ActuatorSpec, ArmSpec, MediumSpec, SpecError, spec_hash

KINDS = ("network", "curve-fit", "surface-fit")
DEGREE = 6
# Table III's training: Adam for 200 epochs (001 IV-C: "up to 200"), the step size halved after
# every 10 epochs without a better validation loss, and the last weights kept. The validation
# split is small (200 points per load case) and noisy next to the differences between epochs:
# keeping its best epoch kept lucky dips (the 65 mm network's 17th epoch, 9 % above the curve fit
# on held-out sweeps, with early stopping after 20 epochs; 1.7 % above with the last weights).
NETWORK_OPTIONS = {"epochs": 200, "patience": 200, "batch_size": 32, "reduce_lr_after": 10, "keep": "last"}
TABLE_POINTS = 4097
TABLE_PRESSURE = 3.0  # the table reaches the curvature of this many times the rated pressure


class QuasistaticTable:
    """P_qs(|kappa|, t) of one segment on a fine curvature grid, linearly interpolated (see module notes)."""

    def __init__(self, qs: QuasistaticModel, points: int = TABLE_POINTS):
        self.model = qs
        self.rating = qs.rating
        end = float(abs(qs.curvature(TABLE_PRESSURE * qs.rating).curvature))
        self.kappa = np.linspace(0.0, end, points)
        self.p = qs.p_qs(self.kappa)
        self.p[0] = 0.0
        if not np.all(np.isfinite(self.p)):
            raise ValueError("quasistatic table: P_qs is not finite on its grid")

    def __call__(self, kappa_abs: np.ndarray) -> np.ndarray:
        return np.interp(kappa_abs, self.kappa, self.p, right=np.nan)

    def describe(self) -> dict:
        return {"width": self.model.width, "rest_length": self.model.rest_length,
                "actuator": asdict(self.model.actuator)}

    @classmethod
    def from_description(cls, d: dict) -> "QuasistaticTable":
        return cls(QuasistaticModel(width=d["width"], rest_length=d["rest_length"],
                                    actuator=ActuatorSpec(**d["actuator"])))


class LoadModel:
    """u = P_qs(|kappa|, t) + P_load(s, |kappa|) for the segments of one width (module docstring)."""

    kind = "load-model"

    def __init__(self, width: float, load_states: Sequence[str], qs: QuasistaticTable, meta: dict | None = None):
        self.width = float(width)
        self.load_states = tuple(load_states)
        self.qs = qs
        self.rating = qs.rating
        self.meta = meta or {}

    def state_index(self, load_state) -> int:
        if isinstance(load_state, (int, np.integer)) and not isinstance(load_state, bool):
            if 0 <= load_state < len(self.load_states):
                return int(load_state)
            raise UsageError(f"load_state: index {load_state} out of range for the {self.width * 1000:g} mm model "
                             f"(0..{len(self.load_states) - 1}: {', '.join(self.load_states)})")
        if load_state in self.load_states:
            return self.load_states.index(load_state)
        raise UsageError(f"load_state: {load_state!r} is not a load state of the {self.width * 1000:g} mm model "
                         f"(it has {', '.join(self.load_states)})")

    def _p_load(self, index: int, kappa_abs: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def load_pressure(self, load_state, kappa) -> np.ndarray:
        """P_load(s, |kappa|) in Pa, the shape of kappa."""
        k = np.abs(np.asarray(kappa, dtype=float))
        return self._p_load(self.state_index(load_state), k.reshape(-1)).reshape(k.shape)

    def quasistatic(self, kappa) -> np.ndarray:
        """P_qs(|kappa|, t) in Pa (the table), the shape of kappa."""
        return self.qs(np.abs(np.asarray(kappa, dtype=float)))

    def pressure(self, load_state, kappa, clip: bool = True) -> np.ndarray:
        """u = P_qs + P_load in Pa for the actuator on kappa's side, clipped to [0, rating] unless told not to."""
        k = np.abs(np.asarray(kappa, dtype=float))
        flat = k.reshape(-1)
        u = self.qs(flat) + self._p_load(self.state_index(load_state), flat)
        if clip:
            u = np.clip(np.nan_to_num(u, nan=self.rating), 0.0, self.rating)
        return u.reshape(k.shape)


class NetworkLoadModel(LoadModel):
    """Table III's network (torch for training; numpy at run time)."""

    def __init__(self, width, load_states, qs, layers, kappa_scale: float, p_mean: float, p_std: float,
                 meta=None, module: torch.nn.Module | None = None):
        super().__init__(width, load_states, qs, meta)
        self.layers = [(w.astype(np.float64), b.astype(np.float64)) for w, b in layers]
        self.kappa_scale, self.p_mean, self.p_std = kappa_scale, p_mean, p_std
        self.module = module
        self._onehot = np.eye(len(self.load_states))

    def inputs(self, index, kappa_abs: np.ndarray) -> np.ndarray:
        """(points, states + 1): the one-hot load state and the scaled curvature."""
        x = np.empty((kappa_abs.shape[0], len(self.load_states) + 1))
        x[:, :-1] = self._onehot[index]
        x[:, -1] = kappa_abs / self.kappa_scale
        return x

    def _p_load(self, index, kappa_abs):
        return inference.dense_stack(self.inputs(index, kappa_abs), self.layers)[:, 0] * self.p_std + self.p_mean


class CurveFitLoadModel(LoadModel):
    """One 6th-order polynomial of |kappa| per load state."""

    def __init__(self, width, load_states, qs, coef: np.ndarray, domain: np.ndarray, meta=None):
        super().__init__(width, load_states, qs, meta)
        self.coef, self.domain = np.asarray(coef, float), np.asarray(domain, float)

    def _p_load(self, index, kappa_abs):
        a, b = self.domain[index]
        return np.polynomial.polynomial.polyval((2 * kappa_abs - (a + b)) / (b - a), self.coef[index])


class SurfaceFitLoadModel(LoadModel):
    """One polynomial surface of total degree 6 in (s, |kappa|) per width."""

    def __init__(self, width, load_states, qs, exponents: np.ndarray, coef: np.ndarray, domain: np.ndarray,
                 meta=None):
        super().__init__(width, load_states, qs, meta)
        self.exponents, self.coef, self.domain = np.asarray(exponents, int), np.asarray(coef, float), \
            np.asarray(domain, float)

    def _s(self, index) -> float:
        n = len(self.load_states)
        return 0.0 if n == 1 else 2.0 * index / (n - 1) - 1.0

    def design(self, s: np.ndarray, kappa_abs: np.ndarray) -> np.ndarray:
        a, b = self.domain
        k = (2 * kappa_abs - (a + b)) / (b - a)
        return (s[:, None] ** self.exponents[:, 0]) * (k[:, None] ** self.exponents[:, 1])

    def _p_load(self, index, kappa_abs):
        return self.design(np.full(kappa_abs.shape, self._s(index)), kappa_abs) @ self.coef


class ArmLoadModel:
    """The feed-forward of a whole staged arm: u_i = P_qs(kappa_i, t_i) + P_load_{t_i}(s, kappa_i).

    `models` are load models of some of the arm's widths; each segment takes the one of its
    width when the configuration is among that model's load states, and P_qs alone otherwise
    (the tip segment, which carries no other segment: 001 models every segment but the last).
    `pressure(load_state, kappa)`: load_state the configuration name (or its index in
    `load_states`); kappa (..., segments) in 1/m; returns u (..., segments) in Pa.
    """

    def __init__(self, spec: ArmSpec, models: Sequence[LoadModel], load_states: Sequence[str] | None = None):
        self.spec = spec
        self.n_segments = spec.n_segments
        self.load_states = tuple(load_states) if load_states is not None else \
            tuple(dict.fromkeys(s for m in models for s in m.load_states))
        self.rating = np.array([s.actuator.pressure_rating for s in spec.segments])
        self._segments: list[tuple] = []  # per segment: (model or None, quasistatic table)
        for seg in spec.segments:
            match = [m for m in models if abs(m.width - 2 * seg.offset) < 1e-9 or abs(m.width - seg.width) < 1e-9]
            model = match[0] if match else None
            self._segments.append((model, model.qs if model else QuasistaticTable(QuasistaticModel.from_segment(seg))))
        self.models = tuple(m for m, _ in self._segments)
        self._fused = {name: _FusedArm.build(self._segments, name) for name in self.load_states}

    def _state_name(self, load_state) -> str:
        if isinstance(load_state, (int, np.integer)) and not isinstance(load_state, bool):
            if not 0 <= load_state < len(self.load_states):
                raise UsageError(f"load_state: index {load_state} out of range (0..{len(self.load_states) - 1}: "
                                 f"{', '.join(self.load_states)})")
            return self.load_states[int(load_state)]
        if load_state not in self.load_states:
            raise UsageError(f"load_state: {load_state!r} is not one of {', '.join(self.load_states)}")
        return load_state

    def pressure(self, load_state, kappa, clip: bool = True) -> np.ndarray:
        name = self._state_name(load_state)
        k = np.abs(np.asarray(kappa, dtype=float))
        if k.shape[-1:] != (self.n_segments,):
            raise UsageError(f"kappa: last axis must be the arm's {self.n_segments} segments, got shape {k.shape}")
        fused = self._fused[name]
        if fused is not None:
            u = fused(k)  # +inf past the quasistatic tables
            if clip:
                return np.minimum(np.maximum(u, 0.0), self.rating)
            u[np.isinf(u)] = np.nan
            return u
        flat = k.reshape(-1, self.n_segments)
        u = np.empty_like(flat)
        for i, (model, qs) in enumerate(self._segments):
            u[:, i] = qs(flat[:, i])
            if model is not None and name in model.load_states:
                u[:, i] += model._p_load(model.load_states.index(name), flat[:, i])
        if clip:
            u = np.clip(np.nan_to_num(u, nan=np.inf), 0.0, self.rating)
        return u.reshape(k.shape)


class _FusedArm:
    """ArmLoadModel.pressure for one load state when every load model it uses is a network.

    The segments' computations are stacked and run together: the quasistatic tables (one grid
    size, each its own uniform spacing) interpolated in one indexing operation, and the networks
    as batched products over the segment axis, the one-hot load state folded into the first
    layer's bias (x W1 = W1[:, s] + kappa W1[:, -1]). A segment without a load model gets zero
    weights (P_load = 0). About twenty numpy calls for any number of segments, where the loop over
    segments takes about twenty per segment. Equal to the loop (tests/test_learning.py).
    """

    def __init__(self, step, table, w1, b1, w2, b2, w3, b3, scale, offset):
        self.step, self.table, self.w1, self.b1, self.w2, self.b2 = step, table, w1, b1, w2, b2
        self.w3, self.b3, self.scale, self.offset = w3, b3, scale, offset
        self.last = table.shape[1] - 1
        self.rows = np.arange(table.shape[0])

    @classmethod
    def build(cls, segments, name: str) -> "_FusedArm | None":
        tables = [qs for _, qs in segments]
        if len({t.kappa.size for t in tables}) != 1:
            return None
        used = [m if m is not None and name in m.load_states else None for m, _ in segments]
        if any(m is not None and not isinstance(m, NetworkLoadModel) for m in used):
            return None
        nets = [m for m in used if m is not None]
        sizes = {(m.layers[0][0].shape[0], m.layers[1][0].shape[0]) for m in nets if len(m.layers) == 3}
        if len(sizes) > 1 or len(sizes) < min(len(nets), 1):
            return None  # networks of other shapes: the loop over segments
        h1, h2 = sizes.pop() if sizes else (1, 1)
        n = len(segments)
        w1, b1, w2 = np.zeros((n, h1)), np.zeros((n, h1)), np.zeros((n, h1, h2))
        b2, w3, b3, scale, offset = np.zeros((n, h2)), np.zeros((n, h2)), np.zeros(n), np.zeros(n), np.zeros(n)
        for i, m in enumerate(used):
            if m is None:
                continue
            (a1, c1), (a2, c2), (a3, c3) = m.layers
            w1[i] = a1[:, -1] / m.kappa_scale
            b1[i] = c1 + a1[:, m.load_states.index(name)]
            w2[i], b2[i], w3[i], b3[i] = a2.T, c2, a3[0], c3[0]
            scale[i], offset[i] = m.p_std, m.p_mean
        step = np.array([t.kappa[1] - t.kappa[0] for t in tables])
        return cls(step, np.stack([t.p for t in tables]), w1, b1, w2, b2, w3, b3, scale, offset)

    def __call__(self, k: np.ndarray) -> np.ndarray:
        x = k / self.step
        i = np.minimum(x.astype(np.int64), self.last - 1)
        f = x - i
        p_qs = self.table[self.rows, i] * (1 - f) + self.table[self.rows, i + 1] * f
        p_qs[x > self.last] = np.inf
        h = np.maximum(k[..., None] * self.w1 + self.b1, 0)
        h = np.maximum((h[..., None, :] @ self.w2)[..., 0, :] + self.b2, 0)
        return p_qs + ((h * self.w3).sum(-1) + self.b3) * self.scale + self.offset


# --- training -----------------------------------------------------------------------------------------


def segment_model(ds: DatasetFolder, width: float) -> QuasistaticModel:
    """The quasistatic model of the dataset's segments of `width`, from their nominal spec."""
    specs = nominal_specs(ds)
    models = []
    for case in ds.manifest["load_cases"]:
        if abs(case["width"] - width) <= 1e-9:
            models.append(QuasistaticModel.from_segment(specs[case["configuration"]].segments[case["segment"]]))
    first = models[0]
    for other in models[1:]:
        if (other.width, other.rest_length, other.actuator) != (first.width, first.rest_length, first.actuator):
            raise InputError(f"{ds.path}: the {width * 1000:g} mm segments of its configurations differ in their "
                             f"actuators or lengths; one load model per width needs them equal")
    return first


def nominal_specs(ds: DatasetFolder) -> dict[str, ArmSpec]:
    """Each configuration's nominal spec, re-made from the task file or the reference arm and checked
    against the spec hash in the manifest."""
    from mjsoft.datasets import load_task
    from mjsoft.spec.reference import load_arm

    out = {}
    source = ds.manifest.get("task", {}).get("source", "")
    task_specs = {}
    if source and Path(source).is_file():
        try:
            task_specs = {c.name: c.spec for c in load_task(source).configurations}
        except SpecError:
            task_specs = {}
    for conf in ds.manifest["configurations"]:
        candidates = [task_specs.get(conf["name"])]
        try:
            candidates.append(load_arm(conf["arm"]).replace(medium=MediumSpec.named(conf["medium"])))
        except SpecError:
            pass
        for spec in candidates:
            if spec is not None and spec_hash(spec) == conf["spec_hash"]:
                out[conf["name"]] = spec
                break
        else:
            raise InputError(f"{ds.path}: cannot re-make the nominal spec of {conf['name']} (neither its task file "
                             f"{source or '?'} nor the reference arm {conf['arm']!r} has spec hash "
                             f"{conf['spec_hash']}); the dataset was made with other arm files")
    return out


def train_load_model(dataset: str | Path, width: float, kind: str, out: str | Path,
                     options: TrainingOptions | None = None, progress: bool = True) -> tuple[LoadModel, dict]:
    """Fit a load model of one segment width (m) on a dataset; write OUT/model.safetensors."""
    if kind not in KINDS:
        raise UsageError(f"--kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    options = options or TrainingOptions(**NETWORK_OPTIONS)
    out = check_output_dir(out, "--out")
    ds = open_dataset(dataset)
    train, val = ds.points("train", width), ds.points("validation", width)
    qs = QuasistaticTable(segment_model(ds, width))
    k_train, k_val = np.abs(train.kappa), np.abs(val.kappa)
    target = train.u - qs(k_train)
    if not np.all(np.isfinite(target)):
        raise InputError(f"{ds.path}: curvatures of the {width * 1000:g} mm segments beyond the quasistatic table")
    states = train.states
    meta = {"format": FORMAT, "kind": "load-model", "versions": versions(),
            "architecture": {"kind": kind, "width": width, "load_states": list(states), "quasistatic": qs.describe(),
                             "degree": DEGREE if kind != "network" else None},
            "dataset": {"path": str(ds.path), "identity_hash": ds.identity_hash, "medium": ds.medium,
                        "signature": ds.load_signature(width)},
            "training": {"points": int(train.u.size), "validation_points": int(val.u.size)}}
    out.mkdir(parents=True, exist_ok=True)
    if kind == "network":
        model, tensors = _train_network(ds, width, states, qs, train.state, k_train, target, k_val, val, options,
                                        out, meta, progress)
    elif kind == "curve-fit":
        coef, domain = [], []
        for i in range(len(states)):
            sel = train.state == i
            p = np.polynomial.Polynomial.fit(k_train[sel], target[sel], DEGREE)
            coef.append(p.coef), domain.append(p.domain)
        model = CurveFitLoadModel(width, states, qs, np.array(coef), np.array(domain), meta)
        tensors = {"coef": model.coef, "domain": model.domain}
    else:
        exps = np.array([(i, j) for i in range(min(DEGREE, len(states) - 1) + 1) for j in range(DEGREE + 1 - i)])
        domain = np.array([k_train.min(), k_train.max()])
        model = SurfaceFitLoadModel(width, states, qs, exps, np.zeros(len(exps)), domain, meta)
        s = np.array([model._s(i) for i in train.state])
        model.coef = np.linalg.lstsq(model.design(s, k_train), target, rcond=None)[0]
        tensors = {"exponents": exps, "coef": model.coef, "domain": domain}
    meta["metrics"] = {"validation": evaluate_points(model, val)}
    meta["training"]["parameters"] = int(sum(np.asarray(v).size for k, v in tensors.items() if k != "domain"
                                             and k != "exponents"))
    write_tensors(out / MODEL_FILE, tensors, meta)
    return model, meta


def _train_network(ds, width, states, qs, train_state, k_train, target, k_val, val, options, out, meta,
                   progress):
    kappa_scale = float(np.max(k_train))
    p_mean, p_std = float(target.mean()), float(target.std() or 1.0)
    onehot = np.eye(len(states))
    x = np.column_stack([onehot[train_state], k_train / kappa_scale])
    xv = np.column_stack([onehot[val.state], k_val / kappa_scale])
    train_set = PointDataset(x, (target - p_mean) / p_std)
    val_set = PointDataset(xv, (val.u - qs(k_val) - p_mean) / p_std)
    torch.manual_seed(options.seed)
    module = LoadNetwork(len(states))
    identity = {"kind": "load-model", "width": width, "dataset": ds.identity_hash,
                "signature": ds.load_signature(width)}
    result = fit(module, torch.nn.functional.mse_loss, lambda epoch: (train_set.x, train_set.y),
                 (val_set.x, val_set.y), options, out / STATE_FILE, identity, progress=progress,
                 desc=f"load model {width * 1000:g} mm")
    state = module.state_dict()
    model = NetworkLoadModel(width, states, qs, inference.linear_layers(state, "net"), kappa_scale, p_mean, p_std,
                             meta, module)
    meta["architecture"].update(parameters=count_parameters(module), inputs=["one-hot load state", "|kappa| / scale"])
    meta["normalization"] = {"kappa_scale": kappa_scale, "p_mean": p_mean, "p_std": p_std}
    meta["training"].update(asdict(options), epochs_run=result.epochs_run, best_epoch=result.best_epoch,
                            train_seconds=result.wall_s, cpu_seconds=result.cpu_s, history=result.history)
    from mjsoft.learning.plots import plot_learning_curve

    plot_learning_curve(result.history, out / "learning_curve.png", f"load model {width * 1000:g} mm",
                        result.best_epoch)
    return model, dict(state)


def load_model_from_checkpoint(tensors: dict, meta: dict, path: Path) -> LoadModel:
    arch = meta["architecture"]
    qs = QuasistaticTable.from_description(arch["quasistatic"])
    t = {k: v.numpy() for k, v in tensors.items()}
    if arch["kind"] == "network":
        module = LoadNetwork(len(arch["load_states"]))
        module.load_state_dict(tensors)
        module.eval()
        n = meta["normalization"]
        return NetworkLoadModel(arch["width"], arch["load_states"], qs, inference.linear_layers(tensors, "net"),
                                n["kappa_scale"], n["p_mean"], n["p_std"], meta, module)
    if arch["kind"] == "curve-fit":
        return CurveFitLoadModel(arch["width"], arch["load_states"], qs, t["coef"], t["domain"], meta)
    if arch["kind"] == "surface-fit":
        return SurfaceFitLoadModel(arch["width"], arch["load_states"], qs, t["exponents"], t["coef"], t["domain"], meta)
    raise CheckpointError(f"{path}: unknown load-model kind {arch['kind']!r}")


def evaluate_points(model: LoadModel, points) -> dict:
    """Errors of u (Pa) per load state and over all: {"per_state": {NAME: {...}}, "all": {...}}."""
    per, errors = {}, []
    for i, name in enumerate(points.states):
        sel = points.state == i
        if not sel.any():
            continue
        err = model.pressure(name, points.kappa[sel]) - points.u[sel]
        per[name] = error_summary(err)
        errors.append(err)
    return {"per_state": per, "all": error_summary(np.concatenate(errors))}


__all__ = ["ArmLoadModel", "CurveFitLoadModel", "KINDS", "LoadModel", "NetworkLoadModel", "QuasistaticTable",
           "SurfaceFitLoadModel", "load_model_from_checkpoint", "train_load_model"]
