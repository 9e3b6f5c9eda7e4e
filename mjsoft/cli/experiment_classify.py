"""`mjsoft experiment classify`: 001 Experiment 1, configuration classification (Table IV)."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.classify):
  1. builds the task's dataset, or reuses a complete one of the same identity
     (default folder datasets/TASK-seedS-HASH: a changed model gets a fresh one);
  2. trains the LSTM (Table I) and the fully connected classifier (Table II), resumably
     (default folder runs/classify-TASK-HASH/{lstm,fc});
  3. runs --trials fresh sweeps per configuration, each of a freshly randomized arm whose seeds
     are disjoint from training and validation, logged as MCAP (RUN/trials/logs/...);
  4. prints Table IV beside 001's and writes RUN/confusion.png and RUN/results.json.

examples:
  mjsoft experiment classify                                  # in air, 001's setting
  mjsoft experiment classify --task experiment1-water --json classify-water.json
  mjsoft experiment classify --task smoke --trials 2          # a quick look
See docs/learning.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("classify", help="001 Experiment 1: which staged arm is it, from one sweep (Table IV)",
                               description="001 Experiment 1: train the LSTM and fully connected load-state "
                                           "classifiers and score them on fresh classification trials.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="experiment1",
                   help="task name or file (default experiment1: air; experiment1-water: the same underwater)")
    p.add_argument("--dataset", type=Path, metavar="DIR", help="dataset folder (default datasets/TASK-seedS-HASH)")
    p.add_argument("--out", type=Path, metavar="DIR", help="run folder (default runs/classify-TASK-HASH)")
    p.add_argument("--seed", type=whole(0), help="dataset and trial seed (default: the task's)")
    p.add_argument("--training-seed", type=whole(0), default=0, help="seed of both trainings (default 0)")
    p.add_argument("--trials", type=whole(1), default=25, help="fresh trials per configuration (default 25, as 001)")
    add_result_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.classify import default_folders, run_classification, table_iv

    if args.json is not None:
        check_output_path(args.json, "--json")
    dataset, out = default_folders(args.task, args.seed)
    out = check_output_dir(args.out or out, "--out")
    result = run_classification(args.task, dataset=args.dataset or dataset, out=out, trials=args.trials,
                                seed=args.seed, training_seed=args.training_seed, workers=args.workers,
                                progress=not args.no_progress, echo=note)
    say(f"Experiment 1 ({result['task']}, {result['medium']}): {result['trials_per_configuration']} trials per "
        f"configuration")
    say(table_iv(result))
    for e in result["excluded_trials"]:
        say(f"  excluded trial {e['id']}: {e['reason']}")
    for arch, c in result["classifiers"].items():
        say(f"  {arch}: trained {c['train_seconds']:.1f} s wall, {c['cpu_seconds']:.1f} s CPU on {c['threads']} "
            f"thread(s); {1000 * c['classify_seconds_per_sweep']:.2f} ms per sweep classified")
    write_results(result, out, args.json)
    say(f"  {out / 'confusion.png'}, {out / 'results.json'}")
    return 0
