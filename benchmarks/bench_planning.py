"""Planning among obstacles (issue 15): the collision check's speed, OMPL's own cost, and the table.

    PYTHONPATH=$PWD python benchmarks/bench_planning.py                      # checks + a small table
    PYTHONPATH=$PWD python benchmarks/bench_planning.py --table plan-table.json   # + a full run's figures

Targets (issue 15):
  - a collision check of a 3-segment configuration against 20 obstacle segments <= 20 us,
    vectorized and amortized;
  - >= 90 % of the feasible problems solved for every thickness (000: 95.2, 92.9, 97.6, 92.9 %);
  - the median plan <= 1 s.

Peers side by side in one process, on the same configurations: 000's two stages (boxes, then
exact), the exact stage alone on every pair, the boxes alone (000's "fast but chance of false
positive"), and dense sampling of the backbone (points every 5 mm, a contact where one is within
half the thickness of a segment: rounded ends, and misses between samples). Timings are CPU time
of this process, best and worst of the repeats; the machine is shared, so the cost of one small
numpy operation is printed too, to scale by.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from mjsoft.planning.band import piece_boxes, segments_hit_pieces, segments_meet_boxes  # noqa: E402
from mjsoft.planning.scene import load_scene  # noqa: E402
from mjsoft.planning.softsim import PAPER, softsim_arm  # noqa: E402


def cpu(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        out.append(time.process_time() - t0)
    return out


def small_op_cost() -> float:
    a = np.ones(3)
    best = min(cpu(lambda: [a * 2.0 for _ in range(20000)], 5))
    return best / 20000


def exact_all_pairs(pieces, obstacles):
    """The exact stage on every (piece, obstacle) pair, no boxes."""
    b, p, n = pieces.curvature.shape[0], pieces.count, len(obstacles)

    def rep(x, tail=()):
        return np.broadcast_to(x.reshape((b, p, 1) + tail), (b, p, n) + tail)

    hit = segments_hit_pieces(rep(pieces.start, (2,)), rep(pieces.tangent, (2,)), rep(pieces.normal, (2,)),
                              rep(pieces.curvature), np.broadcast_to(pieces.length[:, None], (p, n)),
                              np.broadcast_to(pieces.half_width[:, None], (p, n)), obstacles,
                              pieces.check_start[:, None], pieces.check_end[:, None])
    return hit.any(axis=(1, 2))


def boxes_only(pieces, obstacles):
    return segments_meet_boxes(piece_boxes(pieces)[..., None, :], obstacles).any(axis=(1, 2))


def dense_backbone(arm, kappas, obstacles, spacing=0.005):
    pts = arm.backbone(kappas, int(arm.total_length / spacing) + 1)  # (B, M, 2)
    a, b = obstacles[:, :2], obstacles[:, 2:]
    d = b - a
    rel = pts[:, :, None, :] - a
    u = np.clip((rel * d).sum(-1) / (d * d).sum(-1), 0, 1)
    dist = np.linalg.norm(rel - u[..., None] * d, axis=-1)
    return (dist <= arm.thickness[0] / 2).any(axis=(1, 2))


def bench_collisions(repeats: int, batch: int) -> None:
    scene = load_scene("plan-reef")
    obstacles = scene.obstacles
    print(f"collision check: 3 segments against the {len(obstacles)} obstacle segments of tasks/plan-reef.toml, "
          f"{batch} random configurations per call, {repeats} repeats, CPU time")
    op = small_op_cost()
    print(f"  cost of one small numpy operation here: {op * 1e6:.2f} us (about 0.3-0.5 us on a quiet core)")
    for t, k, _, _ in PAPER:
        arm = softsim_arm(t, k)
        rng = np.random.default_rng(0)
        kappas = rng.uniform(-1, 1, (batch, 3)) * arm.bounds
        pieces = arm.pieces(kappas)
        ours = arm.collides(kappas, obstacles)
        exact = exact_all_pairs(pieces, obstacles)
        boxes = boxes_only(pieces, obstacles)
        dense = dense_backbone(arm, kappas, obstacles)
        assert np.array_equal(ours, exact), "two stages and the exact stage alone must agree"
        assert np.all(boxes | ~ours), "the boxes must never rule out a contact"
        times = {
            "000's two stages (collides)": cpu(lambda: arm.collides(kappas, obstacles), repeats),
            "  of which FK and pieces": cpu(lambda: arm.pieces(kappas), repeats),
            "exact stage on every pair": cpu(lambda: exact_all_pairs(arm.pieces(kappas), obstacles), repeats),
            "boxes alone": cpu(lambda: boxes_only(arm.pieces(kappas), obstacles), repeats),
            "dense backbone, 5 mm": cpu(lambda: dense_backbone(arm, kappas, obstacles), max(1, repeats // 2)),
        }
        print(f"  arm {t * 100:.1f} cm, max curvature {k / 100:.3f} 1/cm: {ours.mean():.1%} of the configurations "
              f"collide; boxes alone flag {boxes.mean():.1%} (false positives: {(boxes & ~ours).mean():.1%}); "
              f"dense backbone disagrees on {(dense != ours).mean():.2%}")
        for name, ts in times.items():
            lo, hi = min(ts) / batch * 1e6, max(ts) / batch * 1e6
            target = "  [target <= 20 us]" if name.startswith("000") else ""
            print(f"    {name:30s} {lo:8.2f} - {hi:8.2f} us per configuration{target}")
        one = cpu(lambda: [arm.collides(kappas[i], obstacles) for i in range(200)], 3)
        print(f"    {'one configuration per call':30s} {min(one) / 200 * 1e6:8.0f} - {max(one) / 200 * 1e6:8.0f} us "
              f"per call (= {min(one) / 200 / op:.0f} small numpy operations)")


def bench_ompl_overhead(repeats: int) -> None:
    """OMPL's own cost per motion check: RRT-Connect with callbacks that do nothing."""
    from ompl import base, geometric, util

    def run():
        util.setLogLevel(util.LOG_NONE)
        util.RNG.setSeed(1)
        space = base.RealVectorStateSpace(3)
        bounds = base.RealVectorBounds(3)
        bounds.setLow(-1.0)
        bounds.setHigh(1.0)
        space.setBounds(bounds)
        si = base.SpaceInformation(space)
        calls = [0]

        def valid(state):
            return True

        class Motions(base.MotionValidator):
            def checkMotion(self, s1, s2, *rest):
                calls[0] += 1
                return (s1[0] * s2[0]) < 0.9  # a cheap test that rejects some motions

        si.setStateValidityChecker(valid)
        si.setMotionValidator(Motions(si))
        si.setup()
        pdef = base.ProblemDefinition(si)
        start, goal = si.allocState(), si.allocState()
        for i in range(3):
            start[i], goal[i] = -0.99, 0.99
        pdef.setStartAndGoalStates(start, goal, 1e-9)
        planner = geometric.RRT(si)
        planner.setRange(0.05)
        planner.setProblemDefinition(pdef)
        planner.setup()
        t0 = time.process_time()
        planner.solve(base.PlannerTerminationCondition(lambda: calls[0] >= 5000))
        return (time.process_time() - t0) / calls[0]

    per = [run() for _ in range(repeats)]
    print(f"OMPL (RRT) with Python callbacks that do nothing: {min(per) * 1e6:.1f} - {max(per) * 1e6:.1f} us per "
          f"motion check (the planner, nearest neighbours and the nanobind call); the band's motion check costs "
          f"about a millisecond here: OMPL's share of a plan is small")


