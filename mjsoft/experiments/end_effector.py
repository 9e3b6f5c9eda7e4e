"""001 Experiment 3 (IV-D, Table VI, Fig. 3): whole arms controlled to random reachable states.

    result = run_end_effector_experiment("runs/load", "runs/classify/lstm", medium="air", out=Path("runs/exp3"))
    print(table_vi(result))

For every configuration: a fresh randomized arm (the spread of tasks/experiment2.toml, seeds
apart from every training seed); 001's single-shot calibration, one sweep of its base segment
classified by the LSTM (mjsoft.experiments.learned, logged), whose prediction s_hat is kept for
the whole experiment even when it is wrong; `states` random states the arm itself reaches
(mjsoft.experiments.states.settled_states: seeded pressures held until settled), each taken as
a curvature goal for every segment. On every goal each method runs from rest for `run.duration`
(one MCAP log per run):

    curvature_feedback   curvature-pi on motion-capture curvature (the baseline)
    quasistatic          P_qs(kappa_goal) alone (001's "quasistatic model only")
    quasistatic_load     P_qs + P_load(s_hat, kappa_goal) through the network (001's proposed)

The tip error is the distance from the reached tip (the simulator's, averaged over the last
`run.measure` seconds) to the PCC tip at the goal curvatures with the rest lengths (001's
expected location before link shortening, Fig. 3's square), and, beside it, to the PCC tip at
the goal curvatures with the reached arc lengths (what is left once the shortening is taken
out). Paired over the same states: quasistatic minus quasistatic plus load. One Fig. 3-like
PNG per configuration. Each configuration's results are kept in OUT/configurations/ as they
finish; a rerun with the same settings and models reads them back.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Callable

import numpy as np

from mjsoft.build.generator import arm_mjcf, arm_model
from mjsoft.control.goals import Goal
from mjsoft.control.hardware import Hardware
from mjsoft.control.registry import Setup, make_controller
from mjsoft.errors import UsageError
from mjsoft.experiments.compare import RunSettings, run_logged
from mjsoft.experiments.curvature import CONFIGURATIONS, experiment_arm, file_hashes, read_saved
from mjsoft.experiments.learned import load_models, model_checkpoints
from mjsoft.experiments.seeds import check_seed, experiment_seed, model_datasets
from mjsoft.experiments.states import settled_states
from mjsoft.files import save_figure, write_json
from mjsoft.learning.checkpoint import MODEL_FILE
from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.spec.arm import MEDIA, ArmSpec

EXPERIMENT = "experiment-end-effector"
METHODS = ("curvature_feedback", "quasistatic", "quasistatic_load")
LABELS = {"curvature_feedback": "Curvature Control (baseline)", "quasistatic": "Quasistatic Model Only Control",
          "quasistatic_load": "Quasistatic Plus Load Model Control"}
COLOURS = {"curvature_feedback": "tab:green", "quasistatic": "magenta", "quasistatic_load": "tab:red"}
DEFAULT_SEED = 13
# Random states: each segment's pressure within this fraction of its rating.
STATE_FRACTION = 0.9

# 001 Table VI: tip error (cm), mean, std and max, per configuration.
PAPER = {
    "80-65-50": {"curvature_feedback": {"mean_cm": 2.791, "std_cm": 0.380, "max_cm": 3.386},
                 "quasistatic": {"mean_cm": 9.215, "std_cm": 5.535, "max_cm": 17.267},
                 "quasistatic_load": {"mean_cm": 3.468, "std_cm": 0.512, "max_cm": 4.490}},
    "80-65-35": {"curvature_feedback": {"mean_cm": 3.342, "std_cm": 0.402, "max_cm": 4.099},
                 "quasistatic": {"mean_cm": 9.572, "std_cm": 5.484, "max_cm": 18.171},
                 "quasistatic_load": {"mean_cm": 3.9282, "std_cm": 0.602, "max_cm": 5.339}},
    "80-50-35": {"curvature_feedback": {"mean_cm": 3.672, "std_cm": 0.626, "max_cm": 5.103},
                 "quasistatic": {"mean_cm": 8.110, "std_cm": 4.457, "max_cm": 15.162},
                 "quasistatic_load": {"mean_cm": 4.125, "std_cm": 0.698, "max_cm": 5.479}},
}


def method_controller(method: str, models_dir: Path, classifier: Path, calibration_seed: int,
                      log_dir: Path | None) -> tuple[str, dict]:
    if method == "curvature_feedback":
        return "curvature-pi", {}
    if method == "quasistatic":
        return "quasistatic", {}
    options = {"model": "network", "model.dir": str(models_dir), "model.calibration": "lstm",
               "model.classifier": str(classifier), "model.seed": calibration_seed}
    if log_dir is not None:
        options["model.log"] = str(log_dir)
    return "quasistatic-load", options


def run_end_effector_experiment(models_dir: str | Path, classifier: str | Path, *, medium: str = "air",
                                out: str | Path, states: int = 25, seed: int = DEFAULT_SEED,
                                run: RunSettings = RunSettings(), configurations=CONFIGURATIONS,
                                progress: Callable[[int, int, str], None] | None = None, echo=print) -> dict:
    """The experiment (module docstring); returns the JSON-able result (see `result_json`)."""
    if medium not in MEDIA:
        raise UsageError(f"--medium: must be one of {', '.join(sorted(MEDIA))}, got {medium!r}")
    if states < 1:
        raise UsageError(f"--states: must be >= 1, got {states}")
    models_dir, classifier, out = Path(models_dir), Path(classifier), Path(out)
    if not (classifier / MODEL_FILE).exists():
        raise UsageError(f"--classifier: no {MODEL_FILE} in {classifier} (an LSTM checkpoint folder, as "
                         f"`mjsoft train classifier --arch lstm --out DIR` writes)")
    check_seed(seed, model_datasets(load_models(models_dir, "network", "--models")))
    identity = {"experiment": EXPERIMENT, "medium": medium, "states": states, "seed": seed,
                "run": dataclasses.asdict(run), "hardware": Hardware().describe(),
                "models": file_hashes(model_checkpoints(models_dir, "network", "--models").values()),
                "classifier": file_hashes([classifier])}
    total, done = len(configurations) * states * len(METHODS), 0
    results = {}
    for configuration in configurations:
        saved_file = out / "configurations" / f"{configuration}.json"
        saved = read_saved(saved_file)
        if saved is not None and saved.get("identity") == identity:
            results[configuration] = saved
            done += states * len(METHODS)
            if progress is not None:
                progress(done, total, f"{configuration} (read back)")
            continue
        spec = experiment_arm(configuration, medium, seed, EXPERIMENT)
        reached = settled_states(spec, states, experiment_seed(seed, EXPERIMENT, configuration, "states"),
                                   STATE_FRACTION, duration=max(run.duration, 2 * run.measure), measure=run.measure)
        model, mjcf = arm_model(spec), arm_mjcf(spec)
        cache: dict = {}
        rows = {m: {"tip_error": [], "tip_error_arc": [], "tip": [], "kappa": [], "status": 0} for m in METHODS}
        calibration = None
        cal_seed = int(experiment_seed(seed, EXPERIMENT, configuration, "calibration").generate_state(1)[0])
        for j, state in enumerate(reached):
            goal = Goal(curvature=tuple(float(k) for k in state.kappa), label=f"state {j}")
            run_seed = experiment_seed(seed, EXPERIMENT, configuration, "run", j)
            for method in METHODS:
                name, options = method_controller(method, models_dir, classifier, cal_seed, out / "calibration")
                controller = make_controller(name, spec, goal, Setup(Hardware(), run_seed, options, cache))
                if method == "quasistatic_load" and calibration is None:
                    calibration = controller.calibration.describe()
                    echo(f"{configuration}: calibration sweep classified as {calibration['detail']['predicted']}")
                path = out / "runs" / configuration / f"state{j:02d}-{method}.mcap"
                r = run_logged(spec, controller, run, path, command="experiment end-effector", seed=seed,
                               model=model, mjcf=mjcf, goal_index=j, name=method,
                               config={"experiment": EXPERIMENT, "configuration": configuration, "state_index": j,
                                       "state": state.to_json(), "goal": goal.describe(), "method": method,
                                       "controller": name, "options": options, "medium": medium})
                row = rows[method]
                row["tip_error"].append(r.tip_error)
                row["tip_error_arc"].append(r.tip_error_arc)
                row["tip"].append(r.tip.tolist())
                row["kappa"].append(r.kappa.tolist())
                row["status"] += bool(r.status)
                done += 1
                if progress is not None:
                    progress(done, total, f"{configuration} state {j} {method}")
        goals = np.array([s.kappa for s in reached])
        arm = PCCArm.from_spec(spec, bounded=False)
        entry = {"identity": identity, "configuration": configuration, "calibration": calibration,
                 "predicted_load_state": calibration["detail"]["predicted"],
                 "states": [s.to_json() for s in reached],
                 "expected_tip": [arm.tip_position(k).tolist() for k in goals],
                 "methods": rows}
        write_json(saved_file, entry)
        plot_fig3(entry, spec, out / f"fig3-{configuration}.png", medium)
        results[configuration] = entry
        echo(f"{configuration}: mean tip error " + ", ".join(
            f"{m} {100 * np.mean(rows[m]['tip_error']):.2f} cm" for m in METHODS))
    return result_json(results, medium, seed, states, run, models_dir, classifier, out)


def _stats_cm(values) -> dict:
    v = 100 * np.asarray(values, dtype=float)
    return {"mean_cm": float(v.mean()), "std_cm": float(v.std()), "max_cm": float(v.max())}


def result_json(results: dict, medium, seed, states, run, models_dir, classifier, out) -> dict:
    configurations = {}
    for name, entry in results.items():
        rows = entry["methods"]
        c = {"predicted_load_state": entry["predicted_load_state"], "calibration": entry["calibration"]}
        for m in METHODS:
            c[m] = {**_stats_cm(rows[m]["tip_error"]), "arc_length": _stats_cm(rows[m]["tip_error_arc"]),
                    "runs_with_status": rows[m]["status"]}
        qs, load = np.array(rows["quasistatic"]["tip_error"]), np.array(rows["quasistatic_load"]["tip_error"])
        base = np.array(rows["curvature_feedback"]["tip_error"])
        c["paired"] = {
            "quasistatic_minus_quasistatic_load": {"mean_cm": float(100 * (qs - load).mean()),
                                                   "std_cm": float(100 * (qs - load).std()),
                                                   "quasistatic_worse_on": int((qs > load).sum()), "states": len(qs)},
            "quasistatic_load_minus_curvature_feedback": {"mean_cm": float(100 * (load - base).mean()),
                                                          "std_cm": float(100 * (load - base).std())}}
        c["figure"] = str(Path(out) / f"fig3-{name}.png")
        configurations[name] = c
    return {"experiment": "end-effector", "medium": medium, "seed": seed, "states_per_configuration": states,
            "run": dataclasses.asdict(run), "models": str(models_dir), "classifier": str(classifier), "out": str(out),
            "configurations": configurations, "paper": PAPER, "units": "cm"}


def table_vi(result: dict) -> str:
    """Table VI of this run beside 001's, as text (tip error against the PCC tip at rest lengths)."""
    names = list(result["configurations"])
    head = f"{'':48}" + "".join(f"{n + ' mean +- std':>24}{'max':>8}" for n in names)
    lines = [f"Experiment 3 ({result['medium']}): tip error (cm) against the PCC tip at rest lengths, "
             f"{result['states_per_configuration']} states per configuration", head]
    for method in METHODS:
        for who in ("mjsoft", "001"):
            cells = ""
            for n in names:
                s = (result["configurations"][n] if who == "mjsoft" else result["paper"].get(n, {})).get(method)
                cells += f"{'-':>24}{'-':>8}" if s is None else f"{s['mean_cm']:>15.2f} +- {s['std_cm']:.2f}" \
                                                                 f"{s['max_cm']:>8.2f}"
            lines.append(f"{LABELS[method] + ', ' + who:48}{cells}")
    lines.append(f"{'(against the PCC tip at the reached arc lengths)':48}")
    for method in METHODS:
        cells = "".join(f"{result['configurations'][n][method]['arc_length']['mean_cm']:>15.2f} +- "
                        f"{result['configurations'][n][method]['arc_length']['std_cm']:.2f}"
                        f"{result['configurations'][n][method]['arc_length']['max_cm']:>8.2f}" for n in names)
        lines.append(f"{LABELS[method] + ', mjsoft':48}{cells}")
    lines.append("predicted load state: " + ", ".join(
        f"{n}: {result['configurations'][n]['predicted_load_state']}" for n in names))
    lines.append("quasistatic minus quasistatic plus load, paired (cm): " + ", ".join(
        f"{n}: {p['mean_cm']:.2f} +- {p['std_cm']:.2f} (worse on {p['quasistatic_worse_on']}/{p['states']})"
        for n, p in ((n, result["configurations"][n]["paired"]["quasistatic_minus_quasistatic_load"])
                     for n in names)))
    return "\n".join(lines)


