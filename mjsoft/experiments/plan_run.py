"""A plan run on the MuJoCo arm: the scene's obstacles as geoms, a controller tracking the plan.

    outcome = plan_to_tip(arm, scene, goal)                        # mjsoft.planning.query
    run = execute_plan(spec, outcome.arm, outcome.timed, scene.obstacles, "curvature-pi",
                       log=Path("logs/plan.mcap"))
    print(run.summary())

The arm starts at rest in the plan's first shape (`pose_at_rest`: the PCC shape's joint angles,
each segment's actuator at its quasistatic pressure for it), not straight: a plan starts where
the scene says, and the straight arm may lie inside an obstacle. For `lead_in` seconds the
controller is aimed at that shape, then at the plan's curvature reference `timed.at(t)`
(re-aimed before each of its decisions), then held at the last shape for `settle` seconds; one
rollout through `mjsoft.sim.rollout` (a log's keyframes hold the posed start, so it replays).

The obstacles are boxes in the model (`obstacle_N`, one per segment (x0, z0, x1, z1) of the
arm frame): `wall` thick in the arm's plane, as long as the segment plus the wall (a box's
sides meet at its corners) and deep enough across the plane (y) to hold the plates whatever
they do there. The arm's geoms collide with them (contype 2 / conaffinity 1 against 1 / 1) and
never with each other, so every contact MuJoCo finds is the arm touching an obstacle. A plan
keeps the band `margin` clear of each segment's line; the wall takes half its thickness out of
that (the default wall, 2 mm, against the scenes' 2 mm margin).

Measured at every step: the contacts (how many steps had one, the most at once, the deepest
penetration, the largest normal force, which obstacles), and from the plan's start on, the
tip's deviation from the plan (world tip in the arm frame against the PCC tip of the plan's
curvatures at rest lengths): "tracking" against the reference at the same time, "path" against
the nearest point of the planned tip path whenever it was passed (what is left once lag is
forgiven). Both include what the plan's model leaves out: the segments' shortening, gravity,
buoyancy and drag, and the controller's own error.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mjsoft.build.generator import arm_mjspec
from mjsoft.build.names import joint_names
from mjsoft.control.goals import Goal
from mjsoft.control.hardware import Hardware
from mjsoft.control.log import ControlLog
from mjsoft.control.registry import Setup, label, make_controller
from mjsoft.logs import DISPLAY_RATE, LogWriter, Recorder
from mjsoft.mechanics.kinematics import arm_frame, world_to_arm
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.planning.arm import PlanarArm, as_obstacles
from mjsoft.planning.path import TimedPath
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Policy, rollout
from mjsoft.spec.arm import ArmSpec, SpecError, quantity, validate

OBSTACLE_PREFIX = "obstacle_"
OBSTACLE_RGBA = (0.45, 0.35, 0.3, 1.0)


@dataclass(frozen=True)
class ExecutionSettings:
    lead_in: float = quantity("time", ">=0", 2.0, doc="aimed at the plan's first shape before it starts")
    settle: float = quantity("time", ">=0", 3.0, doc="held at the plan's last shape after it ends")
    wall: float = quantity("length", ">0", 0.002, doc="thickness of an obstacle box in the arm's plane")
    display_rate: float = quantity("frequency", ">0", DISPLAY_RATE, doc="the log's display channels")

    def __post_init__(self):
        validate(self, "execute")


# --- the model ------------------------------------------------------------------------------


def obstacles_mjspec(spec: ArmSpec, obstacles, wall: float = 0.002, depth: float | None = None) -> mujoco.MjSpec:
    """The arm of `spec` with each obstacle segment (x0, z0, x1, z1; m, arm frame) a box geom
    `obstacle_N` in the world, contact on. `depth`: the boxes' extent across the plane (default:
    twice the widest plate span, centred on the plane)."""
    segments = as_obstacles(obstacles)
    m = arm_mjspec(spec)
    m.modelname = f"{spec.name}-obstacles"
    if depth is None:
        depth = 2.0 * max(PlanarArm.from_spec(spec).thickness)
    origin, rotation = arm_frame(spec)
    across = rotation[:, 1]  # the arm frame's y: the normal of the plane the arm bends in
    for k, (x0, z0, x1, z1) in enumerate(segments):
        p0 = origin + rotation @ np.array([x0, 0.0, z0])
        p1 = origin + rotation @ np.array([x1, 0.0, z1])
        length = float(np.linalg.norm(p1 - p0))
        along = (p1 - p0) / length if length > 0 else rotation[:, 0]
        frame = np.column_stack([along, across, np.cross(along, across)])
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, frame.ravel())
        m.worldbody.add_geom(name=f"{OBSTACLE_PREFIX}{k}", type=mujoco.mjtGeom.mjGEOM_BOX,
                             size=[length / 2 + wall / 2, depth / 2, wall / 2], pos=list((p0 + p1) / 2),
                             quat=list(quat), rgba=list(OBSTACLE_RGBA))
    m.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return m


def pose_at_rest(sim: ArmSim, curvatures) -> None:
    """Put the simulated arm at rest in the PCC shape of `curvatures` (1/m per segment, planar,
    base first) at rest lengths: every interval's bend joint at kappa times the plate spacing, no
    axial strain, and each segment's actuator that bends it that way at its quasistatic pressure
    (commanded and reached), the other vented."""
    spec, m, d = sim.spec, sim.model, sim.data
    kappa = np.asarray(curvatures, dtype=float)
    if kappa.shape != (spec.n_segments,):
        raise SpecError(f"curvatures: {spec.name} has {spec.n_segments} segments, got shape {kappa.shape}")
    pressures = np.zeros(m.nu)
    for i, seg in enumerate(spec.segments):
        if seg.layout != "planar":
            raise SpecError(f"{spec.name}: segment {i} is not planar")
        for j in range(1, seg.plates):
            joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, joint_names(i, j, seg.layout)[1])
            d.qpos[m.jnt_qposadr[joint]] = kappa[i] * seg.plate_spacing
        state = QuasistaticModel.from_segment(seg).pressure(kappa[i])
        if not np.isfinite(state.pressure):
            raise SpecError(f"curvatures[{i}]: {kappa[i]:g} 1/m is beyond segment {i}'s reach")
        pressures[sim.actuator_index(i, int(state.actuator))] = float(state.pressure)
    d.qvel[:] = 0.0
    sim.set_pressures(pressures, clip=True)
    for a in range(m.nu):
        if m.actuator_actnum[a]:
            d.act[m.actuator_actadr[a]] = d.ctrl[a]
    sim.refresh(force=True)


# --- the policy -----------------------------------------------------------------------------


class PlanFollower(Policy):
    """A controller re-aimed at a curvature reference before each of its decisions.

    reference(t) -> (n,) curvatures (1/m), t in seconds from the rollout's start.
    """

    def __init__(self, controller, reference, description: dict | None = None):
        self.controller, self.reference = controller, reference
        self.period = controller.period
        self.name = f"plan-follower/{controller.name}"
        self._description = description or {}
        self._start = 0.0

    def reset(self, sim) -> None:
        self._start = sim.time
        self.controller.set_goal(Goal(curvature=self._curvature(sim.time)))
        self.controller.reset(sim)

    def observe(self, sim):
        return self.controller.observe(sim)

    def act(self, time, observation):
        self.controller.set_goal(Goal(curvature=self._curvature(time)))
        return self.controller.act(time, observation)

    def _curvature(self, time: float) -> tuple[float, ...]:
        return tuple(float(v) for v in self.reference(time - self._start))

    def describe(self) -> dict:
        return {"name": self.name, "period": self.period, "controller": self.controller.describe(),
                **self._description}


# --- the run --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Contacts:
    """The arm against the obstacles over a run (every step)."""

    steps: int = 0  # steps with at least one contact
    most: int = 0  # the most contacts at one step
    max_penetration: float = 0.0  # m
    max_force: float = 0.0  # N, normal
    first_time: float | None = None  # s
    obstacles: tuple[int, ...] = ()  # the obstacle segments touched

    def to_json(self) -> dict:
        return {"steps": self.steps, "most_at_once": self.most, "max_penetration": self.max_penetration,
                "max_normal_force": self.max_force, "first_time": self.first_time, "obstacles": list(self.obstacles)}


@dataclass(frozen=True)
class ExecutionResult:
    controller: str
    settings: ExecutionSettings
    times: np.ndarray  # (K,) s from the run's start, every step
    tip: np.ndarray  # (K, 3) m, arm frame: the simulated tip
    planned_tip: np.ndarray  # (K, 2) (x, z) m, arm frame: the plan's tip at the reference of that time
    tracked: np.ndarray  # (K,) bool: from the plan's start on (the deviation's steps)
    tracking: np.ndarray  # (K,) m: |tip - planned tip at the same time|
    path: np.ndarray  # (K,) m: |tip - nearest point of the planned tip path|
    contacts: Contacts
    goal_tip: np.ndarray  # (x, z) m: the plan's last tip
    status: tuple[str, ...] = ()
    events: list = field(default_factory=list)
    log: Path | None = None

    @property
    def end_error(self) -> float:
        """|tip - the plan's last tip| at the end of the run (m), out of plane included."""
        x, y, z = self.tip[-1]
        return float(np.linalg.norm([x - self.goal_tip[0], y, z - self.goal_tip[1]]))

    def deviation(self, kind: str = "tracking") -> dict:
        d = (self.tracking if kind == "tracking" else self.path)[self.tracked]
        return {"rms": float(np.sqrt(np.mean(d**2))), "max": float(d.max())}

    def to_json(self) -> dict:
        return {"controller": self.controller, "settings": dataclasses.asdict(self.settings),
                "duration": float(self.times[-1]), "steps": int(len(self.times)),
                "deviation": {"tracking": self.deviation("tracking"), "path": self.deviation("path")},
                "end_error": self.end_error, "contacts": self.contacts.to_json(), "status": list(self.status),
                "events": [[t, list(s)] for t, s in self.events],
                "log": None if self.log is None else str(self.log),
                "units": {"deviation": "m", "end_error": "m", "max_penetration": "m", "max_normal_force": "N"}}

    def summary(self) -> str:
        t, p, c = self.deviation("tracking"), self.deviation("path"), self.contacts
        lines = [f"executed with {self.controller}: {self.times[-1]:.1f} s ({self.settings.lead_in:g} s at the start "
                 f"shape, the plan, {self.settings.settle:g} s held)",
                 f"  tip from the plan: tracking RMS {t['rms'] * 1e3:.1f} mm, max {t['max'] * 1e3:.1f} mm; path RMS "
                 f"{p['rms'] * 1e3:.1f} mm, max {p['max'] * 1e3:.1f} mm; at the end {self.end_error * 1e3:.1f} mm "
                 f"from the plan's last tip"]
        if c.steps:
            lines.append(f"  contacts: {c.steps} steps (first at {c.first_time:.2f} s, up to {c.most} at once) with "
                         f"obstacle segments {list(c.obstacles)}; max penetration {c.max_penetration * 1e3:.2f} mm, "
                         f"max normal force {c.max_force:.3g} N")
        else:
            lines.append("  contacts: none")
        if self.status:
            lines.append("  controller status at the end: " + "; ".join(self.status))
        return "\n".join(lines)


