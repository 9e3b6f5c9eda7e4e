"""Which planning problems have a solution, decided exhaustively and independently of the planners.

A regular grid over the curvature box (G values per segment, ends included) is a graph: a node
is a free state (`MotionChecker.free`), an edge joins grid neighbours (one segment's curvature
one step apart) when the motion between them is certified (`MotionChecker.motions_free`, the
same test the planners' motions pass). Every edge of the grid is checked, so the graph's
connected components are exact for the grid. A query attaches its start and each goal to the
free nodes around it (the corners of its cell and their neighbours) by certified motions; it
is feasible when an attached start node and an attached goal node share a component, and the
path through the grid (`GridGraph.path`) is then a proof: every motion on it is certified.

The grid can only miss solutions, never invent one: a path through a passage narrower than a
grid step is not found. The table counts any problem a planner solves as feasible too (its path
is a proof of the same kind) and reports how many that were (`mjsoft.planning.table`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from mjsoft.errors import UsageError
from mjsoft.planning.motion import MotionChecker

CHUNK = 20000  # states per vectorized call while sweeping the grid


@dataclass
class GridGraph:
    """The free grid of one arm among one set of obstacles, with its certified edges."""

    checker: MotionChecker
    resolution: int
    axes: list[np.ndarray]
    free: np.ndarray  # bool, shape (G,) * n
    labels: np.ndarray  # component of each node (-1 where not free)
    edges: np.ndarray  # (E, 2) flat node indices joined by certified motions
    seconds: float = 0.0

    @property
    def nodes(self) -> np.ndarray:
        """(G^n, n) the grid's states, in flat-index order."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.reshape(-1) for m in mesh], axis=-1)

    def state(self, flat) -> np.ndarray:
        idx = np.unravel_index(np.asarray(flat), self.free.shape)
        return np.stack([self.axes[i][j] for i, j in enumerate(idx)], axis=-1)

    def attach(self, kappa) -> np.ndarray:
        """Flat indices of the free nodes that `kappa` (free) reaches by a certified motion: the
        corners of its grid cell and their neighbours (4^n candidates at most)."""
        kappa = np.asarray(kappa, dtype=float)
        g = self.resolution
        cand = []
        for i, axis in enumerate(self.axes):
            step = axis[1] - axis[0]
            low = int(np.clip(np.floor((kappa[i] - axis[0]) / step), 0, g - 2))
            cand.append(np.arange(max(0, low - 1), min(g, low + 3)))
        idx = np.array(list(itertools.product(*cand)))
        flat = np.ravel_multi_index(tuple(idx.T), self.free.shape)
        flat = flat[self.free.reshape(-1)[flat]]
        if flat.size == 0:
            return flat
        states = self.state(flat)
        ok = self.checker.motions_free(np.broadcast_to(kappa, states.shape), states, ends_free=True)
        return flat[ok]

    def connects(self, start, goals) -> tuple[bool, np.ndarray | None]:
        """(feasible, path): is some goal (G, n) reachable from start through the grid? path:
        (K, n) start, grid nodes, goal, every motion certified (None if not feasible)."""
        from_start = self.attach(start)
        if from_start.size == 0:
            return False, None
        start_labels = set(self.labels.reshape(-1)[from_start].tolist())
        for goal in np.atleast_2d(goals):
            to_goal = self.attach(goal)
            shared = [f for f in to_goal if self.labels.reshape(-1)[f] in start_labels]
            if shared:
                return True, self.path(start, goal, from_start, np.array(shared))
        return False, None

    def path(self, start, goal, from_start, to_goal) -> np.ndarray:
        """A path of certified motions start -> a node of `from_start` -> grid -> `to_goal` -> goal."""
        n = self.free.size
        graph = coo_matrix((np.ones(len(self.edges)), (self.edges[:, 0], self.edges[:, 1])), shape=(n, n)).tocsr()
        target = int(to_goal[0])
        label = self.labels.reshape(-1)[target]
        source = next(int(f) for f in from_start if self.labels.reshape(-1)[f] == label)
        _, parents = breadth_first_order(graph, source, directed=False, return_predecessors=True)
        chain = [target]
        while chain[-1] != source:
            chain.append(int(parents[chain[-1]]))
        return np.vstack([start, self.state(np.array(chain[::-1])), goal])


def grid_graph(checker: MotionChecker, resolution: int = 41, progress=None) -> GridGraph:
    """Sweep the grid: every node's state and every edge's motion, then the components."""
    import time

    if resolution < 3:
        raise UsageError(f"resolution: need at least 3 grid values per segment, got {resolution}")
    t0 = time.perf_counter()
    arm = checker.arm
    axes = [np.linspace(-b, b, resolution) for b in arm.state_bounds]
    dims = len(axes)
    shape = (resolution,) * dims
    mesh = np.meshgrid(*axes, indexing="ij")
    nodes = np.stack([m.reshape(-1) for m in mesh], axis=-1)
    free = np.concatenate([checker.free(nodes[i:i + CHUNK]) for i in range(0, len(nodes), CHUNK)])
    free_grid = free.reshape(shape)
    flat = np.arange(free.size).reshape(shape)
    edges = []
    for axis in range(dims):
        lo = np.take(flat, np.arange(resolution - 1), axis=axis).reshape(-1)
        hi = np.take(flat, np.arange(1, resolution), axis=axis).reshape(-1)
        both = free[lo] & free[hi]
        lo, hi = lo[both], hi[both]
        ok = np.concatenate([checker.motions_free(nodes[lo[i:i + CHUNK]], nodes[hi[i:i + CHUNK]], ends_free=True,
                                                  probes=0) for i in range(0, len(lo), CHUNK)]) if lo.size else lo
        edges.append(np.stack([lo[ok], hi[ok]], axis=-1))
        if progress is not None:
            progress(axis + 1, dims)
    edges = np.concatenate(edges) if edges else np.zeros((0, 2), int)
    n = free.size
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    labels = np.where(free, labels, -1).reshape(shape)
    return GridGraph(checker, resolution, axes, free_grid, labels, edges, time.perf_counter() - t0)
