"""The water of issue 16 against slender-body references, and the speed of the step.

    python benchmarks/bench_water.py             # every check, about 2 min on one core
    python benchmarks/bench_water.py --rounds 15 # more paired rounds for the speed

Each figure is printed next to the issue's target. "before" is the model of the committed MJCF on
main before issue 16 was merged (`git show BEFORE:models/NAME.xml`), run side by side where a
before/after helps:
MuJoCo's ellipsoid model on every geom, spring tendons, a weld at the mount.

Targets (issue 16):
- the straight held arm in a current at 0.1, 0.2, 0.3 m/s, two arms, within 20 % of the
  documented finite-cylinder reference (docs/hydrodynamics.md, "The water");
- the trailing arm's normal force: the right sign (up), within 30 % of the cross-flow principle;
- an inclined rigid cylinder at 30 and 60 degrees: normal force as sin^2;
- the axial added mass at most a fifth of the normal;
- a free decay in still water against a Morison estimate;
- net buoyancy of a pressurized arm against the volume from the geometry (no tolerance given: 10 %);
- real-time factor on 80-65-50 under water >= 250 on one core (stretch 350), tip error against
  dt/10 under 2 %.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mjsoft.build.fluid import (  # noqa: E402
    ROUND_HULL_FACTOR,
    bar_areas,
    cross_flow_force,
    cylinder_normal_drag,
    morison_pendulum,
    rotating_cylinder_drag,
    skin_friction,
    sphere_drag,
    swing_peaks,
)
from mjsoft.build.generator import arm_model  # noqa: E402
from mjsoft.build.layout import arm_layout  # noqa: E402
from mjsoft.build.names import BASE_JOINT  # noqa: E402
from mjsoft.experiments.hydro import RIGID_HINGE, RIGID_LINK, RigidArmSim, RigidArmSpec, StrokeTask  # noqa: E402
from mjsoft.sim.arm_sim import ArmSim  # noqa: E402
from mjsoft.sim.schedules import Ramp  # noqa: E402
from mjsoft.spec.reference import load_arm  # noqa: E402
from mjsoft.spec.units import GRAVITY, PSI  # noqa: E402

SPEEDS = (0.1, 0.2, 0.3)


def verdict(ok: bool) -> str:
    return "met" if ok else "NOT MET"


# main just before issue 16 came in: the first parent of its merge commit.
BEFORE = "a4a3889^1"


def model_before(name: str) -> mujoco.MjModel | None:
    """The committed model of `name` on main before issue 16, or None outside a git checkout."""
    try:
        xml = subprocess.run(["git", "-C", str(ROOT), "show", f"{BEFORE}:models/{name}.xml"], capture_output=True,
                             text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return mujoco.MjModel.from_xml_string(xml)


def with_current(spec, current):
    return spec.replace(medium=dataclasses.replace(spec.medium, current=tuple(current)))


def re(medium, speed, size):
    return medium.density * speed * size / medium.viscosity


def base_dofs(model):
    adr = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, BASE_JOINT)]
    return slice(adr, adr + 6)


def fluid_force(model, data) -> np.ndarray:
    return np.array(data.qfrc_fluid[base_dofs(model)][:3])


def held_drag(model, current) -> np.ndarray:
    """Fluid force on the arm held straight at rest in a uniform current."""
    model.opt.wind[:] = current
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return fluid_force(model, data)


# --- references -------------------------------------------------------------------------------


def spatial_reference(spec, speed) -> float:
    """Finite cylinder (the hull, L/D 7.4, both ends free) and sphere (the gripper) across the
    flow, with the coefficients at this speed's Reynolds numbers."""
    d, length = spec.segments[0].body.diameter, spec.rest_length
    radius = (3 * spec.tip.volume / (4 * math.pi)) ** (1 / 3)
    q = 0.5 * spec.medium.density * speed**2
    return q * (cylinder_normal_drag(re(spec.medium, speed, d), length / d) * d * length
                + sphere_drag(re(spec.medium, speed, 2 * radius)) * math.pi * radius**2)


def planar_reference(spec, speed) -> float:
    """Across the bending plane: each actuator tube a finite cylinder (its segment's length), each
    plate and spacer a bar (White's flat plate normal to the flow, or end-on), at this speed."""
    q = 0.5 * spec.medium.density * speed**2
    area = 0.0
    for seg in spec.segments:
        d = seg.actuator.outer_diameter
        area += seg.n_actuators * cylinder_normal_drag(re(spec.medium, speed, d), seg.length / d) * d * seg.length
    for lay in arm_layout(spec):
        for comp in lay.components:
            if comp.shape == "box":
                area += bar_areas(*comp.size, comp.com).normal_y
    return q * area


