"""`mjsoft experiment curvature`: 001 Experiment 2, each loaded segment controlled to curvatures (Table V)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mjsoft.cli.common import note, number, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.curvature):
  for each of the six load cases (80-65-50, 80-65-35, 80-50-35; every segment but the tip), on a
  fresh randomized arm (seeds apart from every training seed) in --medium:
  1. the segment's reachable range: what it reaches alone at its rating (settled from rest);
  2. --curvatures goals equally spaced over it, that segment controlled, the others vented;
  3. on each goal, from rest: curvature feedback (curvature-pi, the baseline) and
     quasistatic-load with the individual curve fit, the single surface fit and the network
     of --models, each given the ground-truth load state; one MCAP log per run (OUT/runs/);
  4. Table V per width (|curvature error| mean +- std and max, 1/m) beside 001's, OUT/results.json.
  A rerun with the same settings reads back the load cases already done (OUT/cases/).

examples:
  mjsoft experiment load datasets/exp2 datasets/exp2-heldout --out runs/load     # the models
  mjsoft experiment curvature --models runs/load --json table-v-air.json
  mjsoft experiment curvature --models runs/load --medium water --json table-v-water.json
  mjsoft experiment curvature --models runs/load --curvatures 2 --duration 5     # a quick look
See docs/control.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("curvature", help="001 Experiment 2: loaded segments to curvatures (Table V)",
                               description="001 Experiment 2: control each loaded segment to curvatures over its "
                                           "range with curvature feedback and the three load models, load state "
                                           "known.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--models", type=Path, required=True, metavar="DIR",
                   help="folder of the load-model checkpoints ({network,curve-fit,surface-fit}-WIDTHmm/, as "
                        "`mjsoft experiment load --out DIR` writes)")
    p.add_argument("--medium", choices=("air", "water"), default="air", help="default air (001's setting)")
    p.add_argument("--curvatures", type=whole(1), default=25, help="goals per load case (default 25, as 001)")
    p.add_argument("--seed", type=whole(0), default=13, help="arms' and sensors' seed (default 13; a training "
                                                              "seed is refused)")
    add_run_options(p)
    p.set_defaults(func=run)


def add_run_options(p) -> None:
    p.add_argument("--duration", type=number(positive=True), default=15.0, metavar="S",
                   help="controlled time of each run from rest (default 15 s)")
    p.add_argument("--measure", type=number(positive=True), default=2.0, metavar="S",
                   help="the reached state: the mean over the last S seconds (default 2)")
    p.add_argument("--out", type=Path, metavar="DIR", help="run folder (default runs/experiment-NAME-MEDIUM)")
    p.add_argument("--json", type=Path, metavar="PATH", help="also write the results as JSON here")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run_settings(args):
    from mjsoft.errors import UsageError
    from mjsoft.experiments.compare import RunSettings
    from mjsoft.spec.arm import SpecError

    try:
        return RunSettings(duration=args.duration, measure=args.measure)
    except SpecError as exc:
        raise UsageError(f"--measure: {exc}") from None


def progress_bar(total_hint: str):
    from tqdm import tqdm

    bar = tqdm(total=0, unit="run", desc=total_hint, file=sys.stderr, dynamic_ncols=True, disable=None)

    def update(done, total, what):
        bar.total = total
        bar.n = done
        bar.set_postfix_str(what)
        bar.refresh()
    return bar, update


def prepare(args, name: str) -> Path:
    if args.json is not None:
        check_output_path(args.json, "--json")
    return check_output_dir(args.out or Path("runs") / f"experiment-{name}-{args.medium}", "--out")


def run(args) -> int:
    from mjsoft.experiments.curvature import run_curvature_experiment, table_v

    out = prepare(args, "curvature")
    settings = run_settings(args)
    bar, update = progress_bar("runs")
    try:
        result = run_curvature_experiment(args.models, medium=args.medium, out=out, curvatures=args.curvatures,
                                          seed=args.seed, run=settings,
                                          progress=None if args.no_progress else update, echo=note)
    finally:
        bar.close()
    say(table_v(result))
    for w, row in result["widths"].items():
        d = row["network_minus_curve_fit"]
        say(f"  {w}: network minus curve fit, paired: {d['mean']:+.4f} +- {d['std']:.4f} 1/m "
            f"(network worse on {d['network_worse_on']}/{d['goals']} goals)")
    write_results(result, out, args.json)
    say(f"  {out / 'results.json'}; logs in {out / 'runs'}")
    return 0
