"""`mjsoft run-task`: a policy on an underwater task for N seeded episodes, each logged to MCAP."""

from __future__ import annotations

import argparse
from pathlib import Path

from mjsoft.cli.common import note, say
from mjsoft.envs import POLICY_NAMES, TASK_NAMES
from mjsoft.errors import UsageError
from mjsoft.files import check_output_dir, check_output_path, write_json

TASKS_HELP = """tasks (their full statement: pydoc mjsoft.envs.reach / mjsoft.envs.pick_place):
  reach       001's planar 80-65-50 arm in a vertical plane, in water: the tip to a random reachable
              target; success: within 1 cm for 1 s. Observation: pressures (fraction of rating),
              curvatures (kappa cos phi, kappa sin phi per segment), tip_position, tip_orientation,
              target_position, target_to_tip. Action: one pressure fraction in [0, 1] per actuator.
              Time limit 12 s.
  pick_place  004's spatial arm with a suction gripper (MuJoCo adhesion) in a tank: pick a 40 mm shell
              off the floor and put it in a cup; success: the shell in the cup for 1 s, slower than
              1 cm/s, released. Observation: the arm's, object_to_tip, object_orientation, cup_to_tip,
              gripper [suction, touching, holding, slipped]. Action: 6 chamber pressure fractions and the
              suction level, each in [0, 1]. Time limit 40 s.
both: control rate 25 Hz (40 ms); actions outside [0, 1] are clipped to it (no command beyond a
rating); a wrong shape, a non-float dtype or a NaN is an error.
policies: expert (PCC inverse kinematics with 004's chamber statics or 001's quasistatic model,
corrected by the measured tip; sees the object's measured position, never the randomized arm),
random (uniform actions), zero (everything vented)."""


def register(sub) -> None:
    p = sub.add_parser(
        "run-task", help="run a policy on reach or pick_place for N seeded episodes (success rate, logs)",
        description="Run POLICY on TASK for --episodes seeded episodes (episode k has seed S + k: a new "
                    "layout, and with --randomize-arm, a new arm from mjsoft.spec.variation). Prints each "
                    "episode and the success rate; every episode is an MCAP log with the object and the "
                    "gripper in its 3D scene (mjsoft replay LOG --check re-simulates it).",
        epilog=TASKS_HELP + "\n\nexample: mjsoft run-task pick_place --policy expert --episodes 5 --json out.json",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("task", metavar="TASK", help=f"one of: {', '.join(TASK_NAMES)} (dashes allowed)")
    p.add_argument("--policy", default="expert", help=f"one of: {', '.join(POLICY_NAMES)} (default: expert)")
    p.add_argument("--episodes", type=int, default=1, metavar="N", help="number of episodes (default: 1)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first episode (default: 0)")
    p.add_argument("--arm", metavar="SPEC", help="arm spec TOML or reference name (default: the task's)")
    p.add_argument("--medium", choices=("water", "air"), default="water", help="default: water")
    p.add_argument("--randomize-arm", action="store_true",
                   help="a new arm per episode within mjsoft.spec.variation's default spread")
    p.add_argument("--json", metavar="PATH", type=Path,
                   help='write {"success_rate": x, "episodes": [{"seed", "success", "seconds_to_success", '
                        '"object_to_cup_m", ...}]} here')
    p.add_argument("--video", metavar="DIR", type=Path,
                   help="render the first successful episode to DIR/<log name>.mp4 (needs EGL or OSMesa and "
                        "mjsoft[video])")
    p.add_argument("--log-dir", metavar="DIR", type=Path, default=Path("logs"),
                   help="where the episode logs go (default: logs/)")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.episodes < 1:
        raise UsageError(f"--episodes: must be >= 1, got {args.episodes}")
    if args.policy not in POLICY_NAMES:
        raise UsageError(f"--policy: must be one of {', '.join(POLICY_NAMES)}, got {args.policy!r}")
    if args.json is not None:
        check_output_path(args.json, "--json")
    check_output_dir(args.log_dir, "--log-dir")
    if args.video is not None:
        check_output_dir(args.video, "--video")
        _check_video()
    from mjsoft.envs import make_task  # dm_control is imported only when a task runs

    task = make_task(args.task, args.arm, args.medium, seed=args.seed, randomize_arm=args.randomize_arm)
    from mjsoft.envs.episodes import run_episodes, summary

    def show(r):
        extra = (f"object to cup {r.object_to_cup_m * 1000:6.1f} mm  slips {r.slips}" if r.object_to_cup_m is not None
                 else f"tip to target {r.final_distance_m * 1000:6.1f} mm")
        when = f"{r.seconds_to_success:5.2f} s" if r.success else "   -   "
        say(f"seed {r.seed:5d}  {'success' if r.success else 'failure'}  {when}  {extra}  {r.log}")

    results = run_episodes(task, args.policy, args.episodes, args.seed, args.log_dir, on_episode=show)
    out = summary(results)
    say(f"{task.name} / {args.policy}: success rate {out['success_rate']:.3f} over {len(results)} episodes")
    if args.json is not None:
        write_json(args.json, out, indent=1)
    if args.video is not None:
        good = [r for r in results if r.success]
        if not good:
            note("--video: no successful episode to render")
        else:
            from mjsoft.logs.render import View, render_video

            log = Path(good[0].log)
            path, frames, backend = render_video(log, args.video / (log.stem + ".mp4"),
                                                 view=View(azimuth=60.0, elevation=-25.0, distance=0.6))
            say(f"video: {path} ({frames} frames, {backend})")
    return 0


def _check_video() -> None:
    """Fail now, in one line, if the video could not be written at the end."""
    from mjsoft.errors import MissingDependency
    from mjsoft.logs.render import INSTALL_AV, open_gl_context

    try:
        import av  # noqa: F401
    except ImportError:
        raise MissingDependency(INSTALL_AV) from None
    _, context = open_gl_context(64, 64)
    context.free()

