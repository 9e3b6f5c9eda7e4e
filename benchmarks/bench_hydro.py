"""Hydrodynamic loads of the moving spatial arm, side by side with 004 (issue 6).

Runs the full experiment of tasks/hydro.toml (4 amplitudes x 3 frequencies x 5 trials, each cell's
command matched to its amplitude on the nominal arm unless the task says "static"; towing at
4 speeds x 5 trials, the rigid comparison), prints the tables, how the matching went, the ratio of
every simulated cell to 004's figure, the targets and the trends; then the added mass and the
arm's first bending mode, what moves the cells that 004 gives figures for (the static command,
stroke profile, added mass, damping, the meaning of "frequency", the zeroing of the transducer;
each variant with its own matched command), and the drag of the held arm against closed forms.

Targets (issue 6): force < 1 N and torque < 0.08 N m in every cell; 004's trends with amplitude
and frequency; every cell within a factor of 2 of 004, or an explanation of which modelling
choice moves it.

    python benchmarks/bench_hydro.py [--task tasks/hydro.toml] [--quick]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import mujoco
import numpy as np

from mjsoft.build.fluid import cylinder_normal_drag, sphere_drag
from mjsoft.build.layout import arm_layout, total_mass, total_volume
from mjsoft.experiments.hydro import (
    PAPER_FORCE_LIMIT,
    PAPER_STROKES,
    PAPER_TORQUE_LIMIT,
    StrokeTask,
    load_task,
    paper_figures,
    rigid_table,
    run_experiment,
    run_rigid_trial,
    run_trial,
    stroke_command,
    stroke_plane,
    stroke_table,
    towing_table,
)
from mjsoft.sim.arm_sim import ArmSim


def say(text=""):
    print(text, flush=True)


def check(label: str, ok: bool) -> str:
    return f"  [{'PASS' if ok else 'FAIL'}] {label}"


def trends(cells) -> list[str]:
    """004's trends, measured on the simulated cells."""
    by = {(round(c.amplitude * 1e3), round(c.frequency * 1e3)): c for c in cells}
    amps = sorted({a for a, _ in by})
    freqs = sorted({f for _, f in by})
    force = {k: c.stat("force")[0] for k, c in by.items()}
    torque = {k: c.stat("torque")[0] for k, c in by.items()}
    out = []
    for f in freqs:
        seq = [force[(a, f)] for a in amps]
        out.append(check(f"force grows with amplitude at {f / 1e3:g} Hz: "
                         + " < ".join(f"{v:.3f}" for v in seq), all(np.diff(seq) > 0)))
        seq = [torque[(a, f)] for a in amps]
        out.append(check(f"torque grows with amplitude at {f / 1e3:g} Hz: "
                         + " < ".join(f"{v:.4f}" for v in seq), all(np.diff(seq) > 0)))
    for a in amps:
        seq = [force[(a, f)] for f in freqs]
        out.append(check(f"force grows with frequency at {a} mm: " + " < ".join(f"{v:.3f}" for v in seq),
                         all(np.diff(seq) > 0)))
    lo, hi = amps[0], amps[-1]
    if 300 in freqs and 500 in freqs:
        g3 = force[(hi, 300)] / force[(lo, 300)] - 1
        g5 = force[(hi, 500)] / force[(lo, 500)] - 1
        out.append(check(f"force grows faster with amplitude at 0.5 Hz than at 0.3 Hz: {g5:+.0%} vs {g3:+.0%} "
                         f"(004: +146% vs +60%)", g5 > g3))
        t3 = torque[(hi, 300)] / torque[(lo, 300)] - 1
        out.append(f"         torque growth {lo}->{hi} mm at 0.3 Hz: {t3:+.0%} (004: +47%)")
        out.append(f"         force 0.5 Hz / 0.3 Hz at {lo} mm: {force[(lo, 500)] / force[(lo, 300)]:.2f} (004: 2.08); "
                   f"torque at {lo} mm: {torque[(lo, 500)] / torque[(lo, 300)]:.2f} (004: 2.36), at {hi} mm: "
                   f"{torque[(hi, 500)] / torque[(hi, 300)]:.2f} (004: 3.81)")
    if 300 in freqs and 400 in freqs:
        ratios = [force[(a, 400)] / force[(a, 300)] for a in amps]
        out.append(f"         force 0.4 Hz / 0.3 Hz: {', '.join(f'{r:.2f}' for r in ratios)} "
                   f"(004: 'remained similar', i.e. about 1)")
    # Each load as offset + slope x A through the two amplitudes 004 gives (50 and 200 mm): how
    # fast it grows with the amplitude, and what it would be with no motion at all.
    for f in freqs:
        if (lo, f) not in by or (hi, f) not in by or lo != 50 or hi != 200:
            continue
        for name, sim, index, unit in (("force", force, 0, "N"), ("torque", torque, 1, "N m")):
            paper = (PAPER_STROKES.get((lo, f), (None, None))[index], PAPER_STROKES.get((hi, f), (None, None))[index])
            if None in paper:
                continue
            slope = (sim[(hi, f)] - sim[(lo, f)]) / 0.15
            pslope = (paper[1] - paper[0]) / 0.15
            out.append(f"         {name} at {f / 1e3:g} Hz as offset + slope x A (50 and 200 mm): sim "
                       f"{sim[(lo, f)] - slope * 0.05:+.4f} {unit} + {slope:.3f} {unit}/m x A; 004 "
                       f"{paper[0] - pslope * 0.05:+.4f} {unit} + {pslope:.3f} {unit}/m x A (slope sim/004 "
                       f"{slope / pslope:.2f})")
    return out


