"""003 again: learned kinematics of the three-muscle arm, and tracking with the inverse model.

    result = run_kinematics("003-trajectories", trials=12)

1. builds the task's trajectory dataset, or reuses a complete one of the same identity
   (datasets/TASK-seedS-HASH, as mjsoft.experiments.classify);
2. per map (configuration-task, task-configuration, forward, inverse: mjsoft.learning.kinematics),
   003's hyperparameter search through Optuna (mjsoft.learning.search; RUN/search/MAP), then the
   best architecture trained again for longer with a decaying step (003: "training was
   conducted with decaying learning rate"; RUN/models/MAP), scored on the test split;
3. tracking in the simulator with the inverse model as the controller (mjsoft.control.tracking):
   a planar path (a horizontal circle) and an out-of-plane one (a circle whose radius, and so
   its height, swings twice per turn), each run open loop (003's way) and with feedback on the
   motion-capture tip; RMS and max tip error over the path's points, one MCAP log per run
   (RUN/tracking/*.mcap), the reference against the tracked paths in RUN/tracking.png.

The references lie on the arm's reachable surface: with two degrees of freedom the tip moves
on a surface, which gravity pulls a few millimetres inside 003's constant-curvature sphere at
large bends (3 mm at 90 degrees on models/003-arm.toml). `reachable_profile` measures it: the
settled tip of the simulated arm at rising drives in two bending directions (towards a muscle,
and between two), its height z as a function of its distance r from the axis; a reference point
at (r, theta) is put at that height. A path off the surface could not be tracked by any
controller, and its error would say nothing of the model.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjsoft.build.generator import arm_mjcf, arm_model
from mjsoft.control.hardware import Hardware
from mjsoft.control.log import ControlLog
from mjsoft.control.tracking import InverseTracker, TipPath
from mjsoft.datasets import load_task
from mjsoft.datasets.builder import identity, identity_hash
from mjsoft.errors import UsageError
from mjsoft.experiments.classify import ensure_dataset, machine_note
from mjsoft.experiments.trajectories import muscle_directions, pressures_from_drive
from mjsoft.files import save_figure
from mjsoft.learning.kinematics import MAPS, MapData, evaluate, open_trajectories, train_map
from mjsoft.learning.search import search_map
from mjsoft.learning.training import TrainingOptions
from mjsoft.logs import LogWriter, Recorder
from mjsoft.mechanics.kinematics import world_to_arm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import CommandTable, rollout
from mjsoft.spec.arm import ArmSpec
from mjsoft.spec.reference import resolve_task_path

SEARCH_OPTIONS = TrainingOptions(epochs=40, patience=8, batch_size=64)
FINAL_OPTIONS = TrainingOptions(epochs=300, patience=30, batch_size=64, reduce_lr_after=8, reduce_lr_factor=0.5)
FEEDBACK_GAIN = 0.5

# 003's reported models (its tables in section 4): the architectures its search found.
PAPER = {
    "configuration-task": {"lstm_layers": 1, "lstm_units": [30], "dense": [3], "inputs": 2, "outputs": 3},
    "task-configuration": {"lstm_layers": 3, "lstm_units": [45, 45, 45], "dense": [47, 35, 26], "inputs": 3,
                           "outputs": 2},
    "forward": {"lstm_layers": 4, "lstm_units": [103, 103, 103, 103], "dense": [47, 72, 88], "inputs": 3,
                "outputs": 3},
    "inverse": {"lstm_layers": 2, "lstm_units": [89, 89], "dense": [79, 111, 101], "inputs": 3, "outputs": 3},
    "search": {"seeds": 30, "trials": 50},
    "tracking": "planar paths tracked; the out-of-plane path not (the model found its direction, not the path)",
}


# --- the reachable surface and the reference paths ---------------------------------------------


@dataclass(frozen=True)
class Profile:
    """The reachable surface as the tip's height z over its distance r from the axis (m, arm frame)."""

    r: np.ndarray
    z: np.ndarray
    spread: float  # the largest difference in z between the two directions at the same r (m)

    def height(self, r) -> np.ndarray:
        r = np.asarray(r, dtype=float)
        if np.any(r > self.r[-1] + 1e-12) or np.any(r < 0):
            raise UsageError(f"reference: a radius of {float(np.max(r)):.4g} m is beyond the reachable "
                             f"{self.r[-1]:.4g} m")
        return np.interp(r, self.r, self.z)


