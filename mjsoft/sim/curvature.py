"""Curvature and arc length of a segment from its plate positions, as motion capture sees them.

The fit is Pratt's algebraic circle fit (A (x^2 + y^2) + B x + C y + D = 0 with
B^2 + C^2 - 4 A D = 1), evaluated so that a straight segment gives zero curvature instead of
an infinite radius: nothing blows up near zero curvature. Spatial segments are first
projected onto their best-fit plane. Everything is vectorized over leading batch dimensions.
"""

from __future__ import annotations

import numpy as np

_NEWTON_STEPS = 12
# Up to this many fits, a Python loop of scalar fits beats numpy's per-call overhead (12 Newton
# steps of a dozen array operations each); beyond it the vectorized fit wins.
_SCALAR_FITS = 16


def circle_curvature_2d(points: np.ndarray) -> np.ndarray:
    """Unsigned curvature of the best-fit (Pratt) circle through 2D points (..., n, 2), n >= 3.

    Chernov's formulation: Newton's method on the characteristic polynomial of the Pratt
    eigenproblem, started from 0 (which converges to the smallest root), then
    kappa = 2 |det| / sqrt(|N|^2 + 4 det^2 (Mz + 2x)), the reciprocal of the fitted radius
    written so that collinear points (det -> 0) give kappa -> 0.
    """
    pts = np.asarray(points, dtype=float)
    centred = pts - pts.mean(axis=-2, keepdims=True)
    scale = np.sqrt(np.mean(np.sum(centred**2, axis=-1), axis=-1))
    scale = np.where(scale > 0, scale, 1.0)
    q = centred / scale[..., None, None]  # unit RMS radius: the polynomial is well scaled
    z = np.concatenate([q, np.sum(q * q, axis=-1, keepdims=True)], axis=-1)
    m = np.einsum("...ni,...nj->...ij", z, z) / pts.shape[-2]
    moments = (m[..., 0, 0], m[..., 1, 1], m[..., 0, 1], m[..., 0, 2], m[..., 1, 2], m[..., 2, 2])
    if m.ndim == 2:  # one fit: scalar arithmetic is several times faster than numpy on 0-d arrays
        return _pratt_curvature(*(float(v) for v in moments)) / scale
    if m[..., 0, 0].size <= _SCALAR_FITS:  # a few fits (one arm, one instant): the same, fit by fit
        rows = zip(*(v.reshape(-1).tolist() for v in moments))
        return np.array([_pratt_curvature(*row) for row in rows]).reshape(m.shape[:-2]) / scale
    return _pratt_curvature(*moments) / scale


def _nonzero(value):
    return np.where(value != 0, value, 1.0) if isinstance(value, np.ndarray) else (value if value != 0 else 1.0)


def _pratt_curvature(mxx, myy, mxy, mxz, myz, mzz):
    """Curvature of the Pratt circle from centred moments; floats or arrays alike."""
    mz = mxx + myy
    cov = mxx * myy - mxy * mxy
    a2 = 4.0 * cov - 3.0 * mz * mz - mzz
    a1 = mzz * mz + 4.0 * cov * mz - mxz * mxz - myz * myz - mz * mz * mz
    a0 = mxz * mxz * myy + myz * myz * mxx - mzz * cov - 2.0 * mxz * myz * mxy + mz * mz * cov
    scalar = not isinstance(mz, np.ndarray)
    root = 0.0 * mz
    for _ in range(_NEWTON_STEPS):
        value = a0 + root * (a1 + root * (a2 + 4.0 * root * root))
        slope = a1 + root * (2.0 * a2 + 16.0 * root * root)
        new = root - value / _nonzero(slope)
        # Newton converges in a few steps; at a fixed point every further step would repeat it
        # exactly, so stopping there gives the same result as running all the steps.
        if (new == root) if scalar else np.array_equal(new, root):
            break
        root = new
    det = root * root - root * mz + cov
    nx = mxz * (myy - root) - myz * mxy
    ny = myz * (mxx - root) - mxz * mxy
    denom = nx * nx + ny * ny + 4.0 * det * det * (mz + 2.0 * root)
    return 2.0 * abs(det) / _nonzero(denom) ** 0.5


def arc_length(points: np.ndarray, curvature: np.ndarray) -> np.ndarray:
    """Length along the fitted arc through ordered points (..., n, d): sum of chord-to-arc terms."""
    pts = np.asarray(points, dtype=float)
    steps = np.diff(pts, axis=-2)
    chords = np.sqrt(np.sum(steps * steps, axis=-1))  # what np.linalg.norm computes, without its overhead
    half = np.clip(0.5 * np.asarray(curvature)[..., None] * chords, 0.0, 1.0)
    # 2 asin(k c / 2) / k, written as c * asin(x) / x so that k -> 0 gives the chord.
    ratio = np.where(half > 1e-8, np.arcsin(half) / np.where(half > 1e-8, half, 1.0), 1.0 + half**2 / 6.0)
    return np.sum(chords * ratio, axis=-1)


