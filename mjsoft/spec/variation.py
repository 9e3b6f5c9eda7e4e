"""Seeded manufacturing spread: a perturbed copy of an arm spec.

001 attributes the spread between sweeps to the accumulator tube, friction and manufacturing
imperfection. `randomize` draws, per segment and independently, relative changes of the
actuator strength and stiffness, the masses, the damping and the pressure lag, and an absolute
shift of the actuator offset, each uniform within the `Variation` bounds. The same seed always
gives the same arm, bit for bit.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mjsoft.spec.arm import ArmSpec, SpecError, quantity


@dataclass(frozen=True)
class Variation:
    """Half-widths of the uniform spread; relative (0.1 = +-10 %) except `offset` (m)."""

    stiffness: float = quantity("", ">=0", 0.10, doc="passive, body and backbone stiffness")
    area: float = quantity("", ">=0", 0.05, doc="actuator effective area (pressure force)")
    mass: float = quantity("", ">=0", 0.05, doc="every density and lumped mass")
    damping: float = quantity("", ">=0", 0.20, doc="Kelvin-Voigt damping times")
    lag: float = quantity("", ">=0", 0.20, doc="pressure lag")
    offset: float = quantity("length", ">=0", 0.001, doc="actuator offset from the centre line")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name != "offset" and not 0 <= value < 1:
                raise SpecError(f"variation.{f.name}: must be in [0, 1), got {value:g}")
            if f.name == "offset" and value < 0:
                raise SpecError(f"variation.offset: must be >= 0 m, got {value:g}")


NO_VARIATION = Variation(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def randomize(spec: ArmSpec, seed: int | np.random.SeedSequence, variation: Variation = Variation()) -> ArmSpec:
    """A copy of `spec` with every segment perturbed within `variation`, reproducibly from `seed`."""
    rng = np.random.default_rng(seed)
    segments = []
    for seg in spec.segments:
        # Draw every factor, in a fixed order, whether or not its bound is zero: the draws of a
        # seed then do not shift when one bound changes.
        u = [float(v) for v in rng.uniform(-1.0, 1.0, size=6)]
        stiff = 1.0 + variation.stiffness * u[0]
        area = 1.0 + variation.area * u[1]
        mass = 1.0 + variation.mass * u[2]
        damp = 1.0 + variation.damping * u[3]
        lag = 1.0 + variation.lag * u[4]
        # actuator_offset 0 means "width / 2" on planar arms: keep that when nothing moves it.
        offset = seg.offset + variation.offset * u[5] if variation.offset > 0 else seg.actuator_offset
        act = dataclasses.replace(
            seg.actuator,
            passive_stiffness=seg.actuator.passive_stiffness * stiff,
            effective_area=seg.actuator.effective_area * area,
            damping_time=seg.actuator.damping_time * damp,
            pressure_lag=seg.actuator.pressure_lag * lag,
            wall_density=seg.actuator.wall_density * mass,
            sheath_linear_density=seg.actuator.sheath_linear_density * mass,
            fitting_mass=seg.actuator.fitting_mass * mass,
        )
        plate = dataclasses.replace(seg.plate, density=seg.plate.density * mass)
        body = seg.body
        if body is not None:
            body = dataclasses.replace(body, density=body.density * mass,
                                       bending_stiffness=body.bending_stiffness * stiff,
                                       axial_stiffness=body.axial_stiffness * stiff,
                                       damping_time=body.damping_time * damp)
        backbone = seg.backbone
        if backbone is not None:
            backbone = dataclasses.replace(backbone, density=backbone.density * mass,
                                           bending_stiffness=backbone.bending_stiffness * stiff,
                                           damping_time=backbone.damping_time * damp)
        segments.append(dataclasses.replace(seg, actuator=act, plate=plate, body=body, backbone=backbone,
                                            actuator_offset=offset))
    return spec.replace(segments=tuple(segments))
