"""The band of a planar arm against line-segment obstacles: 000's two-stage collision test.

A planar arm of thickness t is the band swept by a cross-section of half-width r = t / 2 along
its backbone: for each piece (a constant-curvature arc, or a straight dead section) the region

    { p(s) + w n(s) : 0 <= s <= L, |w| <= r }

where p(s) is the backbone, n(s) its unit normal towards the side a positive curvature bends
to. Its outline is two offset arcs (radii 1/k -+ r about the arc's centre; parallel lines when
k = 0) and the two flat cross-sections at its ends. Stage one (000: "use AABB to rule out
clearly non-collision cases") bounds each piece by the axis-aligned box of its arc grown by r
and keeps only the obstacle segments that meet the box (an exact segment-box test: both axes
and the segment's normal). Stage two (000: "circular arc-line intersection last") is exact: a
segment meets the closed region iff an end point lies in it or it crosses the outline.

Every formula is written in the piece's start frame (a along the start tangent, b along the
start normal), in a form that is smooth through k = 0, so a straight piece needs no special
case and nothing divides by k where k may vanish:

    offset curve at w:   k (a^2 + b^2) - 2 b + 2 w - k w^2 = 0      (the line b = w at k = 0)
    offset of a point:   w = (2 b - k (a^2 + b^2)) / (1 + hypot(k a, 1 - k b))
    arc length of it:    k s = atan2(k a, 1 - k b)   (mod 2 pi; s = a at k = 0)

**Grown bands.** With `grow` = g > 0 each piece is taken g wider either side and
ds = asin(g |k| / (1 - |k| r)) / |k| longer at both ends (ds = g when straight): every point
within g of the piece lies in it (seen from the arc's centre, a point within g of one at
radius >= 1/|k| - r is off in angle by at most asin(g / (1/|k| - r))). So a grown band contains
the band's g-neighbourhood; the planner relies on that (`mjsoft.planning.motion`). Needs
g < 1/|k| - r.

Pieces are given as arrays broadcast over any leading batch shape (many configurations at once).
Requires |k| r < 1 (the inner offset arc does not fold over the centre; `PlanarArm` checks it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi

# Boxes are grown by this much beyond r (m): rounding in the box corners must never cut off a
# pair the exact stage would call a contact (the property the tests check).
BOX_PAD = 1e-9
# The exact stage's region is grown by this much (m): contact within a picometre counts, so a
# segment touching the outline is a contact whatever the rounding of its coordinates.
TOUCH = 1e-12


@dataclass(frozen=True)
class Pieces:
    """Pieces of one or many bands, arrays of shape batch + (P,) (vectors: + (2,)).

    start: start point of each piece's backbone; tangent, normal: unit vectors there (normal:
    the side a positive curvature bends towards); curvature: signed, 1/m; length: m; half_width:
    r, m (length and half_width may be (P,)). `check_start` / `check_end` (P,) say which end
    cross-sections lie on the band's outline (the base, the tip, and steps in thickness); the
    others are inside the band (of a band not grown). end: each backbone's end point, where the
    caller has it already (else computed).
    """

    start: np.ndarray
    tangent: np.ndarray
    normal: np.ndarray
    curvature: np.ndarray
    length: np.ndarray
    half_width: np.ndarray
    check_start: np.ndarray
    check_end: np.ndarray
    end: np.ndarray | None = None

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.curvature.shape[:-1]

    @property
    def count(self) -> int:
        return self.curvature.shape[-1]


# --- the arc in its start frame -------------------------------------------------------------------


def arc_point(curvature, s):
    """(a, b): the backbone at arc length s in the start frame (tangent, normal), smooth in k."""
    x = np.asarray(curvature) * np.asarray(s)
    a = s * np.sinc(x / math.pi)  # sin(k s) / k
    half = np.sinc(x / TWO_PI)
    b = 0.5 * x * s * half * half  # (1 - cos k s) / k
    return a, b


def band_coordinates(curvature, length, a, b):
    """(s, w) of points given in the start frame: arc length of the foot and signed offset.

    On a curved piece s is taken within half a turn either side of the piece's middle, so a
    point just before the start has a small negative s and one just past the end s > length;
    on a straight piece s = a.
    """
    k = np.asarray(curvature, dtype=float)
    ka, kb1 = k * a, 1.0 - k * b
    h = np.hypot(ka, kb1)
    w = (2.0 * b - k * (a * a + b * b)) / (1.0 + h)
    half_turn = 0.5 * np.abs(k) * length
    turn = np.arctan2(ka, kb1) * np.sign(k)  # in (-pi, pi]: exact near the start, whatever k
    turn = turn + TWO_PI * np.maximum(0.0, np.ceil((half_turn - math.pi - turn) / TWO_PI))
    safe = np.where(k != 0, np.abs(k), 1.0)
    s = np.where(k != 0, turn / safe, a)
    return s, w


def grown_extension(curvature, half_width, grow):
    """ds: how much longer at each end a piece grown by `grow` is (see the module's note)."""
    k = np.abs(np.asarray(curvature, dtype=float))
    ratio = grow * k / (1.0 - k * half_width)
    safe = np.where(k > 0, k, 1.0)
    return np.where(k > 0, np.arcsin(np.minimum(ratio, 1.0)) / safe, grow)


def _to_local(points, start, tangent, normal):
    """(a, b): points in a piece's start frame (along the tangent, along the normal)."""
    e = points - start
    return (e * tangent).sum(axis=-1), (e * normal).sum(axis=-1)


# --- stage one: boxes -------------------------------------------------------------------------

def piece_boxes(pieces: Pieces, grow=0.0) -> np.ndarray:
    """batch + (P, 4): (xmin, ymin, xmax, ymax) boxes around each piece's arc grown by r (+ grow,
    any shape that broadcasts against the batch: the piece grown as in the module's note).

    An arc turning by at most pi lies between its chord and the chord moved out by its sagitta
    h = (1 - cos(k L / 2)) / |k|, so within the chord's box grown by h; one turning further lies
    in its circle's box. A grown piece's extensions lie within ds of its ends.
    """
    p0, k = pieces.start, pieces.curvature
    length = np.broadcast_to(pieces.length, k.shape)
    p1 = pieces.end
    if p1 is None:
        a, b = arc_point(k, length)
        p1 = p0 + pieces.tangent * a[..., None] + pieces.normal * b[..., None]
    half = 0.25 * k * length
    sag = 0.5 * np.abs(half) * length * np.sinc(half / math.pi) ** 2  # (1 - cos 2 x) / |k|, x = k L / 4
    pad = sag + pieces.half_width + BOX_PAD
    if np.any(grow):
        grow = np.asarray(grow, dtype=float)[..., None]
        pad = pad + grow + grown_extension(k, pieces.half_width, grow)
    lo, hi = np.minimum(p0, p1), np.maximum(p0, p1)
    wide = np.abs(k) * length > math.pi
    if np.any(wide):
        centre = p0 + pieces.normal / np.where(wide, k, 1.0)[..., None]
        radius = np.where(wide, 1.0 / np.where(wide, np.abs(k), 1.0), 0.0)[..., None]
        lo = np.where(wide[..., None], centre - radius, lo)
        hi = np.where(wide[..., None], centre + radius, hi)
        pad = np.where(wide, pad - sag, pad)
    pad = pad[..., None]
    return np.concatenate([lo - pad, hi + pad], axis=-1)


def segments_meet_boxes(boxes: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Exact segment/box overlap (separating axes x, y and the segment's normal), broadcast.

    boxes (..., 4) as (xmin, ymin, xmax, ymax); segments (..., 4) as (x0, y0, x1, y1).
    """
    x0, y0, x1, y1 = (segments[..., i] for i in range(4))
    bx0, by0, bx1, by1 = (boxes[..., i] for i in range(4))
    overlap = ((np.minimum(x0, x1) <= bx1) & (np.maximum(x0, x1) >= bx0)
               & (np.minimum(y0, y1) <= by1) & (np.maximum(y0, y1) >= by0))
    nx, ny = y0 - y1, x1 - x0  # the segment's normal (unnormalized)
    cx, cy = 0.5 * (bx0 + bx1), 0.5 * (by0 + by1)
    hx, hy = 0.5 * (bx1 - bx0), 0.5 * (by1 - by0)
    gap = np.abs((cx - x0) * nx + (cy - y0) * ny)
    return overlap & (gap <= hx * np.abs(nx) + hy * np.abs(ny))


# --- stage two: exact -------------------------------------------------------------------------


def segments_hit_pieces(start, tangent, normal, curvature, length, half_width, segments,
                        check_start=True, check_end=True, grow=0.0) -> np.ndarray:
    """Exact: does each obstacle segment meet the closed region of its piece? Broadcast.

    Arrays are per pair (piece, segment): vectors (..., 2), scalars (...), segments (..., 4);
    `grow` grows the piece as in the module's note. The segment meets the region iff an end
    point lies in it, it crosses one of the two offset curves within the piece's arc length,
    or it crosses an end cross-section (those flagged). The region is taken TOUCH larger all
    round, so that a touching contact survives rounding.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # degenerate roots are masked
        return _hit(start, tangent, normal, curvature, length, half_width, segments, check_start, check_end, grow)


def _hit(start, tangent, normal, curvature, length, half_width, segments, check_start, check_end, grow):
    k = np.asarray(curvature, dtype=float)
    half = np.asarray(half_width, dtype=float)
    grow = np.asarray(grow, dtype=float)
    ext = (grown_extension(k, half, grow) if np.any(grow) else 0.0) + TOUCH
    r = half + grow + TOUCH
    hi_s = np.asarray(length, dtype=float) + ext
    lo_s = np.broadcast_to(-ext, hi_s.shape)
    seg = np.asarray(segments, dtype=float)
    sx, sy, tx, ty = start[..., 0], start[..., 1], tangent[..., 0], tangent[..., 1]
    nx, ny = normal[..., 0], normal[..., 1]
    ex0, ey0, ex1, ey1 = seg[..., 0] - sx, seg[..., 1] - sy, seg[..., 2] - sx, seg[..., 3] - sy
    a0, b0 = ex0 * tx + ey0 * ty, ex0 * nx + ey0 * ny
    da, db = ex1 * tx + ey1 * ty - a0, ex1 * nx + ey1 * ny - b0
    # Crossings of the offset curves w = +r and w = -r: a quadratic in the segment parameter u.
    w = np.stack(np.broadcast_arrays(r, -r), axis=-1)  # (..., 2)
    kk = k[..., None]
    alpha = (k * (da * da + db * db))[..., None]
    beta = (2.0 * (k * (a0 * da + b0 * db) - db))[..., None]
    gamma = (k * (a0 * a0 + b0 * b0) - 2.0 * b0)[..., None] + w * (2.0 - kk * w)
    disc = beta * beta - 4.0 * alpha * gamma
    q = -0.5 * (beta + np.copysign(np.sqrt(disc), beta))  # NaN where disc < 0: no crossing
    u = np.concatenate([np.zeros_like(beta), np.ones_like(beta), q / alpha, gamma / q], axis=-1)
    # End points (u = 0, 1) and crossings in one pass through the band coordinates.
    s, off = band_coordinates(kk, (lo_s + hi_s)[..., None], a0[..., None] + u * da[..., None],
                              b0[..., None] + u * db[..., None])
    within = (s >= lo_s[..., None]) & (s <= hi_s[..., None])
    ends_in = within[..., :2] & (np.abs(off[..., :2]) <= r[..., None])
    crossing = within[..., 2:] & (u[..., 2:] >= 0) & (u[..., 2:] <= 1)  # NaN compares False
    hit = ends_in.any(axis=-1) | crossing.any(axis=-1)
    # The flat ends flagged: where the segment crosses the normal line there, within r of the backbone.
    check = np.stack(np.broadcast_arrays(check_start, check_end), axis=-1)
    if np.any(check):
        at = np.stack(np.broadcast_arrays(lo_s, hi_s), axis=-1)
        pa, pb = arc_point(kk, at)
        ca, sa = np.cos(kk * at), np.sin(kk * at)  # the tangent there
        along = da[..., None] * ca + db[..., None] * sa
        u = ((pa - a0[..., None]) * ca + (pb - b0[..., None]) * sa) / along
        across = (b0[..., None] + u * db[..., None] - pb) * ca - (a0[..., None] + u * da[..., None] - pa) * sa
        hit |= (check & (u >= 0) & (u <= 1) & (np.abs(across) <= r[..., None])).any(axis=-1)
    return hit


# --- both stages over many configurations -----------------------------------------------------


def band_collisions(pieces: Pieces, obstacles: np.ndarray, grow=0.0) -> np.ndarray:
    """batch-shaped bool: does any piece of each band (grown by `grow`, a scalar or one value per
    configuration) meet an obstacle segment (N, 4)?

    Boxes rule out most (piece, obstacle) pairs; the exact test runs on the pairs left. A grown
    band's pieces overlap at their joins, so every end cross-section is then tested.
    """
    obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 4)
    batch = pieces.batch_shape
    if obstacles.shape[0] == 0:
        return np.zeros(batch, dtype=bool)
    grow = np.broadcast_to(np.asarray(grow, dtype=float), batch)
    boxes = piece_boxes(pieces, grow)
    near = segments_meet_boxes(boxes[..., None, :], obstacles)  # batch + (P, N)
    flat = near.reshape(-1, pieces.count, obstacles.shape[0])
    cfg, piece, obs = np.nonzero(flat)
    out = np.zeros(flat.shape[0], dtype=bool)
    if cfg.size:
        count = pieces.count

        def per_config(x, tail=()):
            return x.reshape((-1, count) + tail)[cfg, piece]

        def per_piece(x):
            x = np.asarray(x)
            return x[piece] if x.ndim == 1 else per_config(np.broadcast_to(x, pieces.curvature.shape))

        g = grow.reshape(-1)[cfg]
        grown = g > 0
        hit = segments_hit_pieces(per_config(pieces.start, (2,)), per_config(pieces.tangent, (2,)),
                                  per_config(pieces.normal, (2,)), per_config(pieces.curvature),
                                  per_piece(pieces.length), per_piece(pieces.half_width), obstacles[obs],
                                  pieces.check_start[piece] | grown, pieces.check_end[piece] | grown, g)
        out[cfg[hit]] = True
    return out.reshape(batch)
