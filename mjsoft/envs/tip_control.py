"""Tip position control from the project's models: PCC inverse kinematics, then pressures.

- spatial arms (004): each segment's configuration is its curvature vector u = kappa (cos phi,
  sin phi) and arc length s; 004's chamber statics (mjsoft.mechanics.chambers.ChamberStatics)
  map it to the three chamber pressures exactly (`chamber_pressures`: the statics are linear in
  the pressures once the strains are known), and back (`ChamberStatics.solve`);
- planar arms (001): each segment's curvature; the quasistatic model P_qs(kappa, t)
  (mjsoft.mechanics.quasistatic) gives the pressure of the actuator on the inside of the bend
  and the arc length it shortens to.

`TipController` moves a tool point (the tip, or a gripper beyond it) to a world target: damped
least squares on the PCC model's Jacobian, a few iterations per decision from the last
solution, towards the target plus an offset `bias` integrated from the *measured* tool
position. The models leave out gravity, buoyancy and load (a 1-2 cm tip error on these arms,
docs/kinematics.md); the integral term takes that error out at rest. `damping_pressures` adds
a viscous term on the measured tool velocity, through the same model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, lsq_linear

from mjsoft.mechanics.chambers import ChamberStatics
from mjsoft.mechanics.kinematics import PCCArm, arm_frame
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.spec.actuator import passive_force, pressure_force
from mjsoft.spec.arm import ArmSpec


def chamber_pressures(statics: ChamberStatics, u, arc_length) -> np.ndarray:
    """The three chamber pressures (Pa, unclipped) that hold a segment at curvature vector u (1/m,
    centre line) and centre-line arc length (m), unloaded: 004's Fig. S2 map, inverted.

    Plane sections fix every chamber's strain e_j = e_c - kappa_n . r_j (kappa_n = u s / L); the
    equilibrium sum F_j = EA e_c, sum F_j r_j = -EI kappa_n is then linear in the pressures.
    """
    u = np.asarray(u, dtype=float)
    e_c = arc_length / statics.rest_length - 1.0
    kappa_n = u * (1.0 + e_c)
    xy = np.array([[np.cos(a), np.sin(a)] for a in statics.angles]) * statics.radius
    e = e_c - xy @ kappa_n
    act = statics.actuator
    per_pa = pressure_force(e, 1.0, act)  # F_P is linear in P
    passive = passive_force(e, act)
    w = np.stack([np.ones(3), xy[:, 0], xy[:, 1]])
    rhs = np.array([statics.axial_stiffness * e_c, -statics.bending_stiffness * kappa_n[0],
                    -statics.bending_stiffness * kappa_n[1]]) - w @ passive
    return np.linalg.solve(w * per_pa, rhs)


class SpatialModel:
    """Configuration (segments, 3): the chamber pressures (Pa), through 004's chamber statics.

    Searching over pressures rather than over (u, s) keeps every configuration feasible (a
    bend needs the segment to extend: chambers only push) within the box [0, rating].
    """

    def __init__(self, spec: ArmSpec, tool_offset: float):
        base = PCCArm.from_spec(spec)
        dead = list(base.dead_lengths)
        dead[-1] += tool_offset
        self.pcc = PCCArm(base.lengths, tuple(dead), True, None)
        self.statics = [ChamberStatics.from_segment(s) for s in spec.segments]
        self.ratings = np.array([[s.actuator.pressure_rating] * 3 for s in spec.segments])
        self._linear = [_linear_statics(st) for st in self.statics]

    def initial(self) -> np.ndarray:
        return np.zeros_like(self.ratings)

    def shapes(self, q: np.ndarray):
        """(kappa, phi, arc length), each (..., segments), at pressures (..., segments, 3)."""
        out = [_solve_linear(lin, st, q[..., i, :]) for i, (lin, st) in enumerate(zip(self._linear, self.statics))]
        return tuple(np.stack([o[k] for o in out], axis=-1) for k in range(3))

    def tool(self, q: np.ndarray) -> np.ndarray:
        """(..., 6): tool position and tool axis (arm frame) for pressures (..., segments, 3)."""
        kappa, phi, lengths = self.shapes(q)
        pose = self.pcc.forward(kappa, phi, lengths)
        return np.concatenate([pose[..., :3, 3], pose[..., :3, 2]], axis=-1)

    def feasible(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.clip(q, 0.0, self.ratings)
        return q.reshape(-1), q

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(self.ratings.size), self.ratings.reshape(-1)

    def scale(self) -> np.ndarray:
        return self.ratings


def _linear_statics(st: ChamberStatics):
    """ChamberStatics' equilibrium as a linear system in (e_c, kappa_n x, kappa_n y).

    With the affine chamber law F_j = s P_j A (1 - s e_j / e0) - k e_j and plane sections
    e_j = e_c - kappa_n . r_j, the balance of ChamberStatics.solve is linear in the unknowns,
    so its Newton iteration ends after one step; solving the system directly is the same
    equilibrium for a fraction of the cost (tests/test_envs.py compares the two).
    """
    act = st.actuator
    xy = np.array([[np.cos(a), np.sin(a)] for a in st.angles]) * st.radius
    de = np.stack([np.ones(3), -xy[:, 0], -xy[:, 1]], -1)  # d e_j / d (e_c, kn_x, kn_y)
    w = np.stack([np.ones(3), xy[:, 0], xy[:, 1]], 0)  # rows: sum F, sum F x, sum F y
    return act.sign, act.effective_area, act.zero_force_strain, act.passive_stiffness, de, w


def _solve_linear(lin, st: ChamberStatics, p):
    sign, area, e0, k, de, w = lin
    p = np.asarray(p, dtype=float)
    slope = -(p * area / e0 + k)  # d F_j / d e_j, (..., 3)
    jac = np.einsum("rj,...j,jc->...rc", w, slope, de) + np.diag([-st.axial_stiffness, st.bending_stiffness,
                                                                  st.bending_stiffness])
    rhs = -(sign * p * area) @ w.T  # the residual at zero strain, negated
    x = np.linalg.solve(jac, rhs[..., None])[..., 0]
    e_c, kn = x[..., 0], x[..., 1:]
    kappa_n = np.hypot(kn[..., 0], kn[..., 1])
    return kappa_n / (1.0 + e_c), np.arctan2(kn[..., 1], kn[..., 0]), st.rest_length * (1.0 + e_c)


class PlanarModel:
    """Configuration (segments,): signed curvature, through 001's quasistatic model."""

    def __init__(self, spec: ArmSpec, tool_offset: float):
        base = PCCArm.from_spec(spec)
        dead = list(base.dead_lengths)
        dead[-1] += tool_offset
        self.pcc = PCCArm(base.lengths, tuple(dead), False, base.max_curvature)
        self.qs = [QuasistaticModel.from_segment(s) for s in spec.segments]
        self.max_kappa = np.array(base.max_curvature)

    def initial(self) -> np.ndarray:
        return np.zeros(len(self.qs))

    def _arc_lengths(self, q):
        return np.stack([qs.pressure(q[..., i]).arc_length for i, qs in enumerate(self.qs)], axis=-1)

    def tool(self, q: np.ndarray) -> np.ndarray:
        pose = self.pcc.forward(q, None, self._arc_lengths(q))
        return np.concatenate([pose[..., :3, 3], pose[..., :3, 2]], axis=-1)

    def feasible(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.clip(q, -self.max_kappa, self.max_kappa)
        p = np.zeros(2 * len(self.qs))
        for i, qs in enumerate(self.qs):
            state = qs.pressure(q[i])
            # actuator 0 bends towards +x (positive curvature), the other one stays vented (001)
            p[2 * i + int(state.actuator)] = min(float(np.nan_to_num(state.pressure)), qs.rating)
        return p, q

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return -self.max_kappa, self.max_kappa

    def scale(self) -> np.ndarray:
        return np.ones(len(self.qs))


@dataclass
class TipGains:
    """Gains of TipController (per decision unless stated)."""

    integral: float = 3.0  # 1/s: rate at which the measured error moves the model's target
    bias_limit: float = 0.08  # m: largest correction of the model's target
    iterations: int = 30  # model evaluations allowed per solve (least squares, warm-started)
    tilt_weight: float = 0.05  # m per unit of tool-axis error: how much keeping the tool vertical counts
    # s of measured tool velocity fed back against itself (active damping; 0: off). About
    # 2 zeta / omega for the lowest bending mode in water (period about 2.4 s: zeta about 0.25 added).
    damping: float = 0.2
    settled_speed: float = 0.005  # m/s: the integral correction only acts below this tool speed


class TipController:
    """Puts the tool point at a world target, from the PCC model and the measured tool position."""

    def __init__(self, spec: ArmSpec, tool_offset: float = 0.0, gains: TipGains = TipGains()):
        spatial = any(s.layout == "spatial" for s in spec.segments)
        self.model = SpatialModel(spec, tool_offset) if spatial else PlanarModel(spec, tool_offset)
        self.spatial = spatial
        self.origin, self.rotation = arm_frame(spec)
        self.tool_offset = tool_offset
        self.gains = gains
        self.reset()

    def reset(self) -> None:
        self.q = self.model.initial()
        self.bias = np.zeros(3)
        self.pressures = self.model.feasible(self.q)[0]

    def to_arm(self, world) -> np.ndarray:
        return (np.asarray(world, dtype=float) - self.origin) @ self.rotation

    def tool_position(self, tip_position, tip_rotation) -> np.ndarray:
        """World position of the tool point from a measured tip pose."""
        return np.asarray(tip_position) + np.asarray(tip_rotation)[:, 2] * self.tool_offset

    def correct(self, target_world, measured_world, dt: float) -> None:
        """Integrate the measured tool error into the model's target offset (at rest, dt since the last)."""
        error = self.to_arm(target_world) - self.to_arm(measured_world)
        self.bias = np.clip(self.bias + self.gains.integral * dt * error, -self.gains.bias_limit, self.gains.bias_limit)

    def pressures_for(self, target_world, evaluations: int | None = None) -> np.ndarray:
        """Pressures (Pa, spec actuator order) that the model says put the tool at target + bias,
        from the last solution (which this call updates)."""
        self.solve(self.to_arm(target_world) + self.bias, evaluations)
        return self.pressures.copy()

    def position_jacobian(self, h: float = 1e-4) -> np.ndarray:
        """(3, n): d tool position (arm frame) / d configuration, scaled, at the last solution."""
        scale = self.model.scale()
        x = self.q.reshape(-1) / scale.reshape(-1)
        steps = np.eye(x.size) * h
        tools = self.model.tool(((x + steps) * scale.reshape(-1)).reshape((x.size,) + scale.shape))
        base = self.model.tool(self.q)
        return ((tools[:, :3] - base[:3]) / h).T

    def damping_pressures(self, velocity_world) -> np.ndarray:
        """Pressures (Pa, actuator order) to add to the last solution's so that the model's tool
        point moves against the measured tool velocity by `gains.damping` seconds of it.

        The arm's lowest bending mode is lightly damped in water (docs/envs.md): fed back through
        the model's Jacobian (bounded least squares: chambers only push, within their ratings),
        this damps it, as a viscous term on the tool. Zero when the gain is 0.
        """
        if self.gains.damping <= 0:
            return np.zeros_like(self.pressures)
        v = np.asarray(velocity_world, dtype=float) @ self.rotation
        scale = self.model.scale().reshape(-1)
        lower, upper = self.model.bounds()
        x = self.q.reshape(-1) / scale
        dx = lsq_linear(self.position_jacobian(), -self.gains.damping * v,
                        bounds=(lower / scale - x, upper / scale - x), method="bvls").x
        moved = self.model.feasible(((x + dx) * scale).reshape(self.model.scale().shape))[0]
        return moved - self.pressures

    def solve(self, goal_arm: np.ndarray, evaluations: int | None = None) -> None:
        """The model's configuration nearest the last one that puts its tool point at goal_arm.

        Bounded least squares (scipy's trust-region reflective) from the last solution, on the
        tool position and (spatial arms) the tool axis's tilt from vertical, lightly weighted.
        """
        g = self.gains
        scale = self.model.scale()
        weights = np.r_[np.ones(3), np.full(2, g.tilt_weight)] if self.spatial else np.r_[1.0, 1.0, 1.0, 0.0, 0.0]
        lower, upper = self.model.bounds()
        shape = scale.shape

        def residual(x):
            return self._residual(self.model.tool((x * scale.reshape(-1)).reshape(shape)), goal_arm) * weights

        def jacobian(x, h=1e-4):
            steps = np.eye(x.size) * h
            tools = self.model.tool(((x + steps) * scale.reshape(-1)).reshape((x.size,) + shape))
            base = self.model.tool((x * scale.reshape(-1)).reshape(shape))
            return ((tools - base) / h)[:, [0, 1, 2, 3, 4]].T * weights[:, None]

        x0 = np.clip(self.q.reshape(-1) / scale.reshape(-1), lower / scale.reshape(-1), upper / scale.reshape(-1))
        res = least_squares(residual, x0, jac=jacobian, bounds=(lower / scale.reshape(-1), upper / scale.reshape(-1)),
                            method="trf", x_scale=1.0, max_nfev=evaluations or g.iterations, xtol=1e-10, ftol=1e-12,
                            gtol=1e-12)
        self.pressures, self.q = self.model.feasible(res.x.reshape(shape) * scale)
        self.goal = goal_arm

    @staticmethod
    def _residual(tool: np.ndarray, goal: np.ndarray) -> np.ndarray:
        # position error, then the tool axis's tilt away from the arm's axis (vertical when hanging)
        return np.r_[tool[:3] - goal, tool[3:5]]
