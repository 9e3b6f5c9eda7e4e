"""`mjsoft experiment end-effector`: 001 Experiment 3, whole arms to random reachable states (Table VI)."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import note, say, whole, write_results
from mjsoft.cli.experiment_curvature import add_run_options, prepare, progress_bar, run_settings

EPILOG = """\
what it does (mjsoft.experiments.end_effector):
  for each configuration (80-65-50, 80-65-35, 80-50-35), on a fresh randomized arm (seeds apart
  from every training seed) in --medium:
  1. one calibration sweep of the base segment classified by the LSTM of --classifier (logged,
     OUT/calibration/); its prediction is kept for the whole experiment, even when wrong;
  2. --states random states the arm itself reaches (seeded pressures held until settled);
  3. on each, from rest: curvature feedback (curvature-pi), quasistatic only, and quasistatic
     plus load (the network of --models in the predicted load state); one MCAP log per run;
  4. Table VI (tip error against the PCC tip at rest lengths, and at the reached arc lengths)
     beside 001's, the paired gain of the load model, OUT/fig3-CONFIG.png, OUT/results.json.
  A rerun with the same settings reads back the configurations already done.

examples:
  mjsoft experiment end-effector --models runs/load --classifier runs/classify/lstm --json table-vi-air.json
  mjsoft experiment end-effector --models runs/load --classifier runs/classify/lstm --medium water
  mjsoft experiment end-effector --models runs/load --classifier runs/classify/lstm --states 2 --duration 5
See docs/control.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("end-effector", help="001 Experiment 3: tip accuracy of whole arms (Table VI)",
                               description="001 Experiment 3: calibrate each arm with one LSTM-classified sweep, "
                                           "then control it to random reachable states with curvature feedback, "
                                           "quasistatic only and quasistatic plus load.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--models", type=Path, required=True, metavar="DIR",
                   help="folder of the load-model checkpoints (the network-WIDTHmm/ ones are used)")
    p.add_argument("--classifier", type=Path, required=True, metavar="DIR",
                   help="the LSTM checkpoint folder (mjsoft train classifier --arch lstm --out DIR)")
    p.add_argument("--medium", choices=("air", "water"), default="air", help="default air (001's setting)")
    p.add_argument("--states", type=whole(1), default=25, help="random reachable states per configuration "
                                                               "(default 25, as 001)")
    p.add_argument("--seed", type=whole(0), default=13, help="arms', states' and sensors' seed (default 13; a "
                                                              "training seed is refused)")
    add_run_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.end_effector import run_end_effector_experiment, table_vi

    out = prepare(args, "end-effector")
    settings = run_settings(args)
    bar, update = progress_bar("runs")
    try:
        result = run_end_effector_experiment(args.models, args.classifier, medium=args.medium, out=out,
                                             states=args.states, seed=args.seed, run=settings,
                                             progress=None if args.no_progress else update, echo=note)
    finally:
        bar.close()
    say(table_vi(result))
    write_results(result, out, args.json)
    say(f"  {out / 'results.json'}, {out}/fig3-*.png; logs in {out / 'runs'}")
    return 0
