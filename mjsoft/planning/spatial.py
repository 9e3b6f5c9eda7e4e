"""The spatial variant: a PCC arm bending in three dimensions (004's arm) among spherical obstacles.

The arm is `PCCArm` (spatial) with a diameter: the tube of points within radius rho of the
backbone (its ends rounded: the swept sphere). A state is the segments' curvature vectors
u = (ux_1, uy_1, ux_2, uy_2, ...), u_i = kappa_i (cos phi_i, sin phi_i) (smooth through the
straight pose), within the disks |u_i| <= max_curvature_i. Obstacles are spheres (x, y, z,
radius) in the arm frame.

The same two stages as the planar band (`mjsoft.planning.band`): a box around each arc (its
chord's box grown by the sagitta, or its circle's for an arc turning past pi) grown by rho
rules out the spheres whose boxes miss it; the exact stage is the distance from the sphere's
centre to the arc. In the arc's start frame (a along the tangent, b towards the bend, c along
the binormal) the in-plane offset w and arc length s of the foot are the band's
(`band_coordinates`), the distance is hypot(w, c) when the foot lies on the arc, else the
distance to the nearer end. A sphere meets the tube iff that distance <= rho + radius.
Growing the tube by g is exactly its g-neighbourhood, so the planners' certified motions
(`mjsoft.planning.motion`) hold as they do for the band; the travel bound is
sum_i w_i |du_i| (the arc's rotation vector is s (-uy, ux, 0), linear in u, and the exponential
map does not lengthen: |dp / du_i| <= sigma^2 / 2 on the arc; tested against the backbone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import PCCArm, polar_curvature
from mjsoft.planning.arm import SegmentSizes, set_segment_fields
from mjsoft.planning.band import BOX_PAD, TOUCH, arc_point, band_coordinates


def as_spheres(spheres) -> np.ndarray:
    """(N, 4) float array of spheres (x, y, z, radius), m; checked."""
    arr = np.asarray(spheres, dtype=float)
    if arr.size == 0:
        return np.zeros((0, 4))
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise UsageError(f"obstacles: expected an (N, 4) array of spheres (x, y, z, radius), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr[:, 3] < 0):
        raise UsageError("obstacles: sphere coordinates must be finite and radii >= 0")
    return arr


@dataclass(frozen=True)
class SpatialArm(SegmentSizes):
    """lengths (m), diameter (m, one or per segment), max_curvature (1/m), dead_lengths (m)."""

    lengths: tuple[float, ...]
    diameter: tuple[float, ...] | float
    max_curvature: tuple[float, ...] | float
    dead_lengths: tuple[float, ...] | float = 0.0
    kinematics: PCCArm = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        set_segment_fields(self, "diameter", spatial=True)

    @classmethod
    def from_spec(cls, spec) -> "SpatialArm":
        """A spatial reference arm (spatial-2seg): rest lengths and dead sections, the body's
        diameter, the chamber statics' reach (`PCCArm.from_spec`)."""
        if any(s.layout != "spatial" for s in spec.segments):
            raise UsageError(f"{spec.name}: not a spatial arm (SpatialArm needs spatial segments)")
        pcc = PCCArm.from_spec(spec)
        diameter = tuple(s.body.diameter if s.body is not None else s.width for s in spec.segments)
        return cls(pcc.lengths, diameter, pcc.max_curvature, pcc.dead_lengths)

    def displacement_weights(self) -> np.ndarray:
        """(n,) m^2: no point of the tube moves further than sum_i w_i |d u_i| (see the module note)."""
        lengths = np.asarray(self.lengths)
        after = self.total_length - np.cumsum(lengths) - np.r_[0.0, np.cumsum(self.dead_lengths)[:-1]]
        return lengths * (lengths / 2 + after + max(self.diameter) / 2)

    # --- the configuration space (`mjsoft.planning.motion`) -------------------------------------

    @property
    def state_bounds(self) -> np.ndarray:
        return np.repeat(self.bounds, 2)

    @property
    def state_scale(self) -> np.ndarray:
        return np.repeat(self.displacement_weights(), 2)

    @property
    def max_margin(self) -> float:
        return self.total_length  # a grown tube is exact at any margin; this only bounds the halving

    def _u(self, states) -> np.ndarray:
        states = np.asarray(states, dtype=float)
        if states.shape[-1:] != (2 * self.n_segments,):
            raise UsageError(f"states: expected {2 * self.n_segments} values (ux, uy per segment) in the last axis, "
                             f"got shape {states.shape}")
        return states.reshape(states.shape[:-1] + (self.n_segments, 2))

    def travel(self, a, b) -> np.ndarray:
        du = self._u(b) - self._u(a)
        return np.hypot(du[..., 0], du[..., 1]) @ self.displacement_weights()

    def in_reach(self, states) -> np.ndarray:
        u = self._u(states)
        return np.all(np.hypot(u[..., 0], u[..., 1]) <= self.bounds * (1 + 1e-12), axis=-1)

    @staticmethod
    def checked_obstacles(obstacles) -> np.ndarray:
        return as_spheres(obstacles)

    def states(self, kappa, phi) -> np.ndarray:
        """(..., 2 n) states from curvatures (>= 0) and bending-plane angles."""
        kappa, phi = np.asarray(kappa, dtype=float), np.asarray(phi, dtype=float)
        return np.stack([kappa * np.cos(phi), kappa * np.sin(phi)], axis=-1).reshape(kappa.shape[:-1] + (-1,))

    # --- shapes ------------------------------------------------------------------------------

    def pieces(self, states):
        """Arrays batch + (P, ...): start, tangent, bend direction, curvature (>= 0), length, radius."""
        u = self._u(states)
        kappa, phi = polar_curvature(u)
        frames = self.kinematics.frames(kappa, phi)  # (..., n, 4, 4): end of each dead section
        batch = kappa.shape[:-1]
        base = np.broadcast_to(np.eye(4), batch + (1, 4, 4))
        before = np.concatenate([base, frames[..., :-1, :, :]], axis=-3)
        direction = np.stack([np.cos(phi), np.sin(phi)], axis=-1)  # in the segment's base frame
        starts, tangents, normals, ks, lengths, radii = [], [], [], [], [], []
        for i in range(self.n_segments):
            rot = before[..., i, :3, :3]
            starts.append(before[..., i, :3, 3])
            tangents.append(rot[..., :, 2])
            normals.append(np.einsum("...ij,...j->...i", rot[..., :, :2], direction[..., i, :]))
            ks.append(kappa[..., i])
            lengths.append(self.lengths[i])
            radii.append(self.diameter[i] / 2)
            if self.dead_lengths[i] > 0:
                end = frames[..., i, :, :]
                starts.append(end[..., :3, 3] - end[..., :3, 2] * self.dead_lengths[i])
                tangents.append(end[..., :3, 2])
                normals.append(end[..., :3, 0])
                ks.append(np.zeros(batch))
                lengths.append(self.dead_lengths[i])
                radii.append(self.diameter[i] / 2)
        return (np.stack(starts, -2), np.stack(tangents, -2), np.stack(normals, -2), np.stack(ks, -1),
                np.array(lengths), np.array(radii))

    def backbone(self, states, per_segment: int = 11) -> np.ndarray:
        """(..., N, 3) points along the centre line (`PCCArm.backbone`)."""
        u = self._u(states)
        kappa, phi = polar_curvature(u)
        return self.kinematics.backbone(kappa, phi, per_segment=per_segment)

    # --- collisions --------------------------------------------------------------------------

    def boxes(self, states, grow=0.0) -> np.ndarray:
        """batch + (P, 6): (min xyz, max xyz) around each piece, grown by its radius (+ grow)."""
        start, tangent, normal, k, length, radius = self.pieces(states)
        return tube_boxes(start, tangent, normal, k, length, radius, np.asarray(grow, dtype=float))

    def hits(self, states, spheres, grow) -> np.ndarray:
        """`collides` without its argument checks."""
        start, tangent, normal, k, length, radius = self.pieces(states)
        batch = k.shape[:-1]
        if len(spheres) == 0:
            return np.zeros(batch, bool)
        grow = np.broadcast_to(np.asarray(grow, dtype=float), batch)
        boxes = tube_boxes(start, tangent, normal, k, length, radius, grow)
        lo = spheres[:, :3] - spheres[:, 3:]
        hi = spheres[:, :3] + spheres[:, 3:]
        near = np.all((boxes[..., None, :3] <= hi) & (boxes[..., None, 3:] >= lo), axis=-1)  # batch + (P, N)
        count = k.shape[-1]
        flat = near.reshape(-1, count, len(spheres))
        cfg, piece, obs = np.nonzero(flat)
        out = np.zeros(flat.shape[0], bool)
        if cfg.size:
            def per(x, tail=()):
                return x.reshape((-1, count) + tail)[cfg, piece]

            d = arc_distances(per(start, (3,)), per(tangent, (3,)), per(normal, (3,)), per(k), length[piece],
                              spheres[obs, :3])
            reach = radius[piece] + grow.reshape(-1)[cfg] + spheres[obs, 3] + TOUCH
            out[cfg[d <= reach]] = True
        return out.reshape(batch)

    def collides(self, states, spheres, margin=0.0):
        """Does the tube at `states` (..., 2 n), grown by margin (m), meet any sphere (N, 4)?"""
        margin = np.asarray(margin, dtype=float)
        if margin.size and not np.all(margin >= 0):
            raise UsageError(f"margin: must be >= 0 m, got {margin.min():g}")
        hit = self.hits(states, as_spheres(spheres), margin)
        return bool(hit) if hit.ndim == 0 else hit


