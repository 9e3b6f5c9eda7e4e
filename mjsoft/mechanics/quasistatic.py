"""The quasistatic model of one unloaded planar segment (001 section III-B, eqs. 3-6).

A segment of width t is two longitudinal actuators joined by plates; one is pressurized. Its
cross-section stays plane (constant curvature), so the strain of a fibre at distance y from the
pressurized actuator is linear in y (kinematic closure, eqs. 5-6):

    e(y) = (y - h_P) kappa_n,    e_P = -h_P kappa_n,    e_E = (t - h_P) kappa_n

with h_P the unknown neutral axis (the fibre that keeps its rest length) and kappa_n = theta / L
the bending angle per rest length (the curvature of the neutral axis). The unknowns (kappa_n, h_P)
follow from the balance of the section, read from the total potential
Pi = U_P(e_P) + U_E(e_E) - W_P(P, e_P), stationary in both unknowns (virtual work):

    d Pi / d kappa_n = 0:  -F_P(e_P, P)(-h_P) + (-F_E(e_E))(t - h_P) = 0     (eq. 3, moment)
    d Pi / d h_P     = 0:   F_P(e_P, P) + F_E(e_E) = 0                        (eq. 4, energy, varied)

F_P is the whole force of the pressurized actuator at pressure P (pressure force plus its
elastomer), F_E the passive actuator's, both exactly the characterization the simulator uses
(mjsoft.spec.actuator, from the spec). The solver handles any set of longitudinal members
(`Section`), so a backbone or a prestrained passive actuator, for which h_P lies inside the
section, is solved the same way; for the reference segments it finds F_P = F_E = 0: the
pressurized actuator at its free strain, the passive one at rest, h_P = t.

What the mocap (and ArmSim.curvatures) measures is the curvature of the centre line, y = t/2:

    kappa = kappa_n / (1 + e_c),   arc length s = L (1 + e_c),   e_c = (e_P + e_E) / 2

(every fibre of the arc subtends the same angle theta; the centre line has length L (1 + e_c)).
That is the curvature this module takes and returns; kappa_n is reported beside it.

001's eq. 4 read literally as a *total* energy balance W_P = U_P + U_E at the final pressure is
not an equilibrium: together with eq. 3 its only root is the straight segment, and with the
neutral axis on the passive actuator it gives the dynamic overshoot (about twice the static
strain for linear springs). `total_energy_curvature` evaluates that reading so its distance from
the simulator can be measured (benchmarks/bench_models.py); nothing else uses it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from mjsoft.errors import MjsoftError
from mjsoft.spec.actuator import passive_force, pressure_force
from mjsoft.spec.arm import ActuatorSpec, SegmentSpec

_NEWTON_STEPS = 40
_TOLERANCE = 1e-13  # on strains (dimensionless) and relative pressure


class OutOfReach(MjsoftError, ValueError):
    """A target curvature that the segment cannot reach within its actuator's pressure rating."""


# --- a cross-section of longitudinal members -------------------------------------------------------


ForceLaw = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Member:
    """A longitudinal member of the section at distance y from the pressurized actuator.

    force(e, P): axial force (N, positive extends) at strain e = l / L - 1 and pressure P. The
    derivatives default to central differences; give them where they are known in closed form.
    """

    y: float
    force: ForceLaw
    d_force_d_strain: ForceLaw | None = None
    d_force_d_pressure: ForceLaw | None = None

    def slope(self, e, p):
        if self.d_force_d_strain is not None:
            return self.d_force_d_strain(e, p)
        step = 1e-7
        return (self.force(e + step, p) - self.force(e - step, p)) / (2 * step)

    def gain(self, e, p):
        if self.d_force_d_pressure is not None:
            return self.d_force_d_pressure(e, p)
        step = 1e-3 * np.maximum(1.0, np.abs(p))
        return (self.force(e, p + step) - self.force(e, p - step)) / (2 * step)


