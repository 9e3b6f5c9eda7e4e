"""`mjsoft qs`: the quasistatic model of one unloaded segment, pressure -> curvature and back."""

from __future__ import annotations

import json

from mjsoft.cli.common import number, say, whole
from mjsoft.errors import UsageError
from mjsoft.mechanics.quasistatic import QuasistaticModel
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import PSI, parse_pressure


def register(sub) -> None:
    p = sub.add_parser(
        "qs", help="quasistatic model of one segment: pressure -> curvature, or curvature -> pressure",
        description="001's quasistatic model (moment balance about the unknown neutral axis, the energy "
                    "balance in its variational form, kinematic closure) for one unloaded planar segment "
                    "of SPEC, with the actuator characterization of the spec (the one the simulator uses). "
                    "Give --pressure to get the curvature the segment settles at, or --curvature to get "
                    "P_qs, the pressure that holds it there. Curvature is the centre line's (1/m), signed: "
                    "positive bends towards actuator 0 (+x). A curvature out of reach within the rated "
                    "pressure is an error (exit 2).",
        epilog="examples: mjsoft qs 80 --pressure 8psi;  mjsoft qs 80-65-50 --segment 2 --curvature -3.5 --json")
    p.add_argument("spec", metavar="SPEC", help="spec TOML file or reference arm name (e.g. 80, 80-65-50)")
    p.add_argument("--segment", type=whole(0), default=0, metavar="I", help="segment index (default: 0, the base)")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--pressure", metavar="P",
                      help="gauge pressure: Pa, or with a unit (8psi, 55 kPa, 0.5 bar)")
    what.add_argument("--curvature", type=number(what="curvature (1/m)"), metavar="K",
                      help="centre-line curvature, 1/m (signed)")
    p.add_argument("--actuator", type=int, default=0, choices=(0, 1),
                   help="with --pressure: the pressurized actuator (default: 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    p.set_defaults(func=run)


def run(args) -> int:
    spec = load_arm(args.spec)
    if not 0 <= args.segment < spec.n_segments:
        raise UsageError(f"--segment: {spec.name} has segments 0..{spec.n_segments - 1}, got {args.segment}")
    seg = spec.segments[args.segment]
    if seg.layout != "planar":
        raise UsageError(f"--segment: segment {args.segment} of {spec.name} is spatial; 001's quasistatic model "
                         f"is for planar (two-actuator) segments")
    model = QuasistaticModel.from_segment(seg)
    rating = model.rating
    if args.pressure is not None:
        pressure = parse_pressure(args.pressure, "--pressure")
        if not 0 <= pressure <= rating:
            raise UsageError(f"--pressure: must be within 0 .. {rating:g} Pa ({rating / PSI:g} psi), the "
                             f"actuator's rating, got {pressure:g} Pa")
        state = model.curvature(pressure, actuator=args.actuator)
    else:
        lo, hi = model.reachable_range
        state = model.pressure(args.curvature)
        if not bool(state.reachable):
            raise UsageError(f"--curvature: {args.curvature:g} 1/m is out of reach of segment {args.segment} "
                             f"({seg.width * 1000:g} mm): the rated {rating / PSI:g} psi reaches {lo:.4g} .. "
                             f"{hi:.4g} 1/m unloaded")
    lo, hi = model.reachable_range
    out = {
        "spec": spec.name,
        "segment": args.segment,
        "width": model.width,
        "curvature": float(state.curvature),
        "pressure": float(state.pressure),
        "actuator": int(state.actuator),
        "neutral_axis": float(state.neutral_axis),
        "neutral_curvature": float(state.neutral_curvature),
        "arc_length": float(state.arc_length),
        "strain_pressurized": float(state.strain_pressurized),
        "strain_passive": float(state.strain_passive),
        "reachable_range": [lo, hi],
        "pressure_rating": rating,
    }
    if args.json:
        say(json.dumps(out))
        return 0
    say(f"{spec.name} segment {args.segment}: {seg.width * 1000:g} mm wide, {seg.length * 1000:g} mm long, "
        f"unloaded quasistatic model (001 eqs. 3-6)")
    say(f"  pressure      {out['pressure']:.0f} Pa ({out['pressure'] / PSI:.3f} psi) on actuator {out['actuator']}")
    say(f"  curvature     {out['curvature']:.4f} 1/m, centre line "
        f"(kappa * width = {out['curvature'] * model.width:.4f})")
    say(f"  neutral axis  {out['neutral_axis'] * 1000:.2f} mm from the pressurized actuator "
        f"(the passive one is at {model.width * 1000:g} mm)")
    say(f"  arc length    {out['arc_length'] * 1000:.2f} mm (rest {seg.length * 1000:g} mm); strains "
        f"e_P = {out['strain_pressurized']:.4f}, e_E = {out['strain_passive']:.4f}")
    say(f"  reachable     {lo:.4f} .. {hi:.4f} 1/m at the rated {rating / PSI:g} psi")
    return 0
