"""How long one controller command takes on a 3-segment arm (issue 13: 1 ms or less).

    PYTHONPATH=$PWD python benchmarks/bench_control.py [--decisions 2000] [--repeats 5]

For every registered controller (quasistatic-load with a 6th-order polynomial load model, as
cheap as 001's curve fit) on 80-65-50 in water, a run of `decisions` decisions, each: the controller reads its
sensors (`observe`: a forward pass for this instant's positions, pressure noise, motion capture
where used) and computes its command (`act`: outer law, pressure loop, safety bounds); the
simulator steps between decisions (not timed). Printed per decision: observe + act, and act
alone, as the median of `repeats` runs with their range; beside them, in the same process,
mj_step of the same arm (the peer every decision sits beside) and the default noiseless
`Observation.of(sim)`. Then what a new goal costs: set_goal + the next command, for a
curvature goal (P_qs per segment, the load model) and for a tip goal (inverse kinematics).
CPU time of this process (time.process_time), so other load on a shared machine counts less.

    PYTHONPATH=$PWD python benchmarks/bench_control.py --valves

measures instead what the on-off valves hold: the quasistatic controller on one 80 mm segment in
water, with the pump margin of the defaults and with the pump at full speed (a margin of the
rating), the actual pressure's range and largest step over the last 4 s of a 6 s run.

    PYTHONPATH=$PWD python benchmarks/bench_control.py --models runs/load

adds issue 12's learned load models from that folder (mjsoft.experiments.learned: network, curve
fit, surface fit, each as quasistatic-load with the ground-truth load state), and times one call
of the 80 mm network for one curvature (what a new goal asks of it, once per segment).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import mujoco
import numpy as np

from mjsoft.control import Goal, LoadCalibration
from mjsoft.control.registry import LOAD_MODELS, Setup, make_controller, register_load_model
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import Observation
from mjsoft.spec.reference import load_arm

TARGET_MS = 1.0
ARM = "80-65-50"


class CurveFitLoad:
    """A load model as cheap as a curve fit (001's individual curve fit: a 6th-order polynomial of
    kappa): fitted to the P_qs of the segment with 30 % stiffer actuators (the tests' closed form)."""

    def __init__(self, seg):
        import dataclasses

        act = dataclasses.replace(seg.actuator, passive_stiffness=seg.actuator.passive_stiffness * 1.3)
        model = QuasistaticModel.from_segment(dataclasses.replace(seg, actuator=act))
        kappa = np.linspace(0.0, model.max_curvature, 200)
        self.coefficients = np.polyfit(kappa, model.p_qs(kappa), 6)

    def pressure(self, load_state, kappa):
        return np.polyval(self.coefficients, kappa)


def configurations(models: str | None = None):
    learned = []
    if models is not None:
        import mjsoft.experiments.learned  # noqa: F401 - registers the learned load models

        learned = [("quasistatic-load", {"model": kind, "model.dir": models, "model.calibration": "truth"})
                   for kind in ("network", "curve-fit", "surface-fit")]
    if "curve-fit-bench" not in LOAD_MODELS:
        register_load_model("curve-fit-bench", "benchmark: a polynomial of a stiffer segment's P_qs",
                            lambda spec, options: ([CurveFitLoad(s) for s in spec.segments[:2]] + [None],
                                                   lambda arm: LoadCalibration((1, 1, None), "benchmark")))
    return [("curvature-pi", {}), ("curvature-onoff", {}), ("quasistatic", {}), ("quasistatic", {"loop": "pi"}),
            ("quasistatic-load", {"model": "curve-fit-bench"})] + learned


def label_of(name, options):
    shown = {k: v for k, v in options.items() if k not in ("model.dir", "model.calibration")}
    return name + "".join(f":{k}={v}" for k, v in shown.items())


def network_call(models: str, repeats: int) -> float:
    """CPU time of one call of the 80 mm network for one curvature (median of `repeats` x 1000 calls)."""
    from mjsoft.experiments.learned import load_models

    model = next(m for m in load_models(models, "network") if abs(m.width - 0.08) < 1e-6)
    kappa, state = np.array([1.0]), model.load_states[0]
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(1000):
            model.pressure(state, kappa)
        times.append((time.process_time() - t0) / 1000)
    return statistics.median(times)


def per_decision(spec, name, options, decisions, goal):
    sim = ArmSim(spec)
    controller = make_controller(name, spec, goal, Setup(options=options, seed=1))
    controller.reset(sim)
    both = alone = 0.0
    clock = time.process_time
    for _ in range(decisions):
        t0 = clock()
        obs = controller.observe(sim)
        t1 = clock()
        u = controller.act(sim.time, obs)
        t2 = clock()
        both += t2 - t0
        alone += t2 - t1
        sim.set_pressures(u)
        sim.step()
    return both / decisions, alone / decisions


def peers(spec, decisions):
    sim = ArmSim(spec)
    clock = time.process_time
    t0 = clock()
    for _ in range(decisions):
        mujoco.mj_step(sim.model, sim.data)
    step = (clock() - t0) / decisions
    t0 = clock()
    for _ in range(decisions):
        sim.step()
        Observation.of(sim)
    observation = (clock() - t0) / decisions - step
    return step, observation


def new_goal(spec, name, options, goal, repeats):
    sim = ArmSim(spec)
    controller = make_controller(name, spec, None, Setup(options=options, seed=1))
    controller.reset(sim)
    obs = controller.observe(sim)
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        controller.set_goal(goal)
        controller.act(sim.time, obs)
        times.append(time.process_time() - t0)
    return statistics.median(times)


def valve_ripple() -> None:
    from mjsoft.control import Hardware, Quasistatic
    from mjsoft.sim.rollout import rollout
    from mjsoft.spec.arm import MediumSpec
    from mjsoft.spec.units import PSI

    spec = load_arm("80").replace(medium=MediumSpec.named("water"))
    dt = spec.simulation.timestep
    print("on-off valves, quasistatic on one 80 mm segment in water: actual pressure over the last 4 s of 6 s")
    for margin in (Hardware().supply_margin, spec.segments[0].actuator.pressure_rating):
        for kappa in (0.5, 1.5, 2.5):
            controller = Quasistatic(spec, Goal(curvature=(kappa,)), hardware=Hardware(supply_margin=margin), seed=3)
            sim, p = ArmSim(spec), []
            rollout(sim, controller, 6.0, sample_at=range(int(round(2.0 / dt)), int(round(6.0 / dt)) + 1),
                    on_sample=lambda j: p.append(sim.pressures()[0]))
            p = np.array(p)
            target = float(controller.quasistatic_pressure(np.array([kappa]))[0])
            print(f"  pump margin {margin / PSI:4.1f} psi, kappa {kappa} 1/m: target {target:7.0f} Pa, actual "
                  f"{p.min():7.0f} .. {p.max():7.0f} Pa (range {p.max() - p.min():5.0f}), largest step "
                  f"{np.abs(np.diff(p)).max():5.0f} Pa, curvature {sim.curvatures()[0]:.3f} 1/m")


def fmt(values):
    ms = [v * 1e3 for v in values]
    return f"{statistics.median(ms):7.3f} ms ({min(ms):.3f}-{max(ms):.3f})"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--decisions", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--valves", action="store_true", help="the on-off valves' pressure ripple instead")
    parser.add_argument("--models", metavar="DIR", help="also the learned load models of this folder")
    args = parser.parse_args(argv)
    if args.valves:
        valve_ripple()
        return 0
    spec = load_arm(ARM)
    goal = Goal(curvature=(1.0, 0.8, 0.5))
    print(f"{ARM} ({spec.medium.kind}, {spec.n_segments} segments, {spec.simulation.timestep * 1e3:g} ms step), "
          f"{args.decisions} decisions x {args.repeats} runs, CPU time per decision; target {TARGET_MS:g} ms")
    step, obs = zip(*(peers(spec, args.decisions) for _ in range(args.repeats)))
    print(f"  peers: mj_step {fmt(step)}, noiseless Observation.of(sim) {fmt(obs)}")
    worst = 0.0
    for name, options in configurations(args.models):
        runs = [per_decision(spec, name, options, args.decisions, goal) for _ in range(args.repeats)]
        both, alone = zip(*runs)
        worst = max(worst, statistics.median(both))
        label = label_of(name, options)
        print(f"  {label:<36s} observe+act {fmt(both)}   act {fmt(alone)}   "
              f"{statistics.median(both) / statistics.median(step):5.1f} x mj_step")
    print(f"slowest controller: {worst * 1e3:.3f} ms per command [target <= {TARGET_MS:g} ms]: "
          f"{'met' if worst <= TARGET_MS * 1e-3 else 'NOT met'}")
    print("a new goal (set_goal + the next command), median of", args.repeats)
    for name, options in configurations(args.models):
        label = label_of(name, options)
        curv = new_goal(spec, name, options, goal, args.repeats)
        tip = new_goal(spec, name, options, Goal(tip=(0.131, 0.0, 0.72)), args.repeats)
        print(f"  {label:<36s} curvature goal {curv * 1e3:7.3f} ms   tip goal (IK) {tip * 1e3:7.2f} ms")
    if args.models is not None:
        print(f"one call of the 80 mm network (one curvature): {network_call(args.models, args.repeats) * 1e3:.4f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
