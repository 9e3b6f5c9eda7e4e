"""Re-simulate a log and measure how far the result is from what was logged.

The model is rebuilt from the log's spec.toml (the exact SI values; model.xml rounds to six
digits), or loaded from its model.mjb where the run was a task scene (mjsoft.envs); the
simulation is restarted from each keyframe (the exact mjSTATE_INTEGRATION state, solver warm
start included) and driven with the logged controls (mjsoft.logs.resim). The state
re-simulated up to each keyframe that steps lead to (the periodic ones and the last row's) is
compared with the keyframe, and with every row's state where the log keeps it (format 2, or
states="every_step"). On the same build and platform every state comes out bit for bit equal,
so any deviation means the run depended on something the log does not hold (a model changed
after it was built, forces applied outside the logged controls, a different MuJoCo) and the
check says so.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from mjsoft.logs.reader import LogError, LogReader
from mjsoft.logs.resim import Replay


@dataclass
class CheckResult:
    steps: int  # steps re-simulated
    rows: int  # recorded rows (each one step, or several when record() followed run())
    compared: int  # logged states compared with their re-simulation (keyframes, stored states)
    keyframes: int
    max_deviation: dict[str, float]  # largest |re-simulated - logged| of time, qpos, qvel, act
    worst_row: int | None  # first row with the largest deviation (None when all equal)
    worst_time: float | None
    model_identical: bool | None  # rebuilt model's MJB digest equals the logged one (None: not logged)
    wall: float  # s spent re-simulating
    cpu: float  # CPU s spent re-simulating
    run_wall: float | None  # s the logged run took between its first and last record, if known
    method: str
    notes: list[str] = field(default_factory=list)

    @property
    def largest(self) -> float:
        return max(self.max_deviation.values(), default=0.0)


def check(path, *, method: str = "auto", progress=None) -> CheckResult:
    """Re-simulate the log at `path` from its spec, keyframes and controls; compare with every
    logged state that steps lead to.

    method: "rollout" (mujoco.rollout, in C), "loop" (mj_step from Python) or "auto".
    progress(done_steps, total_steps) is called between stretches when given.
    """
    reader = path if isinstance(path, LogReader) else LogReader(path)
    replay = Replay(reader)
    inputs = replay.inputs
    notes = []
    if reader.problem:
        notes.append(reader.problem)
    if not inputs.rows:
        raise LogError(f"{reader.path}: no recorded steps to re-simulate")
    if replay.model_identical is False:
        notes.append("the model rebuilt from the log differs from the one that ran (its MJB digest differs): "
                     "the run changed the model after building it, or another MuJoCo built it")
    start, cpu = time.perf_counter(), time.process_time()
    result = replay.simulate(method, progress)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    notes += result.notes
    # Logged states that steps lead to (not the start, nor a jump: those are where it restarts).
    compared = sorted(row for row in result.logged if inputs.steps[row] > 0)
    if not any(k.reason == "end" for k in inputs.keyframes) and inputs.stored is None:
        after = inputs.rows - 1 - max((k.row for k in inputs.keyframes), default=0)
        if after > 0:
            notes.append(f"the log ends without its last state (the writer did not finish it): the last {after} "
                         f"rows were re-simulated but could not be compared")
    logged = np.array([result.logged[r] for r in compared]).reshape(len(compared), replay.n_state)
    deviation, worst = _compare(logged, result.state[compared], replay.model)
    worst_row = None if worst is None else compared[worst]
    run_wall = None
    stats = reader.metadata().get("mjsoft.recorder.end")
    if stats and stats.get("wall_s"):
        run_wall = float(stats["wall_s"])
    return CheckResult(steps=result.steps, rows=inputs.rows, compared=len(compared), keyframes=len(inputs.keyframes),
                       max_deviation=deviation, worst_row=worst_row,
                       worst_time=None if worst_row is None else float(result.state[worst_row, 0]),
                       model_identical=replay.model_identical, wall=wall, cpu=cpu, run_wall=run_wall,
                       method="+".join(sorted(result.methods)) or "none", notes=notes)


def _compare(logged: np.ndarray, resim: np.ndarray, model) -> tuple[dict[str, float], int | None]:
    nq, nv, na = model.nq, model.nv, model.na
    parts = {"time": slice(0, 1), "qpos": slice(1, 1 + nq), "qvel": slice(1 + nq, 1 + nq + nv),
             "act": slice(1 + nq + nv, 1 + nq + nv + na)}
    with np.errstate(invalid="ignore"):
        diff = np.abs(resim - logged)
    # NaN where both are NaN is agreement (a run that diverged the same way); one-sided NaN is not.
    both_nan = np.isnan(resim) & np.isnan(logged)
    diff = np.where(both_nan, 0.0, np.where(np.isnan(diff), np.inf, diff))
    deviation = {name: float(diff[:, cols].max(initial=0.0)) for name, cols in parts.items()}
    per_row = diff.max(axis=1, initial=0.0)
    worst = float(per_row.max(initial=0.0))
    return deviation, (None if worst == 0.0 else int(np.argmax(per_row)))
