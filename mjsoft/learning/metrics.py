"""The figures 001 reports: precision and recall per class (eqs. 9-10) and their means; errors of u."""

from __future__ import annotations

import numpy as np


def confusion_matrix(true: np.ndarray, predicted: np.ndarray, classes: int) -> np.ndarray:
    """(classes, classes) counts: row = true class, column = predicted class."""
    m = np.zeros((classes, classes), dtype=np.int64)
    np.add.at(m, (np.asarray(true, dtype=np.int64), np.asarray(predicted, dtype=np.int64)), 1)
    return m


def precision_recall(confusion: np.ndarray, names) -> dict:
    """{"precision": {"mean": x, NAME: x, ...}, "recall": {...}, "accuracy": x, "confusion": [[...]]}.

    Precision = Tp / (Tp + Fp), recall = Tp / (Tp + Fn), as fractions; a class never predicted
    has precision 0 (as scikit-learn's zero_division=0). Means are unweighted over classes
    (001's Table IV: its mean recall 94.67 % is the mean of 100, 96 and 88).
    """
    confusion = np.asarray(confusion)
    tp = np.diag(confusion).astype(float)
    predicted = confusion.sum(axis=0)
    actual = confusion.sum(axis=1)
    precision = np.divide(tp, predicted, out=np.zeros_like(tp), where=predicted > 0)
    recall = np.divide(tp, actual, out=np.zeros_like(tp), where=actual > 0)
    out = {"precision": {"mean": float(precision.mean())}, "recall": {"mean": float(recall.mean())}}
    for i, name in enumerate(names):
        out["precision"][name] = float(precision[i])
        out["recall"][name] = float(recall[i])
    out["accuracy"] = float(tp.sum() / max(confusion.sum(), 1))
    out["confusion"] = confusion.tolist()
    return out


def error_summary(error: np.ndarray) -> dict:
    """RMS, mean absolute and max absolute of an error array (its units), and the count."""
    error = np.asarray(error, dtype=float)
    return {"rms": float(np.sqrt(np.mean(error ** 2))), "mean_abs": float(np.mean(np.abs(error))),
            "max_abs": float(np.max(np.abs(error))), "points": int(error.size)}