def paper_ratios(cells) -> tuple[list[str], int, int]:
    lines, within, total = [], 0, 0
    for c in cells:
        pf, pt = c.paper
        for name, value, paper in (("force", c.stat("force")[0], pf), ("torque", c.stat("torque")[0], pt)):
            if paper is None:
                continue
            ratio = value / paper
            total += 1
            within += 0.5 <= ratio <= 2.0
            lines.append(f"    {c.frequency:.1f} Hz {c.amplitude * 1e3:4.0f} mm {name:6s}: sim {value:.4f}, 004 {paper:.3f}, "
                         f"sim/004 {ratio:.2f}{'' if 0.5 <= ratio <= 2 else '  (outside 0.5-2)'}")
    return lines, within, total


# --- what moves the cells: one nominal trial per variant and cell --------------------------


def with_added_mass(spec, on: bool):
    return spec.replace(medium=dataclasses.replace(spec.medium, added_mass=on))


def net_weight(spec) -> float:
    return (total_mass(spec) - spec.medium.density * total_volume(spec)) * 9.80665


def sensitivity(task, spec, calibration, commands) -> None:
    """One nominal trial per variant and cell, each at its own command: matched again for every
    variant (the amplitude is the cell's A whatever the dynamics), except the static variant."""
    cells = sorted(PAPER_STROKES, key=lambda k: (k[1], k[0]))
    st = task.strokes

    damped = spec.replace(segments=tuple(dataclasses.replace(
        s, body=dataclasses.replace(s.body, damping_time=3 * s.body.damping_time)) for s in spec.segments))
    other_mode = "static" if st.amplitude_mode == "matched" else "matched"
    step = dataclasses.replace(st, profile="step")
    bare = with_added_mass(spec, not spec.medium.added_mass)
    switched = "without added mass" if spec.medium.added_mass else "with added mass"
    variants = [
        ("baseline (task as is)", spec, st, 1.0),
        (f"{other_mode} command", spec, dataclasses.replace(st, amplitude_mode=other_mode), 1.0),
        ("profile step", spec, step, 1.0),
        (switched, bare, st, 1.0),
        (f"step, {switched}", bare, step, 1.0),
        (f"body damping x3 ({3 * spec.segments[0].body.damping_time * 1e3:.0f} ms)", damped, st, 1.0),
        ("f = one move per 1/f", spec, st, 0.5),
    ]
    say(f"\nwhat moves the cells 004 gives figures for (nominal arm, one trial each, {st.amplitude_mode} amplitude "
        f"unless the variant says otherwise, the command made again for each variant; calibration of the task "
        f"reused: none of these changes the statics)")
    head = "  variant                     " + "".join(f"  {a:3d}mm {f / 1e3:.1f}Hz: F T mm" for a, f in cells)
    say(head)
    rows = []
    for name, arm, strokes, fscale in variants:
        wall = time.perf_counter()
        values, scales = [], []
        for a, f in cells:
            key = (a / 1e3, f / 1e3 * fscale)
            # The baseline's commands are the experiment's own (same arm, same task).
            command = (commands[key] if name.startswith("baseline") and key in commands
                       else stroke_command(arm, calibration, strokes, *key))
            trial = command.nominal_trial or run_trial(arm, calibration, strokes, *key, scale=command.scale)
            values.append(trial)
            scales.append(command)
        rows.append((name, values, scales))
        text = "".join(f"  {t.force:6.3f} {t.torque:6.4f} {t.amplitude * 1e3:3.0f}" for t in values)
        say(f"  {name:28s}{text}  ({time.perf_counter() - wall:.0f} s)")
    say("  " + "-" * (len(head) - 2))
    say("  004                         " + "".join(
        f"  {'  -   ' if PAPER_STROKES[k][0] is None else f'{PAPER_STROKES[k][0]:6.3f}'} "
        f"{'  -   ' if PAPER_STROKES[k][1] is None else f'{PAPER_STROKES[k][1]:6.3f}'} {k[0]:3d}" for k in cells))
    say(f"  raw (not zeroed: the net weight in water, {net_weight(spec):+.2f} N here, included), force N / torque N m:")
    for name, values, _ in rows:
        say(f"  {name + ', raw':28s}" + "".join(f"  {t.raw_force:6.3f} {t.raw_torque:6.4f}    " for t in values))
    say("  command scale per variant (static pressures for scale x the target offsets; * = flagged):")
    for name, _, commands_ in rows:
        say(f"    {name:28s} " + "  ".join(f"{c.scale:9.3f}{'*' if c.flag else ' '}" for c in commands_))
    for reading, force_of, torque_of in (("zeroed", "force", "torque"), ("raw", "raw_force", "raw_torque")):
        say(f"  ratio sim/004 per variant, {reading} reading (force/torque):")
        for name, values, _ in rows:
            parts, ratios = [], []
            for (a, f), t in zip(cells, values):
                pf, pt = paper_figures(a / 1e3, f / 1e3)
                parts.append(f"{'-' if pf is None else f'{getattr(t, force_of) / pf:.3f}'}/"
                             f"{'-' if pt is None else f'{getattr(t, torque_of) / pt:.3f}'}")
                ratios += [getattr(t, n) / v for n, v in ((force_of, pf), (torque_of, pt)) if v is not None]
            within = sum(0.5 <= r <= 2.0 for r in ratios)
            say(f"    {name:28s} " + "  ".join(f"{p:>12s}" for p in parts)
                + f"   {within} of {len(ratios)} within 0.5-2")
    by_name = {name: values for name, values, _ in rows}
    say("  rigid arm against the soft arm (nominal trial) on the same cells, with and without added mass on both: "
        "dynamic force N / torque N m (inertia and fluid), rigid/soft")
    for name, arm in (("baseline (task as is)", spec), (switched, bare)):
        parts = []
        for (a, f), soft in zip(cells, by_name[name]):
            r = run_rigid_trial(task.rigid, arm, st, a / 1e3, f / 1e3)
            parts.append(f"{r.dynamic_force:.3f}/{r.dynamic_torque:.3f} x{r.dynamic_force / soft.dynamic_force:.1f}"
                         f"/x{r.dynamic_torque / soft.dynamic_torque:.1f}")
        say(f"    {name:28s} " + "  ".join(f"{p:>20s}" for p in parts))


