"""`mjsoft experiment load`: 001 Experiment 2's load models scored on held-out sweeps."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
Trains, per segment width, the network of Table III, the individual curve fit and the single
surface fit on TRAIN (e.g. tasks/experiment2.toml), and scores them with "quasistatic only"
on every sweep of HELDOUT (the same task built with another seed): RMS and max error of u.

example:
  mjsoft dataset tasks/experiment2.toml --out datasets/exp2
  mjsoft dataset tasks/experiment2.toml --seed 2023 --out datasets/exp2-heldout
  mjsoft experiment load datasets/exp2 datasets/exp2-heldout --out runs/load --json load.json
See docs/learning.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("load", help="001 Experiment 2's load models: error of u on held-out sweeps",
                               description="Score the load models (Table III network, curve fit, surface fit) "
                                           "against the quasistatic model alone on held-out sweeps.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("train", type=Path, metavar="TRAIN", help="dataset the models are trained on")
    p.add_argument("heldout", type=Path, metavar="HELDOUT", help="dataset they are scored on (another seed)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder of the checkpoints")
    p.add_argument("--seed", type=whole(0), default=0, help="training seed of the networks (default 0)")
    add_result_options(p, workers=False)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.load_models import load_table, run_load_models

    if args.json is not None:
        check_output_path(args.json, "--json")
    out = check_output_dir(args.out, "--out")
    result = run_load_models(args.train, args.heldout, out, seed=args.seed, progress=not args.no_progress, echo=note)
    say(f"Load models ({result['medium']}): error of u on the held-out sweeps of {result['heldout_dataset']}")
    say(load_table(result))
    write_results(result, out, args.json)
    return 0