@dataclass(frozen=True)
class Section:
    """Members across a segment of width t (pressurized actuator at y = 0, passive at y = t)."""

    width: float
    members: tuple[Member, ...]

    def strains(self, e_p, e_e):
        """Member strains from the strains at y = 0 and y = t (plane sections)."""
        return [e_p + (m.y / self.width) * (e_e - e_p) for m in self.members]

    def residual(self, e_p, e_e, p):
        """(axial force, moment about the pressurized actuator) of the section, N and N m.

        With the axial force zero, the moment about any line equals the moment about the
        neutral axis, eq. 3; this form stays well conditioned at zero curvature.
        """
        forces = [m.force(e, p) for m, e in zip(self.members, self.strains(e_p, e_e))]
        axial = sum(forces)
        moment = sum(f * m.y for f, m in zip(forces, self.members))
        return axial, moment

    def _linearized(self, e_p, e_e, p):
        """Residual and its derivatives with respect to (e_P, e_E, P)."""
        strains = self.strains(e_p, e_e)
        axial = moment = 0.0
        a_p = a_e = a_pr = m_p = m_e = m_pr = 0.0
        for m, e in zip(self.members, strains):
            f, k, g = m.force(e, p), m.slope(e, p), m.gain(e, p)
            w = m.y / self.width  # d e / d e_E; 1 - w = d e / d e_P
            axial = axial + f
            moment = moment + f * m.y
            a_p, a_e, a_pr = a_p + k * (1 - w), a_e + k * w, a_pr + g
            m_p, m_e, m_pr = m_p + k * (1 - w) * m.y, m_e + k * w * m.y, m_pr + g * m.y
        return axial, moment, (a_p, a_e, a_pr), (m_p, m_e, m_pr)


def actuator_section(act: ActuatorSpec, width: float) -> Section:
    """The planar segment's section: the pressurized actuator at 0 and the passive one at t.

    Forces from mjsoft.spec.actuator (the simulator's characterization). Its derivatives are exact for
    the affine law: d F_P / d e = -P A / e0 - EA, d F_P / d P = F_P(e, 1 Pa) without the elastomer.
    """
    a, e0, k = act.effective_area, act.zero_force_strain, act.passive_stiffness
    pressurized = Member(
        0.0,
        force=lambda e, p: pressure_force(e, p, act) + passive_force(e, act),
        d_force_d_strain=lambda e, p: -np.asarray(p) * a / e0 - k + 0.0 * np.asarray(e),
        d_force_d_pressure=lambda e, p: pressure_force(e, 1.0, act) + 0.0 * np.asarray(p),
    )
    passive = Member(
        width,
        force=lambda e, p: passive_force(e, act) + 0.0 * np.asarray(p),
        d_force_d_strain=lambda e, p: -k + 0.0 * np.asarray(e) * np.asarray(p),
        d_force_d_pressure=lambda e, p: 0.0 * np.asarray(e) * np.asarray(p),
    )
    return Section(width, (pressurized, passive))


# --- solving the section ---------------------------------------------------------------------------


def _solve_2x2(a11, a12, a21, a22, b1, b2):
    det = a11 * a22 - a12 * a21
    det = np.where(det != 0, det, np.nan)
    return (b1 * a22 - b2 * a12) / det, (a11 * b2 - a21 * b1) / det


def solve_strains(section: Section, pressure, initial=None):
    """Strains (e_P, e_E) of the section in equilibrium at `pressure`, vectorized (Newton).

    Returns (e_P, e_E, converged). Started from the straight section unless `initial` is given.
    """
    p = np.asarray(pressure, dtype=float)
    e_p = np.zeros_like(p) if initial is None else np.array(initial[0], dtype=float) + 0 * p
    e_e = np.zeros_like(p) if initial is None else np.array(initial[1], dtype=float) + 0 * p
    done = np.zeros(p.shape, dtype=bool)
    for _ in range(_NEWTON_STEPS):
        axial, moment, (a_p, a_e, _), (m_p, m_e, _) = section._linearized(e_p, e_e, p)
        # moment row scaled by 1/t so both rows are forces
        dp, de = _solve_2x2(a_p, a_e, m_p / section.width, m_e / section.width, -axial, -moment / section.width)
        e_p, e_e = e_p + dp, e_e + de
        done = (np.abs(dp) < _TOLERANCE) & (np.abs(de) < _TOLERANCE)
        if np.all(done | ~np.isfinite(dp)):
            break
    return e_p, e_e, done & np.isfinite(e_p) & np.isfinite(e_e)