# --- numerics: the time step and a low-pass filter on the peaks ------------------------------


def peaks_filtered(spec, calibration, strokes, a, f, scale, cutoffs) -> dict[float | None, tuple[float, float]]:
    """Zeroed force and torque peaks over the stroke cycles of one nominal trial, from its log
    (every step), unfiltered (None) and after a zero-phase 4th-order Butterworth low-pass."""
    import tempfile
    from pathlib import Path

    from scipy.signal import butter, filtfilt

    from mjsoft.experiments.hydro import TrialLog
    from mjsoft.logs import LogReader

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trial.mcap"
        run_trial(spec, calibration, strokes, a, f, scale=scale,
                  log_opener=lambda sim: TrialLog(sim, path, spec, {}, 0, 1))
        w = LogReader(path).arrays("/base/wrench")
    t = w["time"]
    force = np.stack([w[f"force.{x}"] for x in "xyz"], axis=1)
    torque = np.stack([w[f"torque.{x}"] for x in "xyz"], axis=1)
    force, torque = force - force[0], torque - torque[0]  # the first row is the zeroing state
    window = t >= t[-1] - strokes.cycles / f + 1e-9
    fs = 1.0 / np.median(np.diff(t))
    out = {}
    for fc in (None, *cutoffs):
        if fc is None:
            ff, tt = force, torque
        else:
            b, a_ = butter(4, fc / (fs / 2))
            ff, tt = filtfilt(b, a_, force, axis=0), filtfilt(b, a_, torque, axis=0)
        out[fc] = (float(np.linalg.norm(ff[window], axis=1).max()), float(np.linalg.norm(tt[window], axis=1).max()))
    return out


