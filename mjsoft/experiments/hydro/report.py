"""What the experiment reports: the tables beside 004's figures, results.json, the force/torque plot."""

from __future__ import annotations

from pathlib import Path

from mjsoft.experiments.hydro.experiment import HydroResult, RigidCell, StrokeCell, TowingCell
from mjsoft.experiments.hydro.matching import StrokeCommand
from mjsoft.files import save_figure


def _pm(mean_std, digits: int) -> str:
    return f"{mean_std[0]:.{digits}f} +- {mean_std[1]:.{digits}f}"


def _ratio(value: float, paper: float | None) -> str:
    return f"{value / paper:5.2f}" if paper else "    -"


def _nominal(c: StrokeCommand) -> str:
    return "-" if c.nominal_amplitude is None else f"{c.nominal_amplitude * 1e3:.1f}"


def stroke_table(cells: list[StrokeCell]) -> str:
    """Mean +- std per cell and the ratio to 004 where it gives a figure; the command's scale and
    the nominal arm's stroke at it (matched mode), the trials' achieved strokes."""
    lines = ["  f Hz   A mm   scale  nominal mm   achieved mm   force N           torque N m          "
             "004 F N  sim/004   004 T N m  sim/004   raw F N   raw T N m"]
    for c in cells:
        pf, pt = c.paper
        force, torque = c.stat("force"), c.stat("torque")
        flag = f"  ({c.command.flag})" if c.command.flag else ""
        lines.append(
            f"  {c.frequency:4.2f}  {c.amplitude * 1e3:5.0f}   {c.command.scale:5.3f}  {_nominal(c.command):>10s}"
            f"   {_pm(tuple(v * 1e3 for v in c.stat('amplitude')), 0):>11s}"
            f"   {_pm(force, 3):>15s}   {_pm(torque, 4):>17s}"
            f"   {pf if pf is not None else '-':>6}   {_ratio(force[0], pf)}"
            f"   {pt if pt is not None else '-':>9}   {_ratio(torque[0], pt)}"
            f"   {c.stat('raw_force')[0]:7.3f}   {c.stat('raw_torque')[0]:9.4f}{flag}")
    return "\n".join(lines)


def towing_table(cells: list[TowingCell]) -> str:
    lines = []
    if cells:
        c = cells[0].command
        nominal = f", nominal arm in still water {c.nominal_amplitude * 1e3:.1f} mm" if c.nominal_amplitude else ""
        lines.append(f"  command: A = {c.amplitude * 1e3:g} mm at {c.frequency:g} Hz, {c.mode}, scale {c.scale:.3f}"
                     + nominal + (f" ({c.flag})" if c.flag else "") + "; the same at every speed")
    lines.append("  U m/s   drag N (mean along current)   peak force N      peak torque N m     achieved mm")
    for c in cells:
        lines.append(f"  {c.speed:5.2f}   {_pm(c.drag(), 3):>27s}   {_pm(c.stat('force'), 3):>15s}"
                     f"   {_pm(c.stat('torque'), 4):>17s}   {_pm(tuple(v * 1e3 for v in c.stat('amplitude')), 0):>11s}")
    return "\n".join(lines)


def rigid_table(strokes: list[StrokeCell], rigid: list[RigidCell], rigid_mass: float, soft_mass: float) -> str:
    """The rigid arm against the soft arm, cell by cell (soft: mean over trials), with the tip
    strokes each achieved (the rigid arm follows the programmed A; the soft arm reaches A where
    its command is matched)."""
    soft = {(c.amplitude, c.frequency): c for c in strokes}
    lines = [f"  rigid arm {rigid_mass:.3g} kg vs soft arm {soft_mass:.3g} kg; peaks of the zeroed reading, and of its "
             "dynamic part (inertia and fluid: the reading less weight and buoyancy in the current shape)",
             "  f Hz   A mm   tip mm rigid/soft   rigid F N  soft F N  ratio   rigid T N m  soft T N m  ratio"
             "  | dynamic: rigid F  soft F  ratio   rigid T  soft T  ratio"]
    for c in rigid:
        s = soft.get((c.amplitude, c.frequency))
        r = c.rigid
        if s is None:
            lines.append(f"  {c.frequency:4.2f}  {c.amplitude * 1e3:5.0f}   {r.amplitude * 1e3:9.0f}/-      "
                         f"{r.force:9.3f}        -        -   "
                         f"{r.torque:11.3f}          -       -  |           {r.dynamic_force:6.3f}       -      -"
                         f"   {r.dynamic_torque:7.3f}      -      -")
            continue
        sf, st, sdf, sdt = (s.stat(n)[0] for n in ("force", "torque", "dynamic_force", "dynamic_torque"))
        tips = f"{r.amplitude * 1e3:.0f}/{s.stat('amplitude')[0] * 1e3:.0f}"
        lines.append(f"  {c.frequency:4.2f}  {c.amplitude * 1e3:5.0f}   {tips:>17s}   {r.force:9.3f}  {sf:8.3f}"
                     f"  {r.force / sf:5.1f}   {r.torque:11.3f}  {st:10.4f}  {r.torque / st:5.1f}  |           "
                     f"{r.dynamic_force:6.3f}  {sdf:6.3f}  {r.dynamic_force / sdf:5.1f}   {r.dynamic_torque:7.3f}"
                     f"  {sdt:6.4f}  {r.dynamic_torque / sdt:5.1f}")
    return "\n".join(lines)


