"""`mjsoft experiment pcc-networks`: 002's small networks on PCC kinematics, beside its Table IV."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.pcc_networks, mjsoft.learning.pcc_networks):
  1. draws 002's 5000 radii (seeded) and the tips of a two-link PCC manipulator bent with them
     (mjsoft.mechanics.kinematics): inputs (r, phi = s / r), outputs (X, Y);
  2. trains two hidden layers of 4 and of 8 nodes on 80-10-10 and 60-20-20 splits (500 epochs,
     Adam 0.001, L2 0.001), resumably (RUN/hidden4-80-10-10, ...);
  3. prints the test MSE and MAE beside 002's Table IV; writes RUN/results.json.

examples:
  mjsoft experiment pcc-networks --json pcc.json
  mjsoft experiment pcc-networks --epochs 150 --json pcc.json     # a shorter budget
See docs/kinematics.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("pcc-networks", help="002: small networks (r, phi) -> (x, y) of a two-link PCC arm "
                                                    "(Table IV)",
                               description="002 section IV: train two-hidden-layer networks of 4 and 8 nodes on "
                                           "PCC kinematics with 80-10-10 and 60-20-20 splits; MSE and MAE beside "
                                           "002's Table IV.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, metavar="DIR", help="run folder (default runs/pcc-networks-seedS)")
    p.add_argument("--seed", type=whole(0), default=0, help="data, split and training seed (default 0)")
    p.add_argument("--epochs", type=whole(1), default=500, metavar="N",
                   help="epochs of each network (default 500, 002's; fewer for a short budget)")
    add_result_options(p, workers=False)
    p.set_defaults(func=run)


def run(args) -> int:
    from mjsoft.experiments.pcc_networks import run_pcc_networks, table_iv

    if args.json is not None:
        check_output_path(args.json, "--json")
    out = check_output_dir(args.out or Path("runs") / f"pcc-networks-seed{args.seed}", "--out")
    result = run_pcc_networks(out, seed=args.seed, epochs=args.epochs, progress=not args.no_progress, echo=note)
    say("002 Table IV: (r, phi) -> (X, Y) of a two-link PCC manipulator, test split")
    say(table_iv(result))
    say(f"  {result['cpu_s']:.1f} s CPU, {result['wall_s']:.1f} s wall")
    write_results(result, out, args.json)
    say(f"  {out / 'results.json'}")
    return 0