def numerics(task, spec, calibration, commands) -> None:
    cells = sorted(PAPER_STROKES, key=lambda k: (k[1], k[0]))
    st = task.strokes
    say("\nnumerics on the cells 004 gives figures for (nominal arm, the experiment's commands)")
    steps = (0.002, 0.001, 0.0005)
    peaks = {}
    for dt in steps:
        arm = spec.replace(simulation=dataclasses.replace(spec.simulation, timestep=dt))
        for a, f in cells:
            key = (a / 1e3, f / 1e3)
            peaks[dt, key] = run_trial(arm, calibration, st, *key, scale=commands[key].scale)
    say("  time step: peak force / torque change against 0.5 ms, per cell (spec's step: "
        f"{spec.simulation.timestep * 1e3:g} ms)")
    for dt in steps[:-1]:
        parts = []
        for a, f in cells:
            key = (a / 1e3, f / 1e3)
            ref, t = peaks[steps[-1], key], peaks[dt, key]
            parts.append(f"{t.force / ref.force - 1:+.2%}/{t.torque / ref.torque - 1:+.2%}")
        say(f"    {dt * 1e3:g} ms: " + "  ".join(parts))
    say("  low-pass (zero-phase 4th-order Butterworth) on the zeroed wrench, peak change force / torque:")
    for profile in ("cosine", "step"):
        strokes = dataclasses.replace(st, profile=profile)
        parts = {20.0: [], 5.0: []}
        for a, f in cells:
            key = (a / 1e3, f / 1e3)
            scale = (commands[key].scale if profile == st.profile
                     else stroke_command(spec, calibration, strokes, *key).scale)
            result = peaks_filtered(spec, calibration, strokes, *key, scale, (20.0, 5.0))
            raw = result[None]
            for fc in parts:
                parts[fc].append((result[fc][0] / raw[0] - 1, result[fc][1] / raw[1] - 1))
        for fc, values in parts.items():
            say(f"    {profile:6s} {fc:4.0f} Hz: " + "  ".join(f"{x:+.3%}/{y:+.3%}" for x, y in values)
                + f"   (largest {max(max(abs(x), abs(y)) for x, y in values):.3%})")


# --- drag of the held arm against closed forms ----------------------------------------------


def held_arm_force(spec, speed: float) -> np.ndarray:
    """Mean zeroed base force of the unpressurized arm in a current along world +y (N)."""
    sim = ArmSim(spec.replace(medium=dataclasses.replace(spec.medium, current=(0.0, speed, 0.0))))
    sim.model.opt.wind[:] = 0.0
    sim.reset(settle=True)
    zero = sim.base_wrench().force
    sim.model.opt.wind[:] = [0.0, speed, 0.0]
    sim.run(6.0)
    forces = []
    for _ in range(40):
        sim.run(0.05)
        forces.append(sim.base_wrench().force - zero)
    return np.mean(forces, axis=0)


