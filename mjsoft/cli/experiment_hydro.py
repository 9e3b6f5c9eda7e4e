"""`mjsoft experiment hydro`: 004's hydrodynamic loads of a moving arm."""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

from mjsoft.build.layout import total_mass
from mjsoft.cli.common import note, say, whole
from mjsoft.errors import UsageError
from mjsoft.experiments.hydro import (
    TrialLogs,
    load_task,
    planned_logs,
    plot_strokes,
    result_json,
    rigid_table,
    run_experiment,
    stroke_table,
    towing_table,
)
from mjsoft.files import check_output_dir, check_output_path, write_json
from mjsoft.logs import default_log_path
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import UnitError, to_si

HYDRO_EPILOG = """\
what it does:
  1. calibrates the stroke: the static tip offset against chamber pressure, measured on the
     nominal arm (every segment bent in the vertical plane of the stroke direction);
  2. makes each cell's command: the static pressures for the target offsets times a scale.
     --amplitude-mode matched (default): the scale at which the nominal arm's achieved stroke
     is A within strokes.match_tolerance (2 %), found by a few nominal trials (secant), capped
     where the command's peak reaches the pressure rating (an A out of reach there is flagged);
     the arm's first bending mode (0.41 Hz in water) lies in the stroke band, so the static
     command misses A by up to +82 %. --amplitude-mode static: scale 1, open loop;
  3. strokes: for every amplitude A and frequency f, `trials` seeded variations of the arm move
     the tip between about -A/2 and +A/2 (one cycle there and back takes 1/f); each trial's
     force and torque are the peak magnitudes of the base wrench, zeroed at rest in still water;
  4. towing: the same with the arm undulating in a current (a held arm in a current is the arm
     towed through still water), every speed with the command matched in still water;
  5. the rigid comparison: a rigid arm of the same envelope and a rigid manipulator's mass on
     the same tip stroke (the programmed A, which the matched soft arm reaches), read the same way.

water, for both arms: MuJoCo's ellipsoid fluid forces, buoyancy and the strip-theory added mass
that MuJoCo's fluid model leaves out (the arm spec's medium.added_mass, on by default;
--no-added-mass or `added_mass = false` in the task switches it off).

output: the tables on stdout (progress on stderr); in the run directory (default
logs/hydro-ARM-TIME/) one MCAP log per trial, results.json and strokes.png. How many logs
and about how many bytes is said before the run starts (the full default run: 81 logs,
about 0.4 GB); output paths are checked before it starts too.
--json PATH writes {"strokes": [...], "towing": [...], ...} also to PATH.
MuJoCo computes no flow field: there is no wake picture (004 Fig. 4c), only the loads.
See docs/hydrodynamics.md.

examples:
  mjsoft experiment hydro
  mjsoft experiment hydro --amplitudes 100mm --frequencies 0.5 --trials 2 --no-towing --no-rigid
  mjsoft experiment hydro --profile step --no-added-mass --json hydro-step-no-added-mass.json
  mjsoft experiment hydro --amplitude-mode static --no-log     # open loop, the amplitude as it comes
"""