def planar_curvature(points_local: np.ndarray) -> np.ndarray:
    """Signed curvature of a planar segment from plate centres in its base plate frame (..., n, 3).

    The bending plane is the frame's x-z plane; positive curvature bends towards +x
    (towards actuator 0), matching a positive bending-joint angle about y.
    """
    pts = np.asarray(points_local)
    kappa = circle_curvature_2d(pts[..., [0, 2]])
    # The frame's z is the segment's starting tangent, so an arc bending towards +x (by less than
    # a full turn) ends on the +x side: the chord's x component carries the sign.
    chord_x = pts[..., -1, 0] - pts[..., 0, 0]
    return np.where(chord_x >= 0, kappa, -kappa)


def spatial_curvature(points_local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Curvature (>= 0) and bending-plane angle phi of a spatial segment, points in its base plate frame.

    phi is the direction, about the frame's z axis from +x, in which the segment bends (the
    side its centre of curvature lies on); it is 0 for a straight segment.
    """
    pts = np.asarray(points_local, dtype=float)
    centred = pts - pts.mean(axis=-2, keepdims=True)
    _, _, vt = np.linalg.svd(centred)
    normal = vt[..., 2, :]
    # In-plane axes: u along the chord, w = normal x u.
    chord = pts[..., -1, :] - pts[..., 0, :]
    u = chord / np.maximum(np.linalg.norm(chord, axis=-1, keepdims=True), 1e-15)
    # normal x u, written out: np.cross costs more than the rest of an instant's fit (bit for bit the same)
    w = np.stack([normal[..., 1] * u[..., 2] - normal[..., 2] * u[..., 1],
                  normal[..., 2] * u[..., 0] - normal[..., 0] * u[..., 2],
                  normal[..., 0] * u[..., 1] - normal[..., 1] * u[..., 0]], axis=-1)
    coords = np.stack([np.einsum("...ni,...i->...n", centred, u), np.einsum("...ni,...i->...n", centred, w)], -1)
    kappa = circle_curvature_2d(coords)
    # A constant-curvature arc leaving along z ends tilted towards its bending direction, so the
    # chord's x-y direction in the base frame is phi.
    phi = np.arctan2(chord[..., 1], chord[..., 0])
    phi = np.where(kappa > 1e-9, np.mod(phi, 2 * np.pi), 0.0)
    return kappa, phi


def segment_shapes(points: list[np.ndarray], layouts: list[str],
                   arc_lengths: bool = True) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Curvature, arc length and bending plane of every segment of an arm, at one or many instants.

    points[i]: (..., plates_i, 3) plate centres of segment i in its first plate's frame; layouts[i]:
    "planar" or "spatial". Returns three (..., n_segments) arrays: curvature (1/m, signed on planar
    segments), arc length (m) and bending-plane angle (rad, 0 on planar segments). Segments with
    the same layout and plate count are fitted together in one vectorized call. Without
    `arc_lengths` the arc length is None (not fitted).
    """
    lead = np.shape(points[0])[:-2]
    n = len(points)
    curvature, arc, plane = np.empty(lead + (n,)), np.empty(lead + (n,)), np.zeros(lead + (n,))
    groups: dict[tuple[str, int], list[int]] = {}
    for i, (pts, layout) in enumerate(zip(points, layouts)):
        groups.setdefault((layout, np.shape(pts)[-2]), []).append(i)
    for (layout, _), members in groups.items():
        stacked = np.stack([np.asarray(points[i], dtype=float) for i in members], axis=-3)
        if layout == "planar":
            kappa = planar_curvature(stacked)
        else:
            kappa, phi = spatial_curvature(stacked)
            plane[..., members] = phi
        curvature[..., members] = kappa
        if arc_lengths:
            arc[..., members] = arc_length(stacked, np.abs(kappa))
    return curvature, arc if arc_lengths else None, plane


def fibre_length(fibre: np.ndarray, centre: np.ndarray, centre_arc: np.ndarray) -> np.ndarray:
    """Length of a fibre of a bent segment (an actuator along its routing points), from the
    points it passes on each plate (..., n, 3), the plate centres (..., n, 3) and the arc length
    of the centre line (e.g. from segment_shapes): the arc times the ratio of the two polylines,
    exact for an arc, since chords and arcs scale alike with the radius."""
    def polyline(points):
        return np.sum(np.linalg.norm(np.diff(points, axis=-2), axis=-1), axis=-1)

    return np.asarray(centre_arc) * polyline(np.asarray(fibre)) / polyline(np.asarray(centre))
