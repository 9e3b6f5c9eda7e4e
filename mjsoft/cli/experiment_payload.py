"""`mjsoft experiment payload`: beyond 001, a tip payload's mass from one calibration sweep."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.payload):
  1. per configuration, m_max: the tip payload that halves the tip segment's curvature at full
     pressure (settled, in the task's medium);
  2. base-segment sweeps with random payloads in [0, m_max] (training, validation) and a grid
     of payloads from 0 to m_max, each of a freshly randomized arm, logged as MCAP (RUN/sweeps/);
  3. trains one regressor per configuration (Table I's LSTM with a linear output) and prints its
     error against the true mass over the grid; RUN/results.json.

examples:
  mjsoft experiment payload                             # in air
  mjsoft experiment payload --task experiment1-water --json payload-water.json
See docs/learning.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("payload", help="beyond 001: a tip payload's mass from one calibration sweep",
                               description="Estimate the mass of a payload at the tip from one base-segment sweep "
                                           "(001's future work: the classifier turned into a regressor).",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="experiment1",
                   help="task name or file whose arms, protocol, spread and noise are used (default experiment1; "
                        "experiment1-water underwater)")
    p.add_argument("--out", type=Path, metavar="DIR", help="run folder (default runs/payload-TASK-HASH)")
    p.add_argument("--seed", type=whole(0), help="seed of the payloads and sweeps (default: the task's)")
    p.add_argument("--train", type=whole(1), default=150, help="training sweeps per configuration (default 150)")
    p.add_argument("--validation", type=whole(1), default=40, help="validation sweeps per configuration (default 40)")
    p.add_argument("--grid", type=whole(2), default=6, help="payloads of the test grid, 0 to m_max (default 6)")
    p.add_argument("--per-mass", type=whole(1), default=4, help="test sweeps per grid payload (default 4)")
    add_result_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.payload import default_run_folder, payload_table, run_payload

    if args.json is not None:
        check_output_path(args.json, "--json")
    out = check_output_dir(args.out or default_run_folder(args.task, args.seed), "--out")
    result = run_payload(args.task, out=out, seed=args.seed, train=args.train, validation=args.validation,
                         grid=args.grid, per_mass=args.per_mass, workers=args.workers,
                         progress=not args.no_progress, echo=note)
    say(f"Payload estimation ({result['task']}, {result['medium']}): error against the true mass over the grid")
    say(payload_table(result))
    for e in result["excluded"]:
        say(f"  excluded sweep {e['id']}: {e['reason']}")
    write_results(result, out, args.json)
    say(f"  {out / 'results.json'}")
    return 0
