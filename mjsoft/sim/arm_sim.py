"""The simulation core: one arm in its medium, commanded by pressure, read like the hardware.

    sim = ArmSim(load_spec("models/80-65-50.toml"))
    sim.set_pressure(segment=0, actuator=0, pressure=8 * PSI)
    sim.run(2.0)
    sim.curvatures(), sim.base_wrench(), sim.tip_pose()

Readings come from the compiled model the way the lab measures them: curvature and arc length
from fitted plate positions (motion capture), pressures from the actuator state, the base
wrench from the force holding the base to the mount (a 6-axis sensor).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from mjsoft.build.generator import arm_model
from mjsoft.build.names import BASE_BODY, TIP_SITE, actuator_name, pressure_tendon_name, site_name
from mjsoft.errors import MjsoftError
from mjsoft.sim.curvature import fibre_length
from mjsoft.sim.curvature import segment_shapes as fit_segment_shapes
from mjsoft.sim.wrench import InflationBuoyancy, Wrench, base_dofs, base_wrench, mount_generalized_force
from mjsoft.spec.arm import ArmSpec


class SimulationUnstable(MjsoftError, RuntimeError):
    """The state went non-finite or MuJoCo raised a warning that invalidates the data."""


class SettleTimeout(MjsoftError, RuntimeError):
    """The arm kept moving faster than the settle threshold for the whole allowed time."""


class PressureError(MjsoftError, ValueError):
    """A commanded pressure outside [0, rating] of its actuator; names the actuator and the rating."""


# Warnings after which the integration can no longer be trusted.
_FATAL_WARNINGS = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL,
                   mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADCTRL)


@dataclass(frozen=True)
class SegmentShapes:
    """Per segment: curvature (1/m; signed on planar segments), arc length (m), bending plane (rad)."""

    curvature: np.ndarray
    arc_length: np.ndarray
    bending_plane: np.ndarray


class ArmSim:
    """One arm, its MuJoCo model and data, and the readings a user of the hardware would take."""

    def __init__(self, spec: ArmSpec, model: mujoco.MjModel | None = None):
        self.spec = spec
        self.model = model if model is not None else arm_model(spec)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._actuators = [[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator_name(i, k))
                            for k in range(seg.n_actuators)] for i, seg in enumerate(spec.segments)]
        self._tendons = [[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, pressure_tendon_name(i, k))
                          for k in range(seg.n_actuators)] for i, seg in enumerate(spec.segments)]
        self._markers = [np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site_name(i, j))
                                   for j in range(seg.plates)]) for i, seg in enumerate(spec.segments)]
        self._tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, TIP_SITE)
        self._base_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, BASE_BODY)
        self._base_dofs = base_dofs(m, self._base_body)
        # The actuators' fixed tendons measure the change of length; readings give the length.
        self.rest_lengths = np.array([seg.length for seg in spec.segments for _ in range(seg.n_actuators)])
        self._mount = np.array(spec.base.position, dtype=float)
        self.marker_sites = np.concatenate(self._markers)  # every plate centre, segment by segment
        self.first_marker_sites = np.array([ids[0] for ids in self._markers])
        # Every actuator's routing sites, actuator by actuator, plate by plate (InflationBuoyancy).
        self.routing_sites = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site_name(i, j, k))
                                       for i, seg in enumerate(spec.segments) for k in range(seg.n_actuators)
                                       for j in range(seg.plates)])
        self.inflation = InflationBuoyancy.of(spec, m)
        self._fresh_time = None
        self.reset()

    # --- commands ---------------------------------------------------------------------------

    @property
    def n_actuators(self) -> int:
        return self.model.nu

    def actuator_index(self, segment: int, actuator: int) -> int:
        return self._actuators[segment][actuator]

    def reset(self, settle: bool = False) -> None:
        """Back to the straight reference pose at zero pressure and time zero.

        The straight pose is not the equilibrium under gravity and buoyancy; with `settle`, the
        arm is then held at zero pressure until it stops moving (the clock keeps running).
        """
        mujoco.mj_resetData(self.model, self.data)
        self.refresh(force=True)
        if settle:
            self.settle()

    def refresh(self, force: bool = False) -> None:
        """Bring positions, lengths and forces up to the current state; every reading calls it.

        mj_step integrates to the new state but leaves MuJoCo's derived quantities (site
        positions, tendon lengths, constraint forces) at the state before the step. mj_forward
        recomputes them and leaves the warm start alone, so reading never changes the
        trajectory. `force` after changing qpos or qvel by hand at the same time.
        """
        if force or self.data.time != self._fresh_time:
            mujoco.mj_forward(self.model, self.data)
            self._fresh_time = self.data.time

    def pressure_ratings(self) -> np.ndarray:
        """Pressure rating (Pa) of every actuator, model order: the top of its command range."""
        return np.array(self.model.actuator_ctrlrange[:, 1])

    def set_pressure(self, segment: int, actuator: int, pressure: float, clip: bool = False) -> None:
        """Command one actuator's gauge pressure (Pa).

        A pressure outside [0, rating] raises PressureError (MuJoCo would clamp it silently);
        with `clip=True` it is clamped to that range instead. NaN raises either way.
        """
        index = self._actuators[segment][actuator]
        rating = float(self.model.actuator_ctrlrange[index, 1])
        p = float(pressure)
        if not 0.0 <= p <= rating:
            if clip and p == p:
                p = min(max(p, 0.0), rating)
            else:
                raise PressureError(f"segment {segment} actuator {actuator}: pressure {p:g} Pa is outside "
                                    f"[0, {rating:g}] Pa, its rating (clip=True clamps it)")
        self.data.ctrl[index] = p

    def set_pressures(self, pressures, clip: bool = False) -> None:
        """Command every actuator at once, in model order (segment by segment); outside [0, rating]
        raises PressureError naming the first such actuator, or with `clip=True` is clamped."""
        p = np.asarray(pressures, dtype=float)
        top = self.model.actuator_ctrlrange[:, 1]
        if p.shape != top.shape:
            raise PressureError(f"pressures: {p.shape[0] if p.ndim == 1 else p.shape} values, the arm has "
                                f"{top.shape[0]} actuators")
        ok = (p >= 0.0) & (p <= top)
        if not ok.all():
            if clip and not np.isnan(p).any():
                p = np.clip(p, 0.0, top)
            else:
                i = int(np.flatnonzero(~ok)[0])
                segment, actuator = self.actuator_of(i)
                raise PressureError(f"pressures[{i}] (segment {segment} actuator {actuator}): {p[i]:g} Pa is "
                                    f"outside [0, {top[i]:g}] Pa, its rating (clip=True clamps it)")
        self.data.ctrl[:] = p

    def actuator_of(self, index: int) -> tuple[int, int]:
        """(segment, actuator) of a model actuator index."""
        for i, ids in enumerate(self._actuators):
            if index in ids:
                return i, ids.index(index)
        raise IndexError(f"actuator index {index}: the arm has {self.n_actuators} actuators")

    def step(self, n: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n)

    def settle(self, max_time: float = 30.0, speed: float = 1e-4, check_every: float = 0.25) -> float:
        """Hold the current commands until every plate moves slower than `speed` (m/s and rad/s).

        Returns the time it took; raises SettleTimeout if it has not settled by `max_time`.
        """
        start = self.time
        base = self._base_dofs.stop
        while self.time - start < max_time:
            self.run(check_every)
            if np.max(np.abs(self.data.qvel[base:]), initial=0.0) < speed:
                return self.time - start
        raise SettleTimeout(f"arm still moving faster than {speed:g} after {max_time:g} s of settling")

    def run(self, duration: float) -> None:
        """Advance by `duration` seconds, checking every quarter second that it is still physical."""
        dt = self.model.opt.timestep
        steps = max(1, int(round(duration / dt)))
        chunk = max(1, int(round(0.25 / dt)))
        while steps > 0:
            n = min(chunk, steps)
            start = self.time
            self.step(n)
            self.check_stable(since=start)
            steps -= n

    def check_stable(self, since: float | None = None) -> None:
        """Raise SimulationUnstable if the state is non-finite or MuJoCo warned of a bad state."""
        check_stable(self.data, since)

    # --- where the readings come from (read-only: for logs and tools that read mjData directly) ---

    @property
    def tendon_ids(self) -> np.ndarray:
        """Fixed-tendon id of every actuator, in model actuator order (its ten_length is the change
        from the rest length, rest_lengths)."""
        return np.array([t for seg in self._tendons for t in seg], dtype=np.intp)

    @property
    def tip_site(self) -> int:
        return self._tip

    @property
    def base_body(self) -> int:
        """The free base body the mount spring holds."""
        return self._base_body

    @property
    def base_dofs(self) -> slice:
        """The base body's six free-joint dofs (translation in world axes, rotation in its own)."""
        return self._base_dofs

    @property
    def mount(self) -> np.ndarray:
        """The mount point (m, world): where the base wrench is taken about."""
        return self._mount.copy()

    @property
    def fresh(self) -> bool:
        """True when MuJoCo's derived data (positions, lengths, forces) describe the current state:
        a reading would not call mj_forward first. Right after mj_step they describe the state
        the step started from."""
        return self.data.time == self._fresh_time

    # --- readings ---------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return float(self.data.time)

    def commanded_pressures(self) -> np.ndarray:
        return np.array(self.data.ctrl)

    def pressures(self) -> np.ndarray:
        """Actual actuator pressures (Pa): the lagged activation."""
        return np.array(self.data.act)

    def tendon_lengths(self) -> np.ndarray:
        """Length of every actuator (its rest length plus its fixed tendon's change), model actuator order."""
        self.refresh()
        return self.rest_lengths + self.data.ten_length[self.tendon_ids]

    def measured_lengths(self) -> np.ndarray:
        """Every actuator's length as measured on the plates, model order: its fibre of its
        segment's fitted arc (mjsoft.sim.curvature.fibre_length), where tendon_lengths is the
        model's own (its chain of plates on hinged half-links: longer by h theta^2 / 12 for an
        interval h bent by theta)."""
        self.refresh()
        routes, centres = self.data.site_xpos[self.routing_sites], self.data.site_xpos[self.marker_sites]
        out, k, c = [], 0, 0
        for seg, arc in zip(self.spec.segments, self.arc_lengths()):
            for _ in range(seg.n_actuators):
                out.append(fibre_length(routes[k:k + seg.plates], centres[c:c + seg.plates], arc))
                k += seg.plates
            c += seg.plates
        return np.array(out)

    def actuator_tendon(self, index: int) -> int:
        """MuJoCo tendon id of the pressure tendon that model actuator `index` drives."""
        segment, actuator = self.actuator_of(index)
        return self._tendons[segment][actuator]

    def tendon_rest_lengths(self) -> np.ndarray:
        """Length of every actuator in the straight reference pose (its segment's length), model order."""
        return self.rest_lengths.copy()

    def plate_positions(self, segment: int, frame: str = "world") -> np.ndarray:
        """(plates, 3) plate centres, in world or in the segment's first-plate frame."""
        self.refresh()
        ids = self._markers[segment]
        pts = np.array(self.data.site_xpos[ids])
        if frame == "world":
            return pts
        origin = self.data.site_xpos[ids[0]]
        rot = self.data.site_xmat[ids[0]].reshape(3, 3)
        return (pts - origin) @ rot

    def segment_shapes(self, arc_lengths: bool = True) -> SegmentShapes:
        """Curvature, arc length and bending plane of every segment, fitted once from plate positions
        (without `arc_lengths`, the arc lengths are None: shapes_from_sites)."""
        self.refresh()
        d = self.data
        return shapes_from_sites(self.spec, d.site_xpos[self.marker_sites], d.site_xmat[self.first_marker_sites],
                                 arc_lengths)

    def curvatures(self) -> np.ndarray:
        """Per-segment curvature (1/m) fitted from plate positions; signed for planar segments."""
        return self.segment_shapes().curvature

    def bending_planes(self) -> np.ndarray:
        """Per-segment bending-plane angle phi (rad, 0 for planar segments)."""
        return self.segment_shapes().bending_plane

    def arc_lengths(self) -> np.ndarray:
        """Per-segment arc length (m) along the fitted arc from first to last plate."""
        return self.segment_shapes().arc_length

    def tip_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Tip position (m, world) and orientation (3x3, arm tip frame in world)."""
        self.refresh()
        return np.array(self.data.site_xpos[self._tip]), np.array(self.data.site_xmat[self._tip]).reshape(3, 3)

    def base_wrench(self) -> Wrench:
        """Wrench the arm exerts on its mount: everything the mount holds, fluid and buoyancy
        included, the buoyancy of the actuators' inflation too (inflation_buoyancy)."""
        self.refresh()
        held = base_wrench(self.model, self.data, self._base_body, self._mount)
        lift = self.inflation_buoyancy()
        return Wrench(force=held.force + lift.force, torque=held.torque + lift.torque)

    def inflation_buoyancy(self) -> Wrench:
        """What the buoyancy of the actuators' inflation adds to the base wrench (InflationBuoyancy):
        rho g of the volume they gained from rest, upward on the mount. The arm's motion does not
        feel it (mjsoft.sim.wrench)."""
        self.refresh()
        ids = [t for seg in self._tendons for t in seg]
        force, torque = self.inflation.wrench(self.data.ten_length[ids], self.data.site_xpos[self.routing_sites],
                                              self._mount)
        return Wrench(force=force, torque=torque)

    def mount_generalized_force(self) -> np.ndarray:
        """What the mount passes on to the arm, on the base's six free-joint dofs (see mount_wrench)."""
        self.refresh()
        return mount_generalized_force(self.model, self.data, self._base_dofs)


