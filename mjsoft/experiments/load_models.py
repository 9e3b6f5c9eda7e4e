"""001 Experiment 2's models: how well each load model predicts u on sweeps it has never seen.

    result = run_load_models(train_dataset, heldout_dataset)

For every segment width with a load case: the network of Table III, the individual curve fit and
the single surface fit are trained on `train_dataset` (tasks/experiment2.toml: the network's
early stopping reads its validation split, the fits use the training split only), then scored on
every sweep of `heldout_dataset`, the same task built with another seed (fresh arms and noise):
the RMS and max error of u (Pa) per load state. "quasistatic only" (P_load = 0) is the floor the
load models improve on. 001 reports this experiment as curvature errors of closed-loop control
(Table V), which needs the controllers; here the models' own error is measured.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjsoft.learning.data import check_signature, open_dataset
from mjsoft.learning.load_model import (
    KINDS,
    NETWORK_OPTIONS,
    QuasistaticTable,
    evaluate_points,
    segment_model,
    train_load_model,
)
from mjsoft.learning.metrics import error_summary

LABELS = {"quasistatic": "quasistatic only", "curve-fit": "individual curve fit", "surface-fit": "single surface fit",
          "network": "deep network (Table III)"}


def heldout_points(ds, width: float):
    """Every point of both splits of a dataset, for one width (concatenated)."""
    a, b = ds.points("train", width), ds.points("validation", width)
    return type(a)(u=np.concatenate([a.u, b.u]), kappa=np.concatenate([a.kappa, b.kappa]),
                   state=np.concatenate([a.state, b.state]), states=a.states, width=width)


def run_load_models(train_dataset: str | Path, heldout_dataset: str | Path, out: str | Path, seed: int = 0,
                    options=None, progress: bool = True, echo=print) -> dict:
    """The experiment (module docstring); `options` replace the network's training options (NETWORK_OPTIONS)."""
    from mjsoft.learning.training import TrainingOptions

    ds, held = open_dataset(train_dataset), open_dataset(heldout_dataset)
    out = Path(out)
    widths = {}
    for width in ds.widths():
        check_signature(ds.load_signature(width), held.load_signature(width), "load models", str(held.path))
        points = heldout_points(held, width)
        qs = QuasistaticTable(segment_model(ds, width))
        rows = {"quasistatic": _quasistatic_only(qs, points)}
        info = {}
        for kind in KINDS:
            opts = options or TrainingOptions(**NETWORK_OPTIONS, seed=seed)
            model, meta = train_load_model(ds.path, width, kind, out / f"{kind}-{width * 1000:g}mm", opts,
                                           progress=progress)
            rows[kind] = evaluate_points(model, points)
            t = meta["training"]
            info[kind] = {"parameters": t.get("parameters"), "epochs": t.get("best_epoch"),
                          "train_seconds": t.get("train_seconds")}
        widths[f"{width * 1000:g}"] = {"width": width, "load_states": list(points.states),
                                       "heldout_points": int(points.u.size), "errors": rows, "models": info}
        echo(f"{width * 1000:g} mm: RMS of u on held-out sweeps: " + ", ".join(
            f"{k} {v['all']['rms']:.0f} Pa" for k, v in rows.items()))
    return {"train_dataset": str(ds.path), "heldout_dataset": str(held.path), "medium": ds.medium, "widths": widths}


def _quasistatic_only(qs: QuasistaticTable, points) -> dict:
    per, errors = {}, []
    for i, name in enumerate(points.states):
        sel = points.state == i
        err = np.clip(qs(np.abs(points.kappa[sel])), 0, qs.rating) - points.u[sel]
        per[name] = error_summary(err)
        errors.append(err)
    return {"per_state": per, "all": error_summary(np.concatenate(errors))}


def load_table(result: dict) -> str:
    lines = [f"{'width':>6}  {'model':28}{'RMS Pa':>9}{'max Pa':>9}   per load state: RMS Pa"]
    for w, entry in result["widths"].items():
        for kind, row in entry["errors"].items():
            per = ", ".join(f"{n} {e['rms']:.0f}" for n, e in row["per_state"].items())
            lines.append(f"{w + ' mm':>6}  {LABELS[kind]:28}{row['all']['rms']:9.0f}{row['all']['max_abs']:9.0f}"
                         f"   {per}")
    return "\n".join(lines)
