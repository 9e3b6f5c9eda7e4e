"""`mjsoft plot`: figures of what mjsoft produced. `mjsoft plot sweeps DATASET`: u-kappa curves."""

from __future__ import annotations

from pathlib import Path

from mjsoft.cli.common import say, whole
from mjsoft.files import check_output_path


def register(sub) -> None:
    p = sub.add_parser("plot", help="draw figures (PNG) of datasets",
                       description="Draw a figure of something mjsoft made, to PNG.")
    kinds = p.add_subparsers(dest="kind", metavar="KIND", required=True)
    s = kinds.add_parser("sweeps", help="u-kappa curves of a sweep dataset, per configuration and segment",
                         description="One panel per (configuration, swept segment): the measured "
                                     "curvature kappa against the sensor-read pressure u of every sweep "
                                     "(or of the first --max), and a last column with each configuration's "
                                     "mean curve less the mean over configurations, with its sweep-to-"
                                     "sweep spread, segment by segment.")
    s.add_argument("dataset", type=Path, metavar="DATASET", help="dataset folder (made by mjsoft dataset)")
    s.add_argument("--split", choices=("train", "validation", "train_stitched"), default="train",
                   help="which array file (default: train)")
    s.add_argument("--max", type=whole(1), default=50, metavar="N", help="curves drawn per panel (default: 50)")
    s.add_argument("--true", action="store_true", help="plot noiseless pressure and curvature instead")
    s.add_argument("-o", "--output", type=Path, metavar="PNG",
                   help="output file (default: DATASET/plots/sweeps-SPLIT.png)")
    s.set_defaults(func=run_sweeps)


def run_sweeps(args) -> int:
    from mjsoft.datasets.plots import plot_sweeps

    out = args.output if args.output is not None else args.dataset / "plots" / f"sweeps-{args.split}.png"
    check_output_path(out, "--output")
    plot_sweeps(args.dataset, out, split=args.split, max_curves=args.max, true=args.true)
    say(f"wrote {out}")
    return 0
