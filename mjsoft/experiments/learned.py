"""Issue 12's learned models inside the controllers: load models and calibrations by name.

    make_controller("quasistatic-load", spec, goal, Setup(options={
        "model": "network", "model.dir": "runs/load",                       # or curve-fit, surface-fit
        "model.calibration": "lstm", "model.classifier": "runs/classify/lstm"}))   # or calibration=truth

Importing this module registers three load models with mjsoft.control.registry:

    network       Table III's network per segment width (001's proposed load model)
    curve-fit     001's individual curve fit (a 6th-order polynomial per load state)
    surface-fit   001's single surface fit (one polynomial surface per width)

each read from a folder of checkpoints (`dir`: every subfolder holding a model.safetensors of
that kind, as `mjsoft experiment load --out DIR` and `mjsoft train load-model` write them). A
segment takes the model of its width, in the load state the calibration gives it; a segment
without a model of its width, or whose model has no such load state (001's tip segments carry
no load), gets P_qs alone. Two calibrations (option `calibration`):

    lstm    001 IV-D: one sweep of the base segment (the protocol the classifier was trained on,
            the hardware's sensor noise, seeded), classified by the LSTM checkpoint
            `classifier`; the predicted configuration is every segment's load state, kept even
            when it is wrong. The sweep is logged (MCAP) under `log` when given.
    truth   the ground-truth load state: the arm's own configuration (its spec's name, or
            `state`), 001's Experiment 2.

The control package knows none of this: it sees the LoadModel protocol and a LoadCalibration.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Sequence

import numpy as np

from mjsoft.build.generator import arm_mjcf
from mjsoft.control.hardware import DATASET_NOISE
from mjsoft.control.load import LoadCalibration
from mjsoft.control.registry import register_load_model
from mjsoft.datasets.builder import actuator_column
from mjsoft.datasets.jobs import stable_key
from mjsoft.experiments.sweeps import SensorNoise, SweepProtocol, run_sweep
from mjsoft.learning.checkpoint import MODEL_FILE, CheckpointError, load_checkpoint
from mjsoft.learning.load_model import KINDS, LoadModel
from mjsoft.logs import LogWriter
from mjsoft.spec.arm import ArmSpec, SpecError, spec_hash

CALIBRATIONS = ("lstm", "truth")
OPTIONS = ("dir", "calibration", "classifier", "seed", "log", "state")
# A segment takes a model whose width is within this of its own (m).
WIDTH_TOLERANCE = 1e-6


@functools.lru_cache(maxsize=32)
def _checkpoint(path: str):
    return load_checkpoint(path)


def model_checkpoints(folder: str | Path, kind: str, where: str = "dir") -> dict[float, Path]:
    """Width (m) -> checkpoint folder of every load model of `kind` in `folder` (itself, or its subfolders)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise SpecError(f"{where}: {folder} is not a folder of load-model checkpoints")
    found: dict[float, Path] = {}
    candidates = [folder] if (folder / MODEL_FILE).exists() else sorted(p for p in folder.iterdir() if p.is_dir())
    for path in candidates:
        if not (path / MODEL_FILE).exists():
            continue
        try:
            model = _checkpoint(str(path.resolve()))
        except CheckpointError as exc:
            raise SpecError(f"{where}: {exc}") from None
        if getattr(model, "kind", None) != "load-model" or model.meta["architecture"]["kind"] != kind:
            continue
        width = round(model.width, 6)
        if width in found:
            raise SpecError(f"{where}: {folder} holds two {kind} models of width {model.width * 1000:g} mm")
        found[width] = path
    if not found:
        raise SpecError(f"{where}: no {kind} load model in {folder} (expected subfolders such as "
                        f"{kind}-80mm/{MODEL_FILE}, as `mjsoft experiment load --out DIR` writes)")
    return found


def load_models(folder: str | Path, kind: str, where: str = "dir") -> tuple[LoadModel, ...]:
    """Every load model of `kind` in `folder`, one per width, widest first."""
    found = model_checkpoints(folder, kind, where)
    return tuple(_checkpoint(str(found[w].resolve())) for w in sorted(found, reverse=True))


def segment_models(spec: ArmSpec, models: Sequence[LoadModel]) -> tuple[LoadModel | None, ...]:
    """The model of each segment's width (None where there is none)."""
    out = []
    for seg in spec.segments:
        match = [m for m in models if abs(m.width - seg.width) <= WIDTH_TOLERANCE]
        out.append(match[0] if match else None)
    return tuple(out)


def states_for(models: Sequence[LoadModel | None], configuration: str) -> tuple[str | None, ...]:
    """Each segment's load state when the arm is `configuration`: None where its model does not know it."""
    return tuple(configuration if m is not None and configuration in m.load_states else None for m in models)


