"""A planar PCC arm of given thickness among line-segment obstacles (000's SoftSim arm).

The arm is `mjsoft.mechanics.kinematics.PCCArm` (planar: signed curvatures, bending in the x-z
plane of the arm frame) with a thickness: the band `mjsoft.planning.band` describes. Points are
2-vectors (x, z) of the arm frame, the plane the arm bends in: origin at the base plate, +z along
the straight arm, positive curvature bending towards +x. The reference arms hang pointing down
(`kinematics.arm_frame`), so world = base + (x, 0, -z) for them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.planning.band import Pieces, arc_point, band_collisions, piece_boxes


def per_segment(value, n: int, name: str) -> tuple[float, ...]:
    """One value for every segment, or one per segment, as a tuple of n floats; the error names `name`."""
    values = (float(value),) * n if np.ndim(value) == 0 else tuple(float(v) for v in value)
    if len(values) != n:
        raise UsageError(f"{name}: expected one value or {n} (one per segment), got {len(values)}")
    return values


class SegmentSizes:
    """The sizes every planning arm (PlanarArm, SpatialArm) has from its per-segment fields."""

    lengths: tuple[float, ...]
    dead_lengths: tuple[float, ...]
    max_curvature: tuple[float, ...]

    @property
    def n_segments(self) -> int:
        return len(self.lengths)

    @property
    def total_length(self) -> float:
        return float(sum(self.lengths) + sum(self.dead_lengths))

    @property
    def bounds(self) -> np.ndarray:
        """(n,) max |kappa| per segment, 1/m."""
        return np.asarray(self.max_curvature)


def set_segment_fields(arm, width: str, spatial: bool):
    """Check an arm dataclass's lengths, `width` field (thickness, diameter), max_curvature and
    dead_lengths, set each as a tuple per segment and its PCC kinematics; returns the four."""
    lengths = tuple(float(v) for v in np.atleast_1d(arm.lengths))
    n = len(lengths)
    if n == 0:
        raise UsageError("lengths: an arm needs at least one segment")
    check_positive(lengths, "lengths")
    widths = per_segment(getattr(arm, width), n, width)
    bound = per_segment(arm.max_curvature, n, "max_curvature")
    dead = per_segment(arm.dead_lengths, n, "dead_lengths")
    check_positive(widths, width)
    check_positive(bound, "max_curvature")
    check_positive(dead, "dead_lengths", allow_zero=True)
    for name, value in (("lengths", lengths), (width, widths), ("max_curvature", bound), ("dead_lengths", dead)):
        object.__setattr__(arm, name, value)
    object.__setattr__(arm, "kinematics", PCCArm(lengths, dead, spatial=spatial, max_curvature=bound))
    return lengths, widths, bound, dead


def check_positive(values: tuple[float, ...], name: str, allow_zero: bool = False) -> None:
    """Each value finite and > 0 (>= 0 with allow_zero); the error names `name[i]`."""
    for i, v in enumerate(values):
        if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
            raise UsageError(f"{name}[{i}]: must be {'>=' if allow_zero else '>'} 0, got {v!r}")


def as_obstacles(obstacles) -> np.ndarray:
    """(N, 4) float array of segments (x0, z0, x1, z1), m; checked."""
    arr = np.asarray(obstacles, dtype=float)
    if arr.size == 0:
        return np.zeros((0, 4))
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise UsageError(f"obstacles: expected an (N, 4) array of segments (x0, z0, x1, z1), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise UsageError("obstacles: coordinates must be finite")
    return arr


@dataclass(frozen=True)
class PlanarArm(SegmentSizes):
    """Segments of constant curvature with a thickness, bending in one plane.

    lengths: arc length of each segment (m); thickness: width of the band (m), one value or one
    per segment (a tapered arm); max_curvature: reachable |kappa| (1/m), one or per segment;
    dead_lengths: a rigid straight section after each segment (m; spacers), of its thickness.
    """

    lengths: tuple[float, ...]
    thickness: tuple[float, ...] | float
    max_curvature: tuple[float, ...] | float
    dead_lengths: tuple[float, ...] | float = 0.0
    kinematics: PCCArm = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        lengths, thickness, bound, dead = set_segment_fields(self, "thickness", spatial=False)
        n = len(lengths)
        for i, (k, t) in enumerate(zip(bound, thickness)):
            if k * t / 2 >= 1:
                raise UsageError(f"max_curvature[{i}]: {k:g} 1/m folds the inner edge of a {t:g} m thick band "
                                 f"(needs max_curvature * thickness / 2 < 1)")
        # Static layout of the pieces: every arc, then its dead section where it has one.
        seg, length, half, arc = [], [], [], []
        for i in range(n):
            for is_arc, piece_length in ((True, lengths[i]), (False, dead[i])):
                if piece_length > 0:
                    seg.append(i)
                    length.append(piece_length)
                    half.append(thickness[i] / 2)
                    arc.append(is_arc)
        half = np.array(half)
        steps_up = np.r_[True, half[1:] > half[:-1]]
        steps_down = np.r_[half[:-1] > half[1:], True]
        object.__setattr__(self, "_layout", (np.array(seg), np.array(length), half, np.array(arc),
                                             steps_up, steps_down))

    @classmethod
    def from_spec(cls, spec) -> "PlanarArm":
        """A planar reference arm: rest lengths and spacers, the plates' span as thickness, the
        quasistatic model's reach (unloaded, at the rated pressure) as max curvature."""
        if any(s.layout != "planar" for s in spec.segments):
            raise UsageError(f"{spec.name}: not a planar arm (PlanarArm needs planar segments; the spatial "
                             f"arm bends in three dimensions)")
        pcc = PCCArm.from_spec(spec)
        return cls(pcc.lengths, tuple(s.width + 2 * s.plate.margin for s in spec.segments), pcc.max_curvature,
                   pcc.dead_lengths)

    # --- sizes: SegmentSizes ------------------------------------------------------------------

    def displacement_weights(self) -> np.ndarray:
        """(n,) m^2: no point of the band moves further than sum_i weight_i |d kappa_i| along a
        straight line in curvature space.

        For a point on arc i at arc length sigma, |d p / d kappa_i| <= sigma^2 / 2; the arc's end
        frame turns by l_i per unit kappa_i, moving a point a distance rho beyond it by rho l_i,
        with rho at most the length after the arc plus the half-width.
        """
        lengths = np.asarray(self.lengths)
        after = self.total_length - np.cumsum(lengths) - np.r_[0.0, np.cumsum(self.dead_lengths)[:-1]]
        reach = after + max(self.thickness) / 2
        return lengths * (lengths / 2 + reach)

    # --- the configuration space the planners search (`mjsoft.planning.motion`) -------------------

    @property
    def state_bounds(self) -> np.ndarray:
        """(n,) the box of curvatures: |kappa_i| <= max_curvature_i."""
        return self.bounds

    @property
    def state_scale(self) -> np.ndarray:
        """(n,) m^2 per 1/m: the planners' metric, the displacement weight of each axis."""
        return self.displacement_weights()

    def travel(self, a, b) -> np.ndarray:
        """(...) m: no point of the band moves further than this along the motion a -> b."""
        return np.abs(np.asarray(b, dtype=float) - np.asarray(a, dtype=float)) @ self.displacement_weights()

    def in_reach(self, kappas) -> np.ndarray:
        return np.all(np.abs(np.asarray(kappas, dtype=float)) <= self.bounds, axis=-1)

    @staticmethod
    def checked_obstacles(obstacles) -> np.ndarray:
        return as_obstacles(obstacles)

    def hits(self, kappas, obstacles, grow) -> np.ndarray:
        """`collides` without its argument checks (obstacles from `checked_obstacles`, grow in
        [0, max_margin)): the planners' inner loop."""
        return band_collisions(self.pieces(kappas), obstacles, grow)

    # --- shapes ------------------------------------------------------------------------------

    def _kappas(self, kappas) -> np.ndarray:
        kappas = np.asarray(kappas, dtype=float)
        if kappas.shape[-1:] != (self.n_segments,):
            raise UsageError(f"kappas: expected {self.n_segments} curvatures in the last axis, "
                             f"got shape {kappas.shape}")
        return kappas

    def pieces(self, kappas) -> Pieces:
        """The band's pieces (arcs and dead sections) at curvatures (..., n), from the PCC chain."""
        kappas = self._kappas(kappas)
        seg, length, half, arc, up, down = self._layout
        poses = self.kinematics.planar_poses(kappas)  # (..., 2 n + 1, 3): base, arc end, dead end, ...
        row = 2 * seg + np.where(arc, 0, 1)  # the pose each piece starts at
        start, end = poses[..., row, :], poses[..., row + 1, :2]
        sin, cos = np.sin(start[..., 2]), np.cos(start[..., 2])
        tangent = np.stack([sin, cos], axis=-1)
        normal = np.stack([cos, -sin], axis=-1)
        curvature = kappas[..., seg] * arc
        return Pieces(start[..., :2], tangent, normal, curvature, length, half, up, down, end)

    def tip(self, kappas) -> np.ndarray:
        """(..., 2): the tip (end of the last section), (x, z) in the arm frame."""
        return self.kinematics.tip_position(self._kappas(kappas))[..., [0, 2]]

    def _along(self, kappas, n: int):
        if n < 2:
            raise UsageError(f"n: need at least 2 points, got {n}")
        p = self.pieces(kappas)
        length = p.length
        ends = np.cumsum(length)
        sigma = np.linspace(0.0, ends[-1], n)
        idx = np.minimum(np.searchsorted(ends, sigma, side="right"), len(length) - 1)
        s = np.clip(sigma - (ends - length)[idx], 0.0, length[idx])
        k = p.curvature[..., idx]
        a, b = arc_point(k, s)
        t0, n0 = p.tangent[..., idx, :], p.normal[..., idx, :]
        point = p.start[..., idx, :] + t0 * a[..., None] + n0 * b[..., None]
        turn = (k * s)[..., None]
        normal = n0 * np.cos(turn) - t0 * np.sin(turn)
        return point, normal, p.half_width[idx]

    def backbone(self, kappas, n: int = 50) -> np.ndarray:
        """(..., n, 2): points evenly spaced along the centre line, base (the origin) to tip."""
        return self._along(kappas, n)[0]

    def outline(self, kappas, n: int = 100) -> np.ndarray:
        """(..., 2 n, 2): the band's outline as a closed polygon (one edge out, the other back)."""
        point, normal, half = self._along(kappas, n)
        edge = normal * half[:, None]
        return np.concatenate([point + edge, (point - edge)[..., ::-1, :]], axis=-2)

    # --- collisions --------------------------------------------------------------------------

    def boxes(self, kappas, margin: float = 0.0) -> np.ndarray:
        """(..., P, 4): stage one's box of each piece, grown by half its thickness plus margin."""
        return piece_boxes(self.pieces(kappas), margin)

    @property
    def max_margin(self) -> float:
        """The largest margin a band can be grown by (m): min over segments of 1/k_max - r."""
        return float(np.min(1.0 / self.bounds - np.asarray(self.thickness) / 2))

    def collides(self, kappas, obstacles, margin=0.0):
        """Does the band at curvatures (..., n) meet any obstacle segment (N, 4)? bool, shape (...).

        margin (m; one value, or one per configuration) grows the band: what is tested then
        contains every point within margin of the band (`mjsoft.planning.band`, grown bands).
        The planner's allowance for motion between the states it checks.
        """
        margin = np.asarray(margin, dtype=float)
        if margin.size and not (np.all(margin >= 0) and np.all(margin < self.max_margin)):
            raise UsageError(f"margin: must be >= 0 and < {self.max_margin:g} m (1/max_curvature - thickness/2), "
                             f"got {margin.min() if np.any(margin < 0) else margin.max():g}")
        hit = band_collisions(self.pieces(kappas), as_obstacles(obstacles), margin)
        return bool(hit) if hit.ndim == 0 else hit
