"""`mjsoft experiment plan`: 000's results table, RRT (and RRT-Connect, RRT*) by arm thickness."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from tqdm import tqdm

from mjsoft.cli.common import say
from mjsoft.errors import UsageError
from mjsoft.files import check_output_path, write_json
from mjsoft.planning.planners import PLANNERS
from mjsoft.planning.table import TableSettings, format_table, resume_from, run_table

EPILOG = """\
what it does (docs/planning.md):
  1. 000's four arms: three 0.24 m segments, thickness 5.0 / 4.0 / 3.0 / 1.8 cm, maximum
     curvature 0.044 / 0.055 / 0.073 / 0.122 1/cm;
  2. seeded scenes of five boxes (20 obstacle segments) 0.3-0.7 m from the base, the same for
     every arm;
  3. per scene and arm, seeded problems (free start and goal shapes, the direct motion between
     them blocked), drawn until --problems are feasible: feasibility by an exhaustive grid over
     curvature space (every node and edge checked), plus any problem a planner solves;
  4. every planner on every feasible problem, the same budget of motion checks each, seeded.

output: the table next to 000's (successful plans, % of feasible, median time per plan);
--json PATH writes {"rows": [...], "planners": {...}, "paper": [...], "problems": [...]}, and
the table so far after each scene and arm ("complete": false until the end); --resume
runs only what such a partial table lacks.
The full run takes about an hour on a quiet machine core; --scenes 2 --problems 2 is a quick look.

examples:
  mjsoft experiment plan --json plan-table.json
  mjsoft experiment plan --scenes 2 --problems 2 --planners rrt
"""


def register(experiments) -> None:
    p = experiments.add_parser(
        "plan", help="000's planning table: RRT success among obstacles by arm thickness",
        description="000's results table (SoftSim): RRT plans for three-segment arms of four thicknesses among "
                    "obstacles, the share of the feasible problems solved and the time per plan, with "
                    "RRT-Connect and RRT* beside it (OMPL), printed next to 000's figures.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    d = TableSettings()
    p.add_argument("--seed", type=int, default=d.seed, help=f"experiment seed (default: {d.seed})")
    p.add_argument("--scenes", type=int, default=d.scenes, help=f"seeded scenes (default: {d.scenes})")
    p.add_argument("--problems", type=int, default=d.problems,
                   help=f"feasible problems sought per scene and arm (default: {d.problems})")
    p.add_argument("--draws", type=int, default=d.draws,
                   help=f"most problems drawn per scene and arm (default: {d.draws})")
    p.add_argument("--planners", default=",".join(d.planners),
                   help=f"comma-separated, the first one is the table's (default: {','.join(d.planners)})")
    p.add_argument("--budget", type=int, default=d.planner.budget,
                   help=f"motion checks each planner may spend on a problem (default: {d.planner.budget})")
    p.add_argument("--resolution", type=int, default=d.resolution,
                   help=f"feasibility grid values per segment (default: {d.resolution})")
    p.add_argument("--json", type=Path, metavar="PATH", help="also write the table and every problem as JSON here")
    p.add_argument("--resume", action="store_true",
                   help="with --json: keep the (arm, scene) pairs a cut-short run already wrote there and run the rest")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.json is not None:
        check_output_path(args.json, "--json")
    planners = tuple(x.strip() for x in args.planners.split(",") if x.strip())
    unknown = [x for x in planners if x not in PLANNERS]
    if unknown or not planners:
        raise UsageError(f"--planners: choose from {', '.join(PLANNERS)}, got {args.planners!r}")
    for name in ("scenes", "problems", "draws", "budget"):
        if getattr(args, name) < 1:
            raise UsageError(f"--{name}: must be >= 1, got {getattr(args, name)}")
    if args.resolution < 3:
        raise UsageError(f"--resolution: must be >= 3, got {args.resolution}")
    if args.seed < 0:
        raise UsageError(f"--seed: must be >= 0, got {args.seed}")
    d = TableSettings()
    settings = TableSettings(seed=args.seed, scenes=args.scenes, problems=args.problems, draws=args.draws,
                             resolution=args.resolution, planners=planners,
                             planner=dataclasses.replace(d.planner, budget=args.budget))
    previous = None
    if args.resume:
        if args.json is None or not args.json.exists():
            raise UsageError("--resume: needs --json PATH naming the partial table of a run cut short")
        try:
            previous = resume_from(json.loads(args.json.read_text()), settings)
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise UsageError(f"--resume: {args.json} is not a table this command wrote ({exc})") from None

    def checkpoint(partial):  # the table so far, should the run be cut short
        write_json(args.json, partial.to_json())

    with tqdm(total=len(settings.arms) * settings.scenes, unit="scene", desc="plan table",
              initial=len(previous.grid_seconds) if previous else 0) as bar:
        result = run_table(settings, progress=lambda done, total: bar.update(done - bar.n),
                           checkpoint=checkpoint if args.json is not None else None, resume=previous)
    say(format_table(result))
    if args.json is not None:
        write_json(args.json, result.to_json())
        say(f"wrote {args.json}")
    return 0
