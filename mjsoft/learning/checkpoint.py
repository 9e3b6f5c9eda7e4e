"""Checkpoints: weights in safetensors (no pickle, nothing executed on load), everything else beside them.

A checkpoint is one `.safetensors` file: the tensors (weights, or a fit's coefficients) and, in
the file's metadata under "mjsoft", one JSON object:

    format          FORMAT; a newer one is refused in one line
    kind            "classifier" | "load-model" | "payload" | "kinematics"
    architecture    what to build before loading the weights (arch, sizes, parameter count)
    training        the options, seed, epochs run, best epoch, wall and CPU seconds, history
    dataset         the dataset's folder, identity hash and input signature (what the model reads)
    normalization   the input statistics the model was trained with
    metrics         validation figures at the end of training
    versions        mjsoft and torch

`mjsoft train ... --out DIR` writes DIR/model.safetensors; `load_checkpoint(DIR or file)` gives
back the model object (`Classifier`, `LoadModel` or `PayloadEstimator`), on the CPU.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from safetensors import SafetensorError
from safetensors.torch import load as st_load
from safetensors.torch import save as st_save

from mjsoft import __version__
from mjsoft.errors import UsageError
from mjsoft.files import atomic_output

FORMAT = 1
MODEL_FILE = "model.safetensors"
KINDS = ("classifier", "load-model", "payload", "kinematics")


class CheckpointError(UsageError):
    """A checkpoint that cannot be read: missing, damaged, of a newer format, of another kind."""


def versions() -> dict:
    return {"mjsoft": __version__, "torch": torch.__version__.split("+")[0]}


def checkpoint_path(path: str | Path) -> Path:
    """DIR -> DIR/model.safetensors; a file path as given."""
    path = Path(path)
    return path / MODEL_FILE if path.is_dir() else path


def write_tensors(path: str | Path, tensors: dict, meta: dict, fsync: bool = True) -> Path:
    """Tensors (torch or numpy) and a JSON-able `meta`, atomically, as safetensors."""
    data = {k: _tensor(v) for k, v in tensors.items()}
    blob = st_save(data, metadata={"mjsoft": json.dumps(meta, sort_keys=True)})
    with atomic_output(path, "wb", fsync=fsync) as f:
        f.write(blob)
    return Path(path)


def _tensor(v) -> torch.Tensor:
    t = torch.as_tensor(np.asarray(v)) if not isinstance(v, torch.Tensor) else v
    return t.detach().to("cpu").contiguous()


def read_tensors(path: str | Path) -> tuple[dict[str, torch.Tensor], dict]:
    """(tensors on the CPU, meta) of a file written by write_tensors; one-line errors."""
    path = Path(path)
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint") from None
    except IsADirectoryError:
        raise CheckpointError(f"{path}: is a folder without {MODEL_FILE}") from None
    try:
        tensors = st_load(blob)
        header_len = int.from_bytes(blob[:8], "little")
        header = json.loads(blob[8:8 + header_len])
        meta = json.loads(header.get("__metadata__", {}).get("mjsoft", "null"))
    except (SafetensorError, ValueError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{path}: not a readable checkpoint ({exc})") from None
    if not isinstance(meta, dict):
        raise CheckpointError(f"{path}: a safetensors file, but not an mjsoft checkpoint (no 'mjsoft' metadata)")
    return tensors, meta


def read_checkpoint(path: str | Path, kind: str | None = None) -> tuple[dict[str, torch.Tensor], dict, Path]:
    """A model checkpoint's tensors and metadata, checked for format (and kind, when given)."""
    path = checkpoint_path(path)
    tensors, meta = read_tensors(path)
    fmt = meta.get("format")
    if not isinstance(fmt, int):
        raise CheckpointError(f"{path}: checkpoint without a format number")
    if fmt > FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {fmt} is newer than this mjsoft reads ({FORMAT}); "
                              f"upgrade mjsoft (it was written by mjsoft {meta.get('versions', {}).get('mjsoft')})")
    if meta.get("kind") not in KINDS:
        raise CheckpointError(f"{path}: unknown checkpoint kind {meta.get('kind')!r}")
    if kind is not None and meta["kind"] != kind:
        raise CheckpointError(f"{path}: a {meta['kind']} checkpoint, not a {kind}")
    return tensors, meta, path


def load_checkpoint(path: str | Path, device: str = "cpu"):
    """The model in a checkpoint (a DIR of `mjsoft train` or its model.safetensors), ready to use.

    Returns a `Classifier` (classify(u, kappa)), a `LoadModel` (pressure(load_state, kappa)),
    a `PayloadEstimator` (mass(u, kappa)) or a `KinematicModel` (predict(window), 003's maps).
    Weights load on the CPU unless `device` says otherwise; nothing needs a GPU.
    """
    tensors, meta, path = read_checkpoint(path)
    if meta["kind"] == "kinematics":
        from mjsoft.learning.kinematics import KinematicModel

        return KinematicModel.from_checkpoint(tensors, meta, path, device)
    if meta["kind"] == "classifier":
        from mjsoft.learning.classifier import Classifier

        return Classifier.from_checkpoint(tensors, meta, path, device)
    if meta["kind"] == "load-model":
        from mjsoft.learning.load_model import load_model_from_checkpoint

        return load_model_from_checkpoint(tensors, meta, path)
    from mjsoft.learning.payload import PayloadEstimator

    return PayloadEstimator.from_checkpoint(tensors, meta, path, device)