def drag_closed_forms(spec) -> None:
    """The held arm's drag against a finite cylinder of its outline and a sphere of its gripper
    (mjsoft.build.fluid's references at each speed; benchmarks/bench_water.py checks both arms)."""
    rho, nu = spec.medium.density, spec.medium.viscosity / spec.medium.density
    diameter = spec.segments[0].body.diameter
    length = spec.rest_length
    radius = (3 * spec.tip.volume / (4 * math.pi)) ** (1 / 3)
    say("\ndrag of the straight arm held across a current (base force along the current, zeroed; N)")
    say("  U m/s   simulated (vertical)   finite cylinder + sphere   equivalent Cd of the simulated arm on D x L")
    for u in (0.1, 0.2, 0.3):
        held = held_arm_force(spec, u)
        reference = 0.5 * rho * u**2 * (cylinder_normal_drag(u * diameter / nu, length / diameter) * diameter * length
                                        + sphere_drag(2 * radius * u / nu) * math.pi * radius**2)
        say(f"  {u:5.2f}   {held[1]:9.3f} ({held[2]:+.3f})   {reference:24.3f}"
            f"   {2 * held[1] / (rho * diameter * length * u**2):.2f}")


def first_bending_mode(spec, pressure=30e3) -> tuple[float, float]:
    """Frequency (Hz) and damping ratio of the free swing in the stroke plane after the pressure
    is released (the valve lag smooths the release); damping from the log decrement of peaks 2-6."""
    from scipy.signal import find_peaks

    sim = ArmSim(spec)
    plane = stroke_plane(spec, StrokeTask())
    sim.reset(settle=True)
    rest = sim.tip_pose()[0]
    sim.set_pressures(plane.pressures(pressure))
    sim.run(15.0)
    sim.set_pressures(plane.pressures(0.0))
    offsets = []
    for _ in range(int(15.0 / sim.model.opt.timestep)):
        sim.step()
        offsets.append(plane.direction @ (sim.tip_pose()[0] - rest))
    x = np.array(offsets)
    h = sim.model.opt.timestep
    crossings = np.flatnonzero(np.diff(np.sign(x)))
    frequency = 1.0 / (2 * np.mean(np.diff(crossings[:7])) * h)
    peaks, _ = find_peaks(np.abs(x))
    amps = np.abs(x)[peaks][1:7]
    delta = 2 * np.mean(np.log(amps[:-1] / amps[1:]))  # per cycle
    return frequency, delta / math.sqrt(4 * math.pi**2 + delta**2)


