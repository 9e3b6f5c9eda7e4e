"""`mjsoft experiment gauges`: 001's LSTM load-state calibration on the arm's strain gauges (issue 18)."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.gauge_classify):
  1. builds the task's motion-capture dataset, or reuses a complete one (as `experiment classify`);
  2. calibrates the base segment's strain gauges once, by one sweep of the task's first arm with
     motion capture (RUN/gauge-calibration.mcap, RUN/gauges.json);
  3. makes the gauge dataset from the dataset's own sweep logs: kappa from the gauges (RUN/dataset);
  4. trains the LSTM (Table I) on it with `mjsoft train classifier`'s code, resumably (RUN/lstm);
  5. runs --trials fresh sweeps per configuration (logged, RUN/trials/) and classifies each from
     its pressures and its gauges; beside it the motion-capture LSTM of `experiment classify`
     on the same trials, if that run exists;
  6. prints precision and recall, writes RUN/confusion.png and RUN/results.json.
The run folder is what `quasistatic-load:...:calibration=lstm-gauges:calibration.run=RUN` reads.

examples:
  mjsoft experiment gauges --json gauges.json
  mjsoft experiment gauges --task smoke --trials 2          # a quick look
See docs/sensors.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("gauges", help="001's LSTM calibration on strain gauges instead of motion capture",
                               description="Beyond 001: the load-state classifier trained and run on the curvature "
                                           "of the base segment's strain gauges.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="experiment1", help="dataset task (default experiment1: 001's, in air)")
    p.add_argument("--dataset", type=Path, metavar="DIR",
                   help="motion-capture dataset (default datasets/TASK-seedS-HASH)")
    p.add_argument("--out", type=Path, metavar="DIR", help="run folder (default runs/classify-gauges-TASK-HASH)")
    p.add_argument("--gauge", default="liquid-metal", choices=("liquid-metal", "carbon-elastomer"),
                   help="the gauges (default liquid-metal, the reference)")
    p.add_argument("--units", type=whole(0), default=0, help="seed of the physical sensors (default 0)")
    p.add_argument("--seed", type=whole(0), help="dataset and trial seed (default: the task's)")
    p.add_argument("--training-seed", type=whole(0), default=0, help="seed of the training (default 0)")
    p.add_argument("--trials", type=whole(1), default=25, help="fresh trials per configuration (default 25, as 001)")
    add_result_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.gauge_classify import default_folder, run_gauge_classification
    from mjsoft.sim.strain_gauges import preset

    if args.json is not None:
        check_output_path(args.json, "--json")
    gauge = preset(args.gauge)
    out = check_output_dir(args.out or default_folder(args.task, args.seed, gauge, args.units), "--out")
    result = run_gauge_classification(args.task, dataset=args.dataset, out=out, gauge=gauge, units_seed=args.units,
                                      trials=args.trials, seed=args.seed, training_seed=args.training_seed,
                                      workers=args.workers, progress=not args.no_progress, echo=note)
    say(f"Experiment 1 on strain gauges ({result['task']}, {result['medium']}): {args.trials} trials per "
        f"configuration")
    for name, s in result["scores"].items():
        p, r = s["precision"], s["recall"]
        cells = ", ".join(f"{k} P {100 * p[k]:.2f} % R {100 * r[k]:.2f} %" for k in p if k != "mean")
        say(f"  {name}: precision {100 * p['mean']:.2f} %, recall {100 * r['mean']:.2f} %, accuracy "
            f"{100 * s['accuracy']:.2f} % ({cells})")
    c = result["classifier"]
    say(f"  trained {c['train_seconds']:.0f} s wall, {c['cpu_seconds']:.0f} s CPU; best epoch {c['epochs']} of "
        f"{c['epochs_run']}")
    for e in result["excluded_trials"]:
        say(f"  excluded trial {e['id']}: {e['reason']}")
    write_results(result, out, args.json)
    say(f"  {out / 'confusion.png'}, {out / 'results.json'}")
    return 0