def register(experiments) -> None:
    h = experiments.add_parser(
        "hydro", help="004's point-to-point strokes, towing and rigid comparison: peak base force and torque",
        description="Hydrodynamic loads of a moving soft arm (004 sections 2.3.2, 3.2, 4.2): peak force\n"
                    "and torque on the base mount for point-to-point strokes at several amplitudes and\n"
                    "frequencies, the same in a current, and a rigid arm for comparison; printed next to\n"
                    "004's figures.",
        epilog=HYDRO_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    h.add_argument("--task", default="hydro", metavar="TASK",
                   help="experiment file, or the name of a shipped one (default: hydro, i.e. tasks/hydro.toml); "
                        "the options below override it")
    h.add_argument("--arm", help="reference arm name or spec TOML (default: the task's, spatial-2seg)")
    h.add_argument("--seed", type=whole(0), help="experiment seed (every trial's seed derives from it)")
    h.add_argument("--amplitudes", metavar="LIST", help="stroke amplitudes, e.g. 50mm,200mm")
    h.add_argument("--frequencies", metavar="LIST", help="stroke frequencies, e.g. 0.3,0.5 (Hz)")
    h.add_argument("--trials", type=whole(1), help="trials per stroke cell and per towing speed")
    h.add_argument("--cycles", type=whole(1), help="stroke cycles per trial")
    h.add_argument("--profile", choices=("cosine", "step"), help="stroke profile")
    h.add_argument("--amplitude-mode", choices=("matched", "static"),
                   help="matched: scale each cell's command until the nominal arm's stroke is A (default); "
                        "static: the static calibration as is, open loop (strokes.amplitude_mode)")
    h.add_argument("--speeds", metavar="LIST", help="towing speeds, e.g. 0,0.3 (m/s)")
    h.add_argument("--added-mass", action=argparse.BooleanOptionalAction, default=None,
                   help="carry the strip-theory added mass that MuJoCo's fluid model leaves out, on both arms "
                        "(default: as the arm's spec says, medium.added_mass, on unless it says otherwise); "
                        "--no-added-mass: MuJoCo's fluid model as is, a sensitivity case")
    h.add_argument("--no-towing", action="store_true", help="skip the towing runs")
    h.add_argument("--no-rigid", action="store_true", help="skip the rigid-arm comparison")
    h.add_argument("--json", type=Path, metavar="PATH", help="also write the results as JSON here")
    h.add_argument("--plot", type=Path, metavar="PATH",
                   help="write the force/torque plot here (default: strokes.png in the run directory)")
    group = h.add_argument_group("logging")
    group.add_argument("--log", type=Path, metavar="DIR",
                       help="run directory: one MCAP log per trial, results.json, strokes.png "
                            "(default: logs/hydro-ARM-TIME/)")
    group.add_argument("--no-log", action="store_true", help="write no logs (and no run directory)")
    group.add_argument("--log-every", type=whole(1), default=25, metavar="N",
                       help="display channels (wrench, shapes, scene) every N-th simulation step (default: 25, "
                            "i.e. 50 ms on the spatial arm); the state is logged at every step, for re-simulation")
    h.set_defaults(func=run_hydro)


def _quantities(text: str, dimension: str, option: str) -> tuple[float, ...]:
    items = [v.strip() for v in text.split(",") if v.strip()]
    if not items:
        raise UsageError(f"{option}: give at least one value")
    try:
        return tuple(to_si(v, dimension, option) for v in items)
    except UnitError as exc:
        raise UsageError(str(exc)) from None


def _task_with_options(args):
    task = load_task(args.task)
    strokes, towing = {}, {}
    if args.amplitudes is not None:
        strokes["amplitudes"] = _quantities(args.amplitudes, "length", "--amplitudes")
    if args.frequencies is not None:
        strokes["frequencies"] = _quantities(args.frequencies, "frequency", "--frequencies")
    if args.speeds is not None:
        towing["speeds"] = _quantities(args.speeds, "velocity", "--speeds")
    if args.trials is not None:
        strokes["trials"] = towing["trials"] = args.trials
    if args.cycles is not None:
        strokes["cycles"] = args.cycles
    if args.profile is not None:
        strokes["profile"] = args.profile
    if args.amplitude_mode is not None:
        strokes["amplitude_mode"] = args.amplitude_mode
    changes = {}
    if strokes:
        changes["strokes"] = dataclasses.replace(task.strokes, **strokes)
    if towing:
        changes["towing"] = dataclasses.replace(task.towing, **towing)
    if args.arm is not None:
        changes["arm"] = args.arm
    if args.seed is not None:
        changes["seed"] = args.seed
    if args.added_mass is not None:
        changes["added_mass"] = args.added_mass
    return task.replace(**changes) if changes else task


def run_hydro(args) -> int:
    task = _task_with_options(args)
    spec = load_arm(task.arm)
    # Every output checked before anything is simulated: a bad path fails now, not after the run.
    if args.json is not None:
        check_output_path(args.json, "--json")
    want_plot = args.plot is not None
    if want_plot:
        check_output_path(args.plot, "--plot")
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise UsageError("--plot: needs matplotlib, a dependency of mjsoft (pip install matplotlib)") from None
    run_dir = None
    if not args.no_log:
        run_dir = args.log if args.log is not None else default_log_path("hydro", spec.name).with_suffix("")
        check_output_dir(run_dir, "--log")
        for name in ("results.json", "strokes.png"):
            check_output_path(run_dir / name, "--log")
        plan = planned_logs(task, spec, args.log_every, towing=not args.no_towing)
        run_dir.mkdir(parents=True, exist_ok=True)
        note(f"run directory: {run_dir}; this run writes {plan} there, results.json and strokes.png "
             f"(--no-log: none of it)")
    logs = TrialLogs(run_dir, args.log_every) if run_dir is not None else None

    result = run_experiment(task, spec, towing=not args.no_towing, rigid=not args.no_rigid, progress=note, logs=logs)

    st = task.strokes
    cal = result.calibration
    say(f"{spec.name} in {spec.medium.kind}: point-to-point strokes along {math.degrees(st.direction):g} deg, "
        f"{st.shape} shape, {st.profile} profile, {st.cycles} cycles per trial, "
        f"added mass {'on' if result.spec.medium.added_mass else 'off'}, {st.amplitude_mode} amplitude")
    say(f"stroke calibration (static, nominal arm): reach {cal.reach * 1e3:.1f} mm either side at "
        f"{cal.pressures[-1] / 1e3:g} kPa; offsets at {', '.join(f'{p / 1e3:.0f}' for p in cal.pressures)} kPa: "
        f"{', '.join(f'{v * 1e3:.1f}' for v in cal.plus)} mm")
    if st.amplitude_mode == "matched":
        command = (f"each cell's command: the static pressures for the target offsets x scale, the scale matched "
                   f"so that the nominal arm's stroke is A within {st.match_tolerance:.0%} (nominal mm)")
    else:
        command = "each cell's command: the static pressures for the target offsets (scale 1, open loop)"
    say(f"\npeak base force and torque per cell (transducer zeroed at rest in still water; mean +- std of "
        f"{st.trials} trials); {command}; achieved = the trials' peak-to-peak tip strokes; "
        f"sim/004 = simulated mean / 004's figure; raw = not zeroed")
    say(stroke_table(result.strokes))
    flagged = [c for c in result.strokes if c.command.flag]
    if flagged:
        say("flagged: " + "; ".join(f"{c.frequency:g} Hz, {c.amplitude * 1e3:g} mm: {c.command.flag}" for c in flagged))
    if result.towing:
        tw = task.towing
        say(f"\ntowing: A = {tw.amplitude * 1e3:g} mm at {tw.frequency:g} Hz, current {tw.current} the stroke "
            f"(zeroed at rest in still water; mean +- std of {tw.trials} trials). MuJoCo computes no flow field, "
            f"so there is no wake picture: only the loads.")
        say(towing_table(result.towing))
    if result.rigid:
        say("\nrigid comparison (004 4.2: low inertia): the rigid arm follows the programmed cosine stroke of A")
        say(rigid_table(result.strokes, result.rigid, task.rigid.mass, total_mass(spec)))

    data = result_json(result)
    outputs = []
    if run_dir is not None:
        write_json(run_dir / "results.json", data)
        outputs.append(run_dir / "results.json")
    if args.json is not None:
        write_json(args.json, data)
        outputs.append(args.json)
    plot_path = args.plot if want_plot else (run_dir / "strokes.png" if run_dir is not None else None)
    if plot_path is not None and result.strokes:
        try:
            outputs.append(plot_strokes(result, plot_path))
        except ImportError:
            note("plot skipped: matplotlib, a dependency of mjsoft, is not installed (pip install matplotlib)")
    for path in outputs:
        say(f"wrote {path}")
    return 0
