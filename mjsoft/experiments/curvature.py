"""001 Experiment 2 (IV-C, Table V): each loaded segment controlled to curvatures, load state known.

    result = run_curvature_experiment("runs/load", medium="air", out=Path("runs/exp2"))
    print(table_v(result))

For every load case (configuration, loaded segment: every segment but the tip, six on 001's
arms) a fresh randomized arm (the spread of tasks/experiment2.toml, seeds apart from every
training seed: mjsoft.experiments.seeds) in the medium; the segment's reachable range is what
it reaches alone at its rating on the side the datasets sweep (actuator 0, held from rest, the
settled mean); `curvatures` goals equally spaced over it (the midpoints of equal parts, so that
none needs exactly zero or the rating); each goal controls that segment only, the others
vented (001: "only the controlled segment pressurized"). On every goal each method runs from
rest for `run.duration` (mjsoft.experiments.compare.run_controlled, one MCAP log per run):

    curvature_feedback   curvature-pi on motion-capture curvature (the baseline)
    curve_fit            quasistatic-load, model=curve-fit, ground-truth load state
    surface_fit          quasistatic-load, model=surface-fit, ground-truth load state
    network              quasistatic-load, model=network, ground-truth load state

The error is |reached - goal curvature| of the controlled segment (the simulator's noiseless
curvature averaged over the last `run.measure` seconds); Table V pools every load case of a
width, as 001 does. Each load case's results are kept in OUT/cases/ as they finish, and a rerun
with the same settings and models reads them back instead of running them again.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Callable

import numpy as np

from mjsoft.build.generator import arm_mjcf, arm_model
from mjsoft.control.goals import Goal
from mjsoft.control.hardware import Hardware
from mjsoft.control.registry import Setup, make_controller
from mjsoft.datasets import load_task
from mjsoft.errors import UsageError
from mjsoft.experiments.compare import RunSettings, run_logged
from mjsoft.experiments.learned import load_models, model_checkpoints
from mjsoft.experiments.seeds import check_seed, experiment_seed, model_datasets
from mjsoft.experiments.states import settled_state
from mjsoft.files import write_json
from mjsoft.learning.checkpoint import MODEL_FILE
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.spec.arm import MEDIA, ArmSpec, MediumSpec
from mjsoft.spec.reference import load_arm, resolve_task_path
from mjsoft.spec.variation import randomize

EXPERIMENT = "experiment-curvature"
CONFIGURATIONS = ("80-65-50", "80-65-35", "80-50-35")
METHODS = ("curvature_feedback", "curve_fit", "surface_fit", "network")
LABELS = {"curvature_feedback": "Curvature Control (baseline)", "curve_fit": "Individual Curve Fit Control",
          "surface_fit": "Single Surface Fit Control", "network": "Deep Network Control (proposed)"}
KIND = {"curve_fit": "curve-fit", "surface_fit": "surface-fit", "network": "network"}
DEFAULT_SEED = 13

# 001 Table V: |curvature error| (1/m), mean, std and max, per segment width.
PAPER = {
    "80 mm": {"curvature_feedback": {"mean": 0.015, "std": 0.011, "max": 0.047},
              "curve_fit": {"mean": 0.037, "std": 0.021, "max": 0.086},
              "surface_fit": {"mean": 0.071, "std": 0.041, "max": 0.175},
              "network": {"mean": 0.037, "std": 0.028, "max": 0.123}},
    "65 mm": {"curvature_feedback": {"mean": 0.022, "std": 0.016, "max": 0.062},
              "curve_fit": {"mean": 0.189, "std": 0.152, "max": 0.552},
              "surface_fit": {"mean": 0.204, "std": 0.177, "max": 0.551},
              "network": {"mean": 0.103, "std": 0.108, "max": 0.403}},
    "50 mm": {"curvature_feedback": {"mean": 0.026, "std": 0.017, "max": 0.079},
              "curve_fit": {"mean": 0.076, "std": 0.047, "max": 0.160},
              "surface_fit": {"mean": 0.082, "std": 0.052, "max": 0.194},
              "network": {"mean": 0.072, "std": 0.041, "max": 0.154}},
}


def method_controller(method: str, models_dir: Path) -> tuple[str, dict]:
    """(registered controller, options) of a method of Table V."""
    if method == "curvature_feedback":
        return "curvature-pi", {}
    return "quasistatic-load", {"model": KIND[method], "model.dir": str(models_dir), "model.calibration": "truth"}


def experiment_arm(configuration: str, medium: str, seed: int, experiment: str, *key) -> ArmSpec:
    """A fresh randomized arm of `configuration` in `medium`, with the datasets' spread between arms."""
    variation = load_task(resolve_task_path("experiment2")).variation
    nominal = load_arm(configuration).replace(medium=MediumSpec.named(medium))
    return randomize(nominal, experiment_seed(seed, experiment, configuration, *key, "arm"), variation)


