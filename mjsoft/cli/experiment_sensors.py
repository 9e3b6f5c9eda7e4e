"""`mjsoft experiment sensors`: curvature feedback on the arm's strain gauges against motion capture (issue 18)."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import add_result_options, note, say, whole, write_results
from mjsoft.files import check_output_dir, check_output_path

EPILOG = """\
what it does (mjsoft.experiments.sensors):
  1. calibrates the reference strain gauges (liquid metal, one per actuator side) of every arm
     in every medium by one sweep with motion capture, and checks the estimator on a second
     sweep against the true curvature (also for an ideal sensor); every sweep logged;
  2. Table VI again: --states random reachable states per arm and medium, each reached by
     curvature feedback on motion capture (curvature-pi) and on the gauges (gauges-pi), paired;
  3. the sensor-quality sweep: the gauges' noise, hysteresis, drift and lag each swept on
     --sweep-states states of --sweep-arm in --sweep-medium, the others at the reference;
  4. prints the table and the thresholds, writes OUT/sensors.png and OUT/results.json.
Every run is an MCAP log under OUT/runs/ (mjsoft replay LOG --check re-simulates it). A run
whose result is in OUT already is read back: an interrupted experiment resumes.

examples:
  mjsoft experiment sensors --json sensors.json                      # the whole experiment
  mjsoft experiment sensors --arms 80-65-50 --media air --states 5 --sweep-states 3
See docs/sensors.md.
"""


def register(experiments) -> None:
    p = experiments.add_parser("sensors", help="curvature feedback on strain gauges against motion capture "
                                               "(Table VI, sensor quality)",
                               description="Beyond 001: the arm's own stretchable strain gauges in place of the "
                                           "OptiTrack; end-effector error against motion-capture feedback and "
                                           "against the gauges' noise, hysteresis, drift and lag.",
                               epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, metavar="DIR", default=Path("runs/sensors"),
                   help="run folder (default runs/sensors)")
    p.add_argument("--arms", default="80-65-50,80-65-35,80-50-35", help="comma-separated arms (default: 001's three)")
    p.add_argument("--media", default="air,water", help="comma-separated media (default air,water)")
    p.add_argument("--states", type=whole(0), default=25, help="random reachable states per arm and medium "
                                                               "(default 25, as 001's Table VI)")
    p.add_argument("--seed", type=whole(0), default=18, help="seed of the states and of every run (default 18)")
    p.add_argument("--sweep-arm", default="80-65-50", help="arm of the sensor-quality sweep (default 80-65-50)")
    p.add_argument("--sweep-medium", default="air", help="its medium (default air)")
    p.add_argument("--sweep-states", type=whole(0), default=10,
                   help="states per level of the sweep, the first of the table's (default 10; 0: no sweep)")
    p.add_argument("--plot", type=Path, metavar="PATH", help="the sweep's plot (default OUT/sensors.png)")
    add_result_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from tqdm import tqdm

    from mjsoft.experiments.sensors import SensorsSettings, plot_sensors, run_sensors, sensors_table

    out = check_output_dir(args.out, "--out")
    if args.json is not None:
        check_output_path(args.json, "--json")
    plot = args.plot if args.plot is not None else out / "sensors.png"
    check_output_path(plot, "--plot")
    settings = SensorsSettings(arms=_names(args.arms, "--arms"), media=_names(args.media, "--media"),
                               states=args.states, seed=args.seed, sweep_arm=args.sweep_arm,
                               sweep_medium=args.sweep_medium, sweep_states=args.sweep_states)
    bar = tqdm(total=0, desc="sensors", unit="run", disable=args.no_progress, dynamic_ncols=True)

    def progress(done: int, total: int, what: str) -> None:
        if bar.total != total:
            bar.reset(total=total)
        bar.n = done
        bar.set_postfix_str(what, refresh=False)
        bar.refresh()

    try:
        result = run_sensors(settings, out, workers=args.workers, progress=progress)
    finally:
        bar.close()
    say(sensors_table(result))
    cpu = result["cpu_s"]
    note(f"CPU {cpu['runs']:.0f} s in runs, {cpu['calibrations']:.0f} s in calibrations; wall {result['wall_s']:.0f} s "
         f"(load average {result['machine']['load_average_1_5_15']})")
    path = plot_sensors(result, plot)
    write_results(result, out, args.json)
    say(f"  {out / 'results.json'}" + (f", {path}" if path is not None else ""))
    return 0


def _names(text: str, flag: str) -> tuple[str, ...]:
    from mjsoft.errors import UsageError

    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise UsageError(f"{flag}: give at least one name, got {text!r}")
    return names
