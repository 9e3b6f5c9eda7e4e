"""`mjsoft spec`: check a spec and summarize it, or list every field."""

from __future__ import annotations

from mjsoft.build.layout import total_mass, total_volume
from mjsoft.cli.common import say
from mjsoft.spec.arm import describe_fields
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import GRAVITY


def register(sub) -> None:
    p = sub.add_parser("spec", help="check an arm spec and print what it describes",
                       description="Validate a spec (every error names its field) and print the arm's "
                                   "segments, mass, volume and net weight in its medium.")
    p.add_argument("spec", nargs="?", metavar="SPEC", help="spec TOML file or reference arm name")
    p.add_argument("--fields", action="store_true", help="list every spec field with its SI unit")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.fields or args.spec is None:
        for name, unit, doc in describe_fields():
            say(f"{name:42s} {unit:28s} {doc}")
        return 0
    spec = load_arm(args.spec)
    mass, volume = total_mass(spec), total_volume(spec)
    say(f"{spec.name}: {spec.n_segments} segment(s), rest length {spec.rest_length * 1000:.1f} mm, "
        f"in {spec.medium.kind} ({spec.medium.density:g} kg/m^3), gravity {'on' if spec.gravity else 'off'}")
    for i, seg in enumerate(spec.segments):
        act = seg.actuator
        say(f"  segment {i}: {seg.layout}, width {seg.width * 1000:g} mm, length {seg.length * 1000:g} mm, "
            f"{seg.plates} plates, {seg.n_actuators} {act.kind} actuators at {seg.offset * 1000:g} mm, "
            f"rated {act.pressure_rating / 1000:g} kPa"
            + ("" if seg.extensible else f", inextensible backbone ({seg.backbone.diameter * 1000:g} mm rod)"))
    net = (mass - spec.medium.density * volume) * GRAVITY
    say(f"  mass {mass * 1000:.1f} g, displaced volume {volume * 1e6:.1f} cm^3, "
        f"net weight in {spec.medium.kind} {net:+.4f} N")
    say(f"  simulation: {spec.simulation.integrator}, time step {spec.simulation.timestep * 1000:g} ms")
    return 0
