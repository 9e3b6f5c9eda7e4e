"""004's figures that the simulated strokes are compared with (sections 3.2 and 4.2)."""

from __future__ import annotations

# Peak force (N) and torque (N m) where the text gives a figure, keyed by (amplitude mm,
# frequency in mHz). 004 also says that the 0.4 Hz forces stay close to the 0.3 Hz ones, and its
# ratios (2.08x, 2.36x, 3.81x "than those of 0.3 Hz and 0.4 Hz") imply 0.4 Hz values near the
# 0.3 Hz ones at 50 and 200 mm; those are not figures and are left out.
PAPER_STROKES: dict[tuple[int, int], tuple[float | None, float | None]] = {
    (50, 300): (0.178, 0.015),
    (200, 300): (0.284, 0.022),
    (150, 400): (None, 0.031),
    (50, 500): (0.371, 0.036),
    (200, 500): (0.913, 0.084),
}

# 004's targets: "in all amplitudes and frequencies ... forces less than 1 N and torques less than 0.08 N m".
PAPER_FORCE_LIMIT = 1.0
PAPER_TORQUE_LIMIT = 0.08


def paper_figures(amplitude: float, frequency: float) -> tuple[float | None, float | None]:
    """004's peak force (N) and torque (N m) for a cell, None where 004 gives no figure."""
    return PAPER_STROKES.get((round(amplitude * 1e3), round(frequency * 1e3)), (None, None))