def plot_fig3(entry: dict, spec: ArmSpec, path: Path, medium: str) -> Path:
    """001's Fig. 3 for one configuration: per state the PCC arm at the goal (rest lengths), its
    expected tip (orange square) and each method's reached tip (green, magenta, red dots)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arm = PCCArm.from_spec(spec, bounded=False)
    n = len(entry["states"])
    cols = int(np.ceil(np.sqrt(n)))
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(max(8.0, 2.4 * cols), 2.6 * rows + 1.0), squeeze=False)
    for j, ax in enumerate(axes.ravel()):
        if j >= n:
            ax.axis("off")
            continue
        kappa = np.array(entry["states"][j]["kappa"])
        line = arm.backbone(kappa)
        ax.plot(line[:, 0] * 100, line[:, 2] * 100, color="0.6", lw=1.5)
        tip = entry["expected_tip"][j]
        ax.scatter(tip[0] * 100, tip[2] * 100, marker="s", s=36, color="tab:orange", zorder=3,
                   label="expected (PCC, rest lengths)" if j == 0 else None)
        for m in METHODS:
            reached = entry["methods"][m]["tip"][j]
            ax.scatter(reached[0] * 100, reached[2] * 100, s=14, color=COLOURS[m], zorder=4,
                       label=LABELS[m] if j == 0 else None)
        ax.set_aspect("equal")
        ax.invert_yaxis()
        ax.set_title(f"state {j}", fontsize=8)
        ax.tick_params(labelsize=6)
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8)
    fig.suptitle(f"{entry['configuration']} in {medium}, calibrated as {entry['predicted_load_state']}\n"
                 f"expected and reached tips (x, z in cm, arm frame)", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.94))
    out = save_figure(fig, path, dpi=110)
    plt.close(fig)
    return out


__all__ = ["METHODS", "PAPER", "plot_fig3", "result_json", "run_end_effector_experiment", "table_vi"]
