"""The base wrench: what a 6-axis sensor between the mount and the arm reads.

The base is a free body held at the mount point by a stiff spring and damper on its free joint
(mjsoft.build.generator.add_mounted_base); the wrench is the force of that spring and damper
less the mount's own inertial force, so it includes buoyancy and fluid loads (a force sensor
reads cfrc_int, which leaves them out).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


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
    # The mount (the base joint's armature) is held by its spring and damper and accelerates with
    # the base; what it passes on to the arm is their force less its own inertial force. Nothing
    # else acts on these dofs' spring and damper: the arm's joints and tendons have their own.
    return data.qfrc_spring[dofs] + data.qfrc_damper[dofs] - model.dof_armature[dofs] * data.qacc[dofs]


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