def reachable_profile(spec: ArmSpec, low: float, top: float, levels: int = 25, hold: float = 1.5) -> Profile:
    """The settled tip at `levels` drives from 0 to the ratings' reach, towards muscle 0 and between
    muscles 0 and 1 (the least pressurized muscle at `low`), as z(r) (module docstring)."""
    directions = muscle_directions(spec)
    sim = ArmSim(spec)
    dt = spec.simulation.timestep
    per = int(round(hold / dt))
    curves = []
    for direction in (directions[0], directions[0] + directions[1]):  # |e0 + e1| = 1: between the two
        drives = np.linspace(0.0, 1.0, levels)[:, None] * (top - low) * direction / np.linalg.norm(direction)
        commands = pressures_from_drive(drives, directions, low, top)
        sim.reset()
        table = CommandTable(np.repeat(commands, per, axis=0), range(sim.model.nu), sim.model.nu, dt)
        tips = []
        rollout(sim, table, steps=levels * per - 1, sample_at=per * np.arange(1, levels) - 1,
                on_sample=lambda j: tips.append(world_to_arm(spec, sim.tip_pose()[0])))
        tips.append(world_to_arm(spec, sim.tip_pose()[0]))
        tips = np.array(tips)
        curves.append((np.hypot(tips[:, 0], tips[:, 1]), tips[:, 2]))
    r_top = min(c[0][-1] for c in curves)
    grid = np.linspace(0.0, r_top, 200)
    heights = np.array([np.interp(grid, r, z) for r, z in curves])
    return Profile(grid, heights.mean(0), float(np.max(np.abs(heights[0] - heights[1]))))


@dataclass(frozen=True)
class Reference:
    name: str
    description: str
    path: TipPath


def reference_paths(profile: Profile, interval: float, points: int = 80, start: float = 1.0) -> list[Reference]:
    """003's two kinds of path, each `points` points `interval` apart (003's long trajectories: 80).

    planar: a horizontal circle of radius 0.10 m (one turn); out of plane: one turn with the
    radius swinging 0.05-0.13 m twice per turn, so the height changes by 5 cm twice.
    """
    s = np.linspace(0.0, 2 * math.pi, points)
    out = []
    for name, r, text in (("planar", np.full(points, 0.10), "a horizontal circle, r = 0.10 m"),
                          ("out_of_plane", 0.09 + 0.04 * np.sin(2 * s),
                           "one turn, r = 0.09 + 0.04 sin(2 theta) m (height swinging twice)")):
        tip = np.stack([r * np.cos(s), r * np.sin(s), profile.height(r)], axis=-1)
        out.append(Reference(name, text, TipPath(tip, interval, start)))
    return out


# --- tracking ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrackingRun:
    reference: Reference
    mode: str  # "open-loop" | "feedback"
    tip: np.ndarray  # (points, 3) the simulated tip at each point's time (m, arm frame)
    commands: np.ndarray  # (points, 3) Pa
    log: Path | None

    @property
    def error(self) -> np.ndarray:
        return np.linalg.norm(self.tip - self.reference.path.points, axis=1)

    def summary(self) -> dict:
        e = self.error
        return {"rms_m": float(np.sqrt(np.mean(e ** 2))), "max_m": float(e.max()), "mean_m": float(e.mean()),
                "points": int(len(e)), "mode": self.mode, "log": None if self.log is None else str(self.log)}


def track(spec: ArmSpec, model, reference: Reference, feedback: str = "none", gain: float = FEEDBACK_GAIN,
          hardware: Hardware = Hardware(), seed=0, log: Path | None = None) -> TrackingRun:
    """The inverse model tracking one reference path from rest; the tip read at each point's time."""
    sim = ArmSim(spec, arm_model(spec))
    tracker = InverseTracker(spec, model, reference.path, feedback=feedback, gain=gain, hardware=hardware, seed=seed)
    dt = spec.simulation.timestep
    path = reference.path
    at = np.rint((path.start + path.interval * np.arange(len(path.points))) / dt).astype(int)
    tips, commands = np.empty((len(at), 3)), np.empty((len(at), 3))

    def take(j: int) -> None:
        tips[j] = world_to_arm(spec, sim.tip_pose()[0])
        commands[j] = sim.data.ctrl

    writer = None
    recorder = None
    if log is not None:
        writer = LogWriter(log, spec=spec, mjcf=arm_mjcf(spec), command="experiment kinematics", seed=0,
                           config={"reference": reference.name, "description": reference.description,
                                   "feedback": feedback, "gain": gain, "points": path.points.tolist(),
                                   "interval": path.interval, "start": path.start})
        tracker.log = ControlLog(writer)
        recorder = Recorder(sim, writer)
    try:
        rollout(sim, tracker, steps=int(at[-1]), recorder=recorder, sample_at=at, on_sample=take)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    run = TrackingRun(reference, "feedback" if feedback != "none" else "open-loop", tips, commands,
                      None if writer is None else writer.path)
    if writer is not None:
        writer.close(summary=run.summary())
    return run


