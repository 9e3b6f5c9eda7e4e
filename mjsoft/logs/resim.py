"""Re-simulating a log: every recorded step's full state, from its keyframes and controls.

A log stores the inputs of every step (the controls, mj_getState(control_spec), and how many
mj_step calls each recorded row stands for) and full states only at keyframes: the first row,
every Recorder.keyframe_interval of simulated time, wherever the run jumped, and the last row.
MuJoCo is deterministic: the model rebuilt from the log's spec.toml (the exact SI values),
restarted from a keyframe (mjSTATE_INTEGRATION, the solver's warm start included) and driven by
the logged controls gives every state of the run, bit for bit on the same MuJoCo build and
platform. `Replay` restarts from every keyframe, so a reader that wants the state at some
instant re-simulates at most one keyframe interval, and a build that differs in its last bits
drifts for one interval at most. `mjsoft replay --check` (mjsoft.logs.replay) compares the
re-simulated states with the logged ones at every keyframe and at the end.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import mujoco
import numpy as np
from mujoco import rollout

from mjsoft.logs.reader import Inputs, Keyframe, LogError, LogReader, States, read_model
from mjsoft.logs.recorder import model_digest

S = mujoco.mjtState
# mujoco.rollout keeps every state of a stretch in memory (steps x state doubles): past this many
# steps between two keyframes (a format-2 log, or a long stretch of one), a Python loop of
# mj_step re-simulates instead (as exact, a little slower).
ROLLOUT_MAX_STEPS = 200_000


@dataclass(frozen=True)
class Stretch:
    """Rows re-simulated from one restart keyframe: `rows` after it, up to the next restart (that
    one included when steps lead to it, so that it can be compared)."""

    start: Keyframe
    rows: range


@dataclass
class Resimulated:
    state: np.ndarray  # (rows, state size): every row re-simulated (restart rows: their keyframe)
    logged: dict[int, np.ndarray]  # row -> the logged state to compare with (keyframes, stored states)
    steps: int  # mj_step calls
    methods: set[str]
    notes: list[str]


class Replay:
    """One log's run, re-simulated on demand. `model`/`data` may be given (an ArmSim's, to read
    with its readings); by default the log's own (mjsoft.logs.reader.read_model: its model.mjb, or
    rebuilt from spec.toml)."""

    def __init__(self, reader: LogReader, *, inputs: Inputs | None = None, model: mujoco.MjModel | None = None,
                 data: mujoco.MjData | None = None):
        self.reader = reader
        self.inputs = inputs if inputs is not None else reader.inputs()
        info = reader.recorder()
        self.model = model if model is not None else read_model(reader)
        self.data = data if data is not None else mujoco.MjData(self.model)
        m = self.model
        logged_digest = info.get("model_sha256")
        self.model_identical = None if not logged_digest else model_digest(m) == logged_digest
        for key, value in (("nq", m.nq), ("nv", m.nv), ("na", m.na), ("nu", m.nu)):
            if int(info[key]) != value:
                raise LogError(f"{reader.path}: the model rebuilt from the log has {key} = {value}, "
                               f"the log {info[key]}")
        self.n_state = mujoco.mj_stateSize(m, self.inputs.state_spec)
        if self.n_state != int(info["state_size"]) or (mujoco.mj_stateSize(m, self.inputs.control_spec)
                                                       != self.inputs.control.shape[1]):
            raise LogError(f"{reader.path}: state rows do not match the rebuilt model")
        self._scratch = mujoco.MjData(m)
        self.stretches = self._plan()

    # --- the plan ----------------------------------------------------------------------------

    def _plan(self) -> list[Stretch]:
        inputs, path = self.inputs, self.reader.path
        if not inputs.rows:
            return []
        restarts = [k for k in inputs.keyframes if k.restart]
        if not restarts or restarts[0].row != 0:
            raise LogError(f"{path}: no keyframe at the first recorded step: cannot restart the simulation")
        starts = {k.row for k in restarts}
        jumps = [int(r) for r in np.flatnonzero(inputs.steps == 0) if int(r) not in starts]
        if jumps:
            raise LogError(f"{path}: the run jumped at row {jumps[0]} and the log has no keyframe of it")
        out = []
        for k, following in zip(restarts, restarts[1:] + [None]):
            if following is None:
                last = inputs.rows - 1
            else:
                last = following.row if inputs.steps[following.row] > 0 else following.row - 1
            out.append(Stretch(k, range(k.row + 1, last + 1)))
        return out

    def _restart(self, key: Keyframe) -> None:
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, key.state, key.spec)

    def logged_state(self, key: Keyframe) -> np.ndarray:
        """A keyframe's state in the rows' layout (state_spec)."""
        if key.spec == self.inputs.state_spec:
            return key.state
        mujoco.mj_resetData(self.model, self._scratch)
        mujoco.mj_setState(self.model, self._scratch, key.state, key.spec)
        out = np.empty(self.n_state)
        mujoco.mj_getState(self.model, self._scratch, out, self.inputs.state_spec)
        return out

    def state(self) -> np.ndarray:
        """The full state (state_spec) of `data` now."""
        out = np.empty(self.n_state)
        mujoco.mj_getState(self.model, self.data, out, self.inputs.state_spec)
        return out

    # --- every row at once --------------------------------------------------------------------

    def simulate(self, method: str = "auto", progress=None) -> Resimulated:
        """Re-simulate every stretch. method: "rollout" (mujoco.rollout, in C), "loop" (mj_step from
        Python) or "auto". progress(done_steps, total_steps) is called after each stretch."""
        inputs, m = self.inputs, self.model
        out = np.empty((inputs.rows, self.n_state))
        logged: dict[int, np.ndarray] = {}
        if inputs.stored is not None:
            logged.update(enumerate(inputs.stored))
        for k in inputs.keyframes:
            logged[k.row] = self.logged_state(k)
        total = int(inputs.steps[1:].sum())
        done, used, notes = 0, set(), []
        defaults_spec = int(S.mjSTATE_USER) & ~inputs.control_spec
        defaults = np.empty(mujoco.mj_stateSize(m, defaults_spec))
        mujoco.mj_resetData(m, self._scratch)
        mujoco.mj_getState(m, self._scratch, defaults, defaults_spec)
        others = np.empty_like(defaults)
        for stretch in self.stretches:
            self._restart(stretch.start)
            if not inputs.steps[stretch.start.row]:  # else the stretch before re-simulated it (to compare)
                mujoco.mj_getState(m, self.data, out[stretch.start.row], inputs.state_spec)
            rows = stretch.rows
            steps = inputs.steps[rows.start:rows.stop]
            mujoco.mj_getState(m, self.data, others, defaults_spec)
            inputs_default = bool(np.array_equal(others, defaults))
            how = method
            if how == "auto":
                fits = steps.sum() <= ROLLOUT_MAX_STEPS and inputs.state_spec == int(S.mjSTATE_FULLPHYSICS)
                how = "rollout" if inputs_default and fits else "loop"
            if how == "rollout" and not inputs_default:
                note = "a keyframe holds applied forces outside the logged controls: re-simulated in a loop"
                if note not in notes:
                    notes.append(note)
                how = "loop"
            if len(rows):
                if how == "rollout" and not self._rollout(rows, steps, out):
                    note = ("the run diverged (mujoco.rollout stops advancing there; the run's mj_step did not): "
                            "re-simulated in a loop")
                    if note not in notes:
                        notes.append(note)
                    self._restart(stretch.start)
                    how = "loop"
                if how == "loop":
                    self._loop(rows, steps, out)
                used.add(how)
            done += int(steps.sum())
            if progress is not None:
                progress(done, total)
        return Resimulated(out, logged, done, used, notes)

    def _rollout(self, rows: range, steps: np.ndarray, out: np.ndarray) -> bool:
        """False when mujoco.rollout stopped at a divergence (it then repeats the last state)."""
        inputs, m, d = self.inputs, self.model, self.data
        initial = np.empty(mujoco.mj_stateSize(m, int(S.mjSTATE_FULLPHYSICS)))
        mujoco.mj_getState(m, d, initial, int(S.mjSTATE_FULLPHYSICS))
        # The controls of row i drove every step from row i-1 to row i.
        controls = np.repeat(inputs.control[rows.start:rows.stop], steps, axis=0)
        result, _ = rollout.rollout(m, d, initial, controls[None], control_spec=inputs.control_spec,
                                    initial_warmstart=d.qacc_warmstart.copy()[None])
        times = np.concatenate([[initial[0]], result[0, :, 0]])
        if not np.all(np.diff(times) > 0):
            return False
        out[rows.start:rows.stop] = result[0, np.cumsum(steps) - 1]
        return True

    def _loop(self, rows: range, steps: np.ndarray, out: np.ndarray) -> None:
        inputs, m, d = self.inputs, self.model, self.data
        for i, n in zip(rows, steps.tolist()):
            mujoco.mj_setState(m, d, inputs.control[i], inputs.control_spec)
            mujoco.mj_step(m, d, nstep=n)
            mujoco.mj_getState(m, d, out[i], inputs.state_spec)

    def states(self) -> States:
        """Every row's full state: the logged one where the log has it (keyframes, stored states),
        re-simulated elsewhere."""
        inputs = self.inputs
        result = self.simulate()
        for row, state in result.logged.items():
            result.state[row] = state
        return States(inputs.state_spec, inputs.control_spec, result.state, inputs.control, inputs.keyframes)

    # --- row by row ---------------------------------------------------------------------------

    def rows(self, start: float | None = None, end: float | None = None) -> Iterator[int]:
        """Put `data` at each recorded row's state in turn, for rows with time in [start, end] (s,
        inclusive, compared in whole nanoseconds as the log stamps them), and yield the row.

        Re-simulation starts at the last keyframe before the window. `data` is as the run left it
        after mj_step (the warm start included): mj_forward on it gives the run's own readings, and
        leaves the trajectory unchanged.
        """
        inputs, m, d = self.inputs, self.model, self.data
        if not inputs.rows:
            return
        low = -np.inf if start is None else round(start * 1e9)
        high = np.inf if end is None else round(end * 1e9)
        times = np.rint(inputs.approximate_times() * 1e9)
        near = np.flatnonzero((times >= low - 1e3) & (times <= high + 1e3))  # to 1 us, then exactly
        if not len(near):
            return
        first, last = int(near[0]), int(near[-1])
        for stretch, following in zip(self.stretches, self.stretches[1:] + [None]):
            stop = inputs.rows if following is None else following.start.row
            if stop <= first:
                continue
            if stretch.start.row > last:
                return
            self._restart(stretch.start)
            row = stretch.start.row
            while True:
                if row >= first and low <= round(d.time * 1e9) <= high:
                    yield row
                row += 1
                if row >= stop or row > last:
                    break
                mujoco.mj_setState(m, d, inputs.control[row], inputs.control_spec)
                mujoco.mj_step(m, d, nstep=int(inputs.steps[row]))
