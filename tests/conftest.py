import dataclasses
import signal
from pathlib import Path

import pytest

from mjsoft.spec.arm import MediumSpec, load_spec

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"


def reference(name: str):
    return load_spec(MODELS / f"{name}.toml")


def in_medium(spec, kind: str):
    return spec.replace(medium=MediumSpec.named(kind))


def with_timestep(spec, timestep: float, integrator: str | None = None):
    sim = dataclasses.replace(spec.simulation, timestep=timestep,
                              integrator=integrator or spec.simulation.integrator)
    return spec.replace(simulation=sim)


@pytest.fixture
def tmp_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def default_sigint() -> None:
    """preexec_fn of a subprocess a test interrupts with SIGINT: a shell starts a background job
    (pytest ... &, nohup) with SIGINT ignored, a child inherits that, and Python installs its
    KeyboardInterrupt handler only where SIGINT is at its default."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
