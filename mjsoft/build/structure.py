"""Arms of one structure built once: a randomized arm's values written into a shared MjSpec.

A dataset builds one arm per sweep, all of them the same structure (bodies, joints, geoms,
tendons) with different values (manufacturing spread: mjsoft.spec.variation). Building the
MjSpec is most of the cost, compiling it a tenth; so each process keeps the MjSpec of every
structure it has seen, and an arm of a known structure only writes its values into it
(`VALUE_FIELDS`) before MuJoCo compiles it. The result is what the arm's own MjSpec gives, bit
for bit (tested): every arm model is made this way, the first of a structure too.
mjsoft.build.generator.arm_model and arm_mjcf are the way in.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass

import mujoco
import numpy as np

from mjsoft.build.generator import (
    BASE_JOINT,
    Inertial,
    arm_mjspec,
    body_inertial,
    drag_boxes_of,
    geom_values,
    hull_of,
    joint_coefficients,
    joint_values,
    site_values,
    wet,
    write_inertial,
)
from mjsoft.build.layout import arm_layout
from mjsoft.build.names import actuator_name, drag_body_name, pressure_tendon_name
from mjsoft.spec.actuator import gain_parameters
from mjsoft.spec.arm import ArmSpec, spec_to_dict

# Spec fields whose values ArmValues carries, per table (everything else is the structure).
VALUE_FIELDS = {
    "actuator": ("effective_area", "passive_stiffness", "damping_time", "pressure_lag", "wall_density",
                 "sheath_linear_density", "fitting_mass"),
    "plate": ("density",),
    "body": ("density", "bending_stiffness", "axial_stiffness", "damping_time"),
    "backbone": ("density", "bending_stiffness", "damping_time"),
    "segment": ("actuator_offset",),
    "tip": ("mass",),
}


@dataclass(frozen=True)
class ArmValues:
    """The numbers of a built arm that VALUE_FIELDS can change, by element name."""

    inertials: dict[str, Inertial]
    drag_bodies: dict[str, np.ndarray]  # position of each drag box body in its body
    joints: dict[str, tuple[float, float]]  # stiffness, damping
    geoms: dict[str, list[np.ndarray]]  # body -> positions of its geoms, in order
    sites: dict[str, np.ndarray]
    tendons: dict[str, np.ndarray]  # coefficient of each joint of the fixed tendon, in order
    actuators: dict[str, tuple[list[float], float]]  # gainprm[:3], pressure lag


def arm_values(spec: ArmSpec) -> ArmValues:
    layouts = arm_layout(spec)
    hull = hull_of(spec) if wet(spec.medium) else None
    inertials, drag_bodies, joints, geoms, sites = {}, {}, {}, {}, {}
    for lay in layouts:
        boxes = drag_boxes_of(spec, lay, hull) if hull is not None else []
        inertials[lay.name] = body_inertial(lay, spec.medium, spec.gravity, boxes)
        drag_bodies.update({drag_body_name(lay.name, k): np.asarray(box.centre) - [0, 0, lay.origin_z]
                            for k, box in enumerate(boxes)})
        if lay.segment >= 0:
            joints.update({name: (k, c) for name, _, _, k, c in joint_values(spec, lay)})
        geoms[lay.name] = [g.pos for g in geom_values(spec, lay, hull)]
        sites.update({name: pos for name, pos, _, _ in site_values(spec, lay)})
    tendons, actuators = {}, {}
    for i, seg in enumerate(spec.segments):
        coef, _ = joint_coefficients(seg)
        for k in range(seg.n_actuators):
            tendons[pressure_tendon_name(i, k)] = np.tile(coef[k], seg.plates - 1)
            actuators[actuator_name(i, k)] = (gain_parameters(seg.actuator, seg.length), seg.actuator.pressure_lag)
    return ArmValues(inertials, drag_bodies, joints, geoms, sites, tendons, actuators)


def structure_key(spec: ArmSpec) -> str:
    """A hash of everything in a spec but VALUE_FIELDS: arms with equal keys share a structure."""
    data = spec_to_dict(spec)
    for seg in data["segments"]:
        for table in ("actuator", "plate", "body", "backbone"):
            for name in VALUE_FIELDS[table]:
                seg.get(table, {}).pop(name, None)
        for name in VALUE_FIELDS["segment"]:
            seg.pop(name, None)
    for name in VALUE_FIELDS["tip"]:
        data.get("tip", {}).pop(name, None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


class _Structure:
    """An arm's MjSpec, built once, and the handles of the elements whose values change.

    `write` puts another arm's values (same structure) into the attributes of its bodies,
    joints, geoms, sites and actuators. MjSpec cannot change the coefficients of a fixed tendon
    (and deleting elements costs half a millisecond each), so those (the actuator offsets) go
    into the compiled model and the MJCF text instead: `model` and `mjcf` give what the arm's
    own MjSpec would, bit for bit and character for character (tested).
    """

    def __init__(self, spec: ArmSpec):
        self.mjspec = m = arm_mjspec(spec)
        self.bodies = {lay.name: m.body(lay.name) for lay in arm_layout(spec)}
        self.joints = {}
        for body in self.bodies.values():
            self.joints.update({j.name: j for j in body.joints if j.name != BASE_JOINT})
        self.geoms = {name: list(body.geoms) for name, body in self.bodies.items()}
        self.sites = {site.name: site for body in self.bodies.values() for site in body.sites}
        self.drag_bodies = {b.name: b for body in self.bodies.values() for b in body.bodies
                            if b.name.startswith(f"{body.name}_drag")}
        self.actuators = {a.name: a for a in m.actuators}
        self._model = m.compile()
        self._data = mujoco.MjData(self._model)
        tendons = [mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_TENDON, t.name) for t in m.tendons]
        self._wraps = np.concatenate([self._model.tendon_adr[t] + np.arange(self._model.tendon_num[t])
                                      for t in tendons])

    def write(self, values: ArmValues) -> None:
        for name, inertial in values.inertials.items():
            write_inertial(self.bodies[name], inertial)
        for name, pos in values.drag_bodies.items():
            self.drag_bodies[name].pos = list(pos)
        for name, (stiffness, damping) in values.joints.items():
            self.joints[name].stiffness = [stiffness, 0.0, 0.0]
            self.joints[name].damping = [damping, 0.0, 0.0]
        for name, positions in values.geoms.items():
            for geom, pos in zip(self.geoms[name], positions):
                geom.pos = list(pos)
        for name, pos in values.sites.items():
            self.sites[name].pos = list(pos)
        for name, (gain, lag) in values.actuators.items():
            self.actuators[name].gainprm[:3] = gain
            self.actuators[name].dynprm[0] = lag

    def model(self, values: ArmValues) -> mujoco.MjModel:
        """Compile the written spec; the tendons' coefficients in, and MuJoCo's constants that
        depend on them (tendon_length0, invweights, actuator_acc0) computed again."""
        model = self.mjspec.compile()
        model.wrap_prm[self._wraps] = np.concatenate(list(values.tendons.values()))
        mujoco.mj_setConst(model, self._data)
        return model

    def mjcf(self, values: ArmValues) -> str:
        """The written spec's MJCF, the tendons' coefficients in (each joint of a fixed tendon is
        one `coef` attribute, in order, in MuJoCo's six significant digits)."""
        text = self.mjspec.to_xml()
        start, end = text.index("<tendon>"), text.index("</tendon>")
        coefs = iter(np.concatenate(list(values.tendons.values())))
        section = re.sub(r'coef="[^"]*"', lambda _: f'coef="{next(coefs):.6g}"', text[start:end])
        return text[:start] + section + text[end:]


# Built structures of this process, newest last (a dataset's configurations, an experiment's arm).
_CACHE: dict[str, _Structure] = {}
_CACHE_SIZE = 16


def forget_structures() -> None:
    """Drop this process's built structures (the next arm of each is built afresh)."""
    _CACHE.clear()


def shared_structure(spec: ArmSpec) -> tuple[_Structure, ArmValues]:
    """A structure built before for an arm like this one (see arm_model), this arm's values written in."""
    key = structure_key(spec)
    hit = _CACHE.pop(key, None)
    if hit is None:
        hit = _Structure(spec)
    _CACHE[key] = hit
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    values = arm_values(spec)
    hit.write(values)
    return hit, values