def truth_calibration(models: Sequence[LoadModel | None], state: str | None = None):
    """The ground truth: the arm's configuration (its spec's name, or `state`) as every segment's load state."""
    def calibrate(spec: ArmSpec) -> LoadCalibration:
        configuration = state if state is not None else spec.name
        return LoadCalibration(states_for(models, configuration), "ground truth", {"configuration": configuration})
    return calibrate


def calibration_sweep(classifier, spec: ArmSpec, noise: SensorNoise = DATASET_NOISE, seed: int = 0,
                      log: str | Path | None = None) -> dict:
    """001's single-shot calibration: one sweep of the base segment, classified.

    The sweep follows the protocol of the classifier's training data (its checkpoint says which),
    with `noise` on the sensors drawn from `seed`. Returns {"predicted", "probabilities", "log",
    "protocol"}; the sweep is logged to `log` (an MCAP path) when given.
    """
    signature = classifier.meta["dataset"]["signature"]
    protocol = SweepProtocol(**signature["protocol"])
    writer = None
    if log is not None:
        writer = LogWriter(Path(log), spec=spec, mjcf=arm_mjcf(spec), command="calibration", seed=None,
                           config={"calibration": "lstm", "classifier": str(classifier.path),
                                   "protocol": signature["protocol"], "seed": str(seed), "segments": [0]})
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(stable_key("calibration"),
                                                                            stable_key(spec_hash(spec)))))
    try:
        samples = run_sweep(spec, (0,), protocol, noise, rng, writer=writer)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    u = samples.sensor[:, actuator_column(spec, 0, protocol.actuator)]
    kappa = samples.curvature[:, 0]
    probabilities = classifier.probabilities(u, kappa)
    predicted = classifier.classes[int(np.argmax(probabilities))]
    if writer is not None:
        writer.close(summary={"predicted": predicted, "probabilities": probabilities.tolist()})
    return {"predicted": predicted, "probabilities": dict(zip(classifier.classes, probabilities.tolist())),
            "log": None if log is None else str(log), "protocol": signature["protocol"]}


def lstm_calibration(classifier, models: Sequence[LoadModel | None], noise: SensorNoise = DATASET_NOISE, seed: int = 0,
                     log_dir: str | Path | None = None):
    """001 IV-D's calibration (module notes): the classifier's s_hat for every segment, kept even when wrong."""
    def calibrate(spec: ArmSpec) -> LoadCalibration:
        log = None if log_dir is None else Path(log_dir) / f"calibration-{spec.name}-{spec_hash(spec)}.mcap"
        detail = calibration_sweep(classifier, spec, noise, seed, log)
        return LoadCalibration(states_for(models, detail["predicted"]), "lstm", detail)
    return calibrate


def _build(kind: str):
    def build(spec: ArmSpec, options: dict):
        where = f"controllers.quasistatic-load.model.{{}} (model={kind})"
        for key in options:
            if key not in OPTIONS:
                raise SpecError(f"{where.format(key)}: unknown option (known: {', '.join(OPTIONS)})")
        if "dir" not in options:
            raise SpecError(f"{where.format('dir')}: give the folder of the {kind} checkpoints (model.dir=DIR)")
        models = segment_models(spec, load_models(options["dir"], kind, where.format("dir")))
        mode = options.get("calibration", "lstm")
        if mode not in CALIBRATIONS:
            raise SpecError(f"{where.format('calibration')}: must be one of {', '.join(CALIBRATIONS)}, got {mode!r}")
        if mode == "truth":
            state = options.get("state")
            return models, truth_calibration(models, None if state is None else str(state))
        if "classifier" not in options:
            raise SpecError(f"{where.format('classifier')}: calibration=lstm needs the LSTM checkpoint "
                            f"(model.classifier=DIR)")
        try:
            classifier = _checkpoint(str(Path(options["classifier"]).resolve()))
        except CheckpointError as exc:
            raise SpecError(f"{where.format('classifier')}: {exc}") from None
        if getattr(classifier, "arch", None) is None or not hasattr(classifier, "probabilities"):
            raise SpecError(f"{where.format('classifier')}: {options['classifier']} is not a classifier checkpoint")
        seed = options.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise SpecError(f"{where.format('seed')}: an integer >= 0, got {seed!r}")
        return models, lstm_calibration(classifier, models, DATASET_NOISE, seed, options.get("log"))
    return build


SUMMARIES = {"network": "Table III's network per width (001's proposed load model)",
             "curve-fit": "001's individual curve fit: a 6th-order polynomial per load state and width",
             "surface-fit": "001's single surface fit: one polynomial surface per width"}
for _kind in KINDS:
    register_load_model(_kind, SUMMARIES[_kind] + "; model.dir=DIR, model.calibration=lstm|truth, "
                        "model.classifier=DIR", _build(_kind), replace=True)


__all__ = ["CALIBRATIONS", "calibration_sweep", "load_models", "lstm_calibration", "model_checkpoints",
           "segment_models", "states_for", "truth_calibration"]
