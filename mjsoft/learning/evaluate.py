"""`evaluate(checkpoint, dataset, split)`: a trained model's figures on a dataset split.

Classifier: precision and recall per class and their means (fractions), accuracy, and the
confusion matrix (rows true, columns predicted), on the split's base-segment sweeps.
Load model: the RMS, mean and max absolute error of u (Pa) per load state and over all, on
every point of the split's segments of the model's width.
The dataset must present the inputs the model was trained on (its classes or load states, arms
and sweep protocol); one that does not is refused in one line.
"""

from __future__ import annotations

from pathlib import Path

from mjsoft.learning.checkpoint import CheckpointError, load_checkpoint
from mjsoft.learning.classifier import Classifier
from mjsoft.learning.data import check_signature, open_dataset
from mjsoft.learning.load_model import LoadModel, evaluate_points
from mjsoft.learning.metrics import confusion_matrix, precision_recall


def evaluate(checkpoint: str | Path, dataset: str | Path, split: str = "validation") -> dict:
    model = load_checkpoint(checkpoint)
    ds = open_dataset(dataset)
    out = {"checkpoint": str(checkpoint), "dataset": str(ds.path), "split": split}
    if isinstance(model, Classifier):
        check_signature(model.meta["dataset"]["signature"], ds.classifier_signature(), "classifier", str(ds.path))
        sweeps = ds.sweeps(split)
        predicted = model.classify_index(sweeps.u, sweeps.kappa) if len(sweeps.label) else []
        confusion = confusion_matrix(sweeps.label, predicted, len(model.classes))
        out.update(kind="classifier", arch=model.arch, sweeps=int(len(sweeps.label)),
                   **precision_recall(confusion, model.classes))
        return out
    if isinstance(model, LoadModel):
        check_signature(model.meta["dataset"]["signature"], ds.load_signature(model.width), "load model",
                        str(ds.path))
        points = ds.points(split, model.width)
        out.update(kind="load-model", model=model.meta["architecture"]["kind"], width=model.width,
                   **evaluate_points(model, points))
        return out
    raise CheckpointError(f"{checkpoint}: a {model.kind} checkpoint; evaluate reads classifiers and load models")
