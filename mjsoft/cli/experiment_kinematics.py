"""`mjsoft experiment kinematics`: 003's LSTM kinematic models and tracking with the inverse model."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, number, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.kinematics):
  1. builds the task's trajectory dataset (tasks/003-trajectories.toml: 40- and 80-point
     trajectories over the arm's workspace, N(0, 0.001) on 30 %), or reuses a complete one of the
     same identity (default folder datasets/TASK-seedS-HASH);
  2. per map (configuration-task, task-configuration, forward: pressure-task, inverse:
     task-pressure), 003's hyperparameter search through Optuna (1-4 LSTM layers of 16-128
     units, 1-4 dense layers of 8-128, learning rate 1e-4 to 1e-2; TPE, median pruning;
     resumable: RUN/search/MAP/study.journal), then the best architecture trained again with a
     decaying step (RUN/models/MAP: a checkpoint `mjsoft compare` can use);
  3. tracks a planar and an out-of-plane path in the simulator with the inverse model, open loop
     and with feedback on the motion-capture tip; RMS and max tip error, RUN/tracking.png,
     one MCAP log per run (RUN/tracking/);
  4. prints the tables beside 003's, writes RUN/results.json.

The search is the slow part: --trials and --search-epochs bound it (003: 50 trials, 30 seeds).
Everything resumes where it stopped when run again with the same arguments.

examples:
  mjsoft experiment kinematics --json kinematics.json
  mjsoft experiment kinematics --trials 50 --search-epochs 60          # 003's trial count
  mjsoft compare compare-003 --controllers lstm-inverse:model=RUN/models/inverse:feedback=tip
See docs/kinematics.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("kinematics", help="003: LSTM forward and inverse kinematics of a three-muscle arm, "
                                                  "and tracking with the inverse model",
                               description="003: sample trajectories over the workspace of its arm, search and "
                                           "train LSTM models of four kinematic maps, track a planar and an "
                                           "out-of-plane path with the inverse model in the simulator.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="003-trajectories", help="trajectory task name or file (default "
                                                              "003-trajectories)")
    p.add_argument("--dataset", type=Path, metavar="DIR", help="dataset folder (default datasets/TASK-seedS-HASH)")
    p.add_argument("--out", type=Path, metavar="DIR", help="run folder (default runs/kinematics-TASK-HASH)")
    p.add_argument("--seed", type=whole(0), help="dataset seed (default: the task's)")
    p.add_argument("--training-seed", type=whole(0), default=0, help="seed of the search and the trainings "
                                                                      "(default 0)")
    p.add_argument("--trials", type=whole(1), default=12, help="search trials per map (default 12; 003: 50)")
    p.add_argument("--search-epochs", type=whole(1), default=None, metavar="N",
                   help="the most epochs a search trial trains (default 40)")
    p.add_argument("--epochs", type=whole(1), default=None, metavar="N",
                   help="the most epochs of each final training (default 300)")
    p.add_argument("--maps", default=None, metavar="LIST",
                   help="comma-separated maps to learn (default all four; without inverse, no tracking)")
    p.add_argument("--gain", type=number(positive=True), default=None, metavar="G",
                   help="feedback: the fraction of the tip error added to the path offset per decision (default 0.5)")
    add_result_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.kinematics import (
        FEEDBACK_GAIN,
        FINAL_OPTIONS,
        SEARCH_OPTIONS,
        default_folders,
        run_kinematics,
        summary_lines,
    )
    from mjsoft.learning.kinematics import MAPS

    if args.json is not None:
        check_output_path(args.json, "--json")
    dataset, out = default_folders(args.task, args.seed)
    out = check_output_dir(args.out or out, "--out")
    search = SEARCH_OPTIONS if args.search_epochs is None else dataclasses.replace(SEARCH_OPTIONS,
                                                                                   epochs=args.search_epochs)
    final = FINAL_OPTIONS if args.epochs is None else dataclasses.replace(FINAL_OPTIONS, epochs=args.epochs)
    maps = tuple(MAPS) if args.maps is None else tuple(m.strip() for m in args.maps.split(","))
    result = run_kinematics(args.task, dataset=args.dataset or dataset, out=out, trials=args.trials,
                            seed=args.seed, training_seed=args.training_seed, workers=args.workers,
                            search_options=search, final_options=final, maps=maps,
                            gain=FEEDBACK_GAIN if args.gain is None else args.gain,
                            progress=not args.no_progress, echo=note)
    say(f"003 ({result['task']}, {result['arm']}): {args.trials} search trials per map")
    for line in summary_lines(result):
        say(line)
    say(f"  {result['cpu_s']:.0f} s CPU, {result['wall_s']:.0f} s wall")
    write_results(result, out, args.json)
    say(f"  {result.get('plot', 'no plot')}, {out / 'results.json'}")
    return 0
