"""`mjsoft plan`: a collision-free motion of a planar arm to a tip target among a scene's obstacles."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from mjsoft.cli.common import say
from mjsoft.control.registry import CONTROLLERS, Setup, label, make_controller, parse_controllers
from mjsoft.errors import UsageError
from mjsoft.experiments.plan_run import ExecutionSettings
from mjsoft.files import check_output_path, write_json
from mjsoft.logs import default_log_path
from mjsoft.planning.planners import PLANNERS
from mjsoft.planning.query import outcome_json, plan_to_tip
from mjsoft.planning.scene import load_scene
from mjsoft.planning.softsim import SOFTSIM_ARMS, planar_arm
from mjsoft.spec.units import UnitError, to_si

EPILOG = """\
frame: every position is (x, z) in the arm frame, the plane the arm bends in: the base plate at
the origin, z along the straight arm, positive curvature bending towards +x. The reference arms
hang from their mount, so z is the depth below it (the picture draws it downwards).

the arm: a spec's rest segment lengths and spacers; its thickness is each segment's plate span
(width + 2 x plate margin), its reach the quasistatic model's curvature at the rated pressure.
000's arms (softsim-T, T the thickness in cm): three 0.24 m segments of 000's thickness and
maximum curvature; they have no spec, so the plan's JSON has no world frame for them.

the plan: curvature waypoints (1/m per segment, base first), every motion between two of them
certified collision-free all along (the band grown by the margin at checked states; see
docs/planning.md), timed so that no point of the arm moves faster than the scene's speed.

--execute: the plan run on the MuJoCo arm (docs/planning.md, "Running a plan"): the scene's
obstacles as box geoms, contact on; the arm starts at rest in the plan's first shape, is held
there for --lead-in s, follows the plan through --controller (re-aimed at the plan's curvatures
before each decision) and holds the last shape for --settle s. Reported: contacts with the
obstacles (steps, deepest penetration, largest normal force), the tip's deviation from the plan
(RMS and max, m: against the reference at the same time, and against the nearest point of the
planned tip path); the run is logged as MCAP (--log, default logs/plan-SCENE-CONTROLLER-TIME.mcap;
`mjsoft replay LOG --check` re-simulates it). Controllers: {controllers}.

examples:
  mjsoft plan 80-65-50 plan-rock --goal -0.12 640mm --png rock.png
  mjsoft plan softsim-1.8 plan-reef --goal -0.2 0.62 --planner rrtstar --json reef.json
  mjsoft plan 80-65-50 plan-rock --goal -0.12 640mm --execute --controller quasistatic:loop=pi --png run.png