# --- checks -----------------------------------------------------------------------------------


def held_arms() -> None:
    print("1. straight arm held in a current (steady fluid force along the current, N):")
    for name, direction, reference in (("spatial-2seg", (1.0, 0.0, 0.0), spatial_reference),
                                       ("80-65-50", (0.0, 1.0, 0.0), planar_reference)):
        spec = load_arm(name)
        old = model_before(name)
        ok = True
        for u in SPEEDS:
            current = np.array(direction) * u
            new = held_drag(arm_model(spec), current) @ direction
            ref = reference(spec, u)
            before = held_drag(old, current) @ direction if old is not None else math.nan
            ok &= abs(new / ref - 1) <= 0.2
            print(f"   {name:12s} {u:.1f} m/s: sim {new:.4f} (before {before:.4f}), reference {ref:.4f} -> "
                  f"sim/ref {new / ref:.3f} (before {before / ref:.2f})")
        print(f"   target within 20 %: {verdict(ok)}")


def trailing_arm() -> None:
    print("2. the spatial arm trailing in a current (steady, settled; vertical fluid force, N, + is up):")
    spec0 = load_arm("spatial-2seg")
    seg = spec0.segments[0]
    dia, hull = seg.body.diameter, spec0.rest_length
    ok = True
    for u in (0.2, 0.3):
        spec = with_current(spec0, (u, 0.0, 0.0))
        sim = ArmSim(spec)
        sim.run(6.0)
        sim.settle(speed=1e-5, max_time=30)
        m, d = sim.model, sim.data
        force = fluid_force(m, d)
        flow = np.array([u, 0.0, 0.0])
        c_n = cylinder_normal_drag(re(spec.medium, u, dia), hull / dia)
        c_f = skin_friction(re(spec.medium, u, hull))
        layout = arm_layout(spec)
        axes = [d.xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, lay.name)].reshape(3, 3)[:, 2]
                for lay in layout]
        pieces = [sum(c.size[1] for c in lay.components if c.kind in ("body", "dead")) for lay in layout]
        cross = cross_flow_force(axes, pieces, flow, dia, c_n, c_f, spec.medium.density)
        radius = (3 * spec.tip.volume / (4 * math.pi)) ** (1 / 3)
        cross += 0.5 * spec.medium.density * sphere_drag(re(spec.medium, u, 2 * radius)) * math.pi * radius**2 * u * flow
        tip = sim.tip_pose()[0] - np.array(spec.base.position)
        lean = math.degrees(math.atan2(tip[0], -tip[2]))
        old = model_before("spatial-2seg")
        before = math.nan
        if old is not None:
            old.opt.wind[:] = flow
            od = mujoco.MjData(old)
            for _ in range(int(round(10.0 / old.opt.timestep))):
                mujoco.mj_step(old, od)
            mujoco.mj_forward(old, od)
            before = fluid_force(old, od)[2]
        ok &= force[2] > 0 and abs(force[2] / cross[2] - 1) <= 0.3
        print(f"   {u:.1f} m/s: tip {lean:.1f} deg downstream; sim Fz {force[2]:+.4f} (before {before:+.4f}), cross-flow "
              f"on the simulated shape {cross[2]:+.4f} -> {force[2] / cross[2]:.3f}; drag {force[0]:.4f} (cross-flow "
              f"{cross[0]:.4f})")
    print(f"   target (up, within 30 % of the cross-flow principle): {verdict(ok)}")


