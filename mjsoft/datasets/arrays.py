"""The compact array files of a dataset: one .npz per split, written so that the same data gives
the same bytes (fixed member order and timestamps, no compression), and atomically.

One row per (sweep, swept segment). Per row:
    id             sweep id "CONFIG/KEY/SPLIT/INDEX" (KEY names the swept segments: s0, s1, s0+1+2)
    configuration  index into manifest["configurations"]
    segment        the row's segment (its actuator `protocol.actuator` was swept)
    width          that segment's width (m): the load model is one network per width
    load_case      index into manifest["load_cases"] (configuration, segment)
    index          sweep index within (configuration, key, split)
    spec_hash      hash of the sweep's randomized arm spec (the spec attached to its log)
Per row and sample (rows, samples):
    time           s, from the start of the sweep
    command        commanded pressure of the swept actuator (Pa)
    pressure       its actual pressure, after the supply lag (Pa)
    u              its sensor-read pressure: actual + offset + noise (Pa): 001's input u
    kappa          the segment's curvature from noisy markers (1/m, signed on planar segments)
    kappa_true     the same without noise
    arc_length     the segment's arc length from noisy markers (m)
    bending_plane  its bending-plane angle from noisy markers (rad; 0 on planar segments)
Per row, sample and arm segment (rows, samples, max segments; NaN past the arm's last segment):
    kappa_arm, kappa_arm_true
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import numpy as np

from mjsoft.files import atomic_output

SAMPLE_FIELDS = ("time", "command", "pressure", "u", "kappa", "kappa_true", "arc_length", "bending_plane")
ARM_FIELDS = ("kappa_arm", "kappa_arm_true")
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


def write_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """np.savez, but deterministic (sorted members, fixed timestamps) and atomic (temp + rename)."""
    with atomic_output(path) as f:
        with zipfile.ZipFile(f, "w", compression=zipfile.ZIP_STORED) as z:
            for name in sorted(arrays):
                buf = io.BytesIO()
                np.lib.format.write_array(buf, np.ascontiguousarray(arrays[name]), version=(1, 0),
                                          allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_TIME)
                info.external_attr = 0o644 << 16
                z.writestr(info, buf.getvalue())


def read_npz(path: str | Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def empty_rows(samples: int, max_segments: int) -> dict[str, np.ndarray]:
    out = {name: np.zeros((0, samples)) for name in SAMPLE_FIELDS}
    out.update({name: np.zeros((0, samples, max_segments)) for name in ARM_FIELDS})
    out.update(id=np.zeros(0, dtype="<U1"), configuration=np.zeros(0, np.int16), segment=np.zeros(0, np.int16),
               width=np.zeros(0), load_case=np.zeros(0, np.int16), index=np.zeros(0, np.int32),
               spec_hash=np.zeros(0, dtype="<U16"))
    return out


def stack_rows(rows: list[dict], samples: int, max_segments: int) -> dict[str, np.ndarray]:
    """Rows (dicts of per-row values) -> the column arrays of a split file, in the given order."""
    if not rows:
        return empty_rows(samples, max_segments)
    out = {name: np.stack([r[name] for r in rows]) for name in SAMPLE_FIELDS + ARM_FIELDS}
    out["id"] = np.array([r["id"] for r in rows], dtype=str)
    out["configuration"] = np.array([r["configuration"] for r in rows], dtype=np.int16)
    out["segment"] = np.array([r["segment"] for r in rows], dtype=np.int16)
    out["width"] = np.array([r["width"] for r in rows], dtype=np.float64)
    out["load_case"] = np.array([r["load_case"] for r in rows], dtype=np.int16)
    out["index"] = np.array([r["index"] for r in rows], dtype=np.int32)
    out["spec_hash"] = np.array([r["spec_hash"] for r in rows], dtype="<U16")
    return out
