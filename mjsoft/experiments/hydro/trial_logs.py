"""The MCAP log of each trial: one file per trial in the run directory, through the one LogWriter
and Recorder, recorded by the rollout loop from the zeroing on."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mjsoft.build.generator import arm_mjcf
from mjsoft.experiments.hydro.reading import Trial
from mjsoft.logs import LogWriter, Recorder
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.arm import ArmSpec


@dataclass(frozen=True)
class TrialLogs:
    """Where trial logs go: one MCAP per trial in `directory`; the state at every step, the display
    channels at every `every`-th step."""

    directory: Path
    every: int = 25


class TrialLog:
    """The log of one trial: `recorder` goes to the rollout; `close` adds the trial's reading."""

    def __init__(self, sim: ArmSim, path: Path, arm: ArmSpec, config: dict, seed: int, every: int):
        self.writer = LogWriter(path, spec=arm, mjcf=arm_mjcf(arm), command="experiment hydro", config=config,
                                seed=seed)
        self.recorder = Recorder(sim, self.writer, every=every)

    def close(self, trial: Trial) -> Path:
        return self.writer.close(summary=trial.as_dict())

    def abandon(self) -> None:
        self.writer.abandon()
