"""Dataset task files: which arms, which segments, how many sweeps, and every bound of the spread.

    name = "experiment1"
    medium = "air"                     # optional: every arm in this medium ("air" | "water")
    seed = 2021                        # default dataset seed (--seed overrides)

    [split]                            # sweeps per configuration and swept segment
    train = 600
    validation = 150

    [[configurations]]
    arm = "80-65-50"                   # reference arm name, or a spec path relative to this file
    segments = [0]                     # each listed segment swept on its own; "all": all together

    [protocol]   -> mjsoft.experiments.sweeps.SweepProtocol       (ramp, hold, rest, samples)
    [variation]  -> mjsoft.spec.variation.Variation        (per-sweep spread of the arm)
    [noise]      -> mjsoft.experiments.sweeps.SensorNoise         (motion capture and pressure sensors)
    [log]        display_rate = "5 Hz", compression = "zstd"   (each sweep's MCAP log; its state
                 stream holds every step's controls whatever these say)
    [stitch]     train = 0, pieces = [0.2, 0.3, 0.4]  (Algorithm 1 sweeps per configuration)

Errors name the file and the field, like spec files.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from mjsoft.experiments.sweeps import SensorNoise, SweepProtocol
from mjsoft.logs import DISPLAY_RATE
from mjsoft.logs.writer import COMPRESSION
from mjsoft.spec.arm import MEDIA, ArmSpec, MediumSpec, SpecError, choice, from_table, load_toml, quantity, spec_hash
from mjsoft.spec.reference import load_arm, resolve_task_path
from mjsoft.spec.variation import Variation

SPLITS = ("train", "validation")


@dataclass(frozen=True)
class LogOptions:
    """How each sweep's MCAP log is written. Its state stream (/mujoco/state, /mujoco/keyframe)
    always holds every step's controls and keyframes: what `mjsoft replay --check` re-simulates and
    what the samples are made again from. Datasets write thousands of logs, so their chunks are
    zstd-compressed by default (Experiment 1: 191 kB a sweep instead of 389 kB; docs/logs.md)."""

    display_rate: float = quantity("frequency", ">0", DISPLAY_RATE,
                                   doc="rate of the Recorder's display channels (/segments, /tf, ...), "
                                       "Hz of simulated time")
    compression: str = choice(tuple(COMPRESSION), "zstd",
                              doc="MCAP chunk compression: zstd (smallest), lz4, or none (fastest)")

    def __post_init__(self):
        if not self.display_rate > 0:
            raise SpecError(f"log.display_rate: must be > 0 Hz, got {self.display_rate!r}")
        if self.compression not in COMPRESSION:
            raise SpecError(f"log.compression: must be one of {', '.join(COMPRESSION)}, got {self.compression!r}")


@dataclass(frozen=True)
class StitchOptions:
    """Algorithm 1 of 001: training sweeps stitched from pieces of the recorded training sweeps."""

    train: int = field(default=0, metadata={"doc": "stitched sweeps per configuration and segment (0: none)"})
    pieces: tuple[float, ...] = quantity("", "", (0.2, 0.3, 0.4), doc="piece lengths, fractions of a sweep")

    def __post_init__(self):
        if not isinstance(self.train, int) or self.train < 0:
            raise SpecError(f"stitch.train: must be an integer >= 0, got {self.train!r}")
        if not self.pieces or any(not 0 < p <= 1 for p in self.pieces):
            raise SpecError(f"stitch.pieces: each must be in (0, 1], got {list(self.pieces)}")


@dataclass(frozen=True)
class Configuration:
    """One arm and which of its segments are swept. `segments` holds one tuple per sweep kind:
    (0,), (1,) for segments swept one at a time, or (0, 1, 2) for all together."""

    name: str
    spec: ArmSpec
    sweeps: tuple[tuple[int, ...], ...]

    @staticmethod
    def sweep_key(segments: tuple[int, ...]) -> str:
        return "s" + "+".join(str(i) for i in segments)


@dataclass(frozen=True)
class DatasetTask:
    name: str
    configurations: tuple[Configuration, ...]
    split: dict[str, int]
    protocol: SweepProtocol
    variation: Variation
    noise: SensorNoise
    log: LogOptions
    stitch: StitchOptions
    seed: int = 0
    description: str = ""
    source: str = ""

    def identity(self) -> dict:
        """Everything that decides the sweeps' data (not the stitched sweeps, which are rebuilt
        from them each time): two builds with the same identity and seed make the same sweeps."""
        return {
            "task": self.name,
            "configurations": [{"name": c.name, "spec_hash": spec_hash(c.spec),
                                "sweeps": [list(s) for s in c.sweeps]} for c in self.configurations],
            "split": dict(self.split),
            "protocol": dataclasses.asdict(self.protocol),
            "variation": dataclasses.asdict(self.variation),
            "noise": dataclasses.asdict(self.noise),
            "log": dataclasses.asdict(self.log),
        }


_TOP = ("kind", "name", "description", "medium", "seed", "split", "configurations", "protocol", "variation",
        "noise", "log", "stitch")
KINDS = ("sweeps", "trajectories")


def parse_split(raw, splits: tuple[str, ...], units: str) -> dict[str, int]:
    """A task's [split] table: a count >= 0 per split in `splits`, at least one of them > 0."""
    if not isinstance(raw, dict):
        raise SpecError(f"split: expected a table, got {raw!r}")
    for key in raw:
        if key not in splits:
            raise SpecError(f"split.{key}: unknown split (known: {', '.join(splits)})")
    split = {}
    for key in splits:
        value = raw.get(key, 0)
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise SpecError(f"split.{key}: must be an integer >= 0, got {value!r}")
        split[key] = value
    if not any(split.values()):
        raise SpecError(f"split: no {units} (give {' and/or '.join(splits)} > 0)")
    return split


