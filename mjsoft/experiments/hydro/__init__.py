"""Hydrodynamic loads of a moving soft arm: 004's point-to-point strokes, towing, and a rigid arm.

004 (sections 2.3.2, 3.2, 4.2) moves its two-segment arm between two points A apart (50-200 mm)
at 0.3-0.5 Hz, five trials per cell, and reads the peak force and torque on the base mount from
a 6-axis transducer; it also tows the arm, undulating at 0.5 Hz with A = 120 mm, at 0-0.3 m/s;
and it contrasts the soft arm's loads with those of rigid underwater manipulators. This package
runs the same experiments on the simulated arm:

    task = load_task("hydro")                # tasks/hydro.toml, shipped with mjsoft
    result = run_experiment(task)            # strokes, towing, rigid comparison
    print(stroke_table(result.strokes))

How a stroke is made (every choice is stated here and in docs/hydrodynamics.md):
- Stroke: the tip moves along a horizontal world direction (`strokes.direction`, default +x)
  between the points -A/2 and +A/2 either side of its rest position. Every segment bends in the
  vertical plane through that direction ("C" shape; "S" bends the second segment back), driven
  by the chamber combination that bends it exactly in that plane.
- Calibration: the static tip offset against that combination's pressure is measured once on
  the nominal arm, at `calibration_levels` pressures from 0 to the rating on each side (slow
  half-cosine ramp between levels, hold, offset averaged over the tail of the hold). Inverting
  it gives the pressure that puts the tip at a wanted static offset.
- Command: the stroke's target offsets, scaled by a per-cell factor, through that inverse. The
  arm's first bending mode lies inside the stroke band, so the static command (scale 1) misses
  the amplitude badly; `strokes.amplitude_mode = "matched"` (the default) finds, per (A, f),
  the scale at which the NOMINAL arm's achieved stroke is A within `match_tolerance` (secant
  iterations, each a nominal trial: deterministic), since 004 moved its arm between two points A
  apart and the loads belong to the amplitude reached. The scale is capped where the command's
  peak reaches the pressure rating; an A still out of reach there is driven at that cap and
  flagged. "static" keeps scale 1: open loop from the static calibration, the amplitude as it
  comes (also flagged where A/2 is beyond the static reach). The seeded trials then run that
  command; they vary the arm, so their amplitudes scatter around A.
- Frequency f: one stroke cycle, there and back, takes 1/f; each point-to-point move takes 1/(2f).
  Profile "cosine": smooth half-cosine moves back to back (the target offset is -A/2 cos 2 pi f t);
  "step": the valves switch to the far point at each half period. The command reaches the
  chambers through the spec's pressure lag. The achieved amplitude (peak-to-peak tip offset
  along the stroke over the stroke cycles) is measured and reported.
- Reading: the transducer is zeroed with the arm at rest, unpressurized, in still water, as a
  lab zeroes it before a run; a trial's force and torque are the peaks of the magnitudes of the
  zeroed force and torque vectors over the stroke cycles. The raw (unzeroed) peaks and the
  "dynamic" peaks (the reading less the weight and buoyancy of the arm in its current shape,
  i.e. inertia and fluid only) are kept beside them.
- Water: the core's model of it, for the soft and the rigid arm alike (MuJoCo's ellipsoid fluid
  forces, buoyancy, and the strip-theory added mass that MuJoCo's model leaves out, switched by
  the arm's medium.added_mass, on by default); the task's `added_mass` overrides that switch.
- Trials: each trial is the arm perturbed by mjsoft.spec.variation.randomize within the task's
  bounds (run-to-run spread), seeded from the task seed and the cell (numpy SeedSequence with a
  spawn key of the cell's values), so a cell gives the same bits alone or inside a bigger grid.

The modules: `task` (the task file), `strokes` (the stroke plane, the calibration, one trial),
`matching` (a cell's command), `rigid` (the rigid comparison arm), `reading` (the transducer's
peaks, the same for both arms), `experiment` (the grid of cells), `report` (tables, JSON, plot),
`paper` (004's figures), `trial_logs` (each trial's MCAP log). Every trial runs through
mjsoft.sim.rollout.
"""

from mjsoft.experiments.hydro.experiment import (
    HydroResult,
    Progress,
    RigidCell,
    StrokeCell,
    TowingCell,
    cell_command,
    planned_logs,
    run_experiment,
    run_rigid,
    run_strokes,
    run_towing,
    trial_duration,
)
from mjsoft.experiments.hydro.matching import ScaleMatch, StrokeCommand, match_scale, stroke_command
from mjsoft.experiments.hydro.paper import PAPER_FORCE_LIMIT, PAPER_STROKES, PAPER_TORQUE_LIMIT, paper_figures
from mjsoft.experiments.hydro.reading import PeakReading, Trial, static_wrench
from mjsoft.experiments.hydro.report import plot_strokes, result_json, rigid_table, stroke_table, towing_table
from mjsoft.experiments.hydro.rigid import (
    RIGID_BASE,
    RIGID_HINGE,
    RIGID_LINK,
    RigidArmSim,
    rigid_arm_mjspec,
    rigid_link_layout,
    rigid_path,
    run_rigid_trial,
)
from mjsoft.experiments.hydro.strokes import (
    StrokeCalibration,
    StrokePlane,
    StrokeSchedule,
    bending_weights,
    calibrate,
    pressure_rating,
    run_trial,
    stroke_plane,
    stroke_schedule,
    target_offset,
)
from mjsoft.experiments.hydro.task import (
    DEFAULT_TASK,
    STROKES,
    TOWING,
    HydroTask,
    RigidArmSpec,
    StrokeTask,
    TowingTask,
    current_direction,
    horizontal,
    load_task,
    task_from_dict,
    trial_seed,
)
from mjsoft.experiments.hydro.trial_logs import TrialLog, TrialLogs

__all__ = [
    "DEFAULT_TASK", "HydroResult", "HydroTask", "PAPER_FORCE_LIMIT", "PAPER_STROKES", "PAPER_TORQUE_LIMIT",
    "PeakReading", "Progress", "RIGID_BASE", "RIGID_HINGE", "RIGID_LINK", "RigidArmSim", "RigidArmSpec",
    "RigidCell", "STROKES", "ScaleMatch", "StrokeCalibration", "StrokeCell", "StrokeCommand", "StrokePlane",
    "StrokeSchedule", "StrokeTask", "TOWING", "TowingCell", "TowingTask", "Trial", "TrialLog", "TrialLogs",
    "bending_weights", "calibrate", "cell_command", "current_direction", "horizontal", "load_task",
    "match_scale", "paper_figures", "planned_logs", "plot_strokes", "pressure_rating", "result_json",
    "rigid_arm_mjspec", "rigid_link_layout", "rigid_path", "rigid_table", "run_experiment", "run_rigid",
    "run_rigid_trial", "run_strokes", "run_towing", "run_trial", "static_wrench", "stroke_command",
    "stroke_plane", "stroke_schedule", "stroke_table", "target_offset", "task_from_dict", "towing_table",
    "trial_duration", "trial_seed",
]