def solve_pressure(section: Section, curvature, initial_pressure=None):
    """Pressure and strains that hold the section at centre-line `curvature` (>= 0 for the side the
    pressurized actuator bends it to), vectorized (Newton on axial, moment and closure).

    Returns (P, e_P, e_E, converged).
    """
    kappa = np.asarray(curvature, dtype=float)
    t = section.width
    # Start: passive fibre at rest, pressurized fibre where the closure puts it.
    e_p = -kappa * t / (1 + kappa * t / 2)
    e_e = np.zeros_like(kappa)
    p = np.zeros_like(kappa) if initial_pressure is None else np.array(initial_pressure, dtype=float) + 0 * kappa
    if initial_pressure is None:
        # one linear step in P alone from the force balance of the pressurized fibre
        axial, _, (_, _, a_pr), _ = section._linearized(e_p, e_e, p)
        p = np.where(a_pr != 0, -axial / np.where(a_pr != 0, a_pr, 1.0), 0.0)
    done = np.zeros(kappa.shape, dtype=bool)
    scale_p = 1e4  # Pa: pressure unknown scaled to order one in the Newton system
    for _ in range(_NEWTON_STEPS):
        axial, moment, (a_p, a_e, a_pr), (m_p, m_e, m_pr) = section._linearized(e_p, e_e, p)
        # closure: (e_E - e_P) - kappa t (1 + (e_P + e_E) / 2) = 0
        c = (e_e - e_p) - kappa * t * (1 + 0.5 * (e_p + e_e))
        c_p, c_e = -1 - 0.5 * kappa * t, 1 - 0.5 * kappa * t
        jac = np.stack([np.stack(np.broadcast_arrays(a_p, a_e, a_pr * scale_p), -1),
                        np.stack(np.broadcast_arrays(m_p / t, m_e / t, m_pr * scale_p / t), -1),
                        np.stack(np.broadcast_arrays(c_p, c_e, 0 * c_p), -1)], -2)
        rhs = -np.stack(np.broadcast_arrays(axial, moment / t, c), -1)
        ok = np.isfinite(jac).all(axis=(-1, -2)) & (np.abs(np.linalg.det(np.where(np.isfinite(jac), jac, 0))) > 0)
        safe = np.where(ok[..., None, None], jac, np.eye(3))
        step = np.linalg.solve(safe, rhs[..., None])[..., 0]
        step = np.where(ok[..., None], step, np.nan)
        e_p, e_e, p = e_p + step[..., 0], e_e + step[..., 1], p + step[..., 2] * scale_p
        done = (np.abs(step[..., 0]) < _TOLERANCE) & (np.abs(step[..., 1]) < _TOLERANCE) & \
               (np.abs(step[..., 2]) < _TOLERANCE * 10)
        if np.all(done | ~ok):
            break
    return p, e_p, e_e, done & np.isfinite(p)


# --- the model of one segment -------------------------------------------------------------------


@dataclass(frozen=True)
class QuasistaticState:
    """A segment's quasistatic equilibrium, array-valued (one entry per input).

    curvature: centre-line curvature (1/m), signed as the planar convention (positive towards
    actuator 0); pressure: gauge pressure of the pressurized actuator (Pa; NaN where no pressure
    >= 0 holds the segment there); actuator: which one is pressurized (0 or 1);
    neutral_axis: h_P, distance from the pressurized actuator to the neutral axis (m);
    neutral_curvature: kappa_n = bending angle / rest length (1/m, same sign); arc_length: centre
    line (m); strain_pressurized, strain_passive: e_P, e_E; reachable: pressure within [0, rating]
    and solved; converged: the solver met its tolerance.
    """

    curvature: np.ndarray
    pressure: np.ndarray
    actuator: np.ndarray
    neutral_axis: np.ndarray
    neutral_curvature: np.ndarray
    arc_length: np.ndarray
    strain_pressurized: np.ndarray
    strain_passive: np.ndarray
    reachable: np.ndarray
    converged: np.ndarray


