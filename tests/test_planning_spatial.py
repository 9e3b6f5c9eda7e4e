"""The spatial variant: 004's arm (a tube in 3-D) among spheres."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mjsoft.errors import UsageError
from mjsoft.planning.motion import MotionChecker
from mjsoft.planning.spatial import SpatialArm, arc_distances, tube_boxes
from mjsoft.spec.reference import load_arm

ARM = SpatialArm.from_spec(load_arm("spatial-2seg"))


def random_frames(rng, m):
    t = rng.normal(size=(m, 3))
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    n = rng.normal(size=(m, 3))
    n -= (n * t).sum(-1, keepdims=True) * t
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return t, n


def arc_samples(start, t, n, k, length, count):
    """Backbone points by direct trigonometry (not the smooth forms under test)."""
    s = np.linspace(0, 1, count) * length[:, None]
    ks = k[:, None] * s
    curved = k[:, None] > 0
    kk = np.where(curved, k[:, None], 1.0)
    along = np.where(curved, np.sin(ks) / kk, s)
    across = np.where(curved, (1 - np.cos(ks)) / kk, 0.0)
    return start[:, None] + t[:, None] * along[..., None] + n[:, None] * across[..., None]


def test_distance_to_an_arc_against_dense_sampling_on_100000_points():
    rng = np.random.default_rng(15)
    count = 201
    for _ in range(10):
        m = 10_000
        start = rng.uniform(-0.2, 0.2, (m, 3))
        t, n = random_frames(rng, m)
        length = rng.uniform(0.01, 0.3, m)
        k = np.where(rng.uniform(size=m) < 0.15, 0.0, rng.uniform(0, 1, m) * np.minimum(20.0, 5.5 / length))
        pts = start + rng.normal(scale=0.15, size=(m, 3))
        exact = arc_distances(start, t, n, k, length, pts)
        dense = np.linalg.norm(arc_samples(start, t, n, k, length, count) - pts[:, None], axis=-1).min(-1)
        spacing = length / (count - 1)
        assert np.all(exact <= dense + 1e-12)
        assert np.all(dense - exact <= spacing / 2 + 1e-12)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_box_stage_keeps_every_sphere_the_exact_distance_reaches(seed):
    rng = np.random.default_rng(seed)
    m = 64
    start = rng.uniform(-0.2, 0.2, (m, 3))
    t, n = random_frames(rng, m)
    length = rng.uniform(0.01, 0.3, m)
    k = rng.uniform(0, 1, m) * np.minimum(20.0, 6.0 / length)
    radius = rng.uniform(0.005, 0.03, m)
    centre = start + rng.normal(scale=0.1, size=(m, 3))
    sphere_r = rng.uniform(0, 0.05, m)
    contact = arc_distances(start, t, n, k, length, centre) <= radius + sphere_r
    box = tube_boxes(start, t, n, k, length, radius, np.zeros(()))
    kept = np.all((box[:, :3] <= centre + sphere_r[:, None]) & (box[:, 3:] >= centre - sphere_r[:, None]), axis=-1)
    assert np.all(kept | ~contact)


def test_tube_touching_spheres_and_the_rounded_tip():
    straight = np.zeros(4)
    tip = ARM.total_length
    rho = 0.017
    eps = 1e-9
    side = [rho + 0.01 + eps, 0.0, 0.05, 0.01]
    assert not ARM.collides(straight, [side])
    assert ARM.collides(straight, [[rho + 0.01 - eps, 0.0, 0.05, 0.01]])
    assert ARM.collides(straight, [[0.0, 0.0, tip + rho + 0.01 - eps, 0.01]])  # the rounded end
    assert not ARM.collides(straight, [[0.0, 0.0, tip + rho + 0.01 + eps, 0.01]])
    assert ARM.collides(straight, [side], margin=2 * eps)
    with pytest.raises(UsageError, match="radii"):
        ARM.collides(straight, [[0, 0, 0, -1]])
    with pytest.raises(UsageError, match="not a spatial arm"):
        SpatialArm.from_spec(load_arm("80-65-50"))


def test_batch_equals_one_by_one_and_bends_follow_pcc():
    rng = np.random.default_rng(2)
    u = rng.uniform(-1, 1, (200, 4)) * ARM.bounds[0] / math.sqrt(2)
    spheres = np.c_[rng.uniform(-0.15, 0.15, (6, 2)), rng.uniform(0.05, 0.25, 6), rng.uniform(0.01, 0.03, 6)]
    batch = ARM.collides(u, spheres)
    assert 0.1 < batch.mean() < 0.9
    np.testing.assert_array_equal(batch, [ARM.collides(x, spheres) for x in u])
    # the same from the backbone, sampled densely (misses only within the sampling's reach)
    pts = ARM.backbone(u, 400)
    d = np.linalg.norm(pts[:, :, None, :] - spheres[:, :3], axis=-1).min(axis=1) - spheres[:, 3]
    dense = (d <= 0.017).any(-1)
    near = (np.abs(d - 0.017) < 1e-3).any(-1)
    assert np.all((batch == dense) | near)


def test_travel_bounds_every_backbone_point():
    rng = np.random.default_rng(3)
    for _ in range(20):
        a, b = (rng.uniform(-1, 1, (2, 4)) * 4.0)
        steps = np.linspace(0, 1, 101)[:, None]
        pts = ARM.backbone(a + steps * (b - a), 30)
        moved = np.linalg.norm(np.diff(pts, axis=0), axis=-1).sum(axis=0).max()
        assert moved <= ARM.travel(a, b) * (1 + 1e-9)


def test_planner_moves_the_spatial_arm_around_a_sphere():
    pytest.importorskip("ompl")
    from mjsoft.planning.planners import PlannerSettings, plan

    sphere = np.array([[0.0, 0.0, 0.26, 0.03]])  # just below the straight tip
    checker = MotionChecker(ARM, sphere, 0.002)
    start = ARM.states(np.array([5.0, 5.0]), np.array([0.0, 0.0]))  # bent towards +x
    goal = ARM.states(np.array([5.0, 5.0]), np.array([math.pi, math.pi]))  # towards -x
    assert checker.free(start) and checker.free(goal) and not checker.motion_free(start, goal)
    result = plan(checker, start, goal[None], PlannerSettings(planner="rrtconnect", budget=4000, range=0.05, seed=1))
    assert result.solved and checker.path_free(result.path)
    np.testing.assert_allclose(result.path[-1], goal, atol=1e-9)
