"""Two MuJoCo installs side by side: is one slower on bench_sim's sweep, and where?

Issue 11: bench_sim measured 19,500-20,300 steps/s (80-65-50 in water, Euler 8 ms) under MuJoCo
4.0.1 and 12,789 steps/s under 4.1.0 on a machine that may have been slower. This script runs the
same sweep under two interpreters (two virtual environments, one MuJoCo each) in one go,
alternating which goes first round by round, so that both see the same machine and load:

    python benchmarks/bench_mujoco_versions.py --python VENV_A/bin/python --python VENV_B/bin/python [--rounds 6]
    ... --instructions [--steps 200]     # also count instructions inside mj_step (valgrind)

Each round starts one child per interpreter (this file with --child, mjsoft from this checkout
on PYTHONPATH). A child times the Python step loop that bench_sim times (wall and CPU time,
best of --repeat), mujoco.rollout's C loop, the same with the fluid model off, and MuJoCo's own
stage timers (us per step), and checks that both builds compiled the same model. Printed: the
range of each figure over the rounds, and the per-round ratio B/A of CPU times (the figure that
depends least on what else the machine runs). With --instructions, each interpreter also runs
the sweep's first --steps steps under valgrind's callgrind, counting only inside mj_step: the
instructions per step, which no load on the machine changes, and the functions that take them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TIMERS = ("POSITION", "POS_KINEMATICS", "POS_INERTIA", "POS_COLLISION", "POS_MAKE", "POS_PROJECT", "VELOCITY",
          "ACTUATION", "CONSTRAINT", "ADVANCE", "STEP")


def child(repeat: int) -> dict:
    import mujoco
    import numpy as np
    from mujoco import rollout

    from mjsoft.build.generator import arm_model
    from mjsoft.sim.schedules import Ramp
    from mjsoft.spec.reference import load_arm

    sweep = Ramp(peak=82737.0875, ramp_time=8.0, hold_time=4.0, down=False)  # bench_sim's
    spec = load_arm("80-65-50")
    out = {"mujoco": mujoco.__version__}
    for label, medium in (("water", spec.medium),
                          ("no fluid", dataclasses.replace(spec.medium, density=0.0, viscosity=0.0))):
        model = arm_model(spec.replace(medium=medium))
        dt = model.opt.timestep
        n = int(round(sweep.duration / dt))
        ctrl = np.zeros((n, model.nu))
        ctrl[:, 0] = [sweep.command((k + 1) * dt) for k in range(n)]
        best_wall = best_cpu = np.inf
        for _ in range(repeat):
            data = mujoco.MjData(model)
            mujoco.mj_forward(model, data)
            wall, cpu = time.perf_counter(), time.process_time()
            for u in ctrl:  # the Python loop a user writes, as bench_sim times it
                data.ctrl[:] = u
                mujoco.mj_step(model, data)
            best_wall = min(best_wall, time.perf_counter() - wall)
            best_cpu = min(best_cpu, time.process_time() - cpu)
        timers = {name.lower(): data.timer[getattr(mujoco.mjtTimer, f"mjTIMER_{name}")] for name in TIMERS}
        row = {"steps_per_s": n / best_wall, "cpu_us_per_step": best_cpu / n * 1e6,
               "stages_us": {k: t.duration / max(t.number, 1) * 1e6 for k, t in timers.items()},
               "model": [model.nq, model.nv, model.nbody, model.ntendon, model.nu, int(data.nefc)],
               "final_qpos": data.qpos.tolist()}
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        state0 = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        mujoco.mj_getState(model, data, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        best = np.inf
        for _ in range(repeat):
            cpu = time.process_time()
            rollout.rollout(model, data, state0, ctrl[None])
            best = min(best, time.process_time() - cpu)
        row["rollout_cpu_us_per_step"] = best / n * 1e6
        out[label] = row
    return out


def ir_child(xml: str, steps: int, fluid: bool) -> None:
    """The sweep's first `steps` steps from the model's MJCF, importing nothing but MuJoCo (valgrind is slow)."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(xml)
    if not fluid:
        model.opt.density = model.opt.viscosity = 0.0
    data = mujoco.MjData(model)
    for k in range(steps):
        data.ctrl[0] = 82737.0875 * min(1.0, (k + 1) * model.opt.timestep / 8.0)
        mujoco.mj_step(model, data)