@dataclass(frozen=True)
class QuasistaticModel:
    """001's quasistatic model P_qs(kappa, t) of one unloaded planar segment of width t.

        qs = QuasistaticModel.from_segment(load_arm("80").segments[0])
        qs.curvature(8 * PSI).curvature        # pressure -> curvature (actuator 0)
        qs.pressure([1.0, -2.5]).pressure      # curvature -> pressure (the sign picks the actuator)
        qs.reachable_range                     # (most negative, most positive) curvature at rating

    width: actuator centre spacing t (m); rest_length: L (m); actuator: the characterization.
    """

    width: float
    rest_length: float
    actuator: ActuatorSpec
    section: Section = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not self.width > 0:
            raise ValueError(f"width: must be > 0 m, got {self.width!r}")
        if not self.rest_length > 0:
            raise ValueError(f"rest_length: must be > 0 m, got {self.rest_length!r}")
        object.__setattr__(self, "section", actuator_section(self.actuator, self.width))

    @classmethod
    def from_segment(cls, seg: SegmentSpec) -> "QuasistaticModel":
        if seg.layout != "planar":
            raise ValueError("the quasistatic model of 001 is for planar segments (two actuators); "
                             "a spatial segment's statics are mjsoft.mechanics.chambers.ChamberStatics")
        return cls(width=2.0 * seg.offset, rest_length=seg.length, actuator=seg.actuator)

    @classmethod
    def from_spec(cls, spec, segment: int) -> "QuasistaticModel":
        if not 0 <= segment < spec.n_segments:
            raise ValueError(f"segment: {spec.name} has segments 0..{spec.n_segments - 1}, got {segment}")
        return cls.from_segment(spec.segments[segment])

    # --- which way each actuator bends ---------------------------------------------------------

    @staticmethod
    def _side(actuator):
        """+1 for actuator 0 (at +x), -1 for actuator 1: bending towards the pressurized actuator
        (kappa_n > 0, a contracting one) is then positive curvature for actuator 0."""
        return np.where(np.asarray(actuator) == 0, 1.0, -1.0)

    @property
    def rating(self) -> float:
        return self.actuator.pressure_rating

    # --- pressure -> curvature -----------------------------------------------------------------

    def curvature(self, pressure, actuator=0) -> QuasistaticState:
        """Equilibrium of the segment with `actuator` (0 or 1) at `pressure` (Pa), vectorized."""
        p = np.asarray(pressure, dtype=float)
        act = np.broadcast_to(np.asarray(actuator), p.shape)
        if np.any((act != 0) & (act != 1)):
            raise ValueError("actuator: a planar segment has actuators 0 and 1")
        e_p, e_e, ok = solve_strains(self.section, p)
        return self._state(p, act, e_p, e_e, ok)

    def _state(self, p, act, e_p, e_e, ok) -> QuasistaticState:
        t = self.width
        kappa_n = (e_e - e_p) / t  # >= 0 towards the pressurized side
        e_c = 0.5 * (e_p + e_e)
        side = self._side(act)
        with np.errstate(invalid="ignore", divide="ignore"):
            h = np.where(np.abs(kappa_n) > 1e-12, -e_p / np.where(kappa_n != 0, kappa_n, 1.0), t)
        reachable = ok & (p >= 0) & (p <= self.rating * (1 + 1e-12))
        return QuasistaticState(
            curvature=side * kappa_n / (1 + e_c),
            pressure=p,
            actuator=np.asarray(act, dtype=int),
            neutral_axis=h,
            neutral_curvature=side * kappa_n,
            arc_length=self.rest_length * (1 + e_c),
            strain_pressurized=e_p,
            strain_passive=e_e,
            reachable=reachable,
            converged=ok,
        )

    # --- curvature -> pressure (P_qs) ----------------------------------------------------------

    def pressure(self, curvature, strict: bool = False) -> QuasistaticState:
        """P_qs: the pressure that holds the unloaded segment at centre-line `curvature` (1/m).

        The sign of the curvature picks the actuator (positive: the one that bends towards +x).
        Targets no pressure in [0, rating] reaches get reachable False (pressure is the one
        needed, above the rating, or NaN where even unbounded pressure cannot reach, past the
        actuator's free stroke); with `strict` they raise OutOfReach instead.
        """
        kappa = np.asarray(curvature, dtype=float)
        towards_self = 1.0 if self.actuator.kind == "contracting" else -1.0
        act = np.where(kappa * towards_self >= 0, 0, 1)
        p, e_p, e_e, ok = solve_pressure(self.section, self._side(act) * kappa)
        p = np.where(ok & (p >= -1e-9 * self.rating), np.maximum(p, 0.0), np.nan)
        state = self._state(p, act, e_p, e_e, ok & np.isfinite(p))
        if strict and not np.all(state.reachable):
            lo, hi = self.reachable_range
            bad = kappa[~state.reachable] if kappa.ndim else kappa
            first = float(np.ravel(bad)[0])
            raise OutOfReach(f"curvature {first:g} 1/m is outside the reachable range {lo:.4g} .. {hi:.4g} 1/m "
                             f"of a {self.width * 1000:g} mm segment at {self.rating:g} Pa")
        return state

    def p_qs(self, curvature) -> np.ndarray:
        """001's P_qs(kappa, t): pressure only (Pa), NaN where unreachable at any pressure."""
        return self.pressure(curvature).pressure

    # --- reach ---------------------------------------------------------------------------------

    @property
    def max_curvature(self) -> float:
        """|centre-line curvature| at the rated pressure (the pressure-curvature map is monotone)."""
        return float(abs(self.curvature(self.rating).curvature))

    @property
    def reachable_range(self) -> tuple[float, float]:
        k = self.max_curvature
        return (-k, k)

    def in_range(self, curvature) -> np.ndarray:
        """True where |curvature| is within what the rated pressure reaches."""
        return np.abs(np.asarray(curvature, dtype=float)) <= self.max_curvature * (1 + 1e-12)

    # --- the literal reading of eq. 4, for measurement only ------------------------------------

    def total_energy_curvature(self, pressure) -> np.ndarray:
        """Curvature from eq. 4 read as a total energy balance W_P = U_P + U_E at the final pressure.

        Not an equilibrium (see the module notes): with eq. 3 the only root is kappa = 0, so the
        neutral axis is put on the passive actuator (h_P = t, e_E = 0, U_E = 0) and
        W_P(P, e_P) = U_P(e_P) solved for e_P. For linear springs that is the dynamic overshoot
        point, about twice the static strain. Kept to measure how far it is from the simulator.
        """
        act = self.actuator
        p = np.asarray(pressure, dtype=float)
        # W_P = integral_0^e F_pressure de (the pressure force's work as the actuator strains),
        # U_P = integral_0^e -F_E de = EA e^2 / 2. For the affine law both are quadratics in e:
        # W_P = s P A (e - s e^2 / (2 e0)),  U_P = EA e^2 / 2  =>  e = s P A / (EA / 2 + P A / (2 e0)).
        s, a, e0, k = act.sign, act.effective_area, act.zero_force_strain, act.passive_stiffness
        e_p = s * p * a / (k / 2 + p * a / (2 * e0))
        return (-e_p / self.width) / (1 + e_p / 2)  # signed for actuator 0, as curvature()