def check_stable(d: mujoco.MjData, since: float | None = None) -> None:
    """Raise SimulationUnstable if the state of `d` is non-finite or MuJoCo warned of a bad state
    (since the data were made or reset); `since` names the start of the interval checked."""
    when = f"between t = {since:.3f} and {d.time:.3f} s" if since is not None else f"by t = {d.time:.3f} s"
    for w in _FATAL_WARNINGS:
        if d.warning[w].number > 0:
            raise SimulationUnstable(f"MuJoCo warning {w.name} {when} (at dof {d.warning[w].lastinfo})")
    if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
        raise SimulationUnstable(f"state went non-finite {when}")


def shapes_from_sites(spec: ArmSpec, marker_xpos: np.ndarray, first_xmat: np.ndarray,
                      arc_lengths: bool = True) -> SegmentShapes:
    """Segment shapes from plate-centre sites, at one instant or many (leading dimensions).

    marker_xpos (..., plates in all, 3): world positions of every plate centre, segment by
    segment; first_xmat (..., segments, 9): world orientation of each segment's first plate.
    Without `arc_lengths` the arc lengths are not fitted (None): a third of the cost saved where
    only the curvature is read (a controller's motion capture).
    """
    points, start = [], 0
    for i, seg in enumerate(spec.segments):
        pts = marker_xpos[..., start:start + seg.plates, :]
        rot = first_xmat[..., i, :].reshape(first_xmat.shape[:-2] + (3, 3))
        points.append((pts - pts[..., :1, :]) @ rot)
        start += seg.plates
    return SegmentShapes(*fit_segment_shapes(points, [seg.layout for seg in spec.segments], arc_lengths))
