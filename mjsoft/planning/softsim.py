"""000's SoftSim arms (its "Simulation Results" columns) and the arm a planning command names.

000 tabulates four three-segment arms by thickness and maximum curvature: 5.0, 4.0, 3.0 and
1.8 cm with 0.044, 0.055, 0.073 and 0.122 1/cm (kappa_max t = 0.22 for each: the same actuator
strain; the reference arms' spec is tuned to the same number, models/80-65-50.toml). 000 gives no
segment lengths; these arms take 0.24 m, 001's segments and the reference arms'.
"""

from __future__ import annotations

from mjsoft.errors import UsageError
from mjsoft.planning.arm import PlanarArm
from mjsoft.spec.reference import load_arm

# thickness (m), maximum curvature (1/m), successful plans, share of the feasible problems
PAPER = (
    (0.050, 4.4, 40, 0.952),
    (0.040, 5.5, 39, 0.929),
    (0.030, 7.3, 41, 0.976),
    (0.018, 12.2, 39, 0.929),
)
SEGMENT_LENGTHS = (0.24, 0.24, 0.24)
SOFTSIM_ARMS = {f"softsim-{t * 100:.1f}": (t, k) for t, k, _, _ in PAPER}


def softsim_arm(thickness: float, max_curvature: float, lengths=SEGMENT_LENGTHS) -> PlanarArm:
    return PlanarArm(tuple(lengths), thickness, max_curvature)


def planar_arm(name: str):
    """(PlanarArm, spec or None): one of 000's arms by name (softsim-5.0 ... softsim-1.8, no
    spec: they exist only in the plane), or a planar reference arm or spec file."""
    if name in SOFTSIM_ARMS:
        return softsim_arm(*SOFTSIM_ARMS[name]), None
    if name.startswith("softsim"):
        raise UsageError(f"{name}: 000's arms are {', '.join(SOFTSIM_ARMS)}")
    spec = load_arm(name)
    return PlanarArm.from_spec(spec), spec
