"""000's collision test of a planar arm's band against line segments.

The exact stage is checked against an independent oracle built from densely sampled outlines
(polygons and segment-polygon intersection, no circles), the box stage by construction (a
segment through a point of the band is never ruled out), and the special cases by hand:
straight pieces, tangency to either offset arc, end points and end cross-sections.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mjsoft.errors import UsageError
from mjsoft.planning import PlanarArm
from mjsoft.planning.band import Pieces, piece_boxes, segments_hit_pieces, segments_meet_boxes

# --- the oracle: outlines sampled into polygons ---------------------------------------------------

DELTA = 2e-4  # m: the oracle's sampling tolerance (polygons shrunk and grown by this much)
VERTICES = 64  # per offset curve; the chords' sagitta stays below DELTA / 4 for |k| L <= 5, L <= 0.3 m


def arc_frame(start, angle, k, s):
    """Backbone point and normal at arc length s (direct trigonometry, no smooth forms)."""
    t = np.stack([np.cos(angle), np.sin(angle)], -1)
    n = np.stack([np.sin(angle), -np.cos(angle)], -1)  # the tangent turned by -90 deg
    ks = k[..., None] * s
    curved = np.abs(k[..., None]) > 0
    kk = np.where(curved, k[..., None], 1.0)
    along = np.where(curved, np.sin(ks) / kk, s)
    across = np.where(curved, (1 - np.cos(ks)) / kk, 0.0)
    p = start[..., None, :] + t[..., None, :] * along[..., None] + n[..., None, :] * across[..., None]
    normal = n[..., None, :] * np.cos(ks)[..., None] - t[..., None, :] * np.sin(ks)[..., None]
    return p, normal


def band_polygon(start, angle, k, length, r, grow):
    """(M, 2 V, 2): the outline of the band with half-width r + grow over s in [-grow, L + grow]."""
    s = np.linspace(-grow, length + grow, VERTICES, axis=-1)
    p, normal = arc_frame(start, angle, k, s)
    w = (r + grow)[..., None, None]
    return np.concatenate([p + w * normal, (p - w * normal)[..., ::-1, :]], axis=-2)


def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def segment_meets_polygon(poly, seg):
    """Closed segment-polygon intersection: an end point inside (crossing number) or an edge crossed."""
    px, py = poly[..., 0], poly[..., 1]
    qx, qy = np.roll(px, -1, -1), np.roll(py, -1, -1)
    x0, y0, x1, y1 = (seg[:, i, None] for i in range(4))
    o1, o2 = _orient(x0, y0, x1, y1, px, py), _orient(x0, y0, x1, y1, qx, qy)
    o3, o4 = _orient(px, py, qx, qy, x0, y0), _orient(px, py, qx, qy, x1, y1)
    crosses = ((o1 * o2 <= 0) & (o3 * o4 <= 0)).any(-1)

    def inside(x, y):
        up = (py > y) != (qy > y)
        xcross = px + (y - py) * (qx - px) / np.where(qy != py, qy - py, 1.0)
        return ((up & (x < xcross)).sum(-1) % 2) == 1

    return crosses | inside(x0, y0) | inside(x1, y1)


def random_pairs(rng, m):
    """m random (arc, segment) pairs, about half of them in contact (segments up to 0.1 m long)."""
    start = rng.uniform(-0.5, 0.5, (m, 2))
    angle = rng.uniform(-math.pi, math.pi, m)
    length = rng.uniform(0.01, 0.3, m)
    kind = rng.uniform(size=m)
    k = rng.uniform(-1, 1, m) * np.minimum(12.0, 5.0 / length)
    k = np.where(kind < 0.15, 0.0, np.where(kind < 0.25, k * 1e-6, k))  # straight and nearly so
    r = rng.uniform(0.003, 0.04, m)
    r = np.minimum(r, 0.9 / np.maximum(np.abs(k), 1e-12))
    # segments around a point near the band, in any direction
    s = rng.uniform(-0.05, 1.05, m) * length
    p, normal = arc_frame(start, angle, k, s[:, None])
    centre = p[:, 0] + normal[:, 0] * (rng.uniform(-3, 3, m) * r)[:, None]
    half = rng.uniform(0.001, 0.05, m)
    heading = rng.uniform(0, 2 * math.pi, m)
    d = np.stack([np.cos(heading), np.sin(heading)], -1) * half[:, None]
    shift = rng.uniform(-1, 1, m)[:, None] * d
    seg = np.concatenate([centre - d + shift, centre + d + shift], -1)
    return start, angle, k, length, r, seg


def exact(start, angle, k, length, r, seg):
    t = np.stack([np.cos(angle), np.sin(angle)], -1)
    n = np.stack([np.sin(angle), -np.cos(angle)], -1)
    return segments_hit_pieces(start, t, n, k, length, r, seg)


def test_exact_test_agrees_with_dense_sampling_on_100000_pairs():
    rng = np.random.default_rng(15)
    total = ambiguous = 0
    disagree = []
    hits = 0
    for chunk in range(10):
        start, angle, k, length, r, seg = random_pairs(rng, 10_000)
        got = exact(start, angle, k, length, r, seg)
        surely_in = segment_meets_polygon(band_polygon(start, angle, k, length, r - DELTA, -DELTA), seg)
        maybe_in = segment_meets_polygon(band_polygon(start, angle, k, length, r, DELTA), seg)
        assert np.all(maybe_in | ~surely_in)  # the oracle itself: inner polygon inside the outer
        bad = (surely_in & ~got) | (~maybe_in & got)
        disagree.extend(np.nonzero(bad)[0][:3] + chunk * 10_000)
        ambiguous += int(np.sum(maybe_in & ~surely_in))
        hits += int(got.sum())
        total += got.size
    assert total == 100_000
    assert disagree == [], f"exact test and dense sampling disagree beyond {DELTA} m on pairs {disagree}"
    assert 0.3 < hits / total < 0.7  # both outcomes well represented
    assert ambiguous / total < 0.02  # pairs within the sampling tolerance of touching


# --- the box stage never rules out a contact ------------------------------------------------------

finite = dict(allow_nan=False, allow_infinity=False)


@st.composite
def arc_and_point_in_band(draw):
    angle = draw(st.floats(-math.pi, math.pi, **finite))
    length = draw(st.floats(0.005, 0.4, **finite))
    k = draw(st.one_of(st.just(0.0), st.floats(-1e-4, 1e-4, **finite), st.floats(-15.0, 15.0, **finite)))
    r = draw(st.floats(0.001, 0.05, **finite))
    if abs(k) * r >= 0.95:
        r = 0.9 / abs(k)
    start = np.array([draw(st.floats(-1, 1, **finite)), draw(st.floats(-1, 1, **finite))])
    s = draw(st.floats(0, 1, **finite)) * length
    w = draw(st.floats(-1, 1, **finite)) * r
    heading = draw(st.floats(0, 2 * math.pi, **finite))
    before, after = draw(st.floats(0, 0.5, **finite)), draw(st.floats(0, 0.5, **finite))
    return start, angle, k, length, r, s, w, heading, before, after


def single_piece(start, angle, k, length, r):
    t = np.array([math.cos(angle), math.sin(angle)])
    n = np.array([math.sin(angle), -math.cos(angle)])
    return Pieces(start[None], t[None], n[None], np.array([k]), np.array([length]), np.array([r]),
                  np.array([True]), np.array([True]))


@settings(max_examples=600, deadline=None, derandomize=True)
@given(arc_and_point_in_band())
def test_box_stage_never_rules_out_a_segment_through_the_band(case):
    start, angle, k, length, r, s, w, heading, before, after = case
    p, normal = arc_frame(start, np.array(angle), np.array(k), np.array([s]))
    point = p[0] + w * normal[0]
    d = np.array([math.cos(heading), math.sin(heading)])
    seg = np.r_[point - before * d, point + after * d]
    pieces = single_piece(start, angle, k, length, r)
    box = piece_boxes(pieces)[0]
    assert segments_meet_boxes(box, seg)
    assert exact(start[None], np.array([angle]), np.array([k]), np.array([length]), np.array([r]), seg[None])[0]


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_box_stage_keeps_every_pair_the_exact_test_calls_a_contact(seed):
    start, angle, k, length, r, seg = random_pairs(np.random.default_rng(seed), 64)
    got = exact(start, angle, k, length, r, seg)
    t = np.stack([np.cos(angle), np.sin(angle)], -1)
    n = np.stack([np.sin(angle), -np.cos(angle)], -1)
    ones = np.ones(64, bool)
    boxes = piece_boxes(Pieces(start, t, n, k, length, r, ones, ones))
    kept = segments_meet_boxes(boxes, seg)
    assert np.all(kept | ~got)


# --- special cases by hand ------------------------------------------------------------------------

UP = 0.5 * math.pi  # tangent along +y; the normal (positive curvature's side) is then +x


def hit(k, length, r, *seg, angle=UP, start=(0.0, 0.0)):
    return bool(exact(np.array([start]), np.array([angle]), np.array([float(k)]), np.array([length]),
                      np.array([r]), np.array([seg], dtype=float))[0])


def test_straight_piece_is_a_rectangle():
    r, length, eps = 0.025, 0.2, 1e-9
    assert hit(0, length, r, r + eps, -1, r + eps, 1) is False  # parallel, just outside
    assert hit(0, length, r, r - eps, -1, r - eps, 1) is True
    assert hit(0, length, r, r, -1, r, 1) is True  # along the edge: touching counts
    assert hit(0, length, r, -r - eps, 0.05, -r - eps, 0.06) is False
    assert hit(0, length, r, -0.01, 0.05, 0.01, 0.06) is True  # wholly inside
    assert hit(0, length, r, -1, 0.1, 1, 0.1) is True  # crossing both edges
    assert hit(0, length, r, -1, length + eps, 1, length + eps) is False  # just beyond the tip
    assert hit(0, length, r, -1, -eps, 1, -eps) is False  # just behind the base
    assert hit(0, length, r, -1, length, 1, length) is True  # along the tip's cross-section
    assert hit(0, length, r, r + eps, length - 0.01, 2 * r, length + 0.01) is False  # past the corner
    assert hit(0, length, r, r - eps, length + eps, r + 0.01, length + 0.01) is False
    assert hit(0, length, r, r, length, r + 0.01, length + 0.01) is True  # the corner itself


@pytest.mark.parametrize("k", [4.4, -4.4, 12.2, -12.2])
def test_tangency_to_the_outer_offset_arc_and_chords_of_the_inner(k):
    r, length = 0.02, 0.2
    radius = 1.0 / abs(k)
    side = math.copysign(1.0, k)
    centre = np.array([side * radius, 0.0])  # the arc starts at the origin heading +y
    mid = 0.5 * abs(k) * length  # the arc's middle, as an angle from the start seen from the centre
    direction = np.array([-side * math.cos(mid), math.sin(mid)])  # from the centre to the middle
    along = np.array([direction[1], -direction[0]])
    # a segment tangent to the outer offset arc (radius R + r), just outside or just inside it
    for delta, expect in ((1e-9, False), (-1e-9, True)):
        foot = centre + direction * (radius + r + delta)
        assert hit(k, length, r, *(foot - 0.005 * along), *(foot + 0.005 * along)) is expect, delta
    # a chord in the hole (distance R - r - delta from the centre) reaches the inner offset arc
    # iff its half-length reaches sqrt((R - r)^2 - (R - r - delta)^2)
    delta = 1e-7
    inner = radius - r
    critical = math.sqrt(inner ** 2 - (inner - delta) ** 2)
    foot = centre + direction * (inner - delta)
    for half, expect in ((0.99 * critical, False), (1.01 * critical, True)):
        assert hit(k, length, r, *(foot - half * along), *(foot + half * along)) is expect, half


def test_end_points_on_and_off_the_band():
    k, r, length, eps = 5.0, 0.02, 0.3, 1e-9
    p, normal = arc_frame(np.zeros(2), np.array(UP), np.array(k), np.array([0.1]))
    p, normal = p[0], normal[0]
    # a segment ending just short of the outline, pointing away: no contact
    for w, expect in ((r + eps, False), (r - eps, True), (-r - eps, False), (-r + eps, True)):
        q = p + w * normal
        seg = np.r_[q, q + 0.1 * np.sign(w) * normal]
        assert hit(k, length, r, *seg) is expect
    # a degenerate segment (a point)
    assert hit(k, length, r, *p, *p) is True
    # beyond the tip's cross-section
    tip, tip_n = arc_frame(np.zeros(2), np.array(UP), np.array(k), np.array([length]))
    tangent = np.array([tip_n[0, 1], -tip_n[0, 0]]) * -1  # forward at the tip
    q = tip[0] + eps * tangent
    assert hit(k, length, r, *(q - 0.5 * r * tip_n[0]), *(q + 0.5 * r * tip_n[0])) is False
    q = tip[0] - eps * tangent
    assert hit(k, length, r, *(q - 0.5 * r * tip_n[0]), *(q + 0.5 * r * tip_n[0])) is True


# --- the arm ----------------------------------------------------------------------------------------


def test_backbone_and_tip_follow_pcc_kinematics():
    from mjsoft.mechanics.kinematics import PCCArm

    arm = PlanarArm((0.24, 0.2, 0.16), (0.05, 0.04, 0.03), (4.0, 5.0, 7.0), dead_lengths=(0.01, 0.01, 0.0))
    pcc = PCCArm((0.24, 0.2, 0.16), (0.01, 0.01, 0.0))
    kappa = np.array([[3.0, -2.0, 6.5], [0.0, 0.0, 0.0], [-4.0, 5.0, -7.0]])
    np.testing.assert_allclose(arm.tip(kappa), pcc.tip_position(kappa)[..., [0, 2]], atol=1e-15)
    pts = arm.backbone(kappa, 200)
    assert pts.shape == (3, 200, 2)
    np.testing.assert_allclose(pts[:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(pts[:, -1], arm.tip(kappa), atol=1e-14)
    steps = np.linalg.norm(np.diff(pts, axis=-2), axis=-1)
    np.testing.assert_allclose(steps.sum(-1), arm.total_length, rtol=1e-4)  # evenly spaced arcs
    np.testing.assert_allclose(pts[1, :, 0], 0.0, atol=1e-15)  # straight arm along +z


def test_arm_collisions_against_dense_sampling_of_the_whole_band():
    rng = np.random.default_rng(3)
    arm = PlanarArm((0.24,) * 3, (0.05, 0.04, 0.03), (4.4, 5.5, 7.3))
    kappa = rng.uniform(-1, 1, (300, 3)) * arm.bounds
    obstacles = np.c_[rng.uniform(-0.6, 0.6, (8, 1)), rng.uniform(0.0, 0.7, (8, 1)),
                      rng.uniform(-0.6, 0.6, (8, 1)), rng.uniform(0.0, 0.7, (8, 1))]
    obstacles[:, 2:] = obstacles[:, :2] + 0.1 * (obstacles[:, 2:] - obstacles[:, :2])
    got = arm.collides(kappa, obstacles)
    one_by_one = np.array([arm.collides(k, obstacles) for k in kappa])
    np.testing.assert_array_equal(got, one_by_one)
    # the oracle: each segment's own band sampled into polygons, shrunk and grown by DELTA
    p = arm.pieces(kappa)
    angle = np.arctan2(p.tangent[..., 1], p.tangent[..., 0])
    flat = [x.reshape(-1, *x.shape[2:]) for x in (p.start, angle, p.curvature)]
    m = flat[1].shape[0]
    length = np.tile(p.length, len(kappa))
    r = np.tile(p.half_width, len(kappa))
    surely = np.zeros(len(kappa), bool)
    maybe = np.zeros(len(kappa), bool)
    for seg in obstacles:
        segs = np.broadcast_to(seg, (m, 4))
        surely |= segment_meets_polygon(band_polygon(*flat, length, r - DELTA, -DELTA), segs).reshape(-1, 3).any(-1)
        maybe |= segment_meets_polygon(band_polygon(*flat, length, r, DELTA), segs).reshape(-1, 3).any(-1)
    assert np.all(got | ~surely) and np.all(maybe | ~got)
    assert 0.2 < got.mean() < 0.9


def test_margin_grows_the_band():
    arm = PlanarArm((0.2,), 0.04, 5.0)
    wall = np.array([[0.021, 0.0, 0.021, 0.3]])
    assert not arm.collides([0.0], wall)
    assert arm.collides([0.0], wall, margin=0.0011)


def test_tapered_band_checks_the_step_in_thickness():
    arm = PlanarArm((0.2, 0.2), (0.06, 0.02), 2.0)
    # a short segment across the step's exposed face, beside the thin segment: only that face meets it
    seg = np.array([[0.02, 0.2 + 1e-3, 0.02, 0.2 - 1e-3]])
    assert arm.collides([0.0, 0.0], seg)
    assert not arm.collides([0.0, 0.0], seg + [0, 2e-3, 0, 2e-3])


def test_planar_arm_from_the_reference_arm():
    from mjsoft.spec.reference import load_arm

    spec = load_arm("80-65-50")
    arm = PlanarArm.from_spec(spec)
    assert arm.lengths == (0.24, 0.24, 0.24)
    assert arm.dead_lengths == (0.008, 0.008, 0.0)
    np.testing.assert_allclose(arm.thickness, (0.092, 0.077, 0.062))  # plate span: width + 2 x 6 mm margin
    np.testing.assert_allclose(np.asarray(arm.max_curvature) * (0.08, 0.065, 0.05), 0.2198, atol=1e-4)
    with pytest.raises(UsageError, match="not a planar arm"):
        PlanarArm.from_spec(load_arm("spatial-2seg"))


def test_bad_arguments_name_the_field():
    with pytest.raises(UsageError, match=r"thickness: expected one value or 3"):
        PlanarArm((0.2,) * 3, (0.05, 0.04), 4.0)
    with pytest.raises(UsageError, match=r"max_curvature\[0\]: .* folds"):
        PlanarArm((0.2,), 0.05, 50.0)
    with pytest.raises(UsageError, match=r"lengths\[1\]"):
        PlanarArm((0.2, -0.1), 0.05, 4.0)
    with pytest.raises(UsageError, match="obstacles"):
        PlanarArm((0.2,), 0.05, 4.0).collides([0.0], np.zeros((3, 3)))
