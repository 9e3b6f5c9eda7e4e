"""Piecewise constant curvature (PCC) kinematics of planar and spatial arms of any number of segments.

Each segment is a circular arc (curvature kappa, arc length s, bending-plane angle phi) followed
by a rigid straight dead section (spacer plate, connector: SegmentSpec.dead_length). Forward
kinematics chains homogeneous transforms (002 eq. 3; 004 eqs. 4-9):

    T_arc(kappa, s, phi) = [ Rz(phi) Ry(kappa s) Rz(-phi)   p ]      p = (cos phi (1 - cos kappa s) / kappa,
                           [ 0                              1 ]           sin phi (1 - cos kappa s) / kappa,
                                                                          sin kappa s / kappa)
    T_dead(d) = translation d along z,    T_tip = prod_i T_arc,i T_dead,i

Conventions (the arm frame): origin at the base plate, +z along the straight arm. Planar arms bend
in the x-z plane with signed curvature, positive towards +x (towards actuator 0) - the same as
phi = 0, and a negative curvature is the same arc as |kappa| with phi = pi. Spatial curvature is
>= 0 with phi in [0, 2 pi), the direction (about z from +x) the segment bends towards.

Every formula is written with sin(x)/x and (1 - cos x)/x^2, evaluated through numpy's sinc, so
the straight case kappa -> 0 is exact and smooth (no 1/kappa anywhere). Everything is vectorized
over leading batch dimensions.

The arc is computed from the curvature vector u = kappa (cos phi, sin phi), in which it is
smooth through the straight pose (where phi is undefined). Inverse kinematics
(`PCCArm.inverse`) is bounded least squares that keeps every segment within its reachable
curvature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from mjsoft.spec.arm import pointing_quat

TWO_PI = 2.0 * math.pi

# |kappa s| below which the derivative of sin(x)/x is taken from its series (the closed form
# (x cos x - sin x) / x^2 cancels catastrophically near 0).
_SERIES_BELOW = 1e-2


# --- smooth arc functions -------------------------------------------------------------------------


def _sin_over(x):
    """sin(x) / x, 1 at 0."""
    return np.sinc(np.asarray(x) / math.pi)


def _versin_over_sq(x):
    """(1 - cos x) / x^2 = sinc^2(x / 2) / 2, 1/2 at 0."""
    half = _sin_over(np.asarray(x) / 2.0)
    return 0.5 * half * half


def _d_sin_over(x):
    """d/dx [sin(x) / x] = (cos x - sin(x)/x) / x; series near 0."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < _SERIES_BELOW
    safe = np.where(small, 1.0, x)
    closed = (np.cos(safe) - _sin_over(safe)) / safe
    x2 = x * x
    series = x * (-1.0 / 3.0 + x2 * (1.0 / 30.0 - x2 / 840.0))
    return np.where(small, series, closed)