def literal_system_residual(model: QuasistaticModel, pressure: float, kappa_n, h):
    """(eq. 3, eq. 4 as total energy) residuals at neutral-axis curvature kappa_n and neutral axis h.

    For the record of what 001's equations say when eq. 4 is taken as a total balance: scanned over
    (kappa_n, h) it vanishes only at kappa_n = 0 (benchmarks/bench_models.py shows it).
    """
    act = model.actuator
    t, length = model.width, model.rest_length
    kappa_n, h = np.asarray(kappa_n, dtype=float), np.asarray(h, dtype=float)
    e_p, e_e = -h * kappa_n, (t - h) * kappa_n
    f_p = pressure_force(e_p, pressure, act) + passive_force(e_p, act)
    f_e = passive_force(e_e, act)
    moment = -f_p * (-h) + (-f_e) * (t - h)
    s, a, e0, k = act.sign, act.effective_area, act.zero_force_strain, act.passive_stiffness
    work = length * s * pressure * a * (e_p - s * e_p**2 / (2 * e0))
    energy = work - length * k * e_p**2 / 2 - length * k * e_e**2 / 2
    return moment, energy


__all__ = ["Member", "OutOfReach", "QuasistaticModel", "QuasistaticState", "Section", "actuator_section",
           "literal_system_residual", "solve_pressure", "solve_strains"]
