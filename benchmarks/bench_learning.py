"""Issue 12's targets next to the measured figures: classification, training time, run-time costs.

    python benchmarks/bench_learning.py --classify RUN_DIR [--load RUN_DIR] [--payload RUN_DIR] [--rounds N]

RUN_DIRs are the folders of `mjsoft experiment classify`, `mjsoft experiment load` and
`mjsoft experiment payload` (each holds results.json and the checkpoints). The script prints:
- Table I/II parameter counts; LSTM mean precision and recall on the fresh trials (target >= 97 %);
- the LSTM's training time, wall and CPU, with the machine's load (target <= 5 min);
- classifying one sweep (target <= 5 ms): the numpy forward used at run time, and beside it the
  torch module on the same sweep, in the same process;
- one load-model call for a 3-segment arm (target <= 0.1 ms): ArmLoadModel.pressure on 80-65-50
  with the network models, and beside it the same through torch and through the Newton P_qs;
- the network load model against the individual curve fit on held-out sweeps, every width.
Timings: best and median of `rounds` rounds of many calls, wall and CPU. The machine is shared
(load averages of 10-18 on 2 cores were seen): the verdicts use the CPU time, which a loaded
machine inflates far less than the wall time.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np
import torch

from mjsoft.learning import ArmLoadModel, load_checkpoint
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.spec.reference import load_arm


def timed(fn, calls: int, rounds: int) -> tuple[float, float, float]:
    """(best wall, median wall, median CPU) seconds per call over `rounds` rounds of `calls` calls."""
    walls, cpus = [], []
    fn()
    for _ in range(rounds):
        w, c = time.perf_counter(), time.process_time()
        for _ in range(calls):
            fn()
        walls.append((time.perf_counter() - w) / calls)
        cpus.append((time.process_time() - c) / calls)
    return min(walls), float(np.median(walls)), float(np.median(cpus))


def row(what: str, measured: str, target: str, met: bool | None) -> None:
    verdict = "" if met is None else ("met" if met else "NOT met")
    print(f"  {what:70} {measured:48} {target:15} {verdict}")


def ms(t) -> str:
    return f"best {t[0] * 1e3:.3f} / median {t[1] * 1e3:.3f} ms (CPU {t[2] * 1e3:.3f})"


def bench_classify(run: Path, rounds: int) -> None:
    result = json.loads((run / "results.json").read_text())
    print(f"Experiment 1 ({result['task']}, {result['medium']}), {run}:")
    for arch, target in (("lstm", 11373), ("fc", 250883)):
        c = result["classifiers"][arch]
        row(f"{arch} trainable parameters", f"{c['parameters']:,}", f"{target:,}", c["parameters"] == target)
    c = result["classifiers"]["lstm"]
    ok = c["precision"]["mean"] >= 0.97 and c["recall"]["mean"] >= 0.97
    row(f"LSTM mean precision / recall, {result['trials_per_configuration']} fresh trials per configuration",
        f"{100 * c['precision']['mean']:.2f} % / {100 * c['recall']['mean']:.2f} %", ">= 97 %", ok)
    f = result["classifiers"]["fc"]
    row("FC mean precision / recall (001: 94.85 / 94.67 %)",
        f"{100 * f['precision']['mean']:.2f} % / {100 * f['recall']['mean']:.2f} %", "", None)
    load = result.get("machine", {}).get("load_average_1_5_15")
    row(f"LSTM training time (epochs {c['epochs']} of {c['epochs_run']}; load avg at end {load})",
        f"{c['train_seconds']:.0f} s wall, {c['cpu_seconds']:.0f} s CPU", "<= 300 s", c["cpu_seconds"] <= 300)

    lstm, fc = load_checkpoint(run / "lstm"), load_checkpoint(run / "fc")
    from mjsoft.learning.data import open_dataset

    ds = open_dataset(result["dataset"])
    acc = linear_discriminant_on_trials(ds, run, result)
    row("  peer: linear discriminant on the same trials (accuracy)", f"{100 * acc:.2f} %",
        f"LSTM {100 * c['accuracy']:.2f} %", None)
    v = ds.sweeps("validation")
    u, k = v.u[0], v.kappa[0]
    fast = timed(lambda: lstm.classify(u, k), 20, rounds)
    row("classify one sweep, LSTM (numpy, run time; verdict on CPU time)", ms(fast), "<= 5 ms", fast[2] <= 5e-3)
    x = torch.as_tensor(lstm.normalization.apply(np.stack([u, k], -1))[None], dtype=torch.float32)

    def torch_forward():
        with torch.no_grad():
            lstm.module(x)
    slow = timed(torch_forward, 5, rounds)
    row("  the same through the torch module (peer)", ms(slow), "", None)
    f_t = timed(lambda: fc.classify(u, k), 200, rounds)
    row("classify one sweep, FC (verdict on CPU time)", ms(f_t), "<= 5 ms", f_t[2] <= 5e-3)


def linear_discriminant_on_trials(ds, run: Path, result: dict, components: int = 10, reg: float = 1e-3) -> float:
    """A linear classifier's accuracy on the experiment's own trials: how separable they are.

    Trained on the dataset's training sweeps (u in psi and kappa, the 200 numbers of a sweep,
    projected on their first `components` principal directions, pooled covariance), as
    benchmarks/bench_datasets.py --separability does by leave-one-out.
    """
    from mjsoft.datasets import load_task
    from mjsoft.experiments.classify import trial_jobs
    from mjsoft.experiments.trials import run_trials, swept_readings
    from mjsoft.spec.reference import resolve_task_path

    task = load_task(resolve_task_path(result["task"]))
    jobs = trial_jobs(task, task.seed, result["trials_per_configuration"])
    done = run_trials(jobs, run / "trials", workers=1, progress=False)
    feats = lambda u, k: np.concatenate([u / 6894.757, k], axis=-1)  # noqa: E731
    tr = ds.sweeps("train")
    x, y = feats(tr.u, tr.kappa), tr.label
    xt = np.array([feats(*swept_readings(j, done[j.id])) for j in jobs if done[j.id].samples is not None])
    yt = np.array([j.configuration for j in jobs if done[j.id].samples is not None])
    mu = x.mean(0)
    p = np.linalg.svd(x - mu, full_matrices=False)[2][:components]
    z, zt = (x - mu) @ p.T, (xt - mu) @ p.T
    means = np.array([z[y == c].mean(0) for c in range(3)])
    w = sum(np.cov((z[y == c] - means[c]).T) for c in range(3)) / 3 + reg * np.eye(components)
    wi = np.linalg.inv(w)
    d = np.einsum("nci,ij,ncj->nc", zt[:, None] - means, wi, zt[:, None] - means)
    return float(np.mean(np.argmin(d, axis=1) == yt))


def bench_load(run: Path, rounds: int) -> None:
    result = json.loads((run / "results.json").read_text())
    print(f"Load models ({result['medium']}), {run}: RMS error of u on held-out sweeps")
    for w, entry in result["widths"].items():
        e = entry["errors"]
        net, cf, sf, qs = (e[k]["all"]["rms"] for k in ("network", "curve-fit", "surface-fit", "quasistatic"))
        row(f"{w} mm: network vs individual curve fit (surface {sf:.0f}, P_qs only {qs:.0f})",
            f"{net:.0f} vs {cf:.0f} Pa", "network <= fit", net <= cf)
    models = [load_checkpoint(run / f"network-{w}mm") for w in result["widths"]]
    spec = load_arm("80-65-50")
    arm = ArmLoadModel(spec, models)
    kappa = np.array([1.2, 0.9, 0.6])
    t = timed(lambda: arm.pressure("80-65-50", kappa), 2000, rounds)
    row("one load-model call, 3-segment arm (ArmLoadModel, numpy; verdict on CPU)", ms(t), "<= 0.1 ms", t[2] <= 1e-4)
    by_width = {round(m.width, 6): m for m in models}
    mods = [by_width.get(round(s.width, 6)) for s in spec.segments]
    qs_models = [QuasistaticModel.from_segment(s) for s in spec.segments]

    def through_torch():
        with torch.no_grad():
            for i, m in enumerate(mods):
                if m is not None and "80-65-50" in m.load_states:
                    x = torch.as_tensor(m.inputs(m.state_index("80-65-50"), kappa[i:i + 1]), dtype=torch.float32)
                    m.module(x)
    row("  the networks through torch instead (peer)", ms(timed(through_torch, 200, rounds)), "", None)

    def newton():
        for i, q in enumerate(qs_models):
            q.p_qs(kappa[i])
    row("  P_qs by the Newton solver instead of the table (peer)", ms(timed(newton, 100, rounds)), "", None)


def bench_payload(run: Path) -> None:
    result = json.loads((run / "results.json").read_text())
    print(f"Payload estimation ({result['medium']}), {run}: error against the true mass over the grid")
    for name, c in result["configurations"].items():
        row(f"{name}: m_max {1000 * c['m_max_kg']:.1f} g", f"RMS {1000 * c['rms_kg']:.2f} g, max "
            f"{1000 * c['max_abs_kg']:.2f} g ({100 * c['rms_fraction_of_range']:.1f} %)", "(no target)", None)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--classify", type=Path, help="run folder of `mjsoft experiment classify`")
    p.add_argument("--load", type=Path, help="run folder of `mjsoft experiment load`")
    p.add_argument("--payload", type=Path, help="run folder of `mjsoft experiment payload`")
    p.add_argument("--rounds", type=int, default=7)
    args = p.parse_args()
    torch.set_num_threads(1)
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()} (shared; CPU times beside wall)")
    if args.classify:
        bench_classify(args.classify, args.rounds)
    if args.load:
        bench_load(args.load, args.rounds)
    if args.payload:
        bench_payload(args.payload)


if __name__ == "__main__":
    main()