def print_table(data: dict, source: str) -> None:
    print(f"000's table ({source}): problems drawn, feasible (grid + planner proofs), solved, median s per plan")
    for name, rows in data["planners"].items():
        for r in rows:
            ok = r["solved_of_feasible"]
            med = r["median_seconds"]
            mark = "" if ok is None else ("  [>= 90 %: met]" if ok >= 0.9 else "  [>= 90 %: NOT met]")
            timing = "-" if med is None else f"{med:.3f} s (CPU {r['median_cpu_seconds']:.3f} s)" + (
                "  [<= 1 s: met]" if med <= 1 else "  [<= 1 s: NOT met]")
            print(f"  {name:10s} {r['thickness_cm']:4.1f} cm: {r['problems']:3d} drawn, {r['feasible']:3d} feasible "
                  f"({r['feasible_planner_only']} by a planner only), {r['solved']:3d} solved = "
                  f"{'-' if ok is None else f'{ok:.1%}'}{mark}; median {timing}")
        meds = [r["median_seconds"] for r in rows if r["median_seconds"] is not None]
        solved = [p["attempts"][name]["seconds"] for p in data["problems"] if name in p["attempts"]
                  and p["attempts"][name]["solved"]]
        if meds:
            print(f"  {name:10s} median over every solved problem: {statistics.median(solved):.3f} s")
    paper = ", ".join(f"{p['thickness_cm']:.1f} cm {p['solved_of_feasible']:.1%}" for p in data["paper"])
    print(f"  000: {paper}; no time per plan given")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--batch", type=int, default=10000)
    parser.add_argument("--scenes", type=int, default=2, help="scenes of the small table run here (0: none)")
    parser.add_argument("--problems", type=int, default=3, help="feasible problems per scene and arm in it")
    parser.add_argument("--table", type=Path, help="a full run's JSON (mjsoft experiment plan --json)")
    args = parser.parse_args()
    bench_collisions(args.repeats, args.batch)
    bench_ompl_overhead(3)
    if args.scenes:
        from mjsoft.planning.table import TableSettings, run_table

        result = run_table(TableSettings(scenes=args.scenes, problems=args.problems))
        print_table(result.to_json(), f"small run here: {args.scenes} scenes x {args.problems} feasible problems")
    if args.table is not None:
        print_table(json.loads(args.table.read_text()), str(args.table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
