"""The load model a controller adds to the quasistatic model, and the calibration that picks its state.

001's control input for a segment of width t in load state s is (eq. 2)

    u_t = P_qs(kappa, t) + P_load_t(s, kappa)

with s chosen once per arm by a calibration (001: one sweep of the base segment classified by
an LSTM) and kept for the whole experiment, even when it is wrong. A load model is anything
with

    pressure(load_state, kappa) -> u     (Pa, vectorized over kappa)

giving the input pressure u of eq. 2 for the segment at centre-line curvature kappa (1/m,
>= 0: towards the pressurized actuator, the side 001's sweeps drive), P_qs included. Issue 12's
network adds its learned P_load to P_qs; its curve and surface fits give u directly. The
controller (mjsoft.control.laws.QuasistaticLoad) asks it for |kappa| and puts u on the actuator
that P_qs pressurizes: a planar arm hanging down is mirror-symmetric, so the other side needs the
same. One load model serves every segment of its width; `load_state` is whatever the model
takes (issue 12 documents its encoding), and the controller passes it through unread.

A calibration is a function of the arm (the spec of the arm to be controlled) returning a
`LoadCalibration`: one load state per segment, None for a segment the model leaves out (001's
tip segments carry no load).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

from mjsoft.spec.arm import ArmSpec


@runtime_checkable
class LoadModel(Protocol):
    """u = P_qs + P_load for one segment width: `pressure(load_state, kappa)` in Pa, vectorized."""

    def pressure(self, load_state: Any, kappa: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class LoadCalibration:
    """The load state of every segment, chosen once and kept (None: no load model for that segment).

    source: what chose them ("lstm", "ground truth", ...); detail: anything worth logging about
    how (class probabilities, the sweep's log), JSON-serializable.
    """

    states: tuple[Any, ...]
    source: str
    detail: dict = field(default_factory=dict)

    def describe(self) -> dict:
        return {"states": [None if s is None else str(s) for s in self.states], "source": self.source,
                "detail": self.detail}


# A calibration: the arm in, its load states out (run once per arm, e.g. a sweep and a classifier).
Calibration = Callable[[ArmSpec], LoadCalibration]


__all__ = ["Calibration", "LoadCalibration", "LoadModel"]
