"""mjsoft: a MuJoCo testbed for soft, tapered, staged robot arms underwater.

The library API a notebook uses directly:

    from mjsoft import load_spec, ArmSim, PSI
    sim = ArmSim(load_spec("models/80-65-50.toml"))
"""

__version__ = "0.1.0"

from mjsoft.spec import ArmSpec, SpecError, load_spec, save_spec  # noqa: E402
from mjsoft.units import PSI  # noqa: E402
from mjsoft.sim import ArmSim, SimulationUnstable  # noqa: E402

__all__ = ["ArmSim", "ArmSpec", "PSI", "SimulationUnstable", "SpecError", "load_spec", "save_spec", "__version__"]