def ellipsoid_cylinder(angle: float, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """For contrast: one 34 x 250 mm cylinder geom with MuJoCo's ellipsoid model (default
    coefficients) at `angle` from the flow: its fluid force and axis."""
    xml = f"""<mujoco><option density="1000" viscosity="0" gravity="0 0 0" wind="{speed} 0 0"/><worldbody>
    <body euler="0 {math.pi / 2 - angle} 0"><freejoint/><geom type="cylinder" size="0.017 0.125" mass="1"
    fluidshape="ellipsoid"/></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return np.array(d.qfrc_fluid[:3]), d.xmat[1].reshape(3, 3)[:, 2]


def inclined_cylinder() -> None:
    print("3. rigid 34 x 250 mm cylinder held at an angle to a 0.2 m/s current:")
    rigid, speed = RigidArmSpec(), 0.2
    spec = with_current(load_arm("spatial-2seg"), (speed, 0.0, 0.0))
    normal, old_normal = {}, {}
    for flow_angle in (30.0, 60.0, 90.0):
        sim = RigidArmSim(rigid, spec, StrokeTask())
        m, d = sim.model, sim.data
        d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, RIGID_HINGE)]] = math.radians(90 - flow_angle)
        mujoco.mj_forward(m, d)
        axis = d.xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, RIGID_LINK)].reshape(3, 3)[:, 2]
        force = fluid_force(m, d)
        along = force @ axis
        normal[flow_angle] = np.linalg.norm(force - along * axis)
        ef, eaxis = ellipsoid_cylinder(math.radians(flow_angle), speed)
        old_normal[flow_angle] = np.linalg.norm(ef - (ef @ eaxis) * eaxis)
        print(f"   {flow_angle:4.0f} deg: normal {normal[flow_angle]:.5f} N, along the axis {along:+.5f} N "
              f"(ellipsoid model: normal {old_normal[flow_angle]:.5f}, along {ef @ eaxis:+.5f})")
    ratio, old_ratio = normal[30.0] / normal[60.0], old_normal[30.0] / old_normal[60.0]
    print(f"   normal force 30/60 deg: {ratio:.4f} (sin^2 ratio 0.3333; MuJoCo's ellipsoid model {old_ratio:.3f}); "
          f"target sin^2 scaling: {verdict(abs(ratio * 3 - 1) < 0.01)}")


def added_mass() -> None:
    print("4. added mass along and across the spatial arm (free, weightless, still water, from rest):")
    spec = load_arm("spatial-2seg").replace(gravity=False)
    physical = sum(lay.mass for lay in arm_layout(spec))
    carried = {}
    for label, axis in (("across", 0), ("along", 2)):
        sim = ArmSim(spec)
        m = sim.model
        joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, BASE_JOINT)
        m.jnt_stiffness[joint] = 0.0
        m.dof_damping[base_dofs(m)] = 0.0
        m.dof_armature[base_dofs(m)] = 0.0
        m.opt.density = 0.0  # no drag: the inertia alone
        sim.reset()
        for lay in arm_layout(spec):
            sim.data.xfrc_applied[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, lay.name), axis] = lay.mass
        sim.step(10)
        mujoco.mj_forward(m, sim.data)
        mujoco.mj_subtreeVel(m, sim.data)
        acc = sim.data.subtree_linvel[1, axis] / sim.time
        carried[label] = physical / abs(acc) - physical
    ratio = carried["along"] / carried["across"]
    print(f"   added mass carried: across {carried['across'] * 1e3:.1f} g, along {carried['along'] * 1e3:.1f} g -> "
          f"along/across {ratio:.2f} (slender body: about 0.04; target <= 0.2: {verdict(ratio <= 0.2)})")
    print("   MuJoCo's body mass is one scalar: the strip-theory added mass sits in it, the same along the arm "
          "as across; an axial share of zero needs a dof of its own per body (docs/hydrodynamics.md)")


def free_decay() -> None:
    print("5. the rigid link swinging freely on its hinge in still water from 25 deg, against Morison:")
    rigid, spec = RigidArmSpec(), load_arm("spatial-2seg")
    sim = RigidArmSim(rigid, spec, StrokeTask())
    start = math.radians(25)
    angles = sim.free_swing(start, 8.0)
    r, length, mass, rho = rigid.diameter / 2, rigid.length, rigid.mass, spec.medium.density
    volume = math.pi * r**2 * length
    c_n = cylinder_normal_drag(re(spec.medium, spec.medium.reference_speed, 2 * r), length / (2 * r))
    drag = rotating_cylinder_drag(rho, c_n, 2 * r, length)
    times = sim.model.opt.timestep * np.arange(1, len(angles) + 1)
    peaks = {}
    for label, added_inertia in (("strip theory, I_A = m_A L^2 / 3", rho * volume * length**2 / 3),
                                 ("the model's inertia, m_A at the COM", rho * volume * length**2 / 4)):
        inertia = mass * (3 * r**2 + length**2) / 12 + mass * length**2 / 4 + added_inertia
        peaks[label] = swing_peaks(morison_pendulum(times, start, inertia,
                                                    (mass - rho * volume) * GRAVITY * length / 2, drag))
    sim_peaks = swing_peaks(angles)
    print("   amplitude (deg) after 1..4 swings: sim " + " ".join(f"{math.degrees(p):.2f}" for p in sim_peaks[:4]))
    for label, p in peaks.items():
        print(f"   Morison, {label}: " + " ".join(f"{math.degrees(v):.2f}" for v in p[:4]) +
              f" -> sim/Morison after 3: {sim_peaks[2] / p[2]:.3f}")
    print(f"   target (a free decay against a Morison estimate; 5 %): "
          f"{verdict(abs(sim_peaks[2] / peaks['the model' + chr(39) + 's inertia, m_A at the COM'][2] - 1) < 0.05)}")


def pressurized(spec, pressure: float, inflation_in_dynamics: bool = False) -> tuple[float, float, np.ndarray, np.ndarray]:
    """One actuator of each segment at `pressure`, settled: (change of the mount's vertical force,
    rho g of the volume gained by the actuators measured on the plates, rest tip, tip). With
    `inflation_in_dynamics`, the arm also feels that buoyancy (applied at every routing site,
    refreshed twice from the settled shape), and the reading leaves out the term that would
    count it twice."""
    sim = ArmSim(spec)
    sim.settle(speed=1e-5, max_time=30)
    rest, rest_tip = sim.base_wrench().force[2], sim.tip_pose()[0]
    for i in range(spec.n_segments):
        sim.set_pressure(i, 0, pressure)
    sim.run(30.0)
    sim.settle(speed=1e-5, max_time=60)
    m, d = sim.model, sim.data
    for _ in range(2 if inflation_in_dynamics else 0):
        lifts = sim.inflation.volumes(sim.tendon_lengths() - sim.rest_lengths) * spec.medium.density * GRAVITY
        d.qfrc_applied[:] = 0.0
        sites = iter(sim.routing_sites)
        actuators = [seg for seg in spec.segments for _ in range(seg.n_actuators)]  # model order
        for lift, seg in zip(lifts, actuators):
            for _ in range(seg.plates):
                site = next(sites)
                mujoco.mj_applyFT(m, d, np.array([0.0, 0.0, lift / seg.plates]), np.zeros(3),
                                  np.array(d.site_xpos[site]), int(m.site_bodyid[site]), d.qfrc_applied)
        sim.run(30.0)
        sim.settle(speed=1e-5, max_time=60)
    change = sim.base_wrench().force[2] - rest
    if inflation_in_dynamics:
        change -= sim.inflation_buoyancy().force[2]
    volume = sim.inflation.volumes(sim.measured_lengths() - sim.rest_lengths).sum()
    return change, spec.medium.density * GRAVITY * volume, rest_tip, sim.tip_pose()[0]


def pressurized_buoyancy() -> None:
    print("6. net buoyancy of a pressurized arm (one actuator of each segment, settled) against rho g of the volume "
          "its actuators gained, their lengths measured on the plates (mjsoft.spec.actuator.volume_change):")
    for name, pressures in (("spatial-2seg", (45e3, 90e3)), ("80-65-50", (6 * PSI, 12 * PSI))):
        spec = load_arm(name)
        for pressure in pressures:
            change, expected, _, _ = pressurized(spec, pressure)
            print(f"   {name} at {pressure / 1e3:.1f} kPa: volume {expected / (spec.medium.density * GRAVITY) * 1e6:+.2f} "
                  f"cm^3 -> buoyancy {expected:+.4f} N; the mount's vertical force changes by {change:+.4f} N "
                  f"(ratio {change / expected:.3f}): within 10 %: {verdict(abs(change / expected - 1) < 0.1)}")
    print("   the arm's motion does not feel it (the reading adds it, mjsoft.sim.wrench.InflationBuoyancy); applied to "
          "the arm as well, at the rating:")
    for name in ("spatial-2seg", "80-65-50"):
        spec = load_arm(name)
        rating = spec.segments[0].actuator.pressure_rating
        _, _, rest_tip, tip = pressurized(spec, rating)
        _, _, _, tip_felt = pressurized(spec, rating, inflation_in_dynamics=True)
        print(f"   {name}: the tip moves {np.linalg.norm(tip_felt - tip) * 1e3:.2f} mm of its "
              f"{np.linalg.norm(tip - rest_tip) * 1e3:.0f} mm travel")


def sweep_controls(model, timestep):
    ramp = Ramp(peak=12 * PSI, ramp_time=8.0, hold_time=4.0, down=False)
    n = int(round(ramp.duration / timestep))
    ctrl = np.zeros((n, model.nu))
    ctrl[:, 0] = ramp.commands((np.arange(n) + 1) * timestep)
    return ctrl


def speed(rounds: int) -> None:
    print("7. 80-65-50 under water, Euler at 8 ms, one core (CPU time per mj_step, paired interleaved rounds of "
          "2,000 steps of the base-segment sweep):")
    spec = load_arm("80-65-50")
    models = {"new": arm_model(spec)}
    old = model_before("80-65-50")
    if old is not None:
        models["before"] = old
    datas = {k: mujoco.MjData(m) for k, m in models.items()}
    ctrl = sweep_controls(models["new"], 0.008)
    per_step = {k: [] for k in models}
    for _ in range(rounds):
        for k, m in models.items():
            d = datas[k]
            mujoco.mj_resetData(m, d)
            start = time.process_time()
            for u in ctrl[:2000]:
                d.ctrl[:] = u
                mujoco.mj_step(m, d)
            per_step[k].append((time.process_time() - start) / 2000)
    for k, v in per_step.items():
        v = np.array(v)
        print(f"   {k:5s}: {np.median(v) * 1e6:.1f} us/step (quartiles {np.percentile(v, 25) * 1e6:.1f}-"
              f"{np.percentile(v, 75) * 1e6:.1f}, best {v.min() * 1e6:.1f}) -> real-time factor "
              f"{0.008 / np.median(v):.0f} (best {0.008 / v.min():.0f})")
    if "before" in per_step:
        print(f"   new/before, median of the paired ratios: {np.median(np.array(per_step['new']) / per_step['before']):.3f}")
    rtf = 0.008 / np.median(per_step["new"])
    print(f"   target RTF >= 250 (stretch 350): {verdict(rtf >= 250)}{' (stretch met)' if rtf >= 350 else ''}")
    # Accuracy: the whole sweep against a tenth of the step, the tip compared at every 8 ms instant.
    tips, ends = {}, {}
    for dt in (0.008, 0.0008):
        s = spec.replace(simulation=dataclasses.replace(spec.simulation, timestep=dt))
        sim = ArmSim(s)
        every = int(round(0.008 / dt))
        path = []
        for k, u in enumerate(sweep_controls(sim.model, dt), start=1):
            sim.data.ctrl[:] = u
            mujoco.mj_step(sim.model, sim.data)
            if k % every == 0:
                path.append(sim.tip_pose()[0])
        sim.check_stable()
        tips[dt], ends[dt] = np.array(path), sim.curvatures()
    n = min(len(tips[0.008]), len(tips[0.0008]))
    errors = np.linalg.norm(tips[0.008][:n] - tips[0.0008][:n], axis=1)
    travel = np.linalg.norm(tips[0.0008][-1] - (np.array(spec.base.position) - [0, 0, spec.rest_length]))
    kappa_err = np.max(np.abs(ends[0.008] - ends[0.0008])) / np.max(np.abs(ends[0.0008]))
    print(f"   the sweep at 8 ms against 0.8 ms: tip error largest {errors.max() * 1e3:.3f} mm "
          f"({errors.max() / travel * 100:.3f} % of its {travel * 1e3:.0f} mm travel), at the end {errors[-1] * 1e3:.3f} mm; "
          f"curvature at the end {kappa_err * 100:.4f} %: target < 2 %: {verdict(errors.max() / travel < 0.02)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=9, help="paired rounds of the speed measurement")
    parser.add_argument("--only", type=int, nargs="*", help="run only these checks (1-7)")
    args = parser.parse_args()
    try:
        load = " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        load = "?"
    print(f"MuJoCo {mujoco.__version__}; load average {load}; round hull factor {ROUND_HULL_FACTOR:.4f}\n")
    checks = (held_arms, trailing_arm, inclined_cylinder, added_mass, free_decay, pressurized_buoyancy,
              lambda: speed(args.rounds))
    for number, check in enumerate(checks, start=1):
        if not args.only or number in args.only:
            check()
            print()


if __name__ == "__main__":
    main()