def plot_tracking(runs: list[TrackingRun], path: Path, title: str) -> Path:
    """Per reference: the path and the tracked tips in 3D (arm frame, mm), and the tip error over time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r.reference.name for r in runs))
    fig = plt.figure(figsize=(6.2 * len(names), 9))
    styles = {"open-loop": ("tab:red", "open loop (003)"), "feedback": ("tab:blue", "feedback on the mocap tip")}
    for c, name in enumerate(names):
        mine = [r for r in runs if r.reference.name == name]
        ref = mine[0].reference.path.points * 1000
        ax = fig.add_subplot(2, len(names), c + 1, projection="3d")
        ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=1.5, label="reference")
        for r in mine:
            colour, label = styles[r.mode]
            tip = r.tip * 1000
            ax.plot(tip[:, 0], tip[:, 1], tip[:, 2], color=colour, lw=1.2,
                    label=f"{label}: RMS {1000 * r.summary()['rms_m']:.2f} mm")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_zlabel("z (mm, along the arm)")
        ax.invert_zaxis()  # the arm hangs down from its base
        ax.set_title(f"{name.replace('_', '-')}: {mine[0].reference.description}", fontsize=9)
        ax.legend(fontsize=8, loc="upper left")
        ax2 = fig.add_subplot(2, len(names), len(names) + c + 1)
        for r in mine:
            colour, label = styles[r.mode]
            t = r.reference.path.interval * np.arange(len(r.error))
            ax2.plot(t, r.error * 1000, color=colour, label=label)
        ax2.set_xlabel("time along the path (s)")
        ax2.set_ylabel("|tip - reference| (mm)")
        ax2.grid(alpha=0.3)
        ax2.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=110)
    plt.close(fig)
    return out


# --- the experiment ------------------------------------------------------------------------------


def default_folders(task_path, seed: int | None = None) -> tuple[Path, Path]:
    task = load_task(resolve_task_path(task_path))
    seed = task.seed if seed is None else seed
    key = identity_hash(identity(task, seed))[:8]
    return Path("datasets") / f"{task.name}-seed{seed}-{key}", Path("runs") / f"kinematics-{task.name}-{key}"


def run_kinematics(task_path="003-trajectories", *, dataset: str | Path | None = None, out: str | Path | None = None,
                   trials: int = 12, seed: int | None = None, training_seed: int = 0, workers: int | None = None,
                   search_options: TrainingOptions = SEARCH_OPTIONS, final_options: TrainingOptions = FINAL_OPTIONS,
                   maps=tuple(MAPS), gain: float = FEEDBACK_GAIN, progress: bool = True, echo=print) -> dict:
    """The experiment (module docstring); returns the JSON-able result."""
    if trials < 1:
        raise UsageError(f"--trials: must be >= 1, got {trials}")
    for name in maps:
        if name not in MAPS:
            raise UsageError(f"--maps: {name!r} is not one of {', '.join(MAPS)}")
    started, cpu = time.perf_counter(), time.process_time()
    task_file = resolve_task_path(task_path)
    task = load_task(task_file)
    if not hasattr(task, "protocol") or not hasattr(task.protocol, "interval"):
        raise UsageError(f"--task: {task_file} is not a trajectory task (kind = \"trajectories\")")
    seed = task.seed if seed is None else seed
    default_dataset, default_out = default_folders(task_file, seed)
    dataset = Path(dataset) if dataset is not None else default_dataset
    out = Path(out) if out is not None else default_out
    ensure_dataset(task, seed, dataset, workers, progress, echo)
    folder = open_trajectories(dataset)

    models, searches, trained = {}, {}, {}
    for name in maps:
        data = MapData.of(folder, MAPS[name])
        t0 = time.process_time()
        result = search_map(data, out / "search" / name, trials, seed=training_seed,
                            options=dataclasses.replace(search_options, seed=training_seed),
                            source=folder.source(), progress=progress, echo=echo)
        best = result.best
        echo(f"{name}: best of {len(result.trials)} trials {best.architecture.describe()} lr {best.learning_rate:.2e} "
             f"(validation loss {best.value:.3g})")
        final = dataclasses.replace(final_options, learning_rate=best.learning_rate, seed=training_seed)
        model, meta = train_map(dataset, name, best.architecture, out / "models" / name, final, progress, data=data)
        trained[name] = model
        tr = meta["training"]
        models[name] = {"architecture": best.architecture.describe(), "learning_rate": best.learning_rate,
                        "parameters": meta["architecture"]["parameters"], "test": meta["metrics"]["test"],
                        "epochs_run": tr["epochs_run"], "best_epoch": tr["best_epoch"],
                        "train_seconds": tr["train_seconds"], "cpu_seconds": tr["cpu_seconds"],
                        "search": result.describe(), "search_and_training_cpu_s": time.process_time() - t0,
                        "checkpoint": str(out / "models" / name), "paper": PAPER[name]}
        searches[name] = result

    spec = task.spec
    base = {"task": task.name, "dataset": str(dataset), "run": str(out), "arm": spec.name, "models": models,
            "targets": {"out_of_plane_rms_m": 0.005, "planar_rms_m": 0.003}, "paper": PAPER}
    if "inverse" not in maps:  # the models alone: tracking needs the inverse map
        return {**base, "tracking": None, "tracking_open_loop": None, "wall_s": time.perf_counter() - started,
                "cpu_s": time.process_time() - cpu, "machine": machine_note()}
    profile = reachable_profile(spec, task.protocol.min_pressure, task.protocol.top(spec))
    references = reference_paths(profile, folder.interval, start=task.protocol.settle_time)
    runs = []
    for reference in references:
        for feedback in ("none", "tip"):
            mode = "feedback" if feedback == "tip" else "open-loop"
            runs.append(track(spec, trained["inverse"], reference, feedback, gain,
                              log=out / "tracking" / f"{reference.name}-{mode}.mcap"))
            echo(f"tracking {reference.name} ({mode}): RMS {1000 * runs[-1].summary()['rms_m']:.2f} mm, "
                 f"max {1000 * runs[-1].summary()['max_m']:.2f} mm")
    plot = plot_tracking(runs, out / "tracking.png", f"{spec.name}: the inverse model tracking 003's two paths")
    tracking = {r.reference.name: r.summary() for r in runs if r.mode == "feedback"}
    open_loop = {r.reference.name: r.summary() for r in runs if r.mode == "open-loop"}
    return {**base, "tracking": tracking, "tracking_open_loop": open_loop,
            "tracking_controller": {"name": "lstm-inverse", "feedback": "tip", "gain": gain,
                                    "observation": "motion-capture tip marker: 120 Hz, 30 ms latency, 0.15 mm noise "
                                                   "(mjsoft.control.hardware)",
                                    "decision_interval_s": folder.interval},
            "references": {r.name: {"description": r.description, "points": len(r.path.points),
                                    "interval_s": r.path.interval} for r in references},
            "surface": {"r_max_m": float(profile.r[-1]), "direction_spread_m": profile.spread},
            "plot": str(plot), "wall_s": time.perf_counter() - started,
            "cpu_s": time.process_time() - cpu, "machine": machine_note()}


def summary_lines(result: dict) -> list[str]:
    """The tables of the result, beside 003's (its models and its tracking verdict)."""
    lines = [f"{'map':<20s} {'architecture (LSTM x units; dense)':<38s} {'lr':>8s} {'params':>7s} {'test error':<34s} "
             f"003's model"]
    for name, m in result["models"].items():
        a = m["architecture"]
        arch = f"{a['lstm_layers']} x {a['lstm_units']}; {a['dense']}"
        test = m["test"]
        if "distance_m" in test:
            err = f"tip RMS {1000 * test['distance_m']['rms']:.2f} mm, max {1000 * test['distance_m']['max_abs']:.1f}"
        elif "phi_rad" in test:
            err = f"phi RMS {test['phi_rad']['rms']:.4f} rad, bend {test['bend_rad']['rms']:.4f}"
        else:
            err = f"command RMS {test['pressure_pa']['rms'] / 1e5:.4f} bar"
        p = m["paper"]
        paper = f"{p['lstm_layers']} x {p['lstm_units'][0]}; {p['dense']}"
        lines.append(f"{name:<20s} {arch:<38s} {m['learning_rate']:8.1e} {m['parameters']:>7d} {err:<34s} {paper}")
    lines.append("")
    if result["tracking"] is None:
        return lines + ["no tracking: the inverse map was not among --maps"]
    lines.append(f"{'tracking':<14s} {'open loop RMS / max (mm)':>26s} {'feedback RMS / max (mm)':>26s} {'target':>8s}")
    for name, target in (("planar", 3.0), ("out_of_plane", 5.0)):
        o, f = result["tracking_open_loop"][name], result["tracking"][name]
        lines.append(f"{name:<14s} {1000 * o['rms_m']:>14.2f} / {1000 * o['max_m']:<9.2f} "
                     f"{1000 * f['rms_m']:>14.2f} / {1000 * f['max_m']:<9.2f} {'< ' + format(target, 'g'):>8s}")
    lines.append(f"003: {PAPER['tracking']}")
    return lines


__all__ = ["FINAL_OPTIONS", "PAPER", "Profile", "Reference", "SEARCH_OPTIONS", "TrackingRun", "default_folders",
           "evaluate", "plot_tracking", "reachable_profile", "reference_paths", "run_kinematics", "summary_lines",
           "track"]