def _d_versin_over_sq(x):
    """d/dx [(1 - cos x) / x^2] = (sin(x)/x - 2 (1 - cos x)/x^2) / x; series near 0."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < _SERIES_BELOW
    safe = np.where(small, 1.0, x)
    closed = (_sin_over(safe) - 2.0 * _versin_over_sq(safe)) / safe
    x2 = x * x
    series = x * (-1.0 / 12.0 + x2 * (1.0 / 180.0 - x2 / 6720.0))
    return np.where(small, series, closed)


def wrap_angle(angle):
    """Angle(s) wrapped into [0, 2 pi)."""
    wrapped = np.mod(np.asarray(angle, dtype=float), TWO_PI)
    # mod can return exactly 2 pi for tiny negative inputs
    return np.where(wrapped >= TWO_PI, 0.0, wrapped)


def canonical_arc(kappa, phi):
    """(kappa >= 0, phi in [0, 2 pi)) describing the same arc as a signed (kappa, phi)."""
    kappa = np.asarray(kappa, dtype=float)
    phi = np.asarray(phi, dtype=float)
    flip = kappa < 0
    return np.abs(kappa), wrap_angle(np.where(flip, phi + math.pi, phi))


def cartesian_curvature(kappa, phi):
    """u = kappa (cos phi, sin phi): the curvature vector, smooth through the straight pose."""
    kappa = np.asarray(kappa, dtype=float)
    phi = np.asarray(phi, dtype=float)
    return np.stack([kappa * np.cos(phi), kappa * np.sin(phi)], axis=-1)


def polar_curvature(u):
    """(kappa >= 0, phi in [0, 2 pi)) from a curvature vector (..., 2); phi = 0 when straight."""
    u = np.asarray(u, dtype=float)
    kappa = np.hypot(u[..., 0], u[..., 1])
    phi = np.where(kappa > 0, wrap_angle(np.arctan2(u[..., 1], u[..., 0])), 0.0)
    return kappa, phi


# --- transforms -----------------------------------------------------------------------------------


def homogeneous(rotation, position):
    """(..., 4, 4) from (..., 3, 3) and (..., 3)."""
    rotation = np.asarray(rotation, dtype=float)
    position = np.asarray(position, dtype=float)
    shape = np.broadcast_shapes(rotation.shape[:-2], position.shape[:-1])
    out = np.zeros(shape + (4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = position
    out[..., 3, 3] = 1.0
    return out


def arc_transform_u(u, length):
    """Arc transform from the curvature vector u = kappa (cos phi, sin phi) (..., 2) and arc length.

    Rotation about the axis (-uy, ux, 0) by |u| s (Rodrigues, in smooth form); position
    (s^2 ux h, s^2 uy h, s sin(x)/x) with x = |u| s and h = (1 - cos x) / x^2.
    """
    u = np.asarray(u, dtype=float)
    s = np.asarray(length, dtype=float)
    ux, uy = u[..., 0], u[..., 1]
    x = np.hypot(ux, uy) * s
    g, h = _sin_over(x), _versin_over_sq(x)
    shape = np.broadcast_shapes(ux.shape, s.shape)
    ux, uy, s, g, h = (np.broadcast_to(a, shape) for a in (ux, uy, s, g, h))
    out = np.zeros(shape + (4, 4))
    # R = I + s g W + s^2 h W^2 with W = [w]x, w = (-uy, ux, 0).
    sg, s2h = s * g, s * s * h
    out[..., 0, 0] = 1.0 - s2h * ux * ux
    out[..., 0, 1] = -s2h * ux * uy
    out[..., 0, 2] = sg * ux
    out[..., 1, 0] = -s2h * ux * uy
    out[..., 1, 1] = 1.0 - s2h * uy * uy
    out[..., 1, 2] = sg * uy
    out[..., 2, 0] = -sg * ux
    out[..., 2, 1] = -sg * uy
    out[..., 2, 2] = 1.0 - s2h * (ux * ux + uy * uy)
    out[..., 0, 3] = s2h * ux
    out[..., 1, 3] = s2h * uy
    out[..., 2, 3] = sg
    out[..., 3, 3] = 1.0
    return out


def arc_transform(kappa, length, phi=0.0):
    """Homogeneous transform (..., 4, 4) from the start to the end of a constant-curvature arc.

    002 eq. 3: rotation Rz(phi) Ry(kappa s) Rz(-phi); position (cos phi, sin phi) (1 - cos ks)/k
    in x-y and sin(ks)/k along z. kappa may be signed (planar), phi any angle.
    """
    return arc_transform_u(cartesian_curvature(kappa, phi), length)


def dead_transform(length):
    """A rigid straight section: translation along z (004 eq. 7)."""
    length = np.asarray(length, dtype=float)
    out = np.zeros(length.shape + (4, 4))
    out[..., 0, 0] = out[..., 1, 1] = out[..., 2, 2] = out[..., 3, 3] = 1.0
    out[..., 2, 3] = length
    return out


def _arc_derivatives_u(u, length):
    """d T_arc / d ux and d T_arc / d uy, each (..., 4, 4)."""
    u = np.asarray(u, dtype=float)
    s = np.asarray(length, dtype=float)
    ux, uy = u[..., 0], u[..., 1]
    k = np.hypot(ux, uy)
    x = k * s
    g, h = _sin_over(x), _versin_over_sq(x)
    dg, dh = _d_sin_over(x), _d_versin_over_sq(x)
    # d x / d ux = s ux / k; with dg/dx = x * (dg/dx / x) the ratio stays finite at k = 0:
    # dg/dux = dg/dx * s * ux / k = (dg/dx / x) * s^2 * ux. Both series start with a factor x.
    safe_x = np.where(x > 0, x, 1.0)
    dg_over_x = np.where(x > 0, dg / safe_x, -1.0 / 3.0)
    dh_over_x = np.where(x > 0, dh / safe_x, -1.0 / 12.0)
    shape = np.broadcast_shapes(ux.shape, s.shape)
    out = []
    for comp in (0, 1):
        uc = u[..., comp]
        dgc = dg_over_x * s * s * uc  # d g / d u_comp
        dhc = dh_over_x * s * s * uc
        d = np.zeros(shape + (4, 4))
        sg, s2h = s * g, s * s * h
        dsg, ds2h = s * dgc, s * s * dhc
        dux = 1.0 if comp == 0 else 0.0
        duy = 1.0 - dux
        d[..., 0, 0] = -(ds2h * ux * ux + s2h * 2 * ux * dux)
        d[..., 0, 1] = -(ds2h * ux * uy + s2h * (dux * uy + ux * duy))
        d[..., 0, 2] = dsg * ux + sg * dux
        d[..., 1, 0] = d[..., 0, 1]
        d[..., 1, 1] = -(ds2h * uy * uy + s2h * 2 * uy * duy)
        d[..., 1, 2] = dsg * uy + sg * duy
        d[..., 2, 0] = -d[..., 0, 2]
        d[..., 2, 1] = -d[..., 1, 2]
        d[..., 2, 2] = -(ds2h * (ux * ux + uy * uy) + s2h * 2 * (ux * dux + uy * duy))
        d[..., 0, 3] = ds2h * ux + s2h * dux
        d[..., 1, 3] = ds2h * uy + s2h * duy
        d[..., 2, 3] = dsg
        out.append(d)
    return out


# --- the arm --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IKResult:
    """A numerical inverse-kinematics solution.

    kappa, phi: per segment (planar: signed kappa, phi = 0); position: the tip it reaches;
    error: distance to the target (m); success: converged to within the tolerance (a target
    outside the reachable workspace gives the nearest reachable configuration and False).
    """

    kappa: np.ndarray
    phi: np.ndarray
    position: np.ndarray
    error: float
    success: bool


@dataclass(frozen=True)
class Workspace:
    """Sampled configurations (n, segments) and the tip positions (n, 3) they reach, arm frame."""

    kappa: np.ndarray
    phi: np.ndarray
    tip: np.ndarray


@dataclass(frozen=True)
class PCCArm:
    """A chain of constant-curvature segments, each followed by a rigid dead section.

    lengths: arc length of each bending section (m); dead_lengths: rigid section after each
    (m); spatial: False for planar arms (signed curvature in the x-z plane, no phi);
    max_curvature: reachable |kappa| of each segment (1/m; inf for unbounded), the bound
    inverse kinematics and workspace sampling respect.
    """

    lengths: tuple[float, ...]
    dead_lengths: tuple[float, ...]
    spatial: bool = False
    max_curvature: tuple[float, ...] | None = None

    def __post_init__(self):
        n = len(self.lengths)
        if n == 0:
            raise ValueError("lengths: an arm needs at least one segment")
        if len(self.dead_lengths) != n:
            raise ValueError(f"dead_lengths: expected {n} values, got {len(self.dead_lengths)}")
        if self.max_curvature is not None and len(self.max_curvature) != n:
            raise ValueError(f"max_curvature: expected {n} values, got {len(self.max_curvature)}")
        for name in ("lengths", "dead_lengths"):
            for i, v in enumerate(getattr(self, name)):
                if not (math.isfinite(v) and v >= 0 and (v > 0 or name == "dead_lengths")):
                    raise ValueError(f"{name}[{i}]: must be {'>' if name == 'lengths' else '>='} 0 m, got {v!r}")

    @classmethod
    def from_spec(cls, spec, lengths=None, bounded: bool = True) -> "PCCArm":
        """The PCC model of an arm spec, with its rest (or given) bending lengths and dead sections.

        With `bounded`, each segment's max curvature is what its actuators reach at their rated
        pressure, unloaded: the quasistatic model for planar segments, the chamber statics for
        spatial ones.
        """
        segs = spec.segments
        spatial = any(s.layout == "spatial" for s in segs)
        if spatial and not all(s.layout == "spatial" for s in segs):
            raise ValueError(f"{spec.name}: mixes planar and spatial segments; PCCArm needs one kind")
        bounds = None
        if bounded:
            from mjsoft.mechanics.chambers import ChamberStatics
            from mjsoft.mechanics.quasistatic import QuasistaticModel

            bounds = tuple(ChamberStatics.from_segment(s).max_curvature if s.layout == "spatial"
                           else QuasistaticModel.from_segment(s).max_curvature for s in segs)
        lengths = tuple(float(v) for v in (lengths if lengths is not None else [s.length for s in segs]))
        return cls(lengths, tuple(float(s.dead_length) for s in segs), spatial, bounds)

    @property
    def n_segments(self) -> int:
        return len(self.lengths)

    @property
    def rest_length(self) -> float:
        return float(sum(self.lengths) + sum(self.dead_lengths))

    def _bounds(self) -> np.ndarray:
        if self.max_curvature is None:
            return np.full(self.n_segments, np.inf)
        return np.asarray(self.max_curvature, dtype=float)

    def _curvature_vectors(self, kappa, phi) -> np.ndarray:
        kappa = np.asarray(kappa, dtype=float)
        if kappa.shape[-1:] != (self.n_segments,):
            raise ValueError(f"kappa: expected {self.n_segments} curvatures in the last axis, got shape {kappa.shape}")
        if phi is None:
            phi = np.zeros_like(kappa)
        elif not self.spatial and np.any(np.asarray(phi) != 0):
            raise ValueError("phi: a planar arm bends in its x-z plane; give signed curvatures instead")
        return cartesian_curvature(kappa, np.broadcast_to(np.asarray(phi, dtype=float), kappa.shape))

    def _lengths(self, lengths) -> np.ndarray:
        if lengths is None:
            return np.asarray(self.lengths, dtype=float)
        lengths = np.asarray(lengths, dtype=float)
        if lengths.shape[-1:] != (self.n_segments,):
            raise ValueError(f"lengths: expected {self.n_segments} lengths in the last axis, got shape {lengths.shape}")
        return lengths

    def segment_transforms(self, kappa, phi=None, lengths=None) -> np.ndarray:
        """(..., n, 4, 4): each segment's arc followed by its dead section, in its own base frame."""
        u = self._curvature_vectors(kappa, phi)
        arcs = arc_transform_u(u, self._lengths(lengths))
        dead = dead_transform(np.asarray(self.dead_lengths))
        # T_arc @ T_dead: the dead section only adds d * (arc end's z axis) to the position.
        out = arcs.copy()
        out[..., :3, 3] += arcs[..., :3, 2] * dead[..., 2, 3][..., None]
        return out

    def frames(self, kappa, phi=None, lengths=None) -> np.ndarray:
        """(..., n, 4, 4): the pose of the end of each segment's dead section in the arm frame."""
        local = self.segment_transforms(kappa, phi, lengths)
        out = np.empty_like(local)
        acc = local[..., 0, :, :]
        out[..., 0, :, :] = acc
        for i in range(1, self.n_segments):
            acc = acc @ local[..., i, :, :]
            out[..., i, :, :] = acc
        return out

    def forward(self, kappa, phi=None, lengths=None) -> np.ndarray:
        """(..., 4, 4): the tip pose (end of the last dead section) in the arm frame."""
        local = self.segment_transforms(kappa, phi, lengths)
        acc = local[..., 0, :, :]
        for i in range(1, self.n_segments):
            acc = acc @ local[..., i, :, :]
        return acc

    def planar_poses(self, kappa, lengths=None) -> np.ndarray:
        """Planar arms: (..., 2 n + 1, 3) poses (x, z, theta) along the chain, in the arm frame.

        Rows: the base, then the end of each arc and the end of its dead section, in turn
        (a zero-length dead section repeats the arc's end). theta is the tangent's angle from +z
        towards +x (the bending angle so far): tangent (sin theta, cos theta), positive-curvature
        side (cos theta, -sin theta). The same chain as `frames`, in 2-D: a few dozen array
        operations instead of 4 x 4 products, for the planner's many small batches.
        """
        if self.spatial:
            raise ValueError("planar_poses: a spatial arm has no single bending plane")
        kappa = np.asarray(kappa, dtype=float)
        if kappa.shape[-1:] != (self.n_segments,):
            raise ValueError(f"kappa: expected {self.n_segments} curvatures in the last axis, got shape {kappa.shape}")
        s = self._lengths(lengths)
        turn = kappa * s
        after = np.cumsum(turn, axis=-1)
        before = after - turn
        along = s * _sin_over(turn)
        across = turn * s * _versin_over_sq(turn)
        sb, cb, sa, ca = np.sin(before), np.cos(before), np.sin(after), np.cos(after)
        dead = np.asarray(self.dead_lengths)
        step = np.stack([np.stack([sb * along + cb * across, cb * along - sb * across], -1),
                         np.stack([sa * dead, ca * dead], -1)], -2)  # (..., n, 2 [arc, dead], 2 [x, z])
        xz = np.cumsum(step.reshape(kappa.shape[:-1] + (2 * self.n_segments, 2)), axis=-2)
        theta = np.repeat(after, 2, axis=-1)
        poses = np.concatenate([xz, theta[..., None]], axis=-1)
        base = np.zeros(kappa.shape[:-1] + (1, 3))
        return np.concatenate([base, poses], axis=-2)

    def tip_position(self, kappa, phi=None, lengths=None) -> np.ndarray:
        return self.forward(kappa, phi, lengths)[..., :3, 3]

    def backbone(self, kappa, phi=None, lengths=None, per_segment: int = 11) -> np.ndarray:
        """(..., N, 3) points along the centre line, base first, tip last, arm frame.

        `per_segment` points span each arc (both ends included; shared ends counted once), then
        the end of its dead section where there is one.
        """
        if per_segment < 2:
            raise ValueError(f"per_segment: need at least 2 points per arc, got {per_segment}")
        u = self._curvature_vectors(kappa, phi)
        s = self._lengths(lengths)
        frames = self.frames(kappa, phi, lengths)
        batch = u.shape[:-2]
        frac = np.linspace(0.0, 1.0, per_segment)[1:]
        pts = [np.zeros(batch + (1, 3))]
        for i in range(self.n_segments):
            base = frames[..., i - 1, :, :] if i > 0 else homogeneous(np.eye(3), np.zeros(3))
            base = np.broadcast_to(base, batch + (4, 4))
            si = np.asarray(s[..., i])[..., None] * frac  # (..., m)
            local = arc_transform_u(u[..., i, None, :], si)[..., :3, 3]  # (..., m, 3)
            pts.append(np.einsum("...ij,...mj->...mi", base[..., :3, :3], local) + base[..., None, :3, 3])
            if self.dead_lengths[i] > 0:
                pts.append(frames[..., i, None, :3, 3])
        return np.concatenate(pts, axis=-2)

    # --- derivatives ---------------------------------------------------------------------------

    def _jacobian_u(self, u, lengths=None) -> np.ndarray:
        """(..., 3, n, 2): d tip position / d u_i (Cartesian curvature of each segment)."""
        s = self._lengths(lengths)
        arcs = arc_transform_u(u, s)
        dead = np.asarray(self.dead_lengths)
        local = arcs.copy()
        local[..., :3, 3] += arcs[..., :3, 2] * dead[..., None]
        n = self.n_segments
        batch = u.shape[:-2]
        prefix = [np.broadcast_to(np.eye(4), batch + (4, 4))]
        for i in range(n - 1):
            prefix.append(prefix[-1] @ local[..., i, :, :])
        # suffix point: the tip in the frame at the end of arc i (before its dead section)
        tip_after = np.zeros(batch + (n, 4))
        point = np.zeros(batch + (4,))
        point[..., 3] = 1.0
        for i in range(n - 1, -1, -1):
            tip_after[..., i, :] = point.copy()
            tip_after[..., i, 2] += dead[i]  # the dead section of segment i
            point = np.einsum("...ij,...j->...i", local[..., i, :, :], point)
        jac = np.zeros(batch + (3, n, 2))
        d_ux, d_uy = _arc_derivatives_u(u, s)
        for i in range(n):
            for c, d in enumerate((d_ux, d_uy)):
                local_d = np.einsum("...ij,...j->...i", d[..., i, :, :], tip_after[..., i, :])
                jac[..., :, i, c] = np.einsum("...ij,...j->...i", prefix[i][..., :3, :3], local_d[..., :3])
        return jac

    def jacobian(self, kappa, phi=None, lengths=None) -> np.ndarray:
        """d tip position / d configuration.

        Planar arms: (..., 3, n), columns d/d kappa_i. Spatial arms: (..., 3, 2n), columns
        d/d kappa_1..kappa_n then d/d phi_1..phi_n (the phi columns vanish for straight segments).
        """
        kappa = np.asarray(kappa, dtype=float)
        u = self._curvature_vectors(kappa, phi)
        ju = self._jacobian_u(u, lengths)
        ph = np.zeros_like(kappa) if phi is None else np.broadcast_to(np.asarray(phi, dtype=float), kappa.shape)
        c, s = np.cos(ph)[..., None, :], np.sin(ph)[..., None, :]
        d_kappa = ju[..., 0] * c + ju[..., 1] * s
        if not self.spatial:
            return d_kappa
        d_phi = (-ju[..., 0] * s + ju[..., 1] * c) * kappa[..., None, :]
        return np.concatenate([d_kappa, d_phi], axis=-1)

    # --- inverse kinematics and workspace ------------------------------------------------------

    def inverse(self, target, initial=None, lengths=None, tolerance: float = 1e-6, restarts: int = 8,
                seed: int = 0) -> IKResult:
        """Curvatures (and planes) that put the tip at `target` (arm frame, m), each within its bound.

        Bounded nonlinear least squares (scipy's trust-region reflective) on the tip error with
        the analytic Jacobian: planar arms in kappa_i in [-max, max], spatial arms in
        (kappa_i in [0, max], phi_i free). Started from `initial` (kappa, or (kappa, phi)), then
        near the straight arm, then from seeded random configurations, until one converges to
        `tolerance` (m). A target out of reach gives the closest configuration found and
        success False. Redundant arms have many solutions; the one returned depends on the start.
        """
        target = np.asarray(target, dtype=float)
        if target.shape != (3,):
            raise ValueError(f"target: expected a 3-vector, got shape {target.shape}")
        n = self.n_segments
        bounds = self._bounds()
        finite = np.isfinite(bounds)
        reach = np.where(finite, bounds, TWO_PI / np.asarray(self.lengths))
        scale = self.rest_length
        rng = np.random.default_rng(seed)
        if self.spatial:
            lower = np.r_[np.zeros(n), np.full(n, -np.inf)]
            upper = np.r_[bounds, np.full(n, np.inf)]
        else:
            lower, upper = -bounds, bounds

        def split(x):
            return (x[:n], x[n:]) if self.spatial else (x, None)

        def residual(x):
            k, ph = split(x)
            return (self.tip_position(k, ph, lengths) - target) / scale

        def jacobian(x):
            k, ph = split(x)
            return self.jacobian(k, ph, lengths) / scale

        starts = []
        if initial is not None:
            k0, ph0 = initial if isinstance(initial, tuple) else (initial, None)
            k0 = np.asarray(k0, dtype=float)
            if self.spatial:
                k0, ph0 = canonical_arc(k0, np.zeros(n) if ph0 is None else ph0)
                starts.append(np.r_[k0, ph0])
            else:
                starts.append(k0)
        # near straight, bending towards the target (a straight start is a saddle for phi)
        toward = math.atan2(target[1], target[0])
        starts.append(np.r_[0.1 * reach, np.full(n, toward)] if self.spatial
                      else 0.1 * reach * math.copysign(1.0, target[0] if target[0] != 0 else 1.0))
        best = None
        for attempt in range(restarts + len(starts)):
            if attempt < len(starts):
                x0 = starts[attempt]
            elif self.spatial:
                x0 = np.r_[rng.uniform(0.05, 0.95, n) * reach, rng.uniform(0, TWO_PI, n)]
            else:
                x0 = rng.uniform(-0.95, 0.95, n) * reach
            x0 = np.clip(x0, lower, upper)
            res = least_squares(residual, x0, jac=jacobian, bounds=(lower, upper), method="trf",
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100 * n)
            k, ph = split(res.x)
            err = float(np.linalg.norm(residual(res.x)) * scale)
            if best is None or err < best[0]:
                best = (err, k.copy(), None if ph is None else ph.copy())
            if err <= tolerance:
                break
        err, k, ph = best
        if self.spatial:
            k, ph = canonical_arc(k, ph)
            ph = np.where(k > 0, ph, 0.0)
        else:
            ph = np.zeros(n)
        tip = self.tip_position(k, ph if self.spatial else None, lengths)
        return IKResult(k, ph, tip, err, err <= tolerance)

    def sample_workspace(self, n: int, seed: int = 0) -> Workspace:
        """n configurations drawn uniformly within each segment's reachable curvature, and their tips.

        Planar: kappa uniform in [-max, max]. Spatial: the curvature vector uniform over the disk
        of radius max (kappa = max sqrt(U), phi uniform). Unbounded segments draw |kappa s| <= 2 pi.
        """
        rng = np.random.default_rng(seed)
        bounds = self._bounds()
        bounds = np.where(np.isfinite(bounds), bounds, TWO_PI / np.asarray(self.lengths))
        if self.spatial:
            kappa = bounds * np.sqrt(rng.uniform(size=(n, self.n_segments)))
            phi = rng.uniform(0.0, TWO_PI, size=(n, self.n_segments))
        else:
            kappa = rng.uniform(-1.0, 1.0, size=(n, self.n_segments)) * bounds
            phi = np.zeros_like(kappa)
        return Workspace(kappa, phi, self.tip_position(kappa, phi if self.spatial else None))


# --- the arm frame --------------------------------------------------------------------------------


def arm_frame(spec) -> tuple[np.ndarray, np.ndarray]:
    """(origin, rotation): the arm frame in world coordinates (p_world = origin + R p_arm)."""
    w, x, y, z = pointing_quat(spec.base.pointing)
    rot = Rotation.from_quat([x, y, z, w]).as_matrix()  # scipy orders quaternions scalar-last
    return np.asarray(spec.base.position, dtype=float), rot


def world_to_arm(spec, points) -> np.ndarray:
    """World points (..., 3) into the arm frame of `spec` (the reference arms hang pointing down)."""
    origin, rot = arm_frame(spec)
    return (np.asarray(points, dtype=float) - origin) @ rot
