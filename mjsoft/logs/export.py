"""Export a log's channels to arrays for analysis: NumPy .npz (always) or Parquet (with pyarrow).

- .npz: for each topic, `<topic>/<field>` arrays with one row per message (the state stream:
  one row per step), e.g. `segments/curvature` (n, segments), `segments/time` (n,); and
  `meta/spec.toml`, `meta/run` (JSON) so the file stands on its own.
- .parquet: one table, one row per distinct time stamp (nanoseconds) of the chosen topics,
  columns `<topic>/<field>` and `<topic>/<field>/<i>` for vectors; a topic sampled at other
  instants (the state stream at every step, display channels at the display rate) is empty
  (null) there. Spec and run metadata go in the file's key-value metadata.

Topics without numbers (the scene, the transforms) are left out unless asked for by name. With
derived=True (`--derived`), the display channels recomputed from the state stream at every
recorded step are added as `derived/<topic>/<field>`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from mjsoft.errors import MissingDependency, UsageError
from mjsoft.files import atomic_output
from mjsoft.logs.reader import LogError, LogReader

SKIPPED_BY_DEFAULT = ("/scene/arm", "/scene/actuators", "/tf", "/mujoco/keyframe")
FORMATS = (".npz", ".parquet")


def export(reader: LogReader, out: str | Path, topics: list[str] | None = None,
           start: float | None = None, end: float | None = None,
           derived: bool = False) -> tuple[Path, dict[str, int]]:
    """Write the chosen topics (default: every numeric one) between start and end (s, inclusive).

    With `derived`, the display channels recomputed at every recorded step (mjsoft.logs.derive)
    are added as `/derived/<topic>`. Returns the path written and the rows kept per topic.
    """
    out = Path(out)
    if out.suffix not in FORMATS:
        raise UsageError(f"--export: {out}: the file name must end in .npz or .parquet")
    if start is not None and end is not None and end < start:
        raise UsageError(f"--end ({end:g} s) is before --start ({start:g} s)")
    available = [c.topic for c in reader.channels()]
    if topics:
        unknown = [t for t in topics if t not in available]
        if unknown:
            raise UsageError(f"--topics: {', '.join(unknown)} not in the log (topics: {', '.join(available)})")
        chosen = list(topics)
    else:
        chosen = [t for t in available if t not in SKIPPED_BY_DEFAULT]
    tables: dict[str, dict[str, np.ndarray]] = {}
    for topic in chosen:
        columns = reader.arrays(topic)
        # Compare integer nanoseconds, as the log stamps them, so that every topic cuts the same rows.
        stamp = np.rint(columns["time"] * 1e9)
        keep = np.ones(len(stamp), dtype=bool)
        if start is not None:
            keep &= stamp >= np.rint(start * 1e9)
        if end is not None:
            keep &= stamp <= np.rint(end * 1e9)
        tables[topic] = {name: values[keep] for name, values in columns.items()
                         if values.dtype != object}
    if derived:
        from mjsoft.logs.derive import DERIVED, derive

        wanted = [t for t in DERIVED if not topics or t in topics]
        for topic, columns in derive(reader, start, end).items():
            if topic in wanted:
                tables[f"/derived{topic}"] = columns
    if not any(len(t["time"]) for t in tables.values()):
        raise UsageError(_nothing_to_export(reader, chosen, start, end))
    meta = _metadata(reader)
    if out.suffix == ".npz":
        _write_npz(out, tables, meta)
    else:
        _write_parquet(out, tables, meta)
    return out, {topic: len(t["time"]) for topic, t in tables.items()}


def _nothing_to_export(reader: LogReader, topics: list[str], start: float | None, end: float | None) -> str:
    """The one-line reason an export would be empty: the window, or a log with nothing readable."""
    spans = [(c.first, c.last) for c in reader.channels() if c.topic in topics and c.first is not None]
    rows, _, last = reader.recorded()
    if not spans:
        unfinished = "" if reader.complete else " (the writer did not finish it)"
        return f"--export: {reader.path} holds no data on {', '.join(topics) or 'any topic'}{unfinished}"
    low = min(a for a, _ in spans)
    high = max([b for _, b in spans] + ([last] if last is not None else []))
    window = f"{'the start' if start is None else f'{start:g} s'} to {'the end' if end is None else f'{end:g} s'}"
    return f"--start/--end: nothing logged from {window} (the log's readable part spans {low:g} to {high:g} s)"


def _metadata(reader: LogReader) -> dict[str, str]:
    meta = {"log": str(reader.path), "run": json.dumps(reader.run()),
            "versions": json.dumps(reader.metadata().get("mjsoft.versions", {}))}
    try:
        meta["spec.toml"] = reader.attachment("spec.toml").decode()
    except LogError:
        pass
    return meta


def _key(topic: str) -> str:
    return topic.strip("/")


def _write_npz(out: Path, tables, meta) -> None:
    arrays = {f"{_key(topic)}/{name}": values for topic, columns in tables.items() for name, values in columns.items()}
    arrays.update({f"meta/{k}": np.array(v) for k, v in meta.items()})
    with atomic_output(out) as f:
        np.savez_compressed(f, **arrays)


def _write_parquet(out: Path, tables, meta) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise MissingDependency("Parquet export needs pyarrow: pip install 'mjsoft[parquet]' "
                                "(or export to .npz, which needs nothing more)") from None
    stamps = {topic: np.rint(columns["time"] * 1e9).astype(np.int64) for topic, columns in tables.items()}
    all_stamps = np.unique(np.concatenate(list(stamps.values()))) if stamps else np.zeros(0, np.int64)
    fields = {"time": pa.array(all_stamps * 1e-9)}
    for topic, columns in tables.items():
        rows = np.searchsorted(all_stamps, stamps[topic])
        present = np.zeros(len(all_stamps), dtype=bool)
        present[rows] = True
        for name, values in columns.items():
            if name == "time":
                continue
            flat = values.reshape(len(values), -1)
            for i in range(flat.shape[1]):
                column = np.full(len(all_stamps), np.nan)
                column[rows] = flat[:, i]
                label = f"{_key(topic)}/{name}" + (f"/{i}" if values.ndim > 1 else "")
                fields[label] = pa.array(column, mask=~present)
    table = pa.table(fields).replace_schema_metadata({f"mjsoft.{k}": v for k, v in meta.items()})
    with atomic_output(out) as f:
        pq.write_table(table, f, compression="zstd")
