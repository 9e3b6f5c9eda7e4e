"""001's load-state calibration (Experiment 1's LSTM) on the arm's strain gauges instead of motion capture.

    result = run_gauge_classification("experiment1")        # dataset, gauges, training, trials, scores
    calibrate = GaugeLoadCalibration("runs/classify-gauges-experiment1-HASH")
    calibrate(load_arm("80-65-35"))                          # LoadCalibration: one sweep, gauges, the LSTM

001 calibrates once per arm: one sweep of the base segment, its (u, kappa) pairs from the
pressure sensors and the OptiTrack, classified by an LSTM. Here kappa comes from the base
segment's two strain gauges (mjsoft.sim.strain_gauges) through their estimator
(mjsoft.control.curvature_sensing), calibrated once on the bench by one sweep of the 80-65-50
arm with motion capture: the sensorized segment's factory calibration. After that no motion
capture is used: the training sweeps, the trials and the live calibration all read the gauges.

The gauges are passive, so what they read on a logged sweep follows from its state stream: the
side strains of every recorded step (`strains_of_states`) fed to the gauge model at the step
they happened, sampled at the sweep's sample instants. So the gauge dataset is made from the
motion-capture dataset's own sweep logs (`build_gauge_dataset`: the same arms, pressures and
pressure noise; kappa replaced by the gauges' estimate, the motion capture's kept as
kappa_mocap), and trained with issue 12's training code (`train_classifier`) unchanged. Each
sweep's gauge noise, drift since calibration and hysteresis state come from its own seed (the
sweep's SeedSequence, spawned once more under GAUGE_STREAM); the sensors themselves (gain and
zero errors) are the same physical ones in every sweep: the one base segment of 001's three
configurations.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from mjsoft.control.curvature_sensing import GaugeCalibration, calibrate
from mjsoft.control.load import LoadCalibration
from mjsoft.datasets import load_task, read_manifest, read_npz
from mjsoft.datasets.arrays import write_npz
from mjsoft.datasets.backends import LocalBackend, bind
from mjsoft.datasets.builder import actuator_column, identity_hash
from mjsoft.datasets.jobs import stable_key
from mjsoft.datasets.task import SPLITS
from mjsoft.errors import UsageError
from mjsoft.experiments.sweeps import SensorNoise, SweepProtocol, run_sweep, sample_steps
from mjsoft.files import write_json
from mjsoft.logs import LogReader, LogWriter
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.strain_gauges import LIQUID_METAL, GaugeChannels, StrainGaugeSpec, strains_of_states
from mjsoft.spec.arm import ArmSpec, spec_hash
from mjsoft.spec.reference import resolve_task_path

GAUGE_STREAM = stable_key("strain gauges")
GAUGES_FILE = "gauges.json"
# The gauge calibration's sweep noise: spawned from the units seed under this key.
BENCH_KEY = stable_key("gauge bench calibration")
# A load calibration's sweep: its seed spawned under this key (its gauges then under GAUGE_STREAM).
LOAD_CALIBRATION_KEY = stable_key("load calibration")


# --- the gauges on a logged sweep ---------------------------------------------------------------------


def gauge_seed(config: dict) -> np.random.SeedSequence:
    """The gauges' noise stream of a logged sweep: its own seed, spawned under GAUGE_STREAM."""
    return np.random.SeedSequence(int(config["dataset_seed"]),
                                  spawn_key=tuple(int(k) for k in config["seed_spawn_key"]) + (GAUGE_STREAM,))


def gauge_readings_of_log(path: str | Path, calibration: GaugeCalibration) -> tuple[np.ndarray, np.ndarray, dict]:
    """What the calibrated gauges read on a logged sweep: (sample times, dR/R0 (samples, actuators), config).

    The samples are the sweep's own (its protocol's `sample_steps`); the gauges are fed every
    recorded step and each sample takes their newest readout.
    """
    from mjsoft.logs.reader import read_spec

    reader = LogReader(path)
    config = json.loads(reader.metadata()["mjsoft.run"]["config"])
    spec = read_spec(reader)
    protocol = SweepProtocol(**config["protocol"])
    segment = int(config["segments"][0])
    states = reader.states()
    sim = ArmSim(spec)
    dt = sim.model.opt.timestep
    _, at = sample_steps(protocol.ramp(spec.segments[segment].actuator.pressure_rating), dt, protocol.samples)
    times, strains = strains_of_states(sim, states.state, states.state_spec)
    channels = GaugeChannels(calibration.gauge, calibration.units(sim.n_actuators),
                             np.random.default_rng(gauge_seed(config)))
    readings = np.empty((len(at), sim.n_actuators))
    j = 0
    for k in range(int(at[-1]) + 1):
        latest = channels.feed(float(times[k]), strains[k])
        while j < len(at) and at[j] == k:
            readings[j] = latest[1]
            j += 1
    return times[at], readings, config


