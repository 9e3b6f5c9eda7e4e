"""`mjsoft demo`: sweep the base segment of 80-65-50 underwater and show what it does."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from mjsoft.cli.common import add_log_options, note, number, open_log, say, whole
from mjsoft.errors import UsageError
from mjsoft.logs import Recorder
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import CommandTable, rollout
from mjsoft.sim.schedules import Ramp
from mjsoft.spec.arm import MEDIA, MediumSpec
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import PSI


def register(sub) -> None:
    p = sub.add_parser("demo", help="sweep the base segment of an arm and print curvature and base wrench",
                       description="Build an arm (default 80-65-50, underwater), ramp one actuator of one "
                                   "segment from 0 to its rating and back, and print the commanded and "
                                   "actual pressure, the curvature of every segment and the wrench on the "
                                   "base mount as it goes. Writes an MCAP log unless --no-log.")
    p.add_argument("--arm", default="80-65-50", help="reference arm name or spec TOML (default: 80-65-50)")
    p.add_argument("--medium", choices=sorted(MEDIA), help="override the spec's medium")
    p.add_argument("--segment", type=whole(0), default=0, help="segment to sweep (default: 0, the base)")
    p.add_argument("--actuator", type=whole(0), default=0, help="actuator of that segment (default: 0)")
    p.add_argument("--ramp", type=number(positive=True), default=8.0, metavar="S",
                   help="ramp time each way, s (default: 8)")
    p.add_argument("--hold", type=number(0), default=3.0, metavar="S", help="hold at full pressure, s (default: 3)")
    p.add_argument("--rows", type=whole(1), default=8, help="table rows per ramp (default: 8)")
    add_log_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    spec = load_arm(args.arm)
    if args.medium:
        spec = spec.replace(medium=MediumSpec.named(args.medium))
    if not 0 <= args.segment < spec.n_segments:
        raise UsageError(f"--segment: {spec.name} has segments 0..{spec.n_segments - 1}, got {args.segment}")
    seg = spec.segments[args.segment]
    if not 0 <= args.actuator < seg.n_actuators:
        raise UsageError(f"--actuator: segment {args.segment} has actuators 0..{seg.n_actuators - 1}, "
                         f"got {args.actuator}")

    rating = seg.actuator.pressure_rating
    ramp = Ramp(peak=rating, ramp_time=args.ramp, hold_time=args.hold, down=True)
    sim = ArmSim(spec)
    config = {"segment": args.segment, "actuator": args.actuator, "ramp": dataclasses.asdict(ramp)}
    log = open_log(args, "demo", spec, config)
    recorder = Recorder(sim, log) if log is not None else None
    index = sim.actuator_index(args.segment, args.actuator)
    dt = sim.model.opt.timestep
    steps = int(round(ramp.duration / dt))
    schedule = CommandTable(ramp.commands(np.arange(steps + 1) * dt)[:, None], [index], sim.model.nu, dt)
    # Table rows: evenly spaced over the way up and the way down, plus the end of the hold.
    row_times = [ramp.ramp_time * k / args.rows for k in range(args.rows + 1)]
    row_times += [ramp.ramp_time + ramp.hold_time + ramp.ramp_time * k / args.rows for k in range(1, args.rows + 1)]
    row_steps = sorted({int(round(t / dt)) for t in row_times})

    say(f"{spec.name} in {spec.medium.kind}: sweeping segment {args.segment} actuator {args.actuator} "
        f"0 -> {rating / PSI:.1f} psi -> 0 ({ramp.duration:.1f} s simulated, dt {dt * 1000:g} ms)")
    kappa_head = " ".join(f"{'k' + str(i) + ' 1/m':>8s}" for i in range(spec.n_segments))
    say(f"{'t s':>6s} {'cmd psi':>8s} {'p psi':>7s} {kappa_head} {'Fx N':>8s} {'Fy N':>8s} {'Fz N':>8s} "
        f"{'|T| N m':>8s}")
    peak = {"kappa": 0.0, "force": 0.0}

    def row(_: int) -> None:
        kappa = sim.curvatures()
        wrench = sim.base_wrench()
        peak["kappa"] = max(peak["kappa"], abs(kappa[args.segment]))
        peak["force"] = max(peak["force"], float((wrench.force**2).sum() ** 0.5))
        say(f"{sim.time:6.2f} {sim.data.ctrl[index] / PSI:8.2f} {sim.data.act[index] / PSI:7.2f} "
            + " ".join(f"{v:8.3f}" for v in kappa)
            + f" {wrench.force[0]:8.4f} {wrench.force[1]:8.4f} {wrench.force[2]:8.4f} "
            f"{float((wrench.torque**2).sum() ** 0.5):8.5f}")

    wall = time.perf_counter()
    try:
        rollout(sim, schedule, steps=steps, recorder=recorder, sample_at=row_steps, on_sample=row)
    except BaseException:
        if log is not None:
            log.abandon()
            note(f"log left incomplete at {log.partial_path}")
        raise
    wall = time.perf_counter() - wall
    say(f"peak |curvature| of segment {args.segment}: {peak['kappa']:.3f} 1/m; "
        f"peak |base force| {peak['force']:.4f} N; {steps} steps in {wall:.2f} s "
        f"(real-time factor {ramp.duration / wall:.0f}, {'with' if log is not None else 'without'} logging, "
        f"table readings included)")
    if log is not None:
        path = log.close(summary={"peak_curvature": peak["kappa"], "peak_force": peak["force"], "steps": steps})
        say(f"log: {path}")
    return 0
