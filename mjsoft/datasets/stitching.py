"""Algorithm 1 of 001: training sweeps stitched from random pieces of recorded sweeps.

Each generated sweep is built left to right: from the current position, a piece length is drawn
from `pieces` (fractions of a sweep: 20, 30 or 40 %), then a recorded sweep, and that sweep's
samples over [start, start + length) are copied into the same positions, the last piece cut
short at the end. Pieces keep their place in the sweep (a piece from 40-60 % of a recorded
sweep lands at 40-60 %), and they are joined without smoothing, which is what makes them look
like the disturbances of real sweeps (001, III-A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PIECES = (0.2, 0.3, 0.4)


@dataclass(frozen=True)
class StitchPlan:
    """Where every piece of every generated sweep comes from; -1 pads unused piece slots."""

    source: np.ndarray  # (n, max_pieces) index of the recorded sweep
    start: np.ndarray  # (n, max_pieces) first sample of the piece
    end: np.ndarray  # (n, max_pieces) one past its last sample
    length: int  # samples per sweep

    def apply(self, recorded: np.ndarray) -> np.ndarray:
        """Stitch an array of recorded sweeps (recorded, samples, ...) into (n, samples, ...)."""
        recorded = np.asarray(recorded)
        if recorded.shape[1] != self.length:
            raise ValueError(f"recorded sweeps have {recorded.shape[1]} samples, the plan {self.length}")
        out = np.empty((self.source.shape[0],) + recorded.shape[1:], dtype=recorded.dtype)
        for i in range(self.source.shape[0]):
            for src, a, b in zip(self.source[i], self.start[i], self.end[i]):
                if src < 0:
                    break
                out[i, a:b] = recorded[src, a:b]
        return out


def piece_lengths(length: int, pieces=PIECES) -> list[int]:
    """Piece lengths in samples for a sweep of `length` samples (each at least one sample)."""
    return [max(1, int(round(p * length))) for p in pieces]


def stitch_plan(n_recorded: int, length: int, n: int, rng: np.random.Generator, pieces=PIECES) -> StitchPlan:
    """Draw the pieces of `n` stitched sweeps of `length` samples from `n_recorded` recorded ones."""
    if n_recorded < 1:
        raise ValueError("stitching needs at least one recorded sweep")
    lengths = piece_lengths(length, pieces)
    slots = math.ceil(length / min(lengths))
    source = np.full((n, slots), -1, dtype=np.int64)
    start = np.full((n, slots), -1, dtype=np.int64)
    end = np.full((n, slots), -1, dtype=np.int64)
    for i in range(n):
        at, k = 0, 0
        while at < length:
            size = lengths[int(rng.integers(len(lengths)))]  # len <-R- seg_len
            seq = int(rng.integers(n_recorded))  # seq <-R- recorded
            stop = min(at + size, length)  # cut the last piece short
            source[i, k], start[i, k], end[i, k] = seq, at, stop
            at, k = stop, k + 1
    return StitchPlan(source=source, start=start, end=end, length=length)


def stitch(recorded: np.ndarray, n: int, rng: np.random.Generator, pieces=PIECES) -> tuple[np.ndarray, StitchPlan]:
    """Algorithm 1: `n` training sweeps from `recorded` (recorded, samples, ...), and where each piece came from."""
    recorded = np.asarray(recorded)
    plan = stitch_plan(recorded.shape[0], recorded.shape[1], n, rng, pieces)
    return plan.apply(recorded), plan
