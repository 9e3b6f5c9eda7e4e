"""`mjsoft dataset`: build a synthetic sweep dataset from a task file."""

from __future__ import annotations

from pathlib import Path

from mjsoft.cli.common import note, say, whole
from mjsoft.datasets import build_dataset, load_task
from mjsoft.files import check_output_dir
from mjsoft.spec.reference import reference_tasks


def register(sub) -> None:
    p = sub.add_parser(
        "dataset", help="build a dataset of pressure sweeps or trajectories from a task file (tasks/*.toml)",
        description="Simulate every sweep of a task (each configuration, swept segment and split; per "
                    "sweep a randomized arm and fresh sensor noise, all from the seed), log each sweep to "
                    "MCAP, and gather the (u, kappa) samples into one .npz per split with a manifest. "
                    "A task with kind = \"trajectories\" (tasks/003-trajectories.toml) is built the same way, "
                    "one log and one row per trajectory over the arm's workspace. "
                    "An interrupted build resumes where it stopped when run again with the same task "
                    "and seed; a folder that holds another dataset is refused. See docs/datasets.md.")
    p.add_argument("task", metavar="TASK",
                   help="task file, or the name of a shipped one: " + ", ".join(_dataset_tasks())
                        + " (tasks/NAME.toml)")
    p.add_argument("--out", type=Path, metavar="DIR", help="dataset folder (default: datasets/TASKNAME-seedS)")
    p.add_argument("--seed", type=whole(0), help="dataset seed (default: the task's `seed`)")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: a process pool on this machine (default); ray: Ray tasks "
                        "(pip install 'mjsoft[ray]')")
    p.add_argument("--address", metavar="ADDR",
                   help="Ray cluster to join (e.g. 'auto' or 'ray://head:10001'); default: start a local Ray")
    p.add_argument("--workers", type=whole(1), metavar="N", help="processes (local) or CPUs of a local Ray "
                   "(default: every core this process may use)")
    p.add_argument("--limit", type=whole(1), metavar="N",
                   help="only the first N sweeps of each configuration, segment and split (quick checks; "
                        "a later build without --limit into the same folder adds the rest)")
    p.add_argument("--stitch", type=whole(0), metavar="N",
                   help="Algorithm 1: N stitched training sweeps per load case (default: the task's [stitch] train)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _dataset_tasks() -> list[str]:
    return [name for name in reference_tasks() if name != "hydro"]


def run(args) -> int:
    task = load_task(args.task)
    seed = task.seed if args.seed is None else args.seed
    out = args.out if args.out is not None else Path("datasets") / f"{task.name}-seed{seed}"
    check_output_dir(out, "--out")
    report = build_dataset(task, out, seed=seed, backend=args.backend, address=args.address,
                           workers=args.workers, limit=args.limit, stitch=args.stitch,
                           progress=not args.no_progress, echo=note)
    m = report.manifest
    counts = m["counts"]
    unit = m.get("unit", "sweep")
    if unit == "sweep":
        parts = [f"{split}: {c['sweeps']} sweeps, {c['rows']} rows" for split, c in counts.items() if "sweeps" in c]
    else:
        parts = [f"{split}: {c['trajectories']} trajectories ({c['noisy']} noisy), {c['points']} points"
                 for split, c in counts.items()]
    if "train_stitched" in counts:
        parts.append(f"train_stitched: {counts['train_stitched']['rows']} rows")
    say(f"dataset {task.name} (seed {seed}) in {out}: " + "; ".join(parts))
    say(f"  {report.simulated} {m.get('units', 'sweeps')} simulated, {report.loaded} read back from their logs, "
        f"{len(report.excluded)} excluded; {report.wall_s:.1f} s")
    for e in report.excluded:
        say(f"  excluded {e['id']}: {e['reason']}")
    return 0
