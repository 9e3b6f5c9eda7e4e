"""`mjsoft replay`: look into a log, re-simulate it, render it, export it."""

from __future__ import annotations

import json
from pathlib import Path

from mjsoft.cli.common import note, number, say
from mjsoft.errors import UsageError
from mjsoft.files import check_output_path
from mjsoft.logs import LOG_FORMAT, LogReader


def register(sub) -> None:
    p = sub.add_parser(
        "replay", help="inspect, re-simulate, render or export an MCAP log",
        description="Work with a log written by any mjsoft command. With no action, --info. "
                    "--check rebuilds the arm from the log's spec, restarts from its exact initial state and "
                    "drives it with the logged controls, and reports the largest deviation from the logged "
                    "states (zero on the same build and platform; exit status 1 above --tolerance). "
                    "A log whose writer was killed (NAME.mcap.partial) is read up to where it ends.",
        epilog="Examples: mjsoft replay logs/demo-80-65-50-*.mcap --check; "
               "mjsoft replay LOG --video run.mp4 --speed 2; "
               "mjsoft replay LOG --export run.parquet --topics /segments,/base/wrench --start 2 --end 10")
    p.add_argument("log", type=Path, metavar="LOG", help="an .mcap log (or the .mcap.partial of a killed run)")
    p.add_argument("--info", action="store_true", help="duration, channels, message counts, arm, seed, versions")
    check = p.add_argument_group("re-simulation")
    check.add_argument("--check", action="store_true", help="re-simulate and compare with the logged states")
    check.add_argument("--tolerance", type=number(0), default=0.0, metavar="X",
                       help="largest accepted deviation (default 0: bit for bit)")
    video = p.add_argument_group("video (needs an OpenGL backend and PyAV: pip install 'mjsoft[video]')")
    video.add_argument("--video", type=Path, metavar="OUT.mp4", help="render the run offscreen to an MP4")
    video.add_argument("--speed", type=number(positive=True), default=1.0,
                       help="simulated seconds per video second (default 1)")
    video.add_argument("--fps", type=number(positive=True), default=30.0, help="video frames per second (default 30)")
    video.add_argument("--camera", help="a camera of the model by name (e.g. side); default: a free camera")
    video.add_argument("--azimuth", type=number(), default=90.0, help="free camera azimuth, degrees (default 90)")
    video.add_argument("--elevation", type=number(), default=-10.0, help="free camera elevation, degrees (default -10)")
    video.add_argument("--distance", type=number(positive=True),
                       help="free camera distance, m (default 1.8 x arm length)")
    video.add_argument("--size", default="640x480", metavar="WxH", help="frame size in pixels (default 640x480)")
    export = p.add_argument_group("export")
    export.add_argument("--export", type=Path, metavar="OUT",
                        help="write channels to OUT.npz, or OUT.parquet (needs pip install 'mjsoft[parquet]')")
    export.add_argument("--topics", help="comma-separated topics to export (default: every numeric one)")
    export.add_argument("--derived", action="store_true",
                        help="also export pressures, lengths, segment shapes, base wrench and tip pose "
                             "recomputed from the state at every recorded step (as derived/<topic>)")
    p.add_argument("--start", type=number(), metavar="S", help="export/render from this simulated time, s")
    p.add_argument("--end", type=number(), metavar="S", help="export/render up to this simulated time, s")
    p.set_defaults(func=run)


def run(args) -> int:
    for flag, path in (("--video", args.video), ("--export", args.export)):  # before any reading or rendering
        if path is not None:
            check_output_path(path, flag)
    reader = LogReader(args.log)
    if reader.problem:
        note(f"note: {reader.problem}")
    if reader.format is None or reader.format < LOG_FORMAT:
        note(f"note: {reader.format_note}")
    actions = args.check or args.video is not None or args.export is not None
    status = 0
    if args.info or not actions:
        show_info(reader)
    if args.check:
        status = max(status, run_check(reader, args.tolerance))
    if args.export is not None:
        from mjsoft.logs.export import export

        topics = [t.strip() for t in args.topics.split(",") if t.strip()] if args.topics else None
        path, counts = export(reader, args.export, topics, args.start, args.end, derived=args.derived)
        say(f"exported {len(counts)} topic(s) to {path}: " + ", ".join(f"{t} {n} rows" for t, n in counts.items()))
    if args.video is not None:
        from mjsoft.logs.render import View, render_video

        try:
            width, height = (int(v) for v in args.size.lower().split("x"))
        except ValueError:
            raise UsageError(f"--size: expected WIDTHxHEIGHT in pixels, got {args.size!r}") from None
        view = View(camera=args.camera, azimuth=args.azimuth, elevation=args.elevation, distance=args.distance,
                    width=width, height=height)

        def progress(done, total):
            note(f"rendering frame {done}/{total}")

        path, frames, backend = render_video(reader, args.video, speed=args.speed, fps=args.fps, view=view,
                                             start=args.start, end=args.end, progress=progress)
        say(f"wrote {path}: {frames} frames at {args.fps:g} fps, x{args.speed:g} speed (OpenGL: {backend})")
    return status