def gauge_kappa_of_log(path: str | Path, calibration: GaugeCalibration) -> np.ndarray:
    """The swept segment's curvature from the gauges at each sample of a logged sweep (1/m)."""
    _, readings, config = gauge_readings_of_log(path, calibration)
    return calibration.estimator.curvature(readings)[:, int(config["segments"][0])]


def _kappa_job(path: str, calibration: GaugeCalibration) -> tuple[str, np.ndarray]:
    return path, gauge_kappa_of_log(path, calibration)


# --- the gauge dataset ----------------------------------------------------------------------------------


def build_gauge_dataset(source: str | Path, out: str | Path, calibration: GaugeCalibration, *,
                        workers: int | None = None, progress: bool = True) -> Path:
    """`source` (a complete motion-capture dataset with its sweep logs) with kappa from the gauges, in `out`.

    Every field is the source's but kappa (the gauges' estimate; the source's motion-capture
    kappa kept as kappa_mocap); the manifest is the source's with a "gauges" section and an
    identity hash of its own. Written atomically, split by split; a complete one of the same
    identity is reused.
    """
    from tqdm import tqdm

    source, out = Path(source), Path(out)
    manifest = read_manifest(source)
    if manifest.get("status") != "complete":
        raise UsageError(f"{source}: the dataset is not complete; finish it with its `mjsoft dataset` command")
    gauges = calibration.describe()
    ident = {"source": manifest["identity_hash"], "gauges": gauges}
    ident_hash = identity_hash(ident)
    if (out / "manifest.json").exists():
        old = read_manifest(out)
        if old.get("identity_hash") == ident_hash and old.get("status") == "complete":
            return out
    out.mkdir(parents=True, exist_ok=True)
    backend = LocalBackend(workers)
    for split in SPLITS:
        arrays = read_npz(source / f"{split}.npz")
        paths = [str(source / "logs" / f"{i}.mcap") for i in arrays["id"]]
        kappa = {}
        with tqdm(total=len(paths), desc=f"gauges {split}", unit="sweep", disable=not progress,
                  dynamic_ncols=True) as bar:
            for path, k in backend.run(bind(_kappa_job, calibration=calibration), paths):
                kappa[path] = k
                bar.update(1)
        arrays = dict(arrays)
        arrays["kappa_mocap"] = arrays["kappa"]
        arrays["kappa"] = np.stack([kappa[p] for p in paths]) if paths else arrays["kappa"]
        write_npz(out / f"{split}.npz", arrays)
    files = {split: f"{split}.npz" for split in SPLITS}
    write_json(out / "manifest.json", {**manifest, "identity_hash": ident_hash, "files": files,
                                       "gauges": {**gauges, "source": str(source),
                                                  "source_identity_hash": manifest["identity_hash"],
                                                  "kappa": "the gauges' estimate of the swept segment; "
                                                           "kappa_mocap: the source's motion capture"}},
               sort_keys=True, default=str)
    return out


# --- the experiment -------------------------------------------------------------------------------------


def bench_calibration(task, gauge: StrainGaugeSpec, units_seed: int, out: Path) -> GaugeCalibration:
    """The sensorized base segment's one calibration sweep, on the task's first (nominal) arm, logged."""
    from mjsoft.build.generator import arm_mjcf

    path = out / GAUGES_FILE
    if path.exists():
        return GaugeCalibration.from_json(json.loads(path.read_text()))
    spec = task.configurations[0].spec
    writer = LogWriter(out / "gauge-calibration.mcap", spec=spec, mjcf=arm_mjcf(spec), command="experiment gauges",
                       config={"gauge": gauge.describe(), "units_seed": units_seed}, seed=units_seed)
    try:
        cal = calibrate(spec, gauge, units_seed, np.random.SeedSequence(units_seed, spawn_key=(BENCH_KEY,)),
                        writer=writer)
    except BaseException:
        writer.abandon()
        raise
    writer.close(summary={"fit_rms": cal.fit_rms.tolist()})
    write_json(path, {**cal.describe(), "arm": spec.name, "spec_hash": spec_hash(spec)})
    return cal


