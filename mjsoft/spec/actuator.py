"""The actuator characterization: pressure force and passive force as functions of strain, and
the inner volume they imply (volume_change: the buoyancy of inflation).

One definition, read by the MJCF generator (as MuJoCo's affine actuator gain and the joint
stiffness) and by the quasistatic model, so that the two differ only by what the model leaves
out. Sign convention: positive force extends the actuator; strain e = l / l0 - 1.
"""

from __future__ import annotations

import math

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


def volume_change(strain, act: ActuatorSpec, rest_length: float):
    """Change of an actuator's inner volume (m^3) from rest at strain e = l / l0 - 1.

    Extending (a chamber in the body, reinforced against ballooning): its bore, the spec's
    inner_diameter, does not change, so dV = pi r^2 e l0. (The force's fall-off towards e0 is the
    reinforcement taking up load, not a narrower bore.)
    Contracting (a McKibben tube in its sheath): by virtual work the pressure force is
    F_P = P dV/dl (Chou and Hannaford 1996), so the spec's force law is the derivative of the
    volume: dV = integral of F_P / P dl = -A l0 (e + e^2 / (2 e0)): the tube balloons as it
    shortens, most at e = -e0 where its force vanishes. Ballooning at a fixed length (work stored
    in the wall) is in neither characterization and not here.
    """
    e = np.asarray(strain)
    if act.kind == "extending":
        return math.pi * (act.inner_diameter / 2.0) ** 2 * rest_length * e
    return act.effective_area * rest_length * (-e - e**2 / (2.0 * act.zero_force_strain))
