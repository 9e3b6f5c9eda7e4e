"""Which states and straight motions in curvature space are free: the one validity test that the
planners and the exhaustive feasibility search share.

A state is free when it is within the curvature bounds and its band grown by `margin` m
(`PlanarArm.collides(..., margin=m)`) meets no obstacle.

A motion from kappa_a to kappa_b (linear in curvature) is certified free all along, for the
arm's real thickness, not only at sampled states. No point of the band travels further than
D = sum_i w_i |kappa_b,i - kappa_a,i| (`PlanarArm.displacement_weights`), so over a piece of
the motion of travel D_I every point stays within D_I / 2 of where it is at the piece's middle:
if the band there, grown by D_I / 2, is free, the whole piece is. The motion is certified by
halving: a piece whose middle check fails is split in two, down to pieces of travel 2 m, checked
at margin m; a failure there rejects the motion. So a motion in open space costs one check, one
that grazes an obstacle a few levels more. The end state must be free too (it becomes a tree
node), and states along the motion are probed with the band as it is: a probe that hits
rejects the motion at once (no certificate could cover it), which is where most rejected
motions end.

Every check of a level goes to `PlanarArm.collides` in one vectorized call, with one margin per
state, for one motion (the planners) or many (the feasibility grid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.planning.arm import PlanarArm

PROBES = 7  # states probed along each motion, un-grown, in the first call


@dataclass
class MotionChecker:
    """State and motion validity of `arm` among `obstacles`, with margin `margin` (m).

    The arm is a `PlanarArm` (states: curvatures, obstacles: segments (N, 4)) or a
    `SpatialArm` (states: curvature vectors, obstacles: spheres (N, 4)); either gives
    `state_bounds`, `travel`, `in_reach`, `hits` and `max_margin`. Counts the states and
    motions it checks (`states_checked`, `motions_checked`) and the vectorized calls it makes
    (`calls`).
    """

    arm: PlanarArm
    obstacles: np.ndarray
    margin: float = 0.002

    def __post_init__(self):
        self.obstacles = self.arm.checked_obstacles(self.obstacles)
        # Grown bands need margins below 1/k_max - r; half of it keeps the ends' extension short.
        self.max_grow = 0.5 * self.arm.max_margin
        if not (math.isfinite(self.margin) and 0 < self.margin <= self.max_grow):
            raise UsageError(f"margin: must be > 0 and <= {self.max_grow:g} m for this arm, got {self.margin!r}")
        self.states_checked = 0
        self.motions_checked = 0
        self.calls = 0

    def _clear(self, states, grow) -> np.ndarray:
        # The arm's collision test without its argument checks: the obstacles were checked once,
        # and every margin here lies in (0, max_grow] (these calls are most of a plan's time).
        states = np.asarray(states, dtype=float)
        self.states_checked += int(np.prod(states.shape[:-1]))
        self.calls += 1
        return self.arm.in_reach(states) & np.logical_not(self.arm.hits(states, self.obstacles, grow))

    def free(self, kappas) -> np.ndarray:
        """(...) bool: each state within bounds and its band grown by the margin clear."""
        return self._clear(kappas, self.margin)

    def travel(self, a, b) -> np.ndarray:
        """(...) m: the bound D on how far any point of the arm moves from a to b."""
        return self.arm.travel(a, b)

    def motion_free(self, a, b) -> bool:
        """Is the straight motion from a (taken as free) to b certified free?"""
        return bool(self.motions_free(np.asarray(a, dtype=float)[None], np.asarray(b, dtype=float)[None])[0])

    def motions_free(self, a, b, ends_free: bool = False, probes: int = PROBES) -> np.ndarray:
        """(E,) bool: E motions a[e] -> b[e] at once (a[e] taken as free; b[e] checked unless
        `ends_free` says the caller knows it is). `probes` only changes how soon a blocked
        motion is rejected, never the answer."""
        a, b = np.atleast_2d(np.asarray(a, dtype=float)), np.atleast_2d(np.asarray(b, dtype=float))
        e = len(a)
        self.motions_checked += e
        step = b - a
        total = self.arm.travel(a, b)
        alive = np.ones(e, bool)
        # The first call: the end states (at the margin), probes (as they are) and the middles.
        extra, grows = [], []
        if not ends_free:
            extra.append(b)
            grows.append(np.full(e, self.margin))
        if probes:
            frac = np.arange(1, probes + 1) / (probes + 1)
            extra.append((a[:, None, :] + frac[:, None] * step[:, None, :]).reshape(-1, a.shape[1]))
            grows.append(np.zeros(e * probes))
        # Pending pieces of motions: owner, start fraction, length fraction (travel: total * size),
        # starting from the coarsest halving whose middles can be grown by half their travel.
        levels = np.ceil(np.log2(np.maximum(total / (2.0 * self.max_grow), 1.0))).astype(int)
        count = 2 ** levels
        owner = np.repeat(np.arange(e), count)
        size = np.repeat(1.0 / count, count)
        lo = (np.arange(owner.size) - np.repeat(np.cumsum(count) - count, count)) * size
        while owner.size:
            half = 0.5 * total[owner] * size
            mid = a[owner] + (lo + 0.5 * size)[:, None] * step[owner]
            clear = self._clear(np.concatenate([mid, *extra]), np.concatenate([np.maximum(half, self.margin), *grows]))
            if extra:
                tail = clear[len(mid):]
                if not ends_free:
                    alive &= tail[:e]
                    tail = tail[e:]
                if probes:
                    alive &= tail.reshape(e, probes).all(axis=1)
                extra, grows = [], []
            passed = clear[:len(mid)]
            alive[owner[~passed & (half <= self.margin)]] = False  # a finest piece failed
            split = ~passed & (half > self.margin) & alive[owner]
            owner, lo, size = owner[split], lo[split], 0.5 * size[split]
            owner, lo, size = (np.concatenate([owner, owner]), np.concatenate([lo, lo + size]),
                               np.concatenate([size, size]))
        return alive

    def path_free(self, path) -> bool:
        """Every state of a path (K, n) free and every motion between consecutive states certified."""
        path = np.atleast_2d(np.asarray(path, dtype=float))
        return bool(self.free(path[0]) and np.all(self.motions_free(path[:-1], path[1:])))