def tube_boxes(start, tangent, normal, k, length, radius, grow) -> np.ndarray:
    """batch + (P, 6) boxes (min xyz, max xyz) around arcs, grown by radius + grow: the chord's box
    grown by the sagitta (an arc turning by at most pi), else the circle's."""
    a, b = arc_point(k, length)
    end = start + tangent * a[..., None] + normal * b[..., None]
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    quarter = 0.25 * k * length
    sag = 0.5 * quarter * length * np.sinc(quarter / math.pi) ** 2
    pad = sag + radius + BOX_PAD + grow[..., None] if np.ndim(grow) else sag + radius + BOX_PAD + grow
    wide = k * length > math.pi
    if np.any(wide):  # the circle's box: centre +- the radius on every axis
        centre = start + normal / np.where(wide, k, 1.0)[..., None]
        r = np.where(wide, 1.0 / np.where(wide, k, 1.0), 0.0)[..., None]
        lo = np.where(wide[..., None], centre - r, lo)
        hi = np.where(wide[..., None], centre + r, hi)
        pad = np.where(wide, pad - sag, pad)
    pad = pad[..., None]
    return np.concatenate([lo - pad, hi + pad], axis=-1)


def arc_distances(start, tangent, normal, curvature, length, points) -> np.ndarray:
    """Distance from each point (..., 3) to its arc (start, unit tangent and bend direction, k >= 0, L)."""
    e = points - start
    a = (e * tangent).sum(-1)
    b = (e * normal).sum(-1)
    c = (e * np.cross(tangent, normal)).sum(-1)
    s, w = band_coordinates(curvature, length, a, b)
    on_arc = (s >= 0) & (s <= length)
    ea, eb = arc_point(curvature, length)
    end = start + tangent * ea[..., None] + normal * eb[..., None]
    to_ends = np.minimum(np.linalg.norm(e, axis=-1), np.linalg.norm(points - end, axis=-1))
    return np.where(on_arc, np.hypot(w, c), to_ends)