def count_instructions(python: str, xml: str, steps: int, fluid: bool) -> tuple[float, list[tuple[int, str]]]:
    """Instructions per mj_step, and the five functions that execute the most of them."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=mj_step", f"--callgrind-out-file={out}",
                        python, __file__, "--ir-child", xml, str(steps), "1" if fluid else "0"],
                       capture_output=True, text=True, check=True)
        text = subprocess.run(["callgrind_annotate", str(out)], capture_output=True, text=True, check=True).stdout
    total = int(re.search(r"([\d,]+) \(100.0%\)\s+PROGRAM TOTALS", text).group(1).replace(",", ""))
    top = [(int(m.group(1).replace(",", "")), m.group(2))
           for m in re.finditer(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+\S*?:(\S+)", text, re.M)][:5]
    return total / steps, top


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--python", action="append", metavar="EXE", help="an interpreter (give two)")
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--repeat", type=int, default=5, help="runs of the sweep per child (best taken)")
    parser.add_argument("--instructions", action="store_true",
                        help="also count the instructions per mj_step under valgrind (load-independent)")
    parser.add_argument("--steps", type=int, default=200, help="steps counted with --instructions")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--ir-child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.repeat)))
        return
    if args.ir_child:
        ir_child(args.ir_child[0], int(args.ir_child[1]), args.ir_child[2] == "1")
        return
    if not args.python or len(args.python) != 2:
        parser.error("give --python twice: the two interpreters to compare")
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1")
    runs: list[list[dict]] = [[], []]
    for r in range(args.rounds):
        order = (0, 1) if r % 2 == 0 else (1, 0)
        for i in order:
            proc = subprocess.run([args.python[i], __file__, "--child", "--repeat", str(args.repeat)], env=env,
                                  capture_output=True, text=True, check=True)
            runs[i].append(json.loads(proc.stdout.strip().splitlines()[-1]))
    names = [f"MuJoCo {runs[i][0]['mujoco']}" for i in (0, 1)]
    print(f"80-65-50, bench_sim's sweep (0 -> 12 psi over 8 s, held 4 s), Euler 8 ms, one core; {args.rounds} rounds "
          f"alternating {names[0]} (A) and {names[1]} (B); best of {args.repeat} per child")
    for label in ("water", "no fluid"):
        a, b = [r[label] for r in runs[0]], [r[label] for r in runs[1]]
        same = a[0]["model"] == b[0]["model"]
        drift = max(abs(x - y) for x, y in zip(a[0]["final_qpos"], b[0]["final_qpos"]))
        print(f"\n{label}: model sizes (nq nv nbody ntendon nu nefc) {a[0]['model']} vs {b[0]['model']}"
              f" ({'same' if same else 'DIFFERENT'}); final qpos differ by up to {drift:.2e}")

        def span(rows, key):
            values = [r[key] for r in rows]
            return f"{min(values):9,.1f} - {max(values):9,.1f}"

        ratio = sorted(y["cpu_us_per_step"] / x["cpu_us_per_step"] for x, y in zip(a, b))
        rollout_ratio = sorted(y["rollout_cpu_us_per_step"] / x["rollout_cpu_us_per_step"] for x, y in zip(a, b))
        print(f"  {'':28s} {'A':>21s}   {'B':>21s}")
        print(f"  {'Python loop, steps/s (wall)':28s} {span(a, 'steps_per_s')}   {span(b, 'steps_per_s')}")
        print(f"  {'Python loop, CPU us/step':28s} {span(a, 'cpu_us_per_step')}   {span(b, 'cpu_us_per_step')}")
        print(f"  {'mujoco.rollout, CPU us/step':28s} {span(a, 'rollout_cpu_us_per_step')}   "
              f"{span(b, 'rollout_cpu_us_per_step')}")
        print(f"  B/A CPU per step, paired by round: Python loop {ratio[0]:.3f}-{ratio[-1]:.3f} "
              f"(median {ratio[len(ratio) // 2]:.3f}); rollout {rollout_ratio[0]:.3f}-{rollout_ratio[-1]:.3f}")
        print("  MuJoCo's stage timers, us per step (median over rounds), A -> B:")
        for stage in a[0]["stages_us"]:
            ma = sorted(r["stages_us"][stage] for r in a)[len(a) // 2]
            mb = sorted(r["stages_us"][stage] for r in b)[len(b) // 2]
            print(f"    {stage:15s} {ma:7.2f} -> {mb:7.2f}  ({mb / ma if ma else float('nan'):.2f}x)")
    if args.instructions:
        if shutil.which("valgrind") is None:
            print("\n--instructions: valgrind is not installed")
            return
        from mjsoft.build.generator import arm_mjcf
        from mjsoft.spec.reference import load_arm

        with tempfile.TemporaryDirectory() as tmp:
            xml = Path(tmp) / "80-65-50.xml"
            xml.write_text(arm_mjcf(load_arm("80-65-50")))
            print(f"\ninstructions per mj_step (valgrind callgrind, inside mj_step only, the sweep's first "
                  f"{args.steps} steps):")
            for fluid in (True, False):
                counts = [count_instructions(exe, str(xml), args.steps, fluid) for exe in args.python]
                print(f"  {'water' if fluid else 'no fluid':8s}: A {counts[0][0]:,.0f}, B {counts[1][0]:,.0f} "
                      f"(B/A {counts[1][0] / counts[0][0]:.3f})")
                for name, (_, top) in zip("AB", counts):
                    print(f"    {name}: " + ", ".join(f"{fn} {n / args.steps:,.0f}" for n, fn in top))


if __name__ == "__main__":
    main()
