"""Experiment: curvature feedback on the arm's own strain gauges against motion capture (issue 18).

    result = run_sensors(SensorsSettings(), out=Path("runs/sensors"))
    print(sensors_table(result)); plot_sensors(result, "runs/sensors/sensors.png")

Two parts, every run through `mjsoft.experiments.compare.run_controlled` (one controller, one
arm, one goal, one MCAP log):

1. **Table VI with gauges** (001 IV-D's setting): on each reference arm and medium, 25 random
   reachable states (`mjsoft.experiments.states.reachable_states`), each reached from rest by
   curvature feedback on motion capture (`curvature-pi`) and on the reference strain gauges
   (`gauges-pi`, LIQUID_METAL), paired: the same seed for both, so the pressure sensors' offsets
   are the same. Reported: the end-effector error of each (|reached tip - the PCC tip at the
   goal and rest lengths|, as Table VI), their difference, the distance between the two reached
   tips, and the gauges' estimate against the true curvature at the reached state.
2. **Sensor quality** on one arm and medium: the same with the gauges' noise, hysteresis, drift
   and lag each swept over `levels` (the others at the reference), on the first `sweep_states`
   states; the gauges are calibrated anew at each level (a sensor is calibrated as it is).

Before the runs, each gauge set is calibrated by one sweep (mjsoft.control.curvature_sensing) and
checked on a second sweep of the same sensors with fresh noise: the estimator's error against
the simulator's true curvature over the reachable range (both sides, every segment), also for
an ideal sensor (no noise, hysteresis, drift or lag: the estimator's own error). Every sweep is
logged too.

Layout of OUT: calibration/ARM-MEDIUM-VARIANT.mcap (the calibration sweep), ...-check.mcap (the
check sweep), ...json (the calibration and its errors); runs/ARM-MEDIUM-VARIANT/stateNN-CTRL.mcap
and .json (each run's result); results.json; sensors.png. A run or calibration whose .json exists
is read back, not run again: an interrupted experiment resumes.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from mjsoft.build.generator import arm_mjcf
from mjsoft.control.curvature_sensing import (
    CalibrationProtocol,
    GaugeCalibration,
    calibrate,
    calibration_sweep,
)
from mjsoft.control.gauge_feedback import GaugeCurvatureFeedback
from mjsoft.control.registry import GAUGE_CALIBRATION_KEY, Setup, make_controller
from mjsoft.datasets.backends import LocalBackend, bind
from mjsoft.experiments.compare import RunSettings, run_controlled
from mjsoft.experiments.states import REACHABLE_FRACTION, reachable_states
from mjsoft.files import save_figure, write_json
from mjsoft.logs import LogReader, LogWriter
from mjsoft.sim.strain_gauges import CARBON_ELASTOMER, LIQUID_METAL, StrainGaugeSpec
from mjsoft.spec.arm import ArmSpec, MediumSpec, SpecError
from mjsoft.spec.reference import load_arm

ARMS = ("80-65-50", "80-65-35", "80-50-35")
MEDIA = ("air", "water")
BASELINE, GAUGES = "curvature-pi", "gauges-pi"
# Target (issue 18): sensor feedback within this of the motion-capture baseline's mean tip error.
TARGET = 0.005
# The sensor-quality sweep: each parameter over these values, the others at the reference.
LEVELS = {
    "noise": (0.0, 3e-4, 1e-3, 3e-3, 1e-2),
    "hysteresis": (0.0, 2e-3, 5e-3, 1e-2, 2e-2),
    "drift": (0.0, 1e-3, 3e-3, 1e-2),
    "lag": (0.0, 0.1, 0.3, 1.0),
}
UNITS = {"noise": "strain", "hysteresis": "strain", "drift": "strain", "lag": "s"}
IDEAL = LIQUID_METAL.replace(noise=0.0, hysteresis=0.0, drift=0.0, lag=0.0)
# Seeds: the check sweep's noise is spawned from the units seed under this key (the calibration's
# under mjsoft.control.registry.GAUGE_CALIBRATION_KEY; the runs' from the experiment seed).
CHECK_KEY = GAUGE_CALIBRATION_KEY + 1


@dataclass(frozen=True)
class SensorsSettings:
    arms: tuple[str, ...] = ARMS
    media: tuple[str, ...] = MEDIA
    states: int = 25
    seed: int = 18
    fraction: float = REACHABLE_FRACTION
    gauge: StrainGaugeSpec = LIQUID_METAL
    units_seed: int = 0
    sweep_arm: str = "80-65-50"
    sweep_medium: str = "air"
    sweep_states: int = 10
    levels: dict = field(default_factory=lambda: dict(LEVELS))
    run: RunSettings = RunSettings()
    protocol: CalibrationProtocol = CalibrationProtocol()

    def __post_init__(self):
        for arm in self.arms + (self.sweep_arm,):
            load_arm(arm)  # a one-line error for an unknown arm
        for medium in self.media + (self.sweep_medium,):
            MediumSpec.named(medium)
        for name in ("states", "sweep_states"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise SpecError(f"{name}: a whole number >= 0, got {value!r}")
        if self.sweep_states > self.states and self.states:
            raise SpecError(f"sweep_states: {self.sweep_states} is more than the {self.states} states")
        for name in self.levels:
            if name not in LEVELS:
                raise SpecError(f"levels.{name}: not a swept parameter (known: {', '.join(LEVELS)})")

    def describe(self) -> dict:
        return {"arms": list(self.arms), "media": list(self.media), "states": self.states, "seed": self.seed,
                "fraction": self.fraction, "gauge": self.gauge.describe(), "units_seed": self.units_seed,
                "sweep": {"arm": self.sweep_arm, "medium": self.sweep_medium, "states": self.sweep_states,
                          "levels": {k: list(v) for k, v in self.levels.items()}},
                "run": dataclasses.asdict(self.run), "protocol": dataclasses.asdict(self.protocol)}


# --- jobs ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CalibrationJob:
    arm: str
    medium: str
    variant: str
    gauge: StrainGaugeSpec
    units_seed: int
    protocol: CalibrationProtocol

    @property
    def id(self) -> str:
        return f"{self.arm}-{self.medium}-{self.variant}"


@dataclass(frozen=True)
class RunJob:
    arm: str
    medium: str
    variant: str
    state: int
    goal: object  # mjsoft.control.goals.Goal
    seed: int
    controller: str
    calibration: GaugeCalibration | None
    run: RunSettings

    @property
    def id(self) -> str:
        return f"{self.arm}-{self.medium}-{self.variant}/state{self.state:02d}-{self.controller}"


def arm_in(arm: str, medium: str) -> ArmSpec:
    return load_arm(arm).replace(medium=MediumSpec.named(medium))


def variants(settings: SensorsSettings) -> dict[str, StrainGaugeSpec]:
    """The gauge sets the sweep calibrates: "reference", then "PARAM=VALUE" for every level that
    differs from the reference."""
    out = {"reference": settings.gauge}
    for name, values in settings.levels.items():
        for value in values:
            if value != getattr(settings.gauge, name):
                out[f"{name}={value:g}"] = settings.gauge.replace(**{name: float(value)})
    return out


def variant_of(settings: SensorsSettings, name: str, value: float) -> str:
    return "reference" if value == getattr(settings.gauge, name) else f"{name}={value:g}"


def calibration_jobs(settings: SensorsSettings) -> list[CalibrationJob]:
    jobs = []
    for arm in settings.arms:
        for medium in settings.media:
            for variant, gauge in (("reference", settings.gauge), ("ideal", IDEAL)):
                jobs.append(CalibrationJob(arm, medium, variant, gauge, settings.units_seed, settings.protocol))
    if settings.sweep_states:
        have = {j.id for j in jobs}
        for variant, gauge in variants(settings).items():
            job = CalibrationJob(settings.sweep_arm, settings.sweep_medium, variant, gauge, settings.units_seed,
                                 settings.protocol)
            if job.id not in have:
                jobs.append(job)
    return jobs


def run_calibration_job(job: CalibrationJob, root: str) -> dict:
    """Calibrate, then check on a second sweep; both logged. Returns (and writes) the calibration record."""
    out = Path(root) / "calibration"
    record_path = out / f"{job.id}.json"
    if record_path.exists():
        return json.loads(record_path.read_text())
    start, cpu = time.perf_counter(), time.process_time()
    spec = arm_in(job.arm, job.medium)
    mjcf = arm_mjcf(spec)
    config = {"experiment": "sensors", "calibration": job.id, "gauge": job.gauge.describe(),
              "units_seed": job.units_seed, "protocol": dataclasses.asdict(job.protocol)}
    seed = np.random.SeedSequence(job.units_seed, spawn_key=(GAUGE_CALIBRATION_KEY,))
    writer = LogWriter(out / f"{job.id}.mcap", spec=spec, mjcf=mjcf, command="experiment sensors", config=config,
                       seed=job.units_seed)
    try:
        cal = calibrate(spec, job.gauge, job.units_seed, seed, job.protocol, writer=writer)
    except BaseException:
        writer.abandon()
        raise
    writer.close(summary={"fit_rms": cal.fit_rms.tolist()})
    check_seed = np.random.SeedSequence(job.units_seed, spawn_key=(CHECK_KEY,))
    writer = LogWriter(out / f"{job.id}-check.mcap", spec=spec, mjcf=mjcf, command="experiment sensors",
                       config={**config, "check": True}, seed=job.units_seed)
    try:
        sweep = calibration_sweep(spec, job.gauge, cal.units(len(cal.estimator.strain_poly)), check_seed,
                                  job.protocol, writer=writer)
    except BaseException:
        writer.abandon()
        raise
    error = cal.estimator.curvature(sweep.readings) - sweep.kappa_true
    stats = estimator_error(error, sweep.kappa_true, reach=np.abs(sweep.kappa_true).max(axis=0))
    writer.close(summary={"rms": stats["rms"]})
    record = {"id": job.id, "arm": job.arm, "medium": job.medium, "variant": job.variant,
              "calibration": cal.describe(), "check": stats,
              "mocap_rms": np.sqrt(np.mean((sweep.kappa - sweep.kappa_true) ** 2, axis=0)).tolist(),
              "wall_s": time.perf_counter() - start, "cpu_s": time.process_time() - cpu}
    write_json(record_path, record)
    return record


def estimator_error(error: np.ndarray, kappa: np.ndarray, reach: np.ndarray, bins: int = 8) -> dict:
    """RMS and max |kappa_hat - kappa| per segment, and the RMS in `bins` bins of kappa across +-reach."""
    edges = np.linspace(-1.0, 1.0, bins + 1)
    binned = []
    for i in range(error.shape[1]):
        x = kappa[:, i] / reach[i]
        row = []
        for a, b in zip(edges[:-1], edges[1:]):
            m = (x >= a) & (x < b) if b < 1 else (x >= a) & (x <= b)
            row.append(float(np.sqrt(np.mean(error[m, i] ** 2))) if m.any() else None)
        binned.append(row)
    return {"rms": np.sqrt(np.mean(error ** 2, axis=0)).tolist(), "max": np.abs(error).max(axis=0).tolist(),
            "reach": np.asarray(reach).tolist(), "bin_edges": edges.tolist(), "binned_rms": binned}


def run_job(job: RunJob, root: str) -> dict:
    """One controlled run, logged; its result (RunResult.to_json, the gauges' estimate at the end) as JSON."""
    folder = Path(root) / "runs" / f"{job.arm}-{job.medium}-{job.variant}"
    name = f"state{job.state:02d}-{job.controller}"
    record_path = folder / f"{name}.json"
    if record_path.exists():
        return json.loads(record_path.read_text())
    start, cpu = time.perf_counter(), time.process_time()
    spec = arm_in(job.arm, job.medium)
    if job.controller == GAUGES:
        controller = GaugeCurvatureFeedback(spec, job.goal, calibration=job.calibration, seed=job.seed)
    else:
        controller = make_controller(job.controller, spec, job.goal, Setup(seed=job.seed))
    log = folder / f"{name}.mcap"
    writer = LogWriter(log, spec=spec, mjcf=arm_mjcf(spec), command="experiment sensors", seed=job.seed,
                       config={"experiment": "sensors", "run": job.id, "goal": job.goal.describe(),
                               "controller": job.controller, "settings": dataclasses.asdict(job.run)})
    try:
        result = run_controlled(spec, controller, job.run, writer=writer, goal_index=job.state, name=job.controller)
    except BaseException:
        writer.abandon()
        raise
    writer.close(summary={"tip_error": result.tip_error, "status": list(result.status)})
    record = {**result.to_json(), "id": job.id, "arm": job.arm, "medium": job.medium, "variant": job.variant,
              "state": job.state, "seed": job.seed, "wall_s": time.perf_counter() - start,
              "cpu_s": time.process_time() - cpu}
    if job.controller == GAUGES:
        estimate = final_estimate(log, job.run)
        record["estimate"] = estimate.tolist()
        record["estimate_error"] = (estimate - result.kappa).tolist()
    write_json(record_path, record)
    return record


def final_estimate(log: Path, run: RunSettings) -> np.ndarray:
    """The mean of the gauges' curvature estimate (/control/curvature) over the run's final `measure` s."""
    start = run.duration - run.measure - 1e-9
    rows = [list(m.curvature) for _, t, m in LogReader(log).messages(["/control/curvature"]) if t >= start]
    return np.mean(np.array(rows), axis=0)


def run_jobs(settings: SensorsSettings, calibrations: dict[str, GaugeCalibration]) -> list[RunJob]:
    jobs = []

    def add(arm, medium, variant, states):
        goals = reachable_states(arm_in(arm, medium), settings.states, settings.seed, settings.fraction)
        for g in states:
            seed = int(np.random.SeedSequence(settings.seed, spawn_key=(g,)).generate_state(1)[0])
            for controller in (BASELINE, GAUGES):
                if controller == BASELINE and variant != "reference":
                    continue  # the baseline does not depend on the gauges
                cal = calibrations[f"{arm}-{medium}-{variant}"] if controller == GAUGES else None
                jobs.append(RunJob(arm, medium, variant, g, goals[g], seed, controller, cal, settings.run))

    for arm in settings.arms:
        for medium in settings.media:
            add(arm, medium, "reference", range(settings.states))
    in_table = settings.sweep_arm in settings.arms and settings.sweep_medium in settings.media
    for variant in variants(settings):
        if variant == "reference" and in_table:
            continue
        add(settings.sweep_arm, settings.sweep_medium, variant, range(settings.sweep_states))
    return jobs


def run_sensors(settings: SensorsSettings, out: Path, *, workers: int | None = None,
                progress: Callable[[int, int, str], None] | None = None) -> dict:
    """The whole experiment (module notes); returns the JSON-able result."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    backend = LocalBackend(workers)
    cal_jobs = calibration_jobs(settings)
    records = {}
    done = 0
    total = len(cal_jobs)
    for record in backend.run(bind(run_calibration_job, root=str(out)), cal_jobs):
        records[record["id"]] = record
        done += 1
        if progress is not None:
            progress(done, total, f"calibrated {record['id']}")
    calibrations = {k: GaugeCalibration.from_json(r["calibration"]) for k, r in records.items()}
    jobs = run_jobs(settings, calibrations)
    runs = []
    done, total = 0, len(jobs)
    for record in backend.run(bind(run_job, root=str(out)), jobs):
        runs.append(record)
        done += 1
        if progress is not None:
            progress(done, total, record["id"])
    runs.sort(key=lambda r: r["id"])
    return result_json(settings, out, records, runs, time.perf_counter() - start)


# --- reporting -------------------------------------------------------------------------------------


def _stats(values) -> dict:
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if not len(v):
        return {"mean": None, "std": None, "max": None, "n": 0}
    return {"mean": float(v.mean()), "std": float(v.std()), "max": float(np.abs(v).max()), "n": int(len(v))}


def compare_runs(runs: list[dict], arm: str, medium: str, variant: str, states: int | None = None) -> dict:
    """The gauges' runs of one set against the baseline's on the same states (paired)."""
    def pick(controller, which):
        return {r["state"]: r for r in runs if r["arm"] == arm and r["medium"] == medium
                and r["variant"] == which and r["controller"] == controller
                and (states is None or r["state"] < states)}

    base, gauges = pick(BASELINE, "reference"), pick(GAUGES, variant)
    common = sorted(set(base) & set(gauges))
    b = [base[s] for s in common]
    g = [gauges[s] for s in common]
    tip_b = np.array([r["tip_error"] for r in b])
    tip_g = np.array([r["tip_error"] for r in g])
    distance = [float(np.linalg.norm(np.subtract(x["tip"], y["tip"]))) for x, y in zip(b, g)]
    return {"arm": arm, "medium": medium, "variant": variant, "states": len(common),
            "baseline_tip": _stats(tip_b), "gauges_tip": _stats(tip_g),
            "difference": None if not common else float(tip_g.mean() - tip_b.mean()),
            "within_target": None if not common else bool(tip_g.mean() - tip_b.mean() <= TARGET),
            "tip_distance": _stats(distance),
            "baseline_curvature_error": _stats([np.abs(r["curvature_error"]) for r in b]),
            "gauges_curvature_error": _stats([np.abs(r["curvature_error"]) for r in g]),
            "estimate_error": _stats([np.abs(r["estimate_error"]) for r in g]),
            "runs_with_status": {"baseline": sum(1 for r in b if r["status"]),
                                 "gauges": sum(1 for r in g if r["status"])},
            "cpu_s_per_run": {"baseline": _stats([r["cpu_s"] for r in b])["mean"],
                              "gauges": _stats([r["cpu_s"] for r in g])["mean"]}}


def threshold(levels: list[float], differences: list[float | None]) -> float | None:
    """The largest level up to which the difference stays within TARGET (linear between levels);
    None if even the first level exceeds it, the last level if none does."""
    best = None
    for k, (x, d) in enumerate(zip(levels, differences)):
        if d is None:
            continue
        if d > TARGET:
            if k == 0 or differences[k - 1] is None:
                return best
            x0, d0 = levels[k - 1], differences[k - 1]
            return float(x0 + (TARGET - d0) / (d - d0) * (x - x0))
        best = x
    return best


def result_json(settings: SensorsSettings, out: Path, calibrations: dict, runs: list[dict], wall: float) -> dict:
    table = [compare_runs(runs, arm, medium, "reference") for arm in settings.arms for medium in settings.media]
    sweep = {}
    if settings.sweep_states:
        for name, values in settings.levels.items():
            rows = [compare_runs(runs, settings.sweep_arm, settings.sweep_medium,
                                 variant_of(settings, name, v), settings.sweep_states) for v in values]
            sweep[name] = {"levels": list(values), "unit": UNITS[name], "rows": rows,
                           "reference": getattr(settings.gauge, name),
                           "carbon_elastomer": getattr(CARBON_ELASTOMER, name),
                           "threshold": threshold(list(values), [r["difference"] for r in rows])}
    estimator = [{"arm": c["arm"], "medium": c["medium"], "variant": c["variant"], **c["check"],
                  "fit_rms": c["calibration"]["fit_rms"], "mocap_rms": c["mocap_rms"]}
                 for c in calibrations.values() if c["variant"] in ("reference", "ideal")]
    load = os.getloadavg()
    return {"experiment": "sensors", "settings": settings.describe(), "out": str(out), "table": table,
            "sweep": sweep, "estimator": estimator, "target_m": TARGET,
            "met": all(row["within_target"] for row in table if row["within_target"] is not None),
            "cpu_s": {"runs": float(sum(r["cpu_s"] for r in runs)),
                      "calibrations": float(sum(c["cpu_s"] for c in calibrations.values()))},
            "wall_s": wall, "machine": {"cpus": os.cpu_count(), "load_average_1_5_15": [round(v, 2) for v in load]},
            "units": {"tip": "m", "curvature": "1/m", "levels": UNITS}}


def _mm(v):
    return "-" if v is None else f"{1000 * v:.1f}"


def _num(v, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def _pm(s: dict, scale: float = 1000.0, digits: int = 1) -> str:
    if s["mean"] is None:
        return "-"
    return f"{scale * s['mean']:.{digits}f} +- {scale * s['std']:.{digits}f} ({scale * s['max']:.{digits}f})"


def sensors_table(result: dict) -> str:
    """The table (tip errors in mm) and the sweep's thresholds, as text."""
    head = (f"{'arm':<9} {'medium':<6} {'n':>3} {'mocap tip mm':>20} {'gauges tip mm':>20} {'diff mm':>8} "
            f"{'|tip-tip| mm':>12} {'dk gauges 1/m':>14} {'est. err 1/m':>13} {'met':>4}")
    lines = ["Table VI with strain gauges (mean +- std (max); diff: gauges - mocap mean tip error, "
             f"target <= {1000 * TARGET:g} mm)", head, "-" * len(head)]
    for row in result["table"]:
        k, e = row["gauges_curvature_error"], row["estimate_error"]
        lines.append(f"{row['arm']:<9} {row['medium']:<6} {row['states']:>3} {_pm(row['baseline_tip']):>20} "
                     f"{_pm(row['gauges_tip']):>20} {_mm(row['difference']):>8} "
                     f"{_mm(row['tip_distance']['mean']):>12} {_num(k['mean']):>14} {_num(e['mean']):>13} "
                     f"{'yes' if row['within_target'] else 'no':>4}")
    for name, s in result["sweep"].items():
        cells = ", ".join(f"{v:g}: {_mm(r['difference'])}" for v, r in zip(s["levels"], s["rows"]))
        t = "-" if s["threshold"] is None else f"{s['threshold']:.3g}"
        lines.append(f"{name} ({s['unit']}; reference {s['reference']:g}): diff mm by level {cells}; "
                     f"within {1000 * TARGET:g} mm up to {t}")
    return "\n".join(lines)


def plot_sensors(result: dict, path: str | Path) -> Path | None:
    """One panel per swept parameter, against its level: what the gauges add to the motion-capture
    baseline's mean end-effector error (paired states) and how far apart the two reached tips
    are, with the 5 mm target and the reference and carbon-elastomer values marked. (The tip
    error itself spreads over the states far more than the gauges change it.)"""
    if not result["sweep"]:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(result["sweep"])
    cols = 2
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(11, 4.2 * rows), squeeze=False)

    def mm(values):
        return np.array([np.nan if v is None else 1000 * v for v in values])

    for ax, name in zip(axes.ravel(), names):
        s = result["sweep"][name]
        levels = np.array(s["levels"], dtype=float)
        ax.plot(levels, mm([r["difference"] for r in s["rows"]]), marker="o",
                label="gauges - motion capture, mean tip error")
        ax.plot(levels, mm([r["tip_distance"]["mean"] for r in s["rows"]]), marker="s",
                label="reached tips apart (mean)")
        ax.axhline(1000 * TARGET, color="k", lw=1, ls="--", label=f"target {1000 * TARGET:g} mm")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.axvline(s["reference"], color="tab:green", ls=":", label="reference (liquid metal)")
        ax.axvline(s["carbon_elastomer"], color="tab:red", ls=":", label="carbon elastomer")
        nonzero = levels[levels > 0]
        if len(nonzero):
            ax.set_xscale("symlog", linthresh=float(nonzero.min()))
        ax.set_xlim(left=0.0)
        ax.set_xlabel(f"{name} ({s['unit']})")
        ax.set_ylabel("mm")
        ax.set_title(f"{name}: the others at the reference")
        ax.legend(fontsize=7)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    settings = result["settings"]["sweep"]
    fig.suptitle(f"sensor quality: {settings['arm']} in {settings['medium']}, {settings['states']} states, "
                 f"paired with motion-capture feedback")
    fig.tight_layout()
    out = save_figure(fig, path, dpi=110)
    plt.close(fig)
    return out


__all__ = ["BASELINE", "GAUGES", "LEVELS", "SensorsSettings", "TARGET", "calibration_jobs", "compare_runs",
           "estimator_error", "final_estimate", "plot_sensors", "run_jobs", "run_sensors", "sensors_table",
           "threshold", "variants"]
