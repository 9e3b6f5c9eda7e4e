"""The actuator characterization: pressure force and passive force as functions of strain.

One definition, read by the MJCF generator (as MuJoCo's affine actuator gain and the joint
stiffness) and by the quasistatic model, so that the two differ only by what the model leaves
out. Sign convention: positive force extends the actuator; strain e = l / l0 - 1.
"""

from __future__ import annotations

import numpy as np

from mjsoft.spec.arm import ActuatorSpec


def pressure_force(strain, pressure, act: ActuatorSpec):
    """F_P(e, P) = sign * P * A * (1 - sign * e / e0): contracting pulls (< 0), extending pushes."""
    s = act.sign
    return s * np.asarray(pressure) * act.effective_area * (1.0 - s * np.asarray(strain) / act.zero_force_strain)


def passive_force(strain, act: ActuatorSpec):
    """F_E(e) = -EA * e: the elastomer resists being stretched or shortened."""
    return -act.passive_stiffness * np.asarray(strain)


def free_strain(pressure, act: ActuatorSpec):
    """Strain at which an unloaded actuator at `pressure` carries no force: F_P + F_E = 0."""
    s, a, e0, k = act.sign, act.effective_area, act.zero_force_strain, act.passive_stiffness
    p = np.asarray(pressure)
    return s * p * a / (k + p * a / e0)


def gain_parameters(act: ActuatorSpec, rest_length: float) -> list[float]:
    """MuJoCo affine gainprm so that actuator force = (g0 + g1 * dl) * pressure = F_P.

    dl = l - l0 is the actuator's change of length (the length of the generator's fixed tendon,
    zero at rest): with e = dl / l0, g0 = sign * A and g1 = -A / (e0 * l0).
    """
    s, a, e0 = act.sign, act.effective_area, act.zero_force_strain
    return [s * a, -a / (e0 * rest_length), 0.0]