"""


def register(sub) -> None:
    p = sub.add_parser(
        "plan", help="plan a collision-free motion of a planar arm to a tip target among obstacles",
        description="Plan a motion of ARM (planar: signed curvatures in its x-z plane) from the scene's start "
                    "shape until its tip is within the scene's goal tolerance of --goal, avoiding SCENE's "
                    "obstacles, with RRT, RRT-Connect or RRT* in curvature space (OMPL). 000's collision test: "
                    "boxes around each arc grown by half the thickness, then exact arc/segment intersection.",
        epilog=EPILOG.format(controllers=", ".join(sorted(CONTROLLERS))),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("arm", metavar="ARM", help="planar reference arm (e.g. 80-65-50) or spec TOML, or one of 000's "
                                              f"arms ({', '.join(SOFTSIM_ARMS)})")
    p.add_argument("scene", metavar="SCENE", help="scene file (tasks/plan-*.toml) or a shipped scene's name")
    p.add_argument("--goal", nargs=2, required=True, metavar=("X", "Z"),
                   help="tip target in the arm frame: m, or with a unit (250mm; a negative value with a "
                        "unit is read as an option, give it in m: -0.12)")
    p.add_argument("--start", nargs="+", type=float, metavar="K",
                   help="start curvatures, 1/m per segment (default: the scene's start, else straight)")
    p.add_argument("--planner", choices=tuple(PLANNERS), help="planner (default: the scene's [planner] planner)")
    p.add_argument("--seed", type=int, help="seed of the planner's random generators (default: the scene's)")
    p.add_argument("--budget", type=int, help="most motion checks before giving up (default: the scene's)")
    p.add_argument("--speed", help="fastest any point of the arm moves along the plan: m/s or with a unit "
                                   "(default: the scene's [timing] speed)")
    p.add_argument("--json", type=Path, metavar="PATH", help="write the plan as JSON here")
    p.add_argument("--png", type=Path, metavar="PATH", help="draw the obstacles and the arm along the plan here "
                                                            "(with --execute, the simulated tip too)")
    run_group = p.add_argument_group("running the plan on the simulated arm")
    run_group.add_argument("--execute", action="store_true", help="run the plan on the MuJoCo arm among the obstacles")
    run_group.add_argument("--controller", default="curvature-pi", metavar="NAME[:KEY=VALUE...]",
                           help="the controller that tracks the plan, with options as for `mjsoft compare` "
                                "(default: curvature-pi)")
    d = ExecutionSettings()
    run_group.add_argument("--lead-in", metavar="T", help=f"s held at the first shape before the plan "
                                                          f"(default: {d.lead_in:g} s)")
    run_group.add_argument("--settle", metavar="T", help=f"s held at the last shape after it (default: {d.settle:g} s)")
    run_group.add_argument("--log", type=Path, metavar="PATH",
                           help="the run's MCAP log (default: logs/plan-SCENE-CONTROLLER-TIME.mcap)")
    p.set_defaults(func=run)


def _settings(args, scene):
    changes = {}
    if args.planner is not None:
        changes["planner"] = args.planner
    for name in ("seed", "budget"):
        value = getattr(args, name)
        if value is not None:
            if value < (0 if name == "seed" else 1):
                raise UsageError(f"--{name}: must be >= {0 if name == 'seed' else 1}, got {value}")
            changes[name] = value
    return dataclasses.replace(scene.planner, **changes) if changes else scene.planner


def _execution(args, spec, scene_name: str):
    """(controller name, options, ExecutionSettings, log path) for --execute, checked before planning."""
    if spec is None:
        raise UsageError(f"--execute: {args.arm} is one of 000's arms, which exist only in the plane (no spec to "
                         f"simulate); give a reference arm or a spec file")
    chosen = parse_controllers(args.controller)
    if len(chosen) != 1:
        raise UsageError(f"--controller: one controller, got {args.controller!r}")
    name, options = chosen[0]
    make_controller(name, spec, None, Setup(options=dict(options)))  # unknown names and options fail now
    times = {}
    for key, flag in (("lead_in", "--lead-in"), ("settle", "--settle")):
        value = getattr(args, key)
        if value is not None:
            try:
                times[key] = to_si(value, "time", flag)
            except UnitError as exc:
                raise UsageError(str(exc)) from None
            if not times[key] >= 0:
                raise UsageError(f"{flag}: must be >= 0 s, got {value}")
    settings = dataclasses.replace(ExecutionSettings(), **times)
    log = args.log if args.log is not None else default_log_path("plan", f"{scene_name}-{label(name, options)}")
    check_output_path(log, "--log")
    return name, options, settings, log


def run(args) -> int:
    for option, path in (("--json", args.json), ("--png", args.png)):
        if path is not None:
            check_output_path(path, option)
    for option in ("--controller", "--lead-in", "--settle", "--log"):
        attr = option[2:].replace("-", "_")
        if not args.execute and getattr(args, attr) not in (None, "curvature-pi"):
            raise UsageError(f"{option}: only with --execute")
    try:
        goal = np.array([to_si(v, "length", "--goal") for v in args.goal])
        speed = to_si(args.speed, "velocity", "--speed") if args.speed is not None else None
    except UnitError as exc:
        raise UsageError(str(exc)) from None
    if speed is not None and not speed > 0:
        raise UsageError(f"--speed: must be > 0, got {args.speed}")
    arm, spec = planar_arm(args.arm)
    name = spec.name if spec is not None else args.arm
    scene = load_scene(args.scene)
    if args.start is not None and len(args.start) != arm.n_segments:
        raise UsageError(f"--start: {name} has {arm.n_segments} segments, got {len(args.start)} value(s)")
    settings = _settings(args, scene)
    execution = _execution(args, spec, scene.name) if args.execute else None
    outcome = plan_to_tip(arm, scene, goal, args.start, settings, speed)
    r = outcome.result
    say(f"{name} in {scene.name} ({len(scene.obstacles)} obstacle segments): {PLANNERS[r.planner]}, seed "
        f"{r.seed}, goal tip ({goal[0]:g}, {goal[1]:g}) m within {scene.goal_tolerance * 1e3:g} mm, "
        f"{len(outcome.goals)} free goal shape(s)")
    if r.solved:
        timed = outcome.timed
        say(f"solved in {r.seconds:.3f} s ({r.cpu_seconds:.3f} s CPU; {r.motions} motions, {r.states} states checked), "
            f"shortcut in {r.simplify_seconds:.3f} s: {len(r.path)} waypoints, {timed.duration:.1f} s at "
            f"{outcome.speed * 1e3:g} mm/s, tip {outcome.tip_error * 1e3:.2f} mm from the goal")
        say("   t (s)   curvatures (1/m)")
        for t, k in zip(timed.times, timed.curvatures):
            say(f"  {t:6.2f}   " + "  ".join(f"{v:7.3f}" for v in k))
    else:
        say(f"no plan within {settings.budget} motion checks ({r.seconds:.1f} s)"
            + ("; nothing to execute" if execution is not None else ""))
    executed = None
    if execution is not None and r.solved:
        from mjsoft.experiments.plan_run import execute_plan

        controller, options, run_settings, log = execution
        executed = execute_plan(spec, arm, outcome.timed, scene.obstacles, controller, options, run_settings,
                                seed=settings.seed, log=log,
                                config={"scene": scene.name, "goal": goal.tolist(), "planner": settings.planner,
                                        "planner_seed": settings.seed})
        say(executed.summary())
        say(f"wrote {executed.log}")
    if args.json is not None:
        data = outcome_json(outcome, spec)
        if executed is not None:
            data["execution"] = executed.to_json()
        write_json(args.json, data)
        say(f"wrote {args.json}")
    if args.png is not None:
        from mjsoft.planning.draw import draw_plan

        draw_plan(arm, scene.obstacles, outcome.timed, args.png, goal=goal, start=outcome.start,
                  title=f"{name} in {scene.name}: {PLANNERS[r.planner]}" + ("" if r.solved else " (no plan)")
                  + ("" if executed is None else f", run with {executed.controller}"),
                  simulated_tip=None if executed is None else executed.tip[executed.tracked])
        say(f"wrote {args.png}")
    return 0 if r.solved else 1