def default_folder(task_path="experiment1", seed: int | None = None, gauge: StrainGaugeSpec = LIQUID_METAL,
                   units_seed: int = 0) -> Path:
    """runs/classify-gauges-TASK-HASH, HASH of the motion-capture dataset's identity and the gauges."""
    from mjsoft.experiments.classify import default_folders

    dataset, _ = default_folders(task_path, seed)
    task = load_task(resolve_task_path(task_path))
    key = identity_hash({"dataset": dataset.name, "gauge": gauge.describe(), "units": units_seed})[:8]
    return Path("runs") / f"classify-gauges-{task.name}-{key}"


def run_gauge_classification(task_path="experiment1", *, dataset: str | Path | None = None,
                             out: str | Path | None = None, gauge: StrainGaugeSpec = LIQUID_METAL,
                             units_seed: int = 0, trials: int = 25, seed: int | None = None, training_seed: int = 0,
                             options=None, workers: int | None = None, progress: bool = True, echo=print) -> dict:
    """Experiment 1 on the gauges (module notes): the LSTM trained on gauge curvature, scored on fresh trials.

    options: the LSTM's TrainingOptions (default: issue 12's, `classifier_options("lstm")`, seeded
    with `training_seed`)."""
    from mjsoft.experiments.classify import (
        PAPER,
        ensure_dataset,
        experiment_inputs,
        machine_note,
        trial_jobs,
    )
    from mjsoft.experiments.trials import run_trials, swept_readings
    from mjsoft.learning.classifier import classifier_options, train_classifier
    from mjsoft.learning.metrics import confusion_matrix, precision_recall
    from mjsoft.learning.plots import plot_confusions

    task_file, task, seed, dataset, mocap_run = experiment_inputs(task_path, seed, dataset, trials)
    out = Path(out) if out is not None else default_folder(task_file, seed, gauge, units_seed)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    ensure_dataset(task, seed, dataset, workers, progress, echo)
    cal = bench_calibration(task, gauge, units_seed, out)
    echo(f"gauges: calibrated on {task.configurations[0].spec.name}, fit RMS {np.round(cal.fit_rms, 4).tolist()} 1/m")
    gauge_dataset = build_gauge_dataset(dataset, out / "dataset", cal, workers=workers, progress=progress)
    options = options if options is not None else classifier_options("lstm", seed=training_seed)
    classifier, info = train_classifier(gauge_dataset, "lstm", out / "lstm", options, progress=progress)
    echo(f"lstm on gauges: best epoch {info['epochs']} of {info['epochs_run']}, {info['train_seconds']:.0f} s "
         f"({info['cpu_seconds']:.0f} s CPU)")
    jobs = trial_jobs(task, seed, trials)
    results = run_trials(jobs, out / "trials", workers, progress, desc="trials")
    trained = {str(h) for split in SPLITS for h in read_npz(dataset / f"{split}.npz")["spec_hash"]}
    labels, u, kappa, kappa_mocap, excluded = [], [], [], [], []
    for job in jobs:
        r = results[job.id]
        if r.samples is None:
            excluded.append({"id": job.id, "reason": r.reason})
            continue
        if r.spec_hash in trained:
            raise UsageError(f"trial {job.id}: its arm (spec hash {r.spec_hash}) is also in the dataset")
        a, b = swept_readings(job, r)
        labels.append(job.configuration), u.append(a), kappa_mocap.append(b)
        kappa.append(gauge_kappa_of_log(out / "trials" / "logs" / job.relpath, cal))
    labels, u, kappa, kappa_mocap = map(np.array, (labels, u, kappa, kappa_mocap))
    names = classifier.classes
    scores, matrices = {}, {}
    predicted = classifier.classify_index(u, kappa)
    matrices["lstm-gauges"] = confusion_matrix(labels, predicted, len(names))
    scores["lstm-gauges"] = precision_recall(matrices["lstm-gauges"], names)
    mocap = mocap_run / "lstm" / "model.safetensors"
    if mocap.exists():  # the motion-capture LSTM of `mjsoft experiment classify`, on the same trials
        from mjsoft.learning import load_checkpoint

        m = load_checkpoint(mocap_run / "lstm")
        matrices["lstm-mocap"] = confusion_matrix(labels, m.classify_index(u, kappa_mocap), len(names))
        scores["lstm-mocap"] = precision_recall(matrices["lstm-mocap"], names)
    plot_confusions({("LSTM on strain gauges" if k == "lstm-gauges" else "LSTM on motion capture"): v
                     for k, v in matrices.items()}, names, out / "confusion.png",
                    f"{task.name}: {trials} trials per configuration")
    error = kappa - kappa_mocap
    return {"task": task.name, "medium": task.configurations[0].spec.medium.kind, "dataset": str(dataset),
            "gauge_dataset": str(gauge_dataset), "run": str(out), "gauges": cal.describe(),
            "classifier": {**info, **scores["lstm-gauges"]}, "scores": scores, "trials_per_configuration": trials,
            "excluded_trials": excluded, "paper": PAPER["lstm"],
            "trial_kappa_gauges_minus_mocap": {"rms": float(np.sqrt(np.mean(error ** 2))),
                                               "mean": float(error.mean())},
            "wall_s": time.perf_counter() - started, "machine": machine_note()}