def execute_plan(spec: ArmSpec, arm: PlanarArm, timed: TimedPath, obstacles, controller: str = "curvature-pi",
                 options: dict | None = None, settings: ExecutionSettings = ExecutionSettings(), *,
                 hardware: Hardware = Hardware(), seed=0, log: Path | None = None,
                 config: dict | None = None) -> ExecutionResult:
    """Run `timed` on the simulated `spec` among `obstacles` through the named controller.

    `arm` is the plan's arm (`PlanarArm.from_spec(spec)`): its tip at the plan's curvatures is
    the path the simulated tip is measured against. With `log`, the run is written there as MCAP
    (the model with its obstacles attached, the controller's /control/* channels).
    """
    if arm.n_segments != spec.n_segments:
        raise SpecError(f"{spec.name}: {spec.n_segments} segments, the plan's arm has {arm.n_segments}")
    mjspec = obstacles_mjspec(spec, obstacles, settings.wall)
    model = mjspec.compile()
    sim = ArmSim(spec, model)
    pose_at_rest(sim, timed.curvatures[0])
    name = label(controller, options or {})
    lead_in = settings.lead_in

    def reference(t):
        return timed.at(t - lead_in)  # held at the first shape before the plan starts

    follower = PlanFollower(make_controller(controller, spec, Goal(curvature=tuple(timed.at(0.0))),
                                            Setup(hardware, seed, dict(options or {}))),
                            reference, {"lead_in": lead_in, "settle": settings.settle,
                                        "plan_times": timed.times.tolist(),
                                        "plan_curvatures": timed.curvatures.tolist()})
    writer = recorder = None
    if log is not None:
        writer = LogWriter(log, spec=spec, mjcf=mjspec.to_xml(), command="plan", seed=seed, model=model,
                           config={**(config or {}), "controller": name, "execute": dataclasses.asdict(settings)})
        follower.controller.log = ControlLog(writer)
        recorder = Recorder(sim, writer, display_rate=settings.display_rate)
    obstacle_ids = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{OBSTACLE_PREFIX}{k}"): k
                    for k in range(len(as_obstacles(obstacles)))}
    dt = model.opt.timestep
    steps = int(round((lead_in + timed.duration + settings.settle) / dt))
    times, tips = np.empty(steps + 1), np.empty((steps + 1, 3))
    touched: set[int] = set()
    count = most = 0
    depth = force = 0.0
    first = None
    wrench = np.zeros(6)
    d = sim.data

    def take(j: int) -> None:
        nonlocal count, most, depth, force, first
        times[j] = sim.time
        tips[j] = sim.tip_pose()[0]  # brings positions and contacts up to this state
        n = d.ncon
        if n:
            count += 1
            most = max(most, n)
            first = sim.time if first is None else first
            depth = max(depth, float(-d.contact.dist[:n].min()))
            for i in range(n):
                mujoco.mj_contactForce(model, d, i, wrench)
                force = max(force, float(wrench[0]))
                touched.update(obstacle_ids.get(int(g), -1) for g in d.contact.geom[i])

    try:
        rollout(sim, follower, steps=steps, recorder=recorder, sample_at=range(steps + 1), on_sample=take)
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    times -= times[0]
    tip = world_to_arm(spec, tips)
    planned = arm.tip(reference(times))
    tracked = times >= lead_in - 0.5 * dt
    tracking = np.linalg.norm(np.c_[tip[:, 0] - planned[:, 0], tip[:, 1], tip[:, 2] - planned[:, 1]], axis=1)
    dense = arm.tip(timed.at(np.linspace(0.0, timed.duration, 2001)))
    path = _distance_to_polyline(tip, dense)
    touched.discard(-1)
    contacts = Contacts(count, most, max(depth, 0.0), force, first, tuple(sorted(touched)))
    controller_obj = follower.controller
    result = ExecutionResult(name, settings, times, tip, planned, tracked, tracking, path, contacts,
                             arm.tip(timed.curvatures[-1]), controller_obj.status, list(controller_obj.events),
                             None if writer is None else writer.path)
    if writer is not None:
        writer.close(summary={"deviation": result.to_json()["deviation"], "end_error": result.end_error,
                              "contacts": contacts.to_json(), "status": list(result.status)})
    return result


def _distance_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """(K,) distance from each point (x, y, z) to the polyline (M, 2) of (x, z) in the plane y = 0."""
    a, b = line[:-1], line[1:]
    ab = b - a
    length2 = np.maximum((ab**2).sum(1), 1e-30)
    xz = points[:, [0, 2]]
    out = np.empty(len(points))
    for k in range(0, len(points), 256):  # (chunk, M) at a time
        p = xz[k:k + 256, None, :]
        s = np.clip(((p - a) * ab).sum(-1) / length2, 0.0, 1.0)
        d2 = ((a + s[..., None] * ab - p) ** 2).sum(-1).min(1)
        out[k:k + 256] = np.sqrt(d2 + points[k:k + 256, 1] ** 2)
    return out
