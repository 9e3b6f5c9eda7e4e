"""The last word on every command: finite and within [0, rating], whatever came before.

001 (III-B): "since the actuator upper bound pressure ratings are known, we can guarantee a safe
control input". Every controller's command passes through `bound`, which

- replaces a non-finite entry by the safe command for that actuator: the pressure it already
  has (a closed valve: hold), else the last command given, else zero (vent);
- clips every entry into [0, rating];

and says what it did. Reasons are one line each, starting with what they are about
("observation:", "goal:", "calibration:", "command:"), for a caller to read and for the log.
"""

from __future__ import annotations

import numpy as np

# Clipping by less than this (Pa) is rounding, not a fault worth a reason.
CLIP_SLACK = 1e-6


def _as_pressures(values, ratings: np.ndarray) -> np.ndarray:
    """`values` as one float per actuator, NaN wherever it is not a pressure within [0, rating]."""
    try:
        v = np.array(values, dtype=float)
    except (TypeError, ValueError):
        return np.full(ratings.shape, np.nan)
    if v.shape != ratings.shape:
        return np.full(ratings.shape, np.nan)
    with np.errstate(invalid="ignore"):
        v[~((v >= 0.0) & (v <= ratings))] = np.nan  # NaN fails both
    return v


def safe_command(ratings: np.ndarray, held=None, last=None) -> np.ndarray:
    """Per actuator: hold (its actual pressure, where valid), else its last command, else vent (0)."""
    out = np.zeros(ratings.shape)
    for candidate in (last, held):  # later candidates win where valid
        if candidate is not None:
            v = _as_pressures(candidate, ratings)
            good = np.isfinite(v)
            out[good] = v[good]
    return out


def bound(command, ratings: np.ndarray, fallback) -> tuple[np.ndarray, list[str]]:
    """(command within [0, rating] and finite, reasons). `fallback()` gives the safe command
    (safe_command), asked for only when an entry is not finite or the command is not one per actuator."""
    try:
        u = np.array(command, dtype=float)
    except (TypeError, ValueError):
        return fallback(), [f"command: not numbers ({type(command).__name__}), holding"]
    if u.shape != ratings.shape:
        return fallback(), [f"command: shape {u.shape}, the arm has {ratings.shape[0]} actuators; holding"]
    if (u >= 0.0).all() and (u <= ratings).all():  # the usual case (a NaN fails it)
        return u, []
    reasons = []
    bad = ~np.isfinite(u)
    if bad.any():
        u[bad] = fallback()[bad]
        reasons.append(f"command: actuators {np.flatnonzero(bad).tolist()} not finite, holding them")
    over, under = u > ratings + CLIP_SLACK, u < -CLIP_SLACK
    if over.any():
        reasons.append(f"command: actuators {np.flatnonzero(over).tolist()} above their rating, clipped")
    if under.any():
        reasons.append(f"command: actuators {np.flatnonzero(under).tolist()} below zero, clipped")
    np.clip(u, 0.0, ratings, out=u)
    return u, reasons


__all__ = ["CLIP_SLACK", "bound", "safe_command"]