def reachable_range(spec: ArmSpec, segment: int, settle: float = 12.0, measure: float = 2.0) -> float:
    """The curvature the segment reaches alone at its rating on actuator 0's side (settled from rest)."""
    from mjsoft.sim.arm_sim import ArmSim

    sim = ArmSim(spec)
    command = np.zeros(sim.n_actuators)
    command[sim.actuator_index(segment, 0)] = spec.segments[segment].actuator.pressure_rating
    return float(settled_state(spec, command, duration=settle, measure=measure).kappa[segment])


def case_goals(spec: ArmSpec, segment: int, reach: float, n: int) -> list[Goal]:
    """`n` curvatures equally spaced over [0, reach] (the midpoints of n equal parts), that segment only."""
    out = []
    for j, k in enumerate(reach * (np.arange(n) + 0.5) / n):
        kappa = [0.0] * spec.n_segments
        kappa[segment] = float(k)
        out.append(Goal(curvature=tuple(kappa), label=f"{j}", segments=(segment,)))
    return out


def load_cases() -> list[tuple[str, int]]:
    """(configuration, segment) of every loaded segment: every segment but the last, of each arm."""
    return [(c, i) for c in CONFIGURATIONS for i in range(load_arm(c).n_segments - 1)]


def file_hashes(folders) -> dict:
    """What results depend on in checkpoint folders: each model file's SHA-256, by folder name."""
    return {Path(f).name: hashlib.sha256((Path(f) / MODEL_FILE).read_bytes()).hexdigest() for f in folders}


def run_curvature_experiment(models_dir: str | Path, *, medium: str = "air", out: str | Path, curvatures: int = 25,
                             seed: int = DEFAULT_SEED, run: RunSettings = RunSettings(),
                             cases: list[tuple[str, int]] | None = None,
                             progress: Callable[[int, int, str], None] | None = None, echo=print) -> dict:
    """The experiment (module docstring); returns the JSON-able result (see `result_json`)."""
    if medium not in MEDIA:
        raise UsageError(f"--medium: must be one of {', '.join(sorted(MEDIA))}, got {medium!r}")
    if curvatures < 1:
        raise UsageError(f"--curvatures: must be >= 1, got {curvatures}")
    models_dir, out = Path(models_dir), Path(out)
    checkpoints = {kind: model_checkpoints(models_dir, kind, "--models") for kind in KIND.values()}
    every = [m for kind in KIND.values() for m in load_models(models_dir, kind, "--models")]
    check_seed(seed, model_datasets(every))
    cases = cases if cases is not None else load_cases()
    settings = {"experiment": EXPERIMENT, "medium": medium, "curvatures": curvatures, "seed": seed,
                "run": dataclasses.asdict(run), "hardware": Hardware().describe()}
    total, done = len(cases) * curvatures * len(METHODS), 0
    results = []
    for configuration, segment in cases:
        name = f"{configuration}-s{segment}"
        case_file = out / "cases" / f"{name}.json"
        width = round(load_arm(configuration).segments[segment].width, 6)
        # A case depends on the models of its segment's width only.
        identity = {**settings, "models": file_hashes([c[width] for c in checkpoints.values() if width in c])}
        saved = read_saved(case_file)
        if saved is not None and saved.get("identity") == identity:
            results.append(saved)
            done += curvatures * len(METHODS)
            if progress is not None:
                progress(done, total, f"{name} (read back)")
            continue
        spec = experiment_arm(configuration, medium, seed, EXPERIMENT, segment)
        reach = reachable_range(spec, segment, settle=max(run.duration, 2 * run.measure), measure=run.measure)
        goals = case_goals(spec, segment, reach, curvatures)
        model, mjcf = arm_model(spec), arm_mjcf(spec)
        cache: dict = {}
        errors = {m: [] for m in METHODS}
        statuses = {m: 0 for m in METHODS}
        for j, goal in enumerate(goals):
            run_seed = experiment_seed(seed, EXPERIMENT, configuration, segment, "run", j)
            for method in METHODS:
                controller_name, options = method_controller(method, models_dir)
                controller = make_controller(controller_name, spec, goal, Setup(Hardware(), run_seed, options, cache))
                path = out / "runs" / name / f"goal{j:02d}-{method}.mcap"
                r = run_logged(spec, controller, run, path, command="experiment curvature", seed=seed, model=model,
                               mjcf=mjcf, goal_index=j, name=method,
                               config={"experiment": EXPERIMENT, "configuration": configuration, "segment": segment,
                                       "goal_index": j, "goal": goal.describe(), "method": method,
                                       "controller": controller_name, "options": options, "medium": medium})
                errors[method].append(float(r.kappa[segment] - r.kappa_goal[segment]))
                statuses[method] += bool(r.status)
                done += 1
                if progress is not None:
                    progress(done, total, f"{name} goal {j} {method}")
        seg = spec.segments[segment]
        entry = {"identity": identity, "configuration": configuration, "segment": segment,
                 "width": seg.width, "reach": reach, "goals": [g.curvature[segment] for g in goals],
                 "errors": errors, "runs_with_status": statuses,
                 "quasistatic_reach": float(QuasistaticModel.from_segment(seg).max_curvature)}
        write_json(case_file, entry)
        results.append(entry)
        echo(f"{name}: reach {reach:.3f} 1/m; mean |error| " + ", ".join(
            f"{m} {np.mean(np.abs(errors[m])):.4f}" for m in METHODS))
    return result_json(results, medium, seed, curvatures, run, models_dir, out)


