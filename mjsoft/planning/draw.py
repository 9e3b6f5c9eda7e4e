"""A plan drawn in the arm's plane: the obstacles, the arm's shapes along the path, the goal."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mjsoft.files import save_figure
from mjsoft.planning.arm import PlanarArm
from mjsoft.planning.path import TimedPath


def draw_plan(arm: PlanarArm, obstacles, timed: TimedPath | None, path: str | Path, goal=None, start=None,
              frames: int = 12, title: str = "", depth_down: bool = True, simulated_tip=None,
              simulated_label: str = "simulated tip") -> Path:
    """Write a PNG: obstacles (black), the arm's outline at `frames` instants along the plan
    (light to dark), the start (blue) and the end (green) shapes, the goal (red cross), and
    `simulated_tip` ((K, 2) or (K, 3) points of the arm frame, x first and z last) as a line.

    depth_down draws the arm frame's z downwards, as the reference arms hang from their mount.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    sign = -1.0 if depth_down else 1.0
    for x0, z0, x1, z1 in np.asarray(obstacles).reshape(-1, 4):
        ax.plot([x0, x1], [sign * z0, sign * z1], color="black", lw=2, solid_capstyle="round")

    def shape(kappa, **style):
        outline = arm.outline(kappa, 120)
        ax.fill(outline[:, 0], sign * outline[:, 1], **style)

    if timed is not None and len(timed.times):
        instants = np.linspace(0.0, timed.duration, max(frames, 2))
        for j, kappa in enumerate(timed.at(instants)[1:-1]):
            shade = 0.25 + 0.6 * (j + 1) / frames
            shape(kappa, facecolor=(0.5, 0.5, 0.5, 0.12), edgecolor=(0.2, 0.2, 0.2, shade), lw=0.6)
        tips = arm.tip(timed.at(np.linspace(0.0, timed.duration, 200)))
        ax.plot(tips[:, 0], sign * tips[:, 1], color="tab:orange", lw=1, label="tip")
        start = timed.curvatures[0] if start is None else start
        shape(timed.curvatures[-1], facecolor=(0.2, 0.6, 0.2, 0.35), edgecolor="tab:green", lw=1, label="end")
    if start is not None:
        shape(np.asarray(start), facecolor=(0.2, 0.3, 0.8, 0.3), edgecolor="tab:blue", lw=1, label="start")
    if simulated_tip is not None:
        sim_tip = np.asarray(simulated_tip, dtype=float)
        ax.plot(sim_tip[:, 0], sign * sim_tip[:, -1], color="tab:purple", lw=1, ls="--", label=simulated_label)
    if goal is not None:
        ax.plot([goal[0]], [sign * goal[1]], "x", color="tab:red", ms=10, mew=2, label="goal")
    ax.plot([-0.06, 0.06], [0, 0], color="tab:brown", lw=5, label="mount")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, arm frame)")
    ax.set_ylabel("depth below the mount, -z (m)" if depth_down else "z (m, arm frame)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.6)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=120)
    plt.close(fig)
    return out
