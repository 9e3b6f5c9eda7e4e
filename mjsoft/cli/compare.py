"""`mjsoft compare TASK --controllers NAME,...`: controllers side by side on a task file of goals."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from mjsoft.cli.common import note, say
from mjsoft.control.registry import CONTROLLERS, LOAD_MODELS, parse_controllers
from mjsoft.errors import UsageError
from mjsoft.experiments.compare import DEFAULT_TASK, load_task, plot_compare, result_json, run_compare, summary_table
from mjsoft.files import check_output_dir, check_output_path, write_json
from mjsoft.logs import default_log_path
from mjsoft.spec.arm import MEDIA, SpecError
from mjsoft.spec.reference import resolve_task_path
from mjsoft.spec.units import UnitError, to_si

EPILOG = """\
controllers (NAME or NAME:KEY=VALUE:KEY=VALUE; options override the task's [options.NAME]):
{controllers}
  every controller also takes loop=on-off|pi (the pressure loop under it, default on-off, 001's
  valves) and loop.KEY=VALUE (its parameters: dead_band for on-off, kp and ki for pi).
load models for quasistatic-load (model=NAME): {load_models}
  the learned ones take model.dir=DIR (their checkpoints, as `mjsoft experiment load --out DIR`
  writes), model.calibration=lstm (default: one sweep classified by model.classifier=DIR) or
  truth (the arm's own configuration); see docs/control.md.

task file (TOML; see tasks/compare-curvature.toml): arm, medium, seed, controllers (the default
list), [run] duration/measure/sample_rate, [[goals]] curvature = [...] (1/m, one per segment) or
tip = [x, y, z] (m, arm frame: origin at the base plate, +z along the straight arm), [random]
count/fraction/seed (random curvature goals), [hardware] and [noise] (sensors), [options.NAME].

output: the table on stdout (progress on stderr); in the run directory (default
logs/compare-TASK-TIME/) results.json, compare.png and runs/goalGG-CONTROLLER.mcap, one log per run
(the Recorder's streams and /control/goal, /control/sensor, /control/mocap, /control/target,
/control/command, /control/status; check one with `mjsoft replay LOG --check`).

examples:
  mjsoft compare compare-curvature
  mjsoft compare compare-curvature --controllers curvature-pi,curvature-onoff,quasistatic,quasistatic:loop=pi
  mjsoft compare compare-curvature --medium water --duration 10 --json water.json
  mjsoft compare compare-tip --controllers quasistatic-load:model=network:model.dir=runs/load:model.classifier=runs/lstm
"""


def register(sub) -> None:
    controllers = "\n".join(f"  {e.name:<18s} {e.summary}" for e in CONTROLLERS.values())
    load_models = ", ".join(sorted(LOAD_MODELS)) or "none registered yet (issue 12 adds them)"
    p = sub.add_parser("compare", help="run controllers side by side on a task file of goals",
                       description="Run every controller on every goal of TASK (curvatures per segment, or tip "
                                   "positions through inverse kinematics), each from rest, and print one table "
                                   "of curvature and tip errors; draw one plot; log every run as MCAP.",
                       epilog=EPILOG.format(controllers=controllers, load_models=load_models),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("task", nargs="?", default=str(DEFAULT_TASK), metavar="TASK",
                   help="a task file, or the name of a shipped one (default: compare-curvature)")
    p.add_argument("--controllers", metavar="LIST", help="comma-separated controllers (default: the task's list)")
    p.add_argument("--arm", help="override the task's arm (a reference arm name or spec TOML)")
    p.add_argument("--medium", choices=sorted(MEDIA), help="override the task's medium")
    p.add_argument("--duration", metavar="S", help="override run.duration (s, or with a unit)")
    p.add_argument("--seed", type=int, help="override the task seed")
    p.add_argument("--json", type=Path, metavar="PATH", help="also write the results as JSON here")
    p.add_argument("--plot", type=Path, metavar="PATH", help="write the plot here (default: compare.png in the "
                                                              "run directory)")
    group = p.add_argument_group("logging")
    group.add_argument("--log", type=Path, metavar="DIR", help="run directory (default: logs/compare-TASK-TIME/)")
    group.add_argument("--no-log", action="store_true", help="write no MCAP logs and no run directory")
    p.set_defaults(func=run)


def _task(args):
    task = load_task(resolve_task_path(args.task))
    changes = {}
    if args.arm is not None:
        changes["arm"] = args.arm
    if args.medium is not None:
        changes["medium"] = args.medium
    if args.seed is not None:
        if args.seed < 0:
            raise UsageError(f"--seed: must be >= 0, got {args.seed}")
        changes["seed"] = args.seed
    if args.duration is not None:
        try:
            duration = to_si(args.duration, "time", "--duration")
            run = dataclasses.replace(task.run, duration=duration, measure=min(task.run.measure, duration))
        except (UnitError, SpecError) as exc:
            raise UsageError(f"--duration: {exc}") from None
        changes["run"] = run
    return dataclasses.replace(task, **changes) if changes else task


def run(args) -> int:
    task = _task(args)
    spec = task.spec()
    for goal in task.goals:
        if goal.curvature is not None and len(goal.curvature) != spec.n_segments:
            raise UsageError(f"{args.task}: a goal has {len(goal.curvature)} curvatures, {spec.name} has "
                             f"{spec.n_segments} segments")
    try:
        controllers = parse_controllers(args.controllers) if args.controllers else [(c, {}) for c in task.controllers]
    except SpecError as exc:
        raise UsageError(str(exc)) from None
    run_dir = None
    if not args.no_log:
        run_dir = args.log if args.log is not None else default_log_path("compare", task.name).with_suffix("")
        check_output_dir(run_dir, "--log")
    if args.json is not None:
        check_output_path(args.json, "--json")
    plot_path = args.plot if args.plot is not None else (run_dir / "compare.png" if run_dir is not None else None)
    if plot_path is not None:
        check_output_path(plot_path, "--plot")

    from tqdm import tqdm

    bar = tqdm(total=len(task.goals) * len(controllers), unit="run", desc="runs", file=sys.stderr,
               dynamic_ncols=True, disable=None)

    def progress(done, total, what):
        bar.set_postfix_str(what)
        bar.update(1)

    try:
        result = run_compare(task, controllers, out_dir=run_dir, progress=progress, spec=spec)
    finally:
        bar.close()
    say(summary_table(result))
    data = result_json(result)
    outputs = []
    if run_dir is not None:
        outputs.append(write_json(run_dir / "results.json", data))
    if args.json is not None:
        outputs.append(write_json(args.json, data))
    if plot_path is not None:
        outputs.append(plot_compare(result, plot_path))
    if run_dir is not None:
        note(f"logs: {run_dir / 'runs'} ({len(result.runs)} runs)")
    for path in outputs:
        say(f"wrote {path}")
    return 0
