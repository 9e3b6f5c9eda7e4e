"""mjsoft.learning: 001's networks, checkpoints, resumable training, load models, Experiment 1 on tiny data."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import default_sigint

from mjsoft.datasets import build_dataset, load_task, read_npz, write_npz
from mjsoft.learning import (
    ArmLoadModel,
    CheckpointError,
    InputError,
    load_checkpoint,
    train_classifier,
    train_load_model,
)
from mjsoft.learning.checkpoint import read_tensors, write_tensors
from mjsoft.learning.classifier import classifier_options
from mjsoft.learning.evaluate import evaluate
from mjsoft.learning.inference import StackedLSTM, dense_stack, lstm_weights
from mjsoft.learning.load_model import QuasistaticTable
from mjsoft.learning.networks import (
    FCClassifier,
    KerasLSTM,
    LoadNetwork,
    LSTMClassifier,
    _KerasLSTMFunction,
    count_parameters,
    keras_lstm_reference,
)
from mjsoft.learning.training import TrainingOptions
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.spec.reference import load_arm

ROOT = Path(__file__).resolve().parent.parent
TASKS = ROOT / "tasks"
QUIET = {"progress": False}


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("learning") / "smoke"
    build_dataset(load_task(TASKS / "smoke.toml"), out, progress=False, echo=lambda s: None)
    return out


def tiny(arch="lstm", **changes):
    return classifier_options(arch, **{"epochs": 3, "batch_size": 8, **changes})


# --- the networks -------------------------------------------------------------------------------------


def test_parameter_counts_are_001s():
    # Keras: an LSTM layer has 4 u (inputs + u + 1) weights; Table I: 4*30*33 + 4*30*61 + 31*3.
    assert count_parameters(LSTMClassifier()) == 4 * 30 * (2 + 30 + 1) + 4 * 30 * (30 + 30 + 1) + 3 * 31 == 11373
    assert count_parameters(FCClassifier(samples=100)) == 250883
    assert count_parameters(LoadNetwork(3)) == 4 * 128 + 128 + 128 * 32 + 32 + 33


@pytest.mark.parametrize("activation", ["relu", "tanh"])
def test_keras_lstm_step_by_hand(activation):
    # One unit, one input, two steps, written out from Keras's equations.
    layer = KerasLSTM(1, 1, activation, return_sequences=True)
    with torch.no_grad():
        layer.kernel[:] = torch.tensor([[0.5, -0.3, 0.8, 1.2]])  # i, f, o, cell
        layer.recurrent_kernel[:] = torch.tensor([[0.1, 0.2, -0.4, 0.7]])
        layer.bias[:] = torch.tensor([0.05, 1.0, -0.1, 0.2])
    x = torch.tensor([[[1.0], [-0.5]]])
    sig = lambda v: 1 / (1 + np.exp(-v))  # noqa: E731
    act = (lambda v: max(v, 0.0)) if activation == "relu" else np.tanh
    h = c = 0.0
    expected = []
    for xt in (1.0, -0.5):
        z = [0.5 * xt + 0.1 * h + 0.05, -0.3 * xt + 0.2 * h + 1.0, 0.8 * xt - 0.4 * h - 0.1, 1.2 * xt + 0.7 * h + 0.2]
        c = sig(z[1]) * c + sig(z[0]) * act(z[3])
        h = sig(z[2]) * act(c)
        expected.append(h)
    assert np.allclose(layer(x).detach().numpy().ravel(), expected, rtol=1e-6)


@pytest.mark.parametrize("activation", ["relu", "tanh"])
def test_written_out_backward_matches_autograd(activation):
    torch.manual_seed(0)
    x = torch.randn(2, 4, 2, dtype=torch.float64, requires_grad=True)
    w = (0.5 * torch.randn(2, 12, dtype=torch.float64)).requires_grad_()
    u = (0.4 * torch.randn(3, 12, dtype=torch.float64)).requires_grad_()
    b = (0.3 * torch.randn(12, dtype=torch.float64)).requires_grad_()

    def fused(*args):
        return _KerasLSTMFunction.apply(*args, activation)

    assert torch.autograd.gradcheck(fused, (x, w, u, b))
    out = fused(x, w, u, b)
    ref = keras_lstm_reference(x, w, u, b, activation)
    assert torch.allclose(out, ref, atol=1e-14)
    g1 = torch.autograd.grad(out.square().sum(), (x, w, u, b))
    g2 = torch.autograd.grad(ref.square().sum(), (x, w, u, b))
    for a, r in zip(g1, g2):
        assert torch.allclose(a, r, atol=1e-12)


@pytest.mark.parametrize("activation", ["relu", "tanh"])
def test_numpy_forward_is_the_torch_forward(activation):
    torch.manual_seed(1)
    net = LSTMClassifier(activation=activation).eval()
    x = torch.randn(5, 100, 2)
    state = net.state_dict()
    fast = StackedLSTM(lstm_weights(state, "lstm1"), lstm_weights(state, "lstm2"), activation)
    head = [(state["dense.weight"].numpy(), state["dense.bias"].numpy())]
    with torch.no_grad():
        ref = net(x).numpy()
    got = dense_stack(fast(x.numpy()), head)
    assert np.allclose(got, ref, rtol=1e-4, atol=1e-5 * np.abs(ref).max())


# --- classifiers, checkpoints, resuming ------------------------------------------------------------


def test_same_seed_same_weights_and_a_checkpoint_loads_back(smoke, tmp_path):
    a, info = train_classifier(smoke, "lstm", tmp_path / "a", tiny(), stitched=4, **QUIET)
    b, _ = train_classifier(smoke, "lstm", tmp_path / "b", tiny(), stitched=4, **QUIET)
    ta, _ = read_tensors(tmp_path / "a" / "model.safetensors")
    tb, _ = read_tensors(tmp_path / "b" / "model.safetensors")
    assert ta.keys() == tb.keys() and all(torch.equal(ta[k], tb[k]) for k in ta)
    assert info["parameters"] == 11373 and info["epochs_run"] == 3
    loaded = load_checkpoint(tmp_path / "a")
    sweeps = read_npz(smoke / "validation.npz")
    assert np.array_equal(loaded.probabilities(sweeps["u"], sweeps["kappa"]), a.probabilities(sweeps["u"],
                                                                                              sweeps["kappa"]))
    assert loaded.classify(sweeps["u"][0], sweeps["kappa"][0]) in ("80-65-50", "80-65-35", "80-50-35")
    assert np.isclose(loaded.probabilities(sweeps["u"][0], sweeps["kappa"][0]).sum(), 1.0)
    assert (tmp_path / "a" / "learning_curve.png").stat().st_size > 1000
    meta = loaded.meta
    assert meta["dataset"]["identity_hash"] and meta["normalization"]["std"] and meta["metrics"]["validation"]


def test_sweeps_refused_with_one_line(smoke, tmp_path):
    clf, _ = train_classifier(smoke, "fc", tmp_path / "fc", tiny("fc", epochs=1), stitched=0, **QUIET)
    s = read_npz(smoke / "validation.npz")
    u, k = s["u"][0], s["kappa"][0]
    bad = u.copy()
    bad[3] = np.nan
    cases = {"not finite at sample 3": (bad, k), "samples per sweep": (u[:-1], k[:-1]),
             "give u in Pa": (u / 6894.757, k), "give kappa in 1/m": (u, k / 1000)}
    for message, (uu, kk) in cases.items():
        with pytest.raises(InputError, match=message) as err:
            clf.classify(uu, kk)
        assert "\n" not in str(err.value)


def test_newer_or_foreign_checkpoints_are_refused(smoke, tmp_path):
    train_classifier(smoke, "fc", tmp_path / "fc", tiny("fc", epochs=1), stitched=0, **QUIET)
    tensors, meta = read_tensors(tmp_path / "fc" / "model.safetensors")
    write_tensors(tmp_path / "new.safetensors", tensors, {**meta, "format": meta["format"] + 1})
    with pytest.raises(CheckpointError, match="newer than this mjsoft reads"):
        load_checkpoint(tmp_path / "new.safetensors")
    (tmp_path / "junk.safetensors").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(tmp_path / "junk.safetensors")
    # A dataset whose arms differ from the training data's is refused by evaluate.
    other = tmp_path / "other"
    shutil.copytree(smoke, other, ignore=shutil.ignore_patterns("logs"))
    manifest = json.loads((other / "manifest.json").read_text())
    manifest["configurations"][1]["spec_hash"] = "0" * 16
    (other / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match="spec_hashes .* differ from those the classifier was trained on"):
        evaluate(tmp_path / "fc", other)
    # A training folder of other options is refused rather than mixed.
    with pytest.raises(CheckpointError, match="holds the training of another"):
        train_classifier(smoke, "fc", tmp_path / "fc", tiny("fc", epochs=1, seed=5), stitched=0, **QUIET)


KILL_EPOCHS = 8


def _train_command(dataset, out):
    return [sys.executable, "-m", "mjsoft.cli", "train", "classifier", str(dataset), "--arch", "lstm", "--out", str(out),
            "--epochs", str(KILL_EPOCHS), "--patience", "100", "--batch-size", "16", "--stitched", "25",
            "--no-progress"]


def _epochs_saved(out: Path) -> int:
    try:
        return read_tensors(out / "training.safetensors")[1]["epoch"]
    except Exception:
        return 0


@pytest.fixture(scope="module")
def uninterrupted(smoke, tmp_path_factory):
    """The weights of the run the killed ones must reproduce (the command's options, in process)."""
    out = tmp_path_factory.mktemp("whole")
    train_classifier(smoke, "lstm", out, classifier_options("lstm", epochs=KILL_EPOCHS, patience=100, batch_size=16),
                     stitched=25, **QUIET)
    return read_tensors(out / "model.safetensors")[0]


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_training_killed_resumes_to_the_uninterrupted_weights(smoke, uninterrupted, tmp_path, sig):
    out = tmp_path / "cut"
    proc = subprocess.Popen(_train_command(smoke, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=default_sigint)
    deadline = time.monotonic() + 300
    while _epochs_saved(out) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert proc.poll() is None, "training finished before it could be interrupted"
    os.kill(proc.pid, sig)
    proc.wait(timeout=120)
    cut_at = _epochs_saved(out)
    assert 2 <= cut_at < KILL_EPOCHS and not (out / "model.safetensors").exists()
    if sig == signal.SIGINT:
        assert proc.returncode == 130
    # the same command again, here in process: it resumes from the saved epoch
    _, info = train_classifier(smoke, "lstm", out, classifier_options("lstm", epochs=KILL_EPOCHS, patience=100,
                                                                      batch_size=16), stitched=25, **QUIET)
    resumed, meta = read_tensors(out / "model.safetensors")
    assert all(torch.equal(uninterrupted[k], resumed[k]) for k in uninterrupted)
    assert meta["training"]["epochs_run"] == KILL_EPOCHS and meta["training"]["resumed_from"] == cut_at


# --- load models ---------------------------------------------------------------------------------------


def test_quasistatic_table_is_the_closed_form():
    # Reference segments: both actuators force-free, so e_P solves -P A (1 + e/e0) = EA e with
    # e_P = -kappa t / (1 + kappa t / 2) on the centre line (docs/kinematics.md).
    seg = load_arm("80-65-50").segments[1]
    qs = QuasistaticModel.from_segment(seg)
    table = QuasistaticTable(qs)
    kappa = np.linspace(0, qs.max_curvature, 997)
    t, a, e0, ea = qs.width, seg.actuator.effective_area, seg.actuator.zero_force_strain, \
        seg.actuator.passive_stiffness
    e = -kappa * t / (1 + kappa * t / 2)
    closed = -ea * e / (a * (1 + e / e0))
    assert np.max(np.abs(table(kappa) - closed)) < 0.01  # Pa, against up to 83 kPa


def _synthetic(smoke: Path, out: Path, p_load) -> Path:
    """The smoke dataset with u replaced by P_qs(|kappa|) + p_load(state, |kappa|) exactly."""
    shutil.copytree(smoke, out, ignore=shutil.ignore_patterns("logs"))
    qs = QuasistaticTable(QuasistaticModel.from_segment(load_arm("80-65-50").segments[0]))
    for split in ("train", "validation"):
        a = read_npz(out / f"{split}.npz")
        k = np.abs(a["kappa"])
        a["u"] = qs(k) + p_load(a["configuration"][:, None], k)
        write_npz(out / f"{split}.npz", a)
    return out


def test_curve_and_surface_fits_recover_a_polynomial_load(smoke, tmp_path):
    def p_load(state, k):
        return 1500.0 * (state + 1) * k - 300.0 * k ** 3 + 40.0 * k ** 6 + 500 * state

    ds = _synthetic(smoke, tmp_path / "poly", p_load)
    for kind in ("curve-fit", "surface-fit"):
        model, meta = train_load_model(ds, 0.08, kind, tmp_path / kind, **QUIET)
        assert meta["metrics"]["validation"]["all"]["rms"] < 1e-3, kind  # Pa
        back = load_checkpoint(tmp_path / kind)
        k = np.linspace(0.1, 1.5, 7)
        for i, name in enumerate(back.load_states):
            assert np.allclose(back.load_pressure(name, k), p_load(i, k), atol=1e-3)
            assert np.array_equal(back.pressure(name, k), back.pressure(i, k))


def test_network_load_model_interface(smoke, tmp_path):
    ds = _synthetic(smoke, tmp_path / "lin", lambda s, k: 2000.0 * k + 800.0 * s)
    opts = TrainingOptions(epochs=40, patience=40, batch_size=16, seed=3, reduce_lr_after=5, keep="last")
    model, meta = train_load_model(ds, 0.08, "network", tmp_path / "net", opts, **QUIET)
    back = load_checkpoint(tmp_path / "net")
    assert back.width == 0.08 and back.load_states == ("80-65-50", "80-65-35", "80-50-35")
    k = np.array([[0.0, 0.5], [1.0, 1.5]])
    u = back.pressure("80-65-35", k)
    assert u.shape == (2, 2) and np.array_equal(u, back.pressure(1, k)) and np.array_equal(u, back.pressure(1, -k))
    assert np.all((u >= 0) & (u <= back.rating))
    assert np.allclose(u, model.pressure("80-65-35", k))
    # the numpy forward is the torch module's (eval mode)
    x = torch.as_tensor(back.inputs(1, np.abs(k).ravel()), dtype=torch.float32)
    with torch.no_grad():
        ref = back.module(x).numpy() * back.p_std + back.p_mean
    assert np.allclose(back.load_pressure(1, k).ravel(), ref, rtol=1e-5, atol=1e-2)
    # a whole arm's feed-forward (stacked networks) is the per-segment models' sum
    spec = load_arm("80-65-35")
    arm = ArmLoadModel(spec, [back])
    ks = np.array([[0.3, 1.1, 2.0], [1.6, 0.2, 0.9]])
    expected = np.stack([back.pressure("80-65-35", ks[:, 0])] + [
        np.clip(QuasistaticModel.from_segment(spec.segments[i]).p_qs(ks[:, i]), 0, back.rating) for i in (1, 2)], -1)
    assert np.allclose(arm.pressure("80-65-35", ks), expected, atol=0.05)
    assert np.allclose(arm.pressure("80-65-35", ks[0]), expected[0], atol=0.05)
    # 40 epochs on 120 points learn the straight line to well under the pressure range
    assert meta["metrics"]["validation"]["all"]["rms"] < 2000
    with pytest.raises(Exception, match="not a load state"):
        back.pressure("80-65-99", k)
    with pytest.raises(Exception, match="out of range"):
        back.pressure(3, k)


def test_arm_load_model_adds_the_load_only_where_there_is_one(smoke, tmp_path):
    ds = _synthetic(smoke, tmp_path / "c", lambda s, k: 1000.0 + 0 * k)
    model, _ = train_load_model(ds, 0.08, "curve-fit", tmp_path / "cf", **QUIET)
    spec = load_arm("80-65-35")
    arm = ArmLoadModel(spec, [model])
    kappa = np.array([[0.8, 1.0, 1.2], [0.2, 0.3, 0.4]])
    u = arm.pressure("80-65-35", kappa)
    assert u.shape == (2, 3)
    assert np.allclose(u[:, 0], model.pressure("80-65-35", kappa[:, 0]))
    for i in (1, 2):  # no 65 or 35 mm model: P_qs alone
        qs = QuasistaticModel.from_segment(spec.segments[i])
        assert np.allclose(u[:, i], qs.p_qs(kappa[:, i]), atol=0.05)
    assert np.array_equal(arm.pressure(1, kappa), u)


# --- commands and Experiment 1 ---------------------------------------------------------------------


def test_train_and_evaluate_commands(smoke, tmp_path, capsys):
    from mjsoft.cli import main

    out = tmp_path / "lstm"
    assert main(["train", "classifier", str(smoke), "--arch", "lstm", "--out", str(out), "--epochs", "2",
                 "--stitched", "2", "--no-progress"]) == 0
    assert main(["evaluate", str(out), str(smoke), "--json", str(tmp_path / "e.json")]) == 0
    result = json.loads((tmp_path / "e.json").read_text())
    assert set(result["precision"]) == {"mean", "80-65-50", "80-65-35", "80-50-35"}
    assert np.array(result["confusion"]).sum() == 3
    assert main(["train", "load-model", str(smoke), "--width", "80mm", "--kind", "curve-fit",
                 "--out", str(tmp_path / "cf")]) == 0
    assert main(["evaluate", str(tmp_path / "cf"), str(smoke), "--split", "train"]) == 0
    assert "RMS error of u" in capsys.readouterr().out
    assert main(["train", "load-model", str(smoke), "--width", "65mm", "--out", str(tmp_path / "x")]) == 2
    assert "no load case of width 65 mm" in capsys.readouterr().err


def test_experiment_classify_on_tiny_data(smoke, tmp_path):
    from mjsoft.experiments.classify import run_classification, table_iv

    options = {"lstm": tiny(), "fc": tiny("fc")}
    result = run_classification(TASKS / "smoke.toml", dataset=smoke, out=tmp_path / "run", trials=2,
                                options=options, stitched=2, workers=1, progress=False, echo=lambda s: None)
    assert result["trials_per_configuration"] == 2
    c = result["classifiers"]["lstm"]
    assert c["parameters"] == 11373 and np.array(c["confusion"]).sum() == 6
    assert set(c["precision"]) == {"mean", "80-65-50", "80-65-35", "80-50-35"}
    logs = sorted((tmp_path / "run" / "trials" / "logs").rglob("*.mcap"))
    assert len(logs) == 6 and all("/trial/" in str(p) for p in logs)
    assert (tmp_path / "run" / "confusion.png").exists()
    assert "001" in table_iv(result)


def test_experiment_payload_on_tiny_data(tmp_path):
    from mjsoft.experiments.payload import payload_table, run_payload, tip_curvature

    spec = load_task(TASKS / "smoke.toml").configurations[2].spec
    light, heavy = tip_curvature(spec, 0.0), tip_curvature(spec, 0.1)
    assert 0 < heavy < light  # a payload at the tip bends the tip segment less
    masses = {"80-65-50": 0.2, "80-65-35": 0.1, "80-50-35": 0.1}
    result = run_payload(TASKS / "smoke.toml", out=tmp_path / "run", train=3, validation=2, grid=2, per_mass=1,
                         workers=1, options=TrainingOptions(epochs=2, batch_size=4), masses=masses, progress=False,
                         echo=lambda s: None)
    c = result["configurations"]["80-65-35"]
    assert c["m_max_kg"] == 0.1 and [r["mass_kg"] for r in c["grid"]] == [0.0, 0.1]
    logs = sorted((tmp_path / "run" / "sweeps" / "logs").rglob("*.mcap"))
    assert len(logs) == 3 * (3 + 2 + 2)
    est = load_checkpoint(tmp_path / "run" / "80-65-35")
    assert est.configuration == "80-65-35" and np.isfinite(c["rms_kg"])
    assert "80-50-35" in payload_table(result)


def test_experiment_load_on_tiny_data(smoke, tmp_path):
    from mjsoft.experiments.load_models import load_table, run_load_models

    result = run_load_models(smoke, smoke, tmp_path / "run", options=TrainingOptions(epochs=3, batch_size=16),
                             progress=False, echo=lambda s: None)
    errors = result["widths"]["80"]["errors"]
    assert set(errors) == {"quasistatic", "network", "curve-fit", "surface-fit"}
    assert "individual curve fit" in load_table(result)


def test_fit_resumes_a_decaying_step_to_the_same_weights(tmp_path):
    from mjsoft.learning.training import fit

    torch.manual_seed(0)
    x, y = torch.randn(64, 3), torch.randn(64)
    val = (torch.randn(16, 3), torch.randn(16))
    options = TrainingOptions(epochs=9, patience=9, batch_size=8, reduce_lr_after=1, keep="last")

    def run(out, stop_at=None):
        torch.manual_seed(1)
        net = LoadNetwork(2)

        def metrics(module):
            state = out / "state.safetensors"
            if stop_at is not None and state.exists() and read_tensors(state)[1]["epoch"] == stop_at:
                raise KeyboardInterrupt  # in epoch stop_at + 1, after epoch stop_at was saved
            return {}

        result = fit(net, torch.nn.functional.mse_loss, lambda epoch: (x, y), val, options, out / "state.safetensors",
                     {"test": 1}, progress=False, metrics=metrics)
        return net, result

    whole, _ = run(tmp_path / "whole")
    with pytest.raises(KeyboardInterrupt):
        run(tmp_path / "cut", stop_at=4)
    assert read_tensors(tmp_path / "cut" / "state.safetensors")[1]["epoch"] == 4
    resumed, result = run(tmp_path / "cut")
    assert result.resumed_from == 4 and result.best_epoch == 9
    assert all(torch.equal(a, b) for a, b in zip(whole.state_dict().values(), resumed.state_dict().values()))
    lr = read_tensors(tmp_path / "cut" / "state.safetensors")[1]["param_groups"][0]["lr"]
    assert lr < options.learning_rate  # the step did decay (validation on noise stops improving)