def _command_dict(c: StrokeCommand) -> dict:
    return {"amplitude_mode": c.mode, "command_scale": c.scale, "matched": c.mode == "matched" and c.converged,
            "nominal_achieved_amplitude_m": c.nominal_amplitude,
            "match_trials": [{"scale": sc, "nominal_achieved_amplitude_m": a} for sc, a in c.tried]}


def result_json(result: HydroResult) -> dict:
    """{"strokes": [...], "towing": [...]} as the issue specifies, with the rest under other keys."""
    strokes = []
    details = []
    for c in result.strokes:
        pf, pt = c.paper
        (fm, fs), (tm, ts) = c.stat("force"), c.stat("torque")
        strokes.append({"amplitude_m": c.amplitude, "frequency_hz": c.frequency,
                        "force_n_mean": fm, "force_n_std": fs, "torque_nm_mean": tm, "torque_nm_std": ts,
                        "paper_force_n": pf, "paper_torque_nm": pt})
        details.append({"amplitude_m": c.amplitude, "frequency_hz": c.frequency, "reachable": c.reachable,
                        **_command_dict(c.command),
                        "force_ratio_to_paper": fm / pf if pf else None,
                        "torque_ratio_to_paper": tm / pt if pt else None,
                        "achieved_amplitude_m_mean": c.stat("amplitude")[0],
                        "achieved_amplitude_m_std": c.stat("amplitude")[1],
                        "raw_force_n_mean": c.stat("raw_force")[0], "raw_torque_nm_mean": c.stat("raw_torque")[0],
                        "dynamic_force_n_mean": c.stat("dynamic_force")[0],
                        "dynamic_torque_nm_mean": c.stat("dynamic_torque")[0],
                        "trials": [t.as_dict() for t in c.trials]})
    towing = []
    for c in result.towing:
        (dm, ds) = c.drag()
        (fm, fs), (tm, ts) = c.stat("force"), c.stat("torque")
        towing.append({"speed_m_s": c.speed, "current_direction": list(c.direction),
                       "amplitude_m": result.task.towing.amplitude, "frequency_hz": result.task.towing.frequency,
                       "drag_n_mean": dm, "drag_n_std": ds, "force_n_mean": fm, "force_n_std": fs,
                       "torque_nm_mean": tm, "torque_nm_std": ts,
                       "achieved_amplitude_m_mean": c.stat("amplitude")[0],
                       "trials": [t.as_dict() for t in c.trials]})
    rigid = [{"amplitude_m": c.amplitude, "frequency_hz": c.frequency, "mass_kg": result.task.rigid.mass,
              **c.rigid.as_dict()} for c in result.rigid]
    cal = result.calibration
    return {
        "strokes": strokes,
        "towing": towing,
        "stroke_details": details,
        "towing_command": ({"amplitude_m": result.towing[0].command.amplitude,
                            "frequency_hz": result.towing[0].command.frequency,
                            "reachable": result.towing[0].command.reachable,
                            **_command_dict(result.towing[0].command)} if result.towing else None),
        "rigid": rigid,
        "calibration": {"pressure_pa": cal.pressures.tolist(), "offset_plus_m": cal.plus.tolist(),
                        "offset_minus_m": cal.minus.tolist()},
        "task": result.task.as_dict(),
        "arm": result.spec.name,
    }


def plot_strokes(result: HydroResult, path: str | Path) -> Path:
    """Force and torque against amplitude for each frequency, with 004's figures; PNG, written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    freqs = sorted({c.frequency for c in result.strokes})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, f in enumerate(freqs):
        cells = [c for c in result.strokes if c.frequency == f]
        amps = [c.amplitude * 1e3 for c in cells]
        for ax, name, paper_index in ((axes[0], "force", 0), (axes[1], "torque", 1)):
            stats = [c.stat(name) for c in cells]
            ax.errorbar(amps, [s[0] for s in stats], yerr=[s[1] for s in stats], color=colours[i % len(colours)],
                        marker="o", capsize=3, label=f"simulated {f:g} Hz")
            paper = [(a, c.paper[paper_index]) for a, c in zip(amps, cells) if c.paper[paper_index] is not None]
            if paper:
                ax.plot(*zip(*paper), color=colours[i % len(colours)], marker="s", markersize=8,
                        markerfacecolor="none", linestyle="none", label=f"004 {f:g} Hz")
    axes[0].set_ylabel("peak base force (N)")
    axes[1].set_ylabel("peak base torque (N m)")
    for ax in axes:
        ax.set_xlabel("stroke amplitude A (mm)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    st = result.task.strokes
    fig.suptitle(f"{result.spec.name}, point-to-point strokes in water: {st.profile} profile, {st.amplitude_mode} "
                 f"amplitude, added mass {'on' if result.spec.medium.added_mass else 'off'}\nzeroed at rest; "
                 f"mean +- std of {st.trials} trials; squares: 004",
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, format="png", dpi=120)
    plt.close(fig)
    return path
