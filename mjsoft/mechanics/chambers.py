"""004's kinematic model of the three-chamber spatial arm (section 2.2, eqs. 1-22).

Each segment has three chambers on a circle of radius d about its centre line, at 90, 210 and
330 degrees from +x (004 eq. 11; SegmentSpec.actuator_angles). The model is three steps:

1. pressures -> chamber lengths: 004 identifies this map by experiment (its Fig. S2); here it
   is the unloaded statics of the spec's segment (`ChamberStatics`: chamber forces from
   mjsoft.spec.actuator balanced by the body's axial and bending stiffness), the same
   characterization the simulator uses;
2. chamber lengths <-> attitude (kappa, phi, theta): eqs. 1-3 forward, 10-13 back;
3. attitude -> pose: each segment an arc, then its rigid dead section (eqs. 5-9), with the
   *angle correction* alpha at the base of each segment for the weight and load it carries
   (eqs. 14-22: the load moment, a Mooney-Rivlin/"Yeoh" stress in the deforming section, the
   stretch it causes and the angle that stretch tilts the section by).

Choices where 004 is ambiguous (stated in docs/kinematics.md):
- d in eqs. 1-3 is the chamber circle radius (SegmentSpec.offset); 004 calls it "radius of
  soft arm cross-section", but the equations are exact for PCC only with the chambers' distance.
- phi is the direction the segment bends towards (its shortest chamber), from atan2, so it
  covers [0, 2 pi) (004 writes tan^-1 of a ratio).
- eq. 5 as printed applies Rz(phi) twice to the position and has a sign-less Ry; the transform
  here is the proper Rz(phi) Ry(theta) Rz(-phi) arc of mjsoft.mechanics.kinematics.
- eq. 22 prints alpha = arctan(2t/D)^2; the geometry (the edge of a D-wide section stretched
  by t about the centre) gives alpha = arctan(2t/D), used here.
- the correction rotates each segment's base about the axis of the load moment (for the first
  segment that is 004's Ry(-alpha) in its bending plane; "alpha is always toward gravity" for
  the second), by alpha from the moment of the weight (less buoyancy) of everything beyond that
  base plus a tip load, solved self-consistently (the corrected pose sets the lever arms).
- the deforming length L of eq. 21 is a parameter; it defaults to the segment's dead section
  (the only non-bending part of a segment, where 004 says the rotation happens).
- C10 = 0.11 MPa, C01 = 0.02 MPa (004 gives no unit; in MPa they are a silicone's constants,
  in Pa or kPa absurdly soft).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from mjsoft.mechanics.kinematics import PCCArm, arc_transform, arm_frame, homogeneous, wrap_angle
from mjsoft.spec.actuator import passive_force, pressure_force
from mjsoft.spec.arm import ActuatorSpec, ArmSpec, SegmentSpec
from mjsoft.spec.units import GRAVITY

C10 = 0.11e6  # Pa, 004 eq. 18
C01 = 0.02e6  # Pa
SQRT3 = math.sqrt(3.0)

# Chamber angles about z from +x (004 eq. 11: cos(pi/2 - phi), cos(7 pi/6 - phi), cos(11 pi/6 - phi)).
CHAMBER_ANGLES = (math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6)


# --- eqs. 1-3: chamber lengths -> attitude ---------------------------------------------------------


def attitude_from_lengths(l1, l2, l3, d):
    """(kappa, phi, theta) of a segment from its three chamber lengths (004 eqs. 1-3).

    kappa: curvature of the centre line (1/m); phi: bending direction in [0, 2 pi) (0 when
    straight); theta: bending angle (rad). d: chamber circle radius (m).
    """
    l1, l2, l3 = (np.asarray(v, dtype=float) for v in (l1, l2, l3))
    # l1^2 + l2^2 + l3^2 - l1 l2 - l1 l3 - l2 l3, written as half the sum of squared differences so
    # that it cannot go negative by rounding.
    spread = np.sqrt(0.5 * ((l1 - l2) ** 2 + (l1 - l3) ** 2 + (l2 - l3) ** 2))
    kappa = 2.0 * spread / ((l1 + l2 + l3) * d)
    theta = 2.0 * spread / (3.0 * d)
    phi = np.where(spread > 0, wrap_angle(np.arctan2(l2 + l3 - 2.0 * l1, SQRT3 * (l2 - l3))), 0.0)
    return kappa, phi, theta


# --- eqs. 10-13: attitude -> chamber lengths -------------------------------------------------------


def lengths_from_attitude(theta, phi, initial_length, d):
    """Chamber lengths (l1, l2, l3) and centre length L for bending angle theta towards phi (004 eqs. 10-13).

    004's constraint: at most two chambers are pressurized, so the one on the inside of the bend
    (chosen by the sector of phi, eq. 10) keeps its initial length; the others follow from the
    geometry, l_j = L - d theta cos(a_j - phi).
    """
    theta = np.asarray(theta, dtype=float)
    phi = wrap_angle(phi)
    cos = [np.cos(a - phi) for a in CHAMBER_ANGLES]
    # eq. 10: chamber 1 inside for pi/6 <= phi < 5 pi/6, chamber 2 for 5 pi/6 <= phi < 3 pi/2, else 3.
    inside = np.where((phi >= math.pi / 6) & (phi < 5 * math.pi / 6), 0,
                      np.where((phi >= 5 * math.pi / 6) & (phi < 3 * math.pi / 2), 1, 2))
    cos_inside = np.choose(inside, cos)
    centre = initial_length + d * theta * cos_inside  # eqs. 11-13, first line
    lengths = tuple(centre - d * theta * c for c in cos)
    return lengths, centre


# --- pressures -> chamber lengths: the unloaded statics of a spec segment --------------------------


@dataclass(frozen=True)
class ChamberState:
    """Unloaded equilibrium of a spatial segment (arrays over the leading batch shape).

    strains: (..., 3) chamber strains; lengths: (..., 3) chamber lengths (m); centre_strain;
    curvature (1/m, centre line), phi, theta (bending angle), arc_length (centre line, m).
    """

    strains: np.ndarray
    lengths: np.ndarray
    centre_strain: np.ndarray
    curvature: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    arc_length: np.ndarray


@dataclass(frozen=True)
class ChamberStatics:
    """Chamber pressures -> chamber lengths for an unloaded spatial segment (004's Fig. S2 map).

    Chamber j at r_j on the circle of radius d has strain e_j = e_c - kappa_n . r_j (plane
    sections; kappa_n = bending angle / rest length, as a vector towards the bending direction).
    Equilibrium (stationary potential): sum F_j = EA e_c and sum F_j r_j = -EI kappa_n, with
    F_j the chamber force of mjsoft.spec.actuator (pressure force plus any passive stiffness) and
    EA, EI the body's (the joint stiffness of the simulated plates). An inextensible segment (a
    backbone, 003's arm: `extensible` False) keeps e_c = 0 and adds the rod's EI.
    """

    radius: float
    rest_length: float
    actuator: ActuatorSpec
    axial_stiffness: float
    bending_stiffness: float
    angles: tuple[float, ...] = CHAMBER_ANGLES
    extensible: bool = True
    _xy: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        xy = np.array([[math.cos(a), math.sin(a)] for a in self.angles]) * self.radius
        object.__setattr__(self, "_xy", xy)

    @classmethod
    def from_segment(cls, seg: SegmentSpec) -> "ChamberStatics":
        if seg.layout != "spatial":
            raise ValueError("ChamberStatics is for spatial (three-chamber) segments")
        body = seg.body
        ea = body.axial_stiffness if body is not None else 0.0
        ei = body.bending_stiffness if body is not None else 0.0
        if seg.backbone is not None:
            ei += seg.backbone.bending_stiffness
        return cls(seg.offset, seg.length, seg.actuator, ea, ei, tuple(seg.actuator_angles()), seg.extensible)

    def solve(self, pressures, iterations: int = 20) -> ChamberState:
        """Equilibrium at chamber pressures (..., 3) in Pa (Newton; one step for the affine law)."""
        p = np.asarray(pressures, dtype=float)
        if p.shape[-1:] != (3,):
            raise ValueError(f"pressures: expected 3 chamber pressures in the last axis, got shape {p.shape}")
        act = self.actuator
        a, e0, k = act.effective_area, act.zero_force_strain, act.passive_stiffness
        xy = self._xy
        x = np.zeros(p.shape[:-1] + (3,))  # unknowns: e_c, kappa_n x, kappa_n y
        ea, ei = self.axial_stiffness, self.bending_stiffness
        for _ in range(iterations):
            e = x[..., :1] - x[..., 1:2] * xy[:, 0] - x[..., 2:3] * xy[:, 1]  # (..., 3)
            f = pressure_force(e, p, act) + passive_force(e, act)
            slope = -p * a / e0 - k  # d F / d e of the affine law
            res = np.stack([f.sum(-1) - ea * x[..., 0],
                            (f * xy[:, 0]).sum(-1) + ei * x[..., 1],
                            (f * xy[:, 1]).sum(-1) + ei * x[..., 2]], -1)
            de = np.stack([np.ones(3) + 0 * slope, -xy[:, 0] + 0 * slope, -xy[:, 1] + 0 * slope], -1)  # (..., 3, 3)
            w = np.stack([np.ones(3), xy[:, 0], xy[:, 1]], 0)  # rows: weights of each residual
            jac = np.einsum("rj,...j,...jc->...rc", w, slope, de)
            jac = jac + np.diag([-ea, ei, ei])
            if not self.extensible:  # e_c stays 0: its equation becomes e_c = 0
                res[..., 0] = 0.0
                jac[..., 0, :] = [1.0, 0.0, 0.0]
            step = np.linalg.solve(jac, -res[..., None])[..., 0]
            x = x + step
            if np.max(np.abs(step), initial=0.0) < 1e-14:
                break
        e = x[..., :1] - x[..., 1:2] * xy[:, 0] - x[..., 2:3] * xy[:, 1]
        lengths = self.rest_length * (1 + e)
        kappa, phi, theta = attitude_from_lengths(lengths[..., 0], lengths[..., 1], lengths[..., 2], self.radius)
        return ChamberState(e, lengths, x[..., 0], kappa, phi, theta, self.rest_length * (1 + x[..., 0]))

    @property
    def max_curvature(self) -> float:
        """Radius of the largest curvature disk reachable in every direction within the rating.

        The reachable set is bounded by one chamber at its rating and a neighbour from 0 up to
        its rating (a near-regular hexagon); its inscribed radius is the bound.
        """
        rating = self.actuator.pressure_rating
        ramp = np.linspace(0.0, 1.0, 41) * rating
        cases = []
        for i in range(3):
            for j in range(3):
                if i != j:
                    p = np.zeros((ramp.size, 3))
                    p[:, i] = rating
                    p[:, j] = ramp
                    cases.append(p)
        return float(np.min(self.solve(np.concatenate(cases)).curvature))


# --- eqs. 14-22: the angle correction ---------------------------------------------------------------


def mooney_stress(stretch, c10: float = C10, c01: float = C01):
    """004 eq. 18: sigma = (l^4 - 1) / l^3 (2 C10 + C01 (l - 1/l)^2), Pa."""
    lam = np.asarray(stretch, dtype=float)
    return (lam**4 - 1) / lam**3 * (2 * c10 + c01 * (lam - 1 / lam) ** 2)


def stretch_for_stress(stress, c10: float = C10, c01: float = C01):
    """Invert eq. 18 for the stretch (monotone on stretch > 0), vectorized Newton."""
    sigma = np.asarray(stress, dtype=float)
    lam = 1.0 + sigma / (8.0 * c10)  # small-strain start: sigma ~ 8 C10 (l - 1)
    lam = np.maximum(lam, 0.2)
    for _ in range(60):
        f = mooney_stress(lam, c10, c01) - sigma
        h = 1e-7 * lam
        df = (mooney_stress(lam + h, c10, c01) - mooney_stress(lam - h, c10, c01)) / (2 * h)
        step = f / df
        lam = np.maximum(lam - step, 0.5 * lam)
        if np.max(np.abs(step), initial=0.0) < 1e-14:
            break
    return lam


def correction_angle(moment, diameter: float, length: float, c10: float = C10, c01: float = C01):
    """Angle alpha (rad) by which a load moment (N m) tilts a segment's base (004 eqs. 20-22).

    sigma = 12 M / D^3 (eq. 20, 004's approximation of eq. 19); stretch from eq. 18; the edge
    elongates by t = L (stretch - 1) over the deforming length L (eq. 21); alpha = arctan(2 t / D).
    """
    m = np.abs(np.asarray(moment, dtype=float))
    sigma = 12.0 * m / diameter**3
    t = length * (stretch_for_stress(sigma, c10, c01) - 1.0)
    return np.arctan(2.0 * t / diameter)


# --- the whole arm --------------------------------------------------------------------------------


@dataclass(frozen=True)
class ArmPose:
    """004's model output: tip position (m) and rotation in the arm frame, each segment's end frame
    (n, 4, 4), attitudes (kappa, phi, theta per segment), correction angles alpha (rad) and load
    moments (N m) at each segment base."""

    tip_position: np.ndarray
    tip_rotation: np.ndarray
    frames: np.ndarray
    kappa: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    alpha: np.ndarray
    moment: np.ndarray


@dataclass(frozen=True)
class SpatialArmModel:
    """004's kinematics of a spec's spatial arm: pressures -> chamber lengths -> attitudes -> pose.

        model = SpatialArmModel.from_spec(load_arm("spatial-2seg"))
        model.pose([[90e3, 0, 0], [0, 60e3, 0]], correction=True).tip_position

    deforming_lengths: L of eq. 21 per segment (default: its dead section length);
    weights: (arc coordinate along the rest arm (m), net weight (N)) of each lump of the arm,
    weight less buoyancy in the spec's medium (zero without gravity); gravity: unit vector of
    gravity in the arm frame.
    """

    spec: ArmSpec
    statics: tuple[ChamberStatics, ...]
    deforming_lengths: tuple[float, ...]
    weights: tuple[tuple[float, float], ...]
    gravity: np.ndarray
    c10: float = C10
    c01: float = C01

    @classmethod
    def from_spec(cls, spec: ArmSpec, deforming_lengths=None, c10: float = C10, c01: float = C01):
        from mjsoft.build.layout import arm_layout

        if not all(s.layout == "spatial" for s in spec.segments):
            raise ValueError(f"{spec.name}: 004's chamber model needs spatial (three-chamber) segments")
        statics = tuple(ChamberStatics.from_segment(s) for s in spec.segments)
        if deforming_lengths is None:
            deforming_lengths = tuple(s.dead_length if s.dead_length > 0 else s.plate_spacing for s in spec.segments)
        lumps = []
        if spec.gravity:
            for body in arm_layout(spec):
                for comp in body.components:
                    net = (comp.mass - spec.medium.density * comp.volume) * GRAVITY
                    if net != 0:
                        lumps.append((float(comp.com[2]), float(net)))
        _, rot = arm_frame(spec)
        down = rot.T @ np.array([0.0, 0.0, -1.0])
        return cls(spec, statics, tuple(float(v) for v in deforming_lengths), tuple(lumps), down, c10, c01)

    def attitudes(self, pressures):
        """Per segment (kappa, phi, theta, centre length) from chamber pressures (n, 3), unloaded."""
        p = np.asarray(pressures, dtype=float)
        n = self.spec.n_segments
        if p.shape != (n, 3):
            raise ValueError(f"pressures: expected ({n}, 3) chamber pressures, got shape {p.shape}")
        states = [st.solve(p[i]) for i, st in enumerate(self.statics)]
        return (np.array([s.curvature for s in states]), np.array([s.phi for s in states]),
                np.array([s.theta for s in states]), np.array([s.arc_length for s in states]))

    def pose(self, pressures, correction: bool = True, tip_load: float = 0.0, iterations: int = 50) -> ArmPose:
        """The arm's pose at chamber pressures (n, 3) Pa, with or without the angle correction.

        tip_load: an extra weight (N, along gravity) hanging at the tip (004 eq. 14's F).
        """
        kappa, phi, theta, arc = self.attitudes(pressures)
        return self.pose_from_attitudes(kappa, phi, arc, correction, tip_load, iterations)

    def pose_from_attitudes(self, kappa, phi, arc_lengths, correction: bool = True, tip_load: float = 0.0,
                            iterations: int = 50) -> ArmPose:
        spec = self.spec
        n = spec.n_segments
        arm = PCCArm(tuple(float(v) for v in arc_lengths), tuple(s.dead_length for s in spec.segments), True)
        local = arm.segment_transforms(np.asarray(kappa, dtype=float), np.asarray(phi, dtype=float))
        alpha = np.zeros(n)
        axes = np.zeros((n, 3))
        moments = np.zeros(n)
        frames = _chain(local, alpha, axes)
        if correction:
            for _ in range(iterations):
                moment_vectors = self._load_moments(arm, kappa, phi, frames, tip_load)
                moments = np.linalg.norm(moment_vectors, axis=-1)
                new_alpha = np.array([correction_angle(m, s.width, length, self.c10, self.c01)
                                      for m, s, length in zip(moments, spec.segments, self.deforming_lengths)])
                safe = np.where(moments > 0, moments, 1.0)[:, None]
                axes = np.where(moments[:, None] > 0, moment_vectors / safe, 0.0)
                change = np.max(np.abs(new_alpha - alpha))
                alpha = new_alpha
                frames = _chain(local, alpha, axes)
                if change < 1e-12:
                    break
        theta = np.asarray(kappa) * np.asarray(arc_lengths)
        tip = frames[-1]
        return ArmPose(tip[:3, 3].copy(), tip[:3, :3].copy(), frames, np.asarray(kappa, dtype=float),
                       np.asarray(phi, dtype=float), theta, alpha, moments)

    def _load_moments(self, arm: PCCArm, kappa, phi, frames, tip_load: float) -> np.ndarray:
        """Moment (arm frame, N m) of the weight beyond each segment's base, about that base (eq. 14)."""
        spec = self.spec
        starts = np.cumsum([0.0] + [s.length + s.dead_length for s in spec.segments])
        bases = [np.eye(4)] + [frames[i] for i in range(spec.n_segments - 1)]
        # segment ends in their own (corrected) base frames: frames[i] = base_i . Rot(alpha_i) . local_i
        ends = [np.linalg.solve(bases[i], frames[i]) for i in range(spec.n_segments)]
        local = arm.segment_transforms(np.asarray(kappa, dtype=float), np.asarray(phi, dtype=float))
        rotations = [ends[i][:3, :3] @ local[i][:3, :3].T for i in range(spec.n_segments)]  # Rot(alpha_i)
        points, forces = [], []
        for z, w in self.weights:
            i = int(np.clip(np.searchsorted(starts, z, side="right") - 1, 0, spec.n_segments - 1))
            seg = spec.segments[i]
            along = z - starts[i]
            if along <= seg.length:  # on the arc, at the same fraction of its (deformed) length
                s = arm.lengths[i] * along / seg.length
                local = rotations[i] @ arc_transform(kappa[i], s, phi[i])[:3, 3]
            else:  # on the dead section, back from its end along its axis
                local = ends[i][:3, 3] - ends[i][:3, 2] * (seg.length + seg.dead_length - along)
            points.append(bases[i][:3, :3] @ local + bases[i][:3, 3])
            forces.append(w)
        points = np.array(points).reshape(-1, 3)
        forces = np.array(forces)
        tip = frames[-1][:3, 3]
        out = np.zeros((spec.n_segments, 3))
        for i in range(spec.n_segments):
            origin = bases[i][:3, 3]
            beyond = np.array([z >= starts[i] for z, _ in self.weights], dtype=bool)
            lever = points[beyond] - origin
            out[i] = np.cross(lever, forces[beyond, None] * self.gravity).sum(0)
            out[i] += np.cross(tip - origin, tip_load * self.gravity)
        return out


def _chain(local, alpha, axes) -> np.ndarray:
    """Segment end frames with each segment's base rotated by alpha_i about the arm-frame axis_i."""
    n = local.shape[0]
    frames = np.empty_like(local)
    acc = np.eye(4)
    for i in range(n):
        if alpha[i] != 0:
            axis_local = acc[:3, :3].T @ axes[i]
            acc = acc @ homogeneous(Rotation.from_rotvec(alpha[i] * axis_local).as_matrix(), np.zeros(3))
        acc = acc @ local[i]
        frames[i] = acc
    return frames


def statics_spec(spec: ArmSpec, damping_time: float = 0.3) -> ArmSpec:
    """The same arm with a slower-dying body (Kelvin-Voigt time `damping_time`), for measuring statics.

    Joint damping vanishes at rest, so every equilibrium is unchanged; the spatial reference
    arm's lowest bending mode is damped by well under 1 % otherwise and takes minutes of
    simulated time to settle.
    """
    import dataclasses

    segs = tuple(s if s.body is None
                 else dataclasses.replace(s, body=dataclasses.replace(s.body, damping_time=damping_time))
                 for s in spec.segments)
    return spec.replace(segments=segs)


__all__ = ["ArmPose", "C01", "C10", "CHAMBER_ANGLES", "ChamberState", "ChamberStatics", "SpatialArmModel",
           "attitude_from_lengths", "correction_angle", "lengths_from_attitude", "mooney_stress",
           "statics_spec", "stretch_for_stress"]
