"""`mjsoft evaluate CHECKPOINT DATASET`: a trained classifier's or load model's figures on a dataset split."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import say
from mjsoft.files import check_output_path, write_json


def register(sub) -> None:
    p = sub.add_parser(
        "evaluate", help="precision/recall of a classifier or errors of a load model on a dataset",
        description="Evaluate a checkpoint of `mjsoft train` on a dataset split. Classifier: precision and "
                    "recall per class and their means (fractions) and the confusion matrix. Load model: the "
                    "RMS and max error of u (Pa) per load state. A dataset whose inputs differ from those "
                    "the model was trained on is refused.",
        epilog="examples:\n  mjsoft evaluate runs/lstm datasets/experiment1-seed2021\n"
               "  mjsoft evaluate runs/load-80 datasets/experiment2-seed2023 --split train --json e.json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("checkpoint", type=Path, metavar="CHECKPOINT", help="a folder of `mjsoft train` or its .safetensors")
    p.add_argument("dataset", type=Path, metavar="DATASET", help="dataset folder")
    p.add_argument("--split", choices=("train", "validation"), default="validation", help="(default validation)")
    p.add_argument("--json", type=Path, metavar="PATH", help="also write the figures as JSON here")
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.learning.evaluate import evaluate

    if args.json is not None:
        check_output_path(args.json, "--json")
    result = evaluate(args.checkpoint, args.dataset, args.split)
    if result["kind"] == "classifier":
        say(f"{result['arch']} classifier on {result['sweeps']} {args.split} sweeps of {result['dataset']}: "
            f"accuracy {result['accuracy']:.4f}")
        names = [k for k in result["precision"] if k != "mean"]
        say(f"  {'':12} {'precision':>10} {'recall':>10}")
        for name in ["mean"] + names:
            say(f"  {name:12} {result['precision'][name]:10.4f} {result['recall'][name]:10.4f}")
        say("  confusion (rows true, columns predicted): " + "; ".join(
            f"{n}: {row}" for n, row in zip(names, result["confusion"])))
    else:
        say(f"{result['model']} load model, {result['width'] * 1000:g} mm, on {args.split} of {result['dataset']}: "
            f"RMS error of u {result['all']['rms']:.0f} Pa, max {result['all']['max_abs']:.0f} Pa")
        for name, e in result["per_state"].items():
            say(f"  {name}: RMS {e['rms']:.0f} Pa, max {e['max_abs']:.0f} Pa ({e['points']} points)")
    if args.json is not None:
        write_json(args.json, result)
    return 0