def show_info(reader: LogReader) -> None:
    meta = reader.metadata()
    versions, run_meta = meta.get("mjsoft.versions", {}), reader.run()
    state = "finished" if reader.complete else "UNFINISHED"
    say(f"{reader.path}: {state} log, {reader.size / 1e6:.2f} MB, {reader.format_note}")
    if run_meta:
        seed = run_meta.get("seed") or "none"
        say(f"  arm {run_meta.get('arm', '?')} (spec {run_meta.get('spec_hash', '?')}), command "
            f"{run_meta.get('command', '?')}, seed {seed}, started {run_meta.get('started_utc', '?')}")
        config = run_meta.get("config")
        if config and config != "{}":
            say(f"  config {config}")
    if versions:
        say("  versions: " + ", ".join(f"{k} {v}" for k, v in versions.items() if k != "log_format"))
    channels = reader.channels()
    rows, first, last = reader.recorded()
    times = [t for c in channels for t in (c.first, c.last) if t is not None]
    times += [t for t in (first, last) if t is not None]
    recorder = meta.get("mjsoft.recorder")
    if times:
        line = f"  duration {max(times) - min(times):.3f} s simulated ({min(times):.3f} to {max(times):.3f} s)"
        if recorder:
            # Counted in the blocks that can be read: an unfinished log holds fewer than its run made.
            readable = "" if reader.complete else " readable"
            line += (f"; {rows} steps{readable} recorded at {float(recorder['timestep']) * 1e3:g} ms"
                     f" ({recorder['integrator']}), display channels at {float(recorder['display_rate']):g} Hz")
        say(line)
    if recorder:
        kept = recorder.get("states", "every_step")
        say("  state stream: controls of every step, full states "
            + ("of every step" if kept == "every_step" else
               f"at keyframes (every {float(recorder.get('keyframe_interval', 1.0)):g} s, jumps, the end): "
               f"readers re-simulate the rest"))
    summary = meta.get("mjsoft.summary")
    if summary:
        say("  summary: " + ", ".join(f"{k} {json.loads(v)}" for k, v in summary.items()))
    say(f"  {'topic':22s} {'schema':28s} {'messages':>9s} {'first s':>9s} {'last s':>9s}")
    for c in channels:
        first = "" if c.first is None else f"{c.first:9.3f}"
        last = "" if c.last is None else f"{c.last:9.3f}"
        say(f"  {c.topic:22s} {c.schema:28s} {c.count:9d} {first:>9s} {last:>9s}")


def run_check(reader: LogReader, tolerance: float) -> int:
    from mjsoft.logs.reader import model_binary
    from mjsoft.logs.replay import check

    result = check(reader)
    for line in result.notes:
        if line != reader.problem:  # already said when the log was opened
            note(f"note: {line}")
    rate = result.steps / result.wall if result.wall > 0 else float("inf")
    source = "its model.mjb" if model_binary(reader) is not None else "spec.toml"
    line = (f"re-simulated {result.steps} steps ({result.rows} recorded rows) from {source} and "
            f"{result.keyframes} keyframe(s) in {result.wall:.3f} s ({rate:,.0f} steps/s, {result.method})")
    if result.run_wall:
        line += f"; the logged run took {result.run_wall:.3f} s ({result.steps / result.run_wall:,.0f} steps/s)"
    say(line)
    if result.model_identical is not None:
        say(f"model from {source}: " + ("identical to the one that ran (same MJB digest)"
                                                 if result.model_identical else "DIFFERS from the one that ran"))
    dev = result.max_deviation
    parts = ", ".join(f"{k} {v:.3g}" for k, v in dev.items())
    if result.largest == 0.0:
        say(f"largest deviation from the {result.compared} logged states: 0 (bit for bit: {parts})")
        return 0
    say(f"largest deviation from the {result.compared} logged states: {result.largest:.3g} ({parts}); "
        f"first at row {result.worst_row}, t = {result.worst_time:.4f} s")
    if result.largest > tolerance:
        say(f"check FAILED: deviation above the tolerance {tolerance:g}")
        return 1
    return 0
