"""The base wrench: what a 6-axis sensor between the mount and the arm reads.

The base is a free body held at the mount point by a stiff spring and damper on its free joint
(mjsoft.build.generator.add_mounted_base); the wrench is the force of that spring and damper
less the mount's own inertial force, so it includes buoyancy and fluid loads (a force sensor
reads cfrc_int, which leaves them out).

The buoyancy of the chambers' inflation (InflationBuoyancy) is the one load the reading adds
to that force: MuJoCo has no element whose force on the world follows another element's length,
so the arm's motion does not feel it (docs/hydrodynamics.md measures what that leaves out).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from mjsoft.spec.actuator import volume_change
from mjsoft.spec.arm import ArmSpec


@dataclass(frozen=True)
class Wrench:
    """Force (N) and torque (N m) that the arm exerts on its mount, world axes, about the mount point."""

    force: np.ndarray
    torque: np.ndarray


def base_dofs(model: mujoco.MjModel, base_body: int) -> slice:
    """The six free-joint dofs of a mounted base body."""
    adr = model.jnt_dofadr[model.body_jntadr[base_body]]
    return slice(adr, adr + 6)


def base_wrench(model: mujoco.MjModel, data: mujoco.MjData, base_body: int, mount: np.ndarray) -> Wrench:
    """Wrench on the mount of a mounted free base body (mjsoft.build.generator.add_mounted_base).

    The one reading of a mount's 6-axis sensor, shared by every model built that way (the arms,
    and rigid comparison arms): what the mount holds, less its own inertial force.
    """
    generalized = mount_generalized_force(model, data, base_dofs(model, base_body))
    force, torque = mount_wrench(generalized, data.xmat[base_body], data.xpos[base_body], mount)
    return Wrench(force=force, torque=torque)


def mount_generalized_force(model: mujoco.MjModel, data: mujoco.MjData, dofs: slice) -> np.ndarray:
    """What the mount passes on to the arm on the base's six dofs: its spring and damper force
    less its own inertial force."""
    # Nothing else acts on these dofs' spring and damper: the arm's joints and tendons have their own.
    return less_mount_inertia(data.qfrc_spring[dofs] + data.qfrc_damper[dofs], model.dof_armature[dofs],
                              data.qacc[dofs])


def less_mount_inertia(mount_force: np.ndarray, armature: np.ndarray, qacc: np.ndarray) -> np.ndarray:
    """What the mount passes on to the arm, on the base's six dofs: the force of its spring and
    damper (qfrc_spring + qfrc_damper there) less the mount's own inertial force. The mount (the
    base joint's armature) is held by that spring and damper and accelerates with the base. One
    instant (6,) or a batch (..., 6) of forces and base accelerations; `armature` is the base
    dofs' dof_armature."""
    return mount_force - armature * qacc


def mount_wrench(generalized: np.ndarray, base_xmat: np.ndarray, base_xpos: np.ndarray,
                 mount: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(force, torque) of the arm on its mount from mount_generalized_force; batches alike.

    Free-joint dofs: translation in world axes, rotation in the base body's axes about its origin;
    the torque is moved from the base body origin to the mount point (they differ by the mount's give).
    """
    force_on_arm = generalized[..., :3]
    rot = base_xmat.reshape(base_xmat.shape[:-1] + (3, 3))
    torque_on_arm = (rot @ generalized[..., 3:, None])[..., 0]
    lever = base_xpos - mount
    torque_on_arm = torque_on_arm + np.cross(lever, force_on_arm)
    return -force_on_arm, -torque_on_arm


@dataclass(frozen=True)
class InflationBuoyancy:
    """rho g dV of every actuator's inflation (mjsoft.spec.actuator.volume_change), on the mount.

    The arm's bodies carry the buoyancy of their volume at rest (gravcomp, mjsoft.build.generator);
    this is its change as the actuators' lengths change with pressure and load. Each actuator's
    share acts opposite gravity at the mean of its routing sites (the centroid of its chamber or
    tube). Batches alike: leading axes of `changes` and `routes` are rows.
    """

    spec: ArmSpec
    density: float  # of the medium, kg/m^3
    gravity: np.ndarray  # (3,) m/s^2, world

    @classmethod
    def of(cls, spec: ArmSpec, model: mujoco.MjModel) -> "InflationBuoyancy":
        return cls(spec, float(spec.medium.density), np.array(model.opt.gravity, dtype=float))

    def volumes(self, changes: np.ndarray) -> np.ndarray:
        """(..., n_actuators) volume gained (m^3) by each actuator, model order, from its change of
        length (m: its fixed tendon's length)."""
        changes = np.asarray(changes, dtype=float)
        out, k = [], 0
        for seg in self.spec.segments:
            for _ in range(seg.n_actuators):
                out.append(volume_change(changes[..., k] / seg.length, seg.actuator, seg.length))
                k += 1
        return np.stack(out, axis=-1)

    def wrench(self, changes: np.ndarray, routes: np.ndarray, mount: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(force, torque about `mount`) that the buoyancy of the inflation adds to the arm's pull
        on its mount. `routes` (..., n, 3): every actuator's routing sites (world), actuator by
        actuator in model order, plate by plate (mjsoft.build.names.site_name(i, j, k))."""
        routes = np.asarray(routes, dtype=float)
        lift = self.volumes(changes)[..., None] * (-self.density * self.gravity)  # (..., n_actuators, 3)
        bounds = np.cumsum([0] + [seg.plates for seg in self.spec.segments for _ in range(seg.n_actuators)])
        centres = np.stack([routes[..., a:b, :].mean(axis=-2) for a, b in zip(bounds[:-1], bounds[1:])], axis=-2)
        return lift.sum(axis=-2), np.cross(centres - mount, lift).sum(axis=-2)