def added_mass_summary(spec) -> None:
    rho = spec.medium.density
    layouts = arm_layout(spec)
    strip = sum(lay.added_mass(rho) for lay in layouts)
    tip = sum(rho * c.volume / 2 for lay in layouts for c in lay.components if c.kind == "tip")
    volume = total_volume(spec)
    say(f"\nadded mass: the arm is {total_mass(spec) * 1e3:.0f} g and displaces {volume * 1e6:.0f} cm^3 "
        f"({rho * volume * 1e3:.0f} g of water); strip theory gives {strip * 1e3:.0f} g of added mass for sideways "
        f"motion ({(strip - tip) * 1e3:.0f} g hull, {tip * 1e3:.0f} g gripper). MuJoCo's fluid models apply none of "
        f"it (no -m_A dv/dt term); the core carries the strip value "
        f"(medium.added_mass, {'on' if spec.medium.added_mass else 'off'} here).")
    f1, z1 = first_bending_mode(with_added_mass(spec, True))
    f0, z0 = first_bending_mode(with_added_mass(spec, False))
    say(f"first bending mode in the stroke plane (free swing after release from 30 kPa): {f1:.2f} Hz, damping "
        f"ratio {z1:.2f} with the added mass; {f0:.2f} Hz, {z0:.2f} without (MuJoCo as is). The strokes at "
        f"0.3-0.5 Hz drive the arm at {0.3 / f1:.2f}-{0.5 / f1:.2f} of its first mode ({0.3 / f0:.2f}-{0.5 / f0:.2f} "
        f"without).")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default=None, help="experiment file (default: tasks/hydro.toml)")
    parser.add_argument("--quick", action="store_true", help="2 trials per cell, towing at 0 and 0.3 m/s only")
    args = parser.parse_args()
    task = load_task(args.task) if args.task else load_task()
    if args.quick:
        task = task.replace(strokes=dataclasses.replace(task.strokes, trials=2),
                            towing=dataclasses.replace(task.towing, speeds=(0.0, 0.3), trials=2))
    spec = task.arm_spec()
    say(f"mjsoft bench_hydro: {spec.name}, {task.strokes.trials} trials per cell, profile {task.strokes.profile}, "
        f"added mass {'on' if spec.medium.added_mass else 'off'}, seed {task.seed}; MuJoCo {mujoco.__version__}")
    wall = time.perf_counter()
    progress_every = max(1, task.strokes.trials)
    count = {"n": 0}

    def progress(text):
        count["n"] += 1
        if text.startswith("[") and count["n"] % progress_every:
            return
        print("   ", text, flush=True)

    result = run_experiment(task, spec, progress=progress)
    experiment_wall = time.perf_counter() - wall
    say(f"\nfull experiment: {experiment_wall:.0f} s wall on one core")
    cal = result.calibration
    say(f"stroke calibration: reach {cal.reach * 1e3:.1f} mm either side at {cal.pressures[-1] / 1e3:g} kPa "
        f"({2 * cal.reach * 1e3:.0f} mm end to end)")
    flagged = [c for c in result.strokes if c.command.flag]
    say(f"commands ({task.strokes.amplitude_mode}): " + (
        "; ".join(f"{c.frequency:g} Hz {c.amplitude * 1e3:g} mm: {c.command.flag}" for c in flagged)
        if flagged else "every cell reaches its A within the rating"))
    if task.strokes.amplitude_mode == "matched":
        matched = [c.command for c in result.strokes]
        tries = [len(c.tried) for c in matched]
        errors = [abs(c.nominal_amplitude / c.amplitude - 1) for c in matched]
        say(f"  matching: {min(tries)}-{max(tries)} nominal trials per cell ({sum(tries)} in all), nominal stroke "
            f"within {max(errors):.1%} of A (tolerance {task.strokes.match_tolerance:.0%}); scales "
            f"{min(c.scale for c in matched):.3f}-{max(c.scale for c in matched):.3f}; the static command "
            f"(scale 1) gave " + ", ".join(f"{c.tried[0][1] * 1e3:.0f}" for c in matched) + " mm")
        spread = [abs(c.stat("amplitude")[0] / c.amplitude - 1) for c in result.strokes]
        say(f"  trials (varied arms): mean achieved stroke within {max(spread):.1%} of A, std "
            f"{min(c.stat('amplitude')[1] for c in result.strokes) * 1e3:.1f}-"
            f"{max(c.stat('amplitude')[1] for c in result.strokes) * 1e3:.1f} mm")
    say("\nstrokes: peak base force and torque (zeroed at rest in still water), mean +- std")
    say(stroke_table(result.strokes))
    lines, within, total = paper_ratios(result.strokes)
    say("\nratio to 004 where it gives a figure:")
    for line in lines:
        say(line)
    say("\ntargets")
    fmax = max(c.stat("force")[0] for c in result.strokes)
    tmax = max(c.stat("torque")[0] for c in result.strokes)
    worst_f = max(max(t.force for t in c.trials) for c in result.strokes)
    worst_t = max(max(t.torque for t in c.trials) for c in result.strokes)
    say(check(f"force < {PAPER_FORCE_LIMIT:g} N in every cell (largest mean {fmax:.3f} N, largest trial {worst_f:.3f} N)",
              worst_f < PAPER_FORCE_LIMIT))
    say(check(f"torque < {PAPER_TORQUE_LIMIT:g} N m in every cell (largest mean {tmax:.4f}, largest trial "
              f"{worst_t:.4f} N m)", worst_t < PAPER_TORQUE_LIMIT))
    say(check(f"within a factor of 2 of 004: {within} of {total} figures (the others: see the sensitivity below)",
              within == total))
    for line in trends(result.strokes):
        say(line)
    say("\ntowing (A = 120 mm, 0.5 Hz, current across the stroke plane)")
    say(towing_table(result.towing))
    say("\nrigid comparison")
    say(rigid_table(result.strokes, result.rigid, task.rigid.mass, total_mass(spec)))
    added_mass_summary(spec)
    wall = time.perf_counter()
    sensitivity(task, spec, cal, result.commands)
    numerics(task, spec, cal, result.commands)
    drag_closed_forms(spec)
    say(f"\nsensitivity, numerics and drag checks: {time.perf_counter() - wall:.0f} s wall")


if __name__ == "__main__":
    main()
