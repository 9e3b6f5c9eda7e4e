"""002's Table IV again: two hidden layers of 4 and of 8 nodes, 80-10-10 and 60-20-20 splits.

    result = run_pcc_networks(out=Path("runs/pcc-networks"), seed=0)
    print(table_iv(result))

The data and the networks are mjsoft.learning.pcc_networks' (002 section IV: (r, phi) -> (X, Y)
of a two-link PCC manipulator from the project's kinematics, seeded). Each of the four networks
trains in its own folder under `out` (resumable); the same seed gives the same data, splits and
figures.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from mjsoft.learning.pcc_networks import L2, LINK, OPTIONS, R_RANGE, SAMPLES, SPLITS, make_data, train_network

# 002 Table IV (MSE and MAE, no units given)
PAPER = [
    {"hidden": 4, "split": "80-10-10", "mse": 0.0040, "mae": 0.0278},
    {"hidden": 4, "split": "60-20-20", "mse": 0.0052, "mae": 0.0324},
    {"hidden": 8, "split": "80-10-10", "mse": 0.0043, "mae": 0.0286},
    {"hidden": 8, "split": "60-20-20", "mse": 0.0045, "mae": 0.0311},
]
HIDDEN = (4, 8)


def run_pcc_networks(out: Path, seed: int = 0, epochs: int = OPTIONS.epochs, progress: bool = True,
                     echo=print) -> dict:
    """Train the four networks of Table IV (or resume them) and collect their test figures.
    `epochs`: 002's 500 unless a budget asks for fewer."""
    if epochs < 1:
        raise ValueError(f"epochs: must be >= 1, got {epochs}")
    started, cpu = time.perf_counter(), time.process_time()
    options = dataclasses.replace(OPTIONS, epochs=epochs, patience=epochs)
    data = make_data(seed)
    rows = []
    for hidden in HIDDEN:
        for split in SPLITS:
            echo(f"pcc-networks: {hidden} nodes, {split}")
            rows.append(train_network(data, hidden, split, out / f"hidden{hidden}-{split}", seed=seed,
                                      options=options, progress=progress))
    return {"rows": rows, "paper": PAPER, "seed": seed,
            "data": {"samples": SAMPLES, "link_m": LINK, "links": 2, "r_range_m": list(R_RANGE),
                     "inputs": ["r (m)", "phi = s / r (rad)"], "outputs": ["X (m, lateral)", "Y (m, along the arm)"]},
            "training": {"epochs": epochs, "paper_epochs": OPTIONS.epochs, "batch_size": OPTIONS.batch_size,
                         "learning_rate": OPTIONS.learning_rate, "l2": L2, "kept": OPTIONS.keep},
            "units": {"mse": "outputs scaled to [0, 1] over the training split", "mae": "likewise",
                      "mse_m2": "m^2", "mae_m": "m"},
            "wall_s": time.perf_counter() - started, "cpu_s": time.process_time() - cpu}


def table_iv(result: dict) -> str:
    """Our MSE and MAE beside 002's, one row per network and split."""
    paper = {(p["hidden"], p["split"]): p for p in result["paper"]}
    head = f"{'hidden layers':<24s} {'split':<9s} {'MSE':>8s} {'002':>7s} {'MAE':>8s} {'002':>7s} {'MAE (mm)':>9s}"
    lines = [head, "-" * len(head)]
    for r in result["rows"]:
        p = paper[(r["hidden"], r["split"])]
        lines.append(f"{'2 hidden (' + str(r['hidden']) + ' nodes)':<24s} {r['split']:<9s} {r['mse']:8.4f} "
                     f"{p['mse']:7.4f} {r['mae']:8.4f} {p['mae']:7.4f} {1000 * r['mae_m']:9.2f}")
    lines.append("MSE, MAE: test split, outputs scaled to [0, 1] (002 gives no units); MAE (mm): the same in mm")
    return "\n".join(lines)


__all__ = ["HIDDEN", "PAPER", "run_pcc_networks", "table_iv"]
