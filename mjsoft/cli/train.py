"""`mjsoft train classifier|load-model`: train 001's networks (and the curve fits) on a dataset."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import number, say, whole
from mjsoft.errors import UsageError
from mjsoft.spec.units import UnitError, to_si

TRAIN_EPILOG = """\
Both write OUT/model.safetensors (weights, architecture, training options, the dataset's identity,
normalization and validation metrics), OUT/learning_curve.png (networks) and, while training,
OUT/training.safetensors, the state after the last finished epoch: stopped by Ctrl-C or kill, the
same command resumes there and ends with the weights of an uninterrupted run (same seed, same
bits on the CPU). An OUT holding the training of another model, dataset or options is refused.

examples:
  mjsoft train classifier datasets/experiment1-seed2021 --arch lstm --out runs/lstm
  mjsoft train classifier datasets/experiment1-seed2021 --arch fc --out runs/fc --seed 1
  mjsoft train load-model datasets/experiment2-seed2022 --width 80mm --kind network --out runs/load-80
  mjsoft train load-model datasets/experiment2-seed2022 --width 65mm --kind curve-fit --out runs/curve-65
See docs/learning.md.
"""


def register(sub) -> None:
    p = sub.add_parser("train", help="train a load-state classifier or a load model on a dataset",
                       description="Train 001's load-state classifiers (Tables I-II) and load models (Table III "
                                   "and the curve-fit baselines) on a dataset built by `mjsoft dataset`.",
                       epilog=TRAIN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    kinds = p.add_subparsers(dest="what", metavar="WHAT", required=True)
    c = kinds.add_parser("classifier", help="LSTM (Table I) or fully connected (Table II) classifier",
                         description="Train a classifier of the arm configuration from one base-segment sweep "
                                     "of (u, kappa): Adam, up to --epochs, early stopping on the validation "
                                     "loss; each epoch adds --stitched Algorithm 1 sweeps per class.",
                         epilog=TRAIN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    c.add_argument("dataset", type=Path, metavar="DATASET", help="dataset folder (e.g. of tasks/experiment1.toml)")
    c.add_argument("--arch", choices=("lstm", "fc"), required=True, help="lstm: Table I; fc: Table II")
    c.add_argument("--stitched", type=whole(0), default=None, metavar="N",
                   help="Algorithm 1 sweeps per class, drawn anew each epoch (default 100)")
    _common(c, epochs=500, patience=None, batch=None)
    c.set_defaults(func=run_classifier)

    m = kinds.add_parser("load-model", help="load model of one segment width: network, curve fit or surface fit",
                         description="Fit P_load = u - P_qs(kappa, t) for the segments of one width: the network "
                                     "of Table III, a 6th-order polynomial per load state (curve-fit) or one "
                                     "polynomial surface in (s, kappa) (surface-fit).",
                         epilog=TRAIN_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    m.add_argument("dataset", type=Path, metavar="DATASET", help="dataset folder (e.g. of tasks/experiment2.toml)")
    m.add_argument("--width", required=True, help="segment width, e.g. 80mm or 0.08 (m)")
    m.add_argument("--kind", choices=("network", "curve-fit", "surface-fit"), default="network",
                   help="model kind (default: network)")
    _common(m, epochs=200, patience=200, batch=32)
    m.set_defaults(func=run_load_model)


def _common(p, epochs: int, patience: int, batch: int) -> None:
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="checkpoint folder")
    p.add_argument("--seed", type=whole(0), default=0,
                   help="seed of the initial weights, shuffles, dropout (default 0)")
    p.add_argument("--epochs", type=whole(1), default=epochs, help=f"most epochs (default {epochs})")
    p.add_argument("--patience", type=whole(1), default=patience,
                   help="stop after this many epochs without a better validation loss (default "
                        f"{patience or '20'})")
    p.add_argument("--batch-size", type=whole(1), default=batch,
                   help=f"minibatch size (default {batch or '128 for lstm, 64 for fc'})")
    p.add_argument("--learning-rate", type=number(positive=True), default=1e-3, help="Adam's step size (default 1e-3)")
    p.add_argument("--threads", type=whole(1), default=1, help="torch threads (default 1; results depend on it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _load_model_options(args):
    from mjsoft.learning.load_model import NETWORK_OPTIONS
    from mjsoft.learning.training import TrainingOptions

    return TrainingOptions(**{**NETWORK_OPTIONS, "epochs": args.epochs, "patience": args.patience,
                              "batch_size": args.batch_size}, learning_rate=args.learning_rate, seed=args.seed,
                           threads=args.threads)


def _classifier_options(args):
    from mjsoft.learning.classifier import classifier_options

    return classifier_options(args.arch, epochs=args.epochs, patience=args.patience, batch_size=args.batch_size,
                              learning_rate=args.learning_rate, seed=args.seed, threads=args.threads)


def run_classifier(args) -> int:
    from mjsoft.learning.classifier import DEFAULT_STITCHED, train_classifier

    stitched = DEFAULT_STITCHED if args.stitched is None else args.stitched
    try:
        clf, info = train_classifier(args.dataset, args.arch, args.out, _classifier_options(args), stitched,
                                     progress=not args.no_progress)
    except KeyboardInterrupt:
        say(f"interrupted: the last finished epoch is saved in {args.out}; run the same command to resume")
        raise
    v = clf.meta["metrics"]["validation"]
    say(f"{args.arch} classifier: {info['parameters']:,} parameters, best epoch {info['epochs']} of "
        f"{info['epochs_run']}, {info['train_seconds']:.1f} s ({info['cpu_seconds']:.1f} s CPU, "
        f"{info['threads']} thread(s)); validation precision {v['precision']['mean']:.4f}, "
        f"recall {v['recall']['mean']:.4f}")
    say(f"  {args.out / 'model.safetensors'}")
    return 0


def run_load_model(args) -> int:
    from mjsoft.learning.load_model import train_load_model

    try:
        width = to_si(args.width, "length", "--width")
    except UnitError as exc:
        raise UsageError(str(exc)) from None
    try:
        model, meta = train_load_model(args.dataset, width, args.kind, args.out, _load_model_options(args),
                                       progress=not args.no_progress)
    except KeyboardInterrupt:
        say(f"interrupted: the last finished epoch is saved in {args.out}; run the same command to resume")
        raise
    v = meta["metrics"]["validation"]
    say(f"{args.kind} load model, {width * 1000:g} mm ({', '.join(model.load_states)}): validation RMS error of u "
        f"{v['all']['rms']:.0f} Pa, max {v['all']['max_abs']:.0f} Pa")
    for name, e in v["per_state"].items():
        say(f"  {name}: RMS {e['rms']:.0f} Pa, max {e['max_abs']:.0f} Pa ({e['points']} points)")
    say(f"  {args.out / 'model.safetensors'}")
    return 0
