"""Figures of training and evaluation: learning curves and confusion matrices (PNG, no display)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjsoft.files import save_figure


def _figure(*args, **kwargs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def plot_learning_curve(history: list[dict], path: str | Path, title: str, best_epoch: int) -> Path:
    fig, ax = _figure(figsize=(6, 3.6))
    epochs = [h["epoch"] for h in history]
    ax.plot(epochs, [h["train_loss"] for h in history], label="training")
    ax.plot(epochs, [h["validation_loss"] for h in history], label="validation")
    if best_epoch:
        ax.axvline(best_epoch, color="k", lw=0.8, ls="--", label=f"kept: epoch {best_epoch}")
    ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    out = save_figure(fig, path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out


def plot_confusions(matrices: dict[str, np.ndarray], names, path: str | Path, title: str) -> Path:
    """One panel per classifier: rows true configuration, columns predicted, counts annotated."""
    fig, axes = _figure(1, len(matrices), figsize=(4.2 * len(matrices), 3.8), squeeze=False)
    for ax, (label, m) in zip(axes[0], matrices.items()):
        m = np.asarray(m)
        ax.imshow(m, cmap="Blues", vmin=0, vmax=max(int(m.sum(axis=1).max()), 1))
        for i in range(m.shape[0]):
            for j in range(m.shape[1]):
                ax.text(j, i, str(m[i, j]), ha="center", va="center",
                        color="white" if m[i, j] > m.sum(axis=1).max() / 2 else "black")
        ax.set_xticks(range(len(names)), names, rotation=30)
        ax.set_yticks(range(len(names)), names)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        ax.set_title(label)
    fig.suptitle(title)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out