def load_task(path: str | Path):
    """Read a dataset task file (a path, or the name of a shipped one: "smoke", "experiment1").
    A file with kind = "trajectories" is a trajectory task (mjsoft.datasets.trajectories), any
    other a sweep task. Errors name the file and the field."""
    path = resolve_task_path(path)

    def build(data: dict):
        kind = data.get("kind", "sweeps")
        if kind not in KINDS:
            raise SpecError(f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
        if kind == "trajectories":
            from mjsoft.datasets.trajectories import task_from_dict as trajectory_task

            return trajectory_task(data, base=path.parent, source=str(path))
        return task_from_dict(data, base=path.parent, source=str(path))

    return load_toml(path, build, "task")


def task_from_dict(data: dict, base: Path = Path("."), source: str = "") -> DatasetTask:
    for key in data:
        if key not in _TOP:
            raise SpecError(f"{key}: unknown field (known: {', '.join(_TOP)})")
    if data.get("kind", "sweeps") != "sweeps":
        raise SpecError(f"kind: a sweep task says kind = 'sweeps' or nothing, got {data.get('kind')!r}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise SpecError("name: missing (a non-empty string)")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"seed: must be an integer >= 0, got {seed!r}")
    medium = data.get("medium")
    if medium is not None and medium not in MEDIA:
        raise SpecError(f"medium: must be one of {', '.join(MEDIA)}, got {medium!r}")

    split = parse_split(data.get("split", {}), SPLITS, "sweeps")

    raw_configs = data.get("configurations")
    if not isinstance(raw_configs, list) or not raw_configs:
        raise SpecError("configurations: a task needs at least one [[configurations]] table")
    configs = tuple(_configuration(c, i, base, medium) for i, c in enumerate(raw_configs))
    names = [c.name for c in configs]
    for n in names:
        if names.count(n) > 1:
            raise SpecError(f"configurations: name {n!r} appears twice (give each a distinct `name`)")

    protocol = from_table(SweepProtocol, data.get("protocol", {}), "protocol")
    for c in configs:
        for segs in c.sweeps:
            protocol.check(c.spec, segs)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise SpecError(f"description: expected a string, got {description!r}")
    return DatasetTask(
        name=name, configurations=configs, split=split, protocol=protocol,
        variation=from_table(Variation, data.get("variation", {}), "variation"),
        noise=from_table(SensorNoise, data.get("noise", {}), "noise"),
        log=from_table(LogOptions, data.get("log", {}), "log"),
        stitch=from_table(StitchOptions, data.get("stitch", {}), "stitch"),
        seed=seed, description=description, source=source)


def _configuration(raw, index: int, base: Path, medium: str | None) -> Configuration:
    where = f"configurations[{index}]"
    if not isinstance(raw, dict):
        raise SpecError(f"{where}: expected a table, got {raw!r}")
    for key in raw:
        if key not in ("arm", "name", "segments"):
            raise SpecError(f"{where}.{key}: unknown field (known: arm, name, segments)")
    arm = raw.get("arm")
    if not isinstance(arm, str) or not arm:
        raise SpecError(f"{where}.arm: missing (a reference arm name or a spec path)")
    local = base / arm
    try:
        spec = load_arm(local if arm.endswith(".toml") else arm)
    except SpecError as exc:
        raise SpecError(f"{where}.arm: {exc}") from None
    if medium is not None:
        spec = spec.replace(medium=MediumSpec.named(medium))
    name = raw.get("name", spec.name)
    if not isinstance(name, str) or not name or "/" in name:
        raise SpecError(f"{where}.name: must be a non-empty string without '/', got {name!r}")
    segments = raw.get("segments", [0])
    if segments == "all":
        sweeps = (tuple(range(spec.n_segments)),)
    elif isinstance(segments, list) and segments:
        for s in segments:
            if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < spec.n_segments:
                raise SpecError(f"{where}.segments: {spec.name} has segments 0..{spec.n_segments - 1}, got {s!r}")
        if len(set(segments)) != len(segments):
            raise SpecError(f"{where}.segments: a segment is listed twice: {segments}")
        sweeps = tuple((s,) for s in segments)
    else:
        raise SpecError(f"{where}.segments: a list of segment indices or \"all\", got {segments!r}")
    return Configuration(name=name, spec=spec, sweeps=sweeps)