# --- the calibration of the controller interface ---------------------------------------------------------


class GaugeLoadCalibration:
    """A `mjsoft.control.load.Calibration` on the gauges: one base-segment sweep of the arm, its
    (u, kappa) from the pressure sensors and the gauges, classified by the gauge-trained LSTM.

    run: a folder of `run_gauge_classification` (its lstm/ and gauges.json). The sweep follows the
    classifier's training protocol, with the datasets' pressure noise, and is logged to
    `log_dir`/calibration-ARM-HASH.mcap. Load states: the configuration on every segment but the
    last (001's tip segments carry no load), as mjsoft.learning.ArmLoadModel takes them.
    """

    def __init__(self, run: str | Path, *, seed: int = 0, log_dir: str | Path = "logs",
                 noise: SensorNoise | None = None):
        from mjsoft.control.hardware import DATASET_NOISE
        from mjsoft.learning import load_checkpoint

        self.run = Path(run)
        if not (self.run / GAUGES_FILE).exists():
            raise UsageError(f"{self.run}: not a gauge classification run (no {GAUGES_FILE}); make one with "
                             f"`mjsoft experiment gauges`")
        self.classifier = load_checkpoint(self.run / "lstm")
        self.gauges = GaugeCalibration.from_json(json.loads((self.run / GAUGES_FILE).read_text()))
        self.protocol = SweepProtocol(**self.classifier.meta["dataset"]["signature"]["protocol"])
        self.seed, self.log_dir = seed, Path(log_dir)
        self.noise = noise if noise is not None else DATASET_NOISE

    def __call__(self, spec: ArmSpec) -> LoadCalibration:
        from mjsoft.build.generator import arm_mjcf

        key = (LOAD_CALIBRATION_KEY,)
        config = {"calibration": "lstm on strain gauges", "run": str(self.run), "segments": [0],
                  "protocol": dataclasses.asdict(self.protocol), "noise": dataclasses.asdict(self.noise),
                  "dataset_seed": self.seed, "seed_spawn_key": list(key)}
        path = self.log_dir / f"calibration-{spec.name}-{spec_hash(spec)[:8]}.mcap"
        writer = LogWriter(path, spec=spec, mjcf=arm_mjcf(spec), command="calibration", config=config,
                           seed=self.seed)
        try:
            samples = run_sweep(spec, [0], self.protocol, self.noise,
                                np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=key)), writer=writer)
        except BaseException:
            writer.abandon()
            raise
        writer.close()
        kappa = gauge_kappa_of_log(path, self.gauges)
        u = samples.sensor[:, actuator_column(spec, 0, self.protocol.actuator)]
        p = self.classifier.probabilities(u, kappa)
        name = self.classifier.classes[int(np.argmax(p))]
        states = tuple(name if i < spec.n_segments - 1 else None for i in range(spec.n_segments))
        return LoadCalibration(states=states, source="lstm on strain gauges",
                               detail={"probabilities": dict(zip(self.classifier.classes, p.tolist())),
                                       "log": str(path), "run": str(self.run)})


__all__ = ["GAUGE_STREAM", "GaugeLoadCalibration", "bench_calibration", "build_gauge_dataset", "default_folder",
           "gauge_kappa_of_log", "gauge_readings_of_log", "run_gauge_classification",
           "gauge_seed"]