def read_saved(path: Path) -> dict | None:
    """A results file written earlier (atomically, so whole or absent), or None."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _stats(values) -> dict:
    v = np.abs(np.asarray(values, dtype=float))
    return {"mean": float(v.mean()), "std": float(v.std()), "max": float(v.max())}


def result_json(cases: list[dict], medium, seed, curvatures, run, models_dir, out) -> dict:
    widths = {}
    for w in sorted({c["width"] for c in cases}, reverse=True):
        mine = [c for c in cases if c["width"] == w]
        row = {m: _stats(np.concatenate([c["errors"][m] for c in mine])) for m in METHODS}
        net = np.abs(np.concatenate([c["errors"]["network"] for c in mine]))
        fit = np.abs(np.concatenate([c["errors"]["curve_fit"] for c in mine]))
        row["network_minus_curve_fit"] = {"mean": float((net - fit).mean()), "std": float((net - fit).std()),
                                          "network_worse_on": int((net > fit).sum()), "goals": int(net.size)}
        row["load_cases"] = [f"{c['configuration']} segment {c['segment']}" for c in mine]
        widths[f"{w * 1000:g} mm"] = row
    return {"experiment": "curvature", "medium": medium, "seed": seed, "curvatures_per_case": curvatures,
            "run": dataclasses.asdict(run), "models": str(models_dir), "out": str(out), "widths": widths,
            "cases": [{k: v for k, v in c.items() if k != "identity"} for c in cases], "paper": PAPER,
            "units": "1/m"}


def table_v(result: dict) -> str:
    """Table V of this run beside 001's, as text."""
    widths = list(result["widths"])
    head = f"{'':42}" + "".join(f"{w + ' mean +- std':>22}{'max':>7}" for w in widths)
    lines = [f"Experiment 2 ({result['medium']}): |curvature error| (1/m) of the controlled segment, "
             f"{result['curvatures_per_case']} curvatures per load case", head]
    for method in METHODS:
        for who in ("mjsoft", "001"):
            cells = ""
            for w in widths:
                s = (result["widths"][w] if who == "mjsoft" else result["paper"].get(w, {})).get(method)
                cells += f"{'-':>22}{'-':>7}" if s is None else \
                    f"{s['mean']:>13.3f} +- {s['std']:.3f}{s['max']:>7.3f}"
            lines.append(f"{LABELS[method] + ', ' + who:42}{cells}")
    return "\n".join(lines)


__all__ = ["CONFIGURATIONS", "METHODS", "PAPER", "case_goals", "experiment_arm", "load_cases", "reachable_range",
           "result_json", "run_curvature_experiment", "table_v"]
