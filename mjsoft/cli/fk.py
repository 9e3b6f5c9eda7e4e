"""`mjsoft fk`: PCC forward kinematics of an arm at given curvatures."""

from __future__ import annotations

import json

import numpy as np

from mjsoft.cli.common import number, say, whole
from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import PCCArm, arm_frame
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import to_si


def register(sub) -> None:
    p = sub.add_parser(
        "fk", help="PCC forward kinematics: tip pose and backbone at given segment curvatures",
        description="Piecewise constant curvature forward kinematics of SPEC at its rest segment lengths, "
                    "dead sections (spacers) included: the tip position and orientation and points along "
                    "the centre line. Planar arms take signed curvatures (positive towards actuator 0, +x); "
                    "spatial arms take curvatures >= 0 and a bending-plane angle per segment (--phi). "
                    "Positions are in the arm frame (origin at the base plate, +z along the straight arm) "
                    "unless --frame world.",
        epilog="examples: mjsoft fk 80-65-50 --curvature 2 -1.5 3;  "
               "mjsoft fk spatial-2seg --curvature 5 3 --phi 90deg 0 --json")
    p.add_argument("spec", metavar="SPEC", help="spec TOML file or reference arm name")
    p.add_argument("--curvature", nargs="+", type=number(what="curvature (1/m)"), required=True, metavar="K",
                   help="curvature of each segment, 1/m, base first")
    p.add_argument("--phi", nargs="+", metavar="F",
                   help="spatial arms: bending-plane angle of each segment, rad or with a unit (90deg)")
    p.add_argument("--points", type=whole(2), default=11, metavar="N",
                   help="backbone points per segment arc, ends included (default: 11)")
    p.add_argument("--frame", choices=("arm", "world"), default="arm",
                   help="frame of the output positions (default: arm)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: tip_position (m), tip_rotation (3x3), points (m)")
    p.set_defaults(func=run)


def run(args) -> int:
    spec = load_arm(args.spec)
    n = spec.n_segments
    if len(args.curvature) != n:
        raise UsageError(f"--curvature: {spec.name} has {n} segment(s), got {len(args.curvature)} value(s)")
    if not all(np.isfinite(args.curvature)):
        raise UsageError("--curvature: values must be finite numbers (1/m)")
    if args.points < 2:
        raise UsageError(f"--points: need at least 2 per segment, got {args.points}")
    arm = PCCArm.from_spec(spec, bounded=False)
    kappa = np.array(args.curvature, dtype=float)
    phi = None
    if args.phi is not None:
        if not arm.spatial:
            raise UsageError(f"--phi: {spec.name} is planar (it bends in its x-z plane); give signed curvatures")
        if len(args.phi) != n:
            raise UsageError(f"--phi: {spec.name} has {n} segment(s), got {len(args.phi)} value(s)")
        phi = np.array([to_si(v, "angle", "--phi") for v in args.phi])
    if arm.spatial and np.any(kappa < 0):
        raise UsageError("--curvature: spatial curvatures are >= 0; the bending direction goes in --phi")
    if arm.spatial and phi is None:
        phi = np.zeros(n)
    tip = arm.forward(kappa, phi)
    points = arm.backbone(kappa, phi, per_segment=args.points)
    position, rotation = tip[:3, 3], tip[:3, :3]
    if args.frame == "world":
        origin, rot = arm_frame(spec)
        position, rotation, points = origin + rot @ position, rot @ rotation, origin + points @ rot.T
    out = {"spec": spec.name, "frame": args.frame, "curvature": kappa.tolist(),
           "phi": (phi if phi is not None else np.zeros(n)).tolist(),
           "segment_lengths": list(arm.lengths), "dead_lengths": list(arm.dead_lengths),
           "tip_position": position.tolist(), "tip_rotation": rotation.tolist(), "points": points.tolist()}
    if args.json:
        say(json.dumps(out))
        return 0
    say(f"{spec.name}: PCC at rest lengths ({', '.join(f'{v * 1000:g}' for v in arm.lengths)} mm; dead sections "
        f"{', '.join(f'{v * 1000:g}' for v in arm.dead_lengths)} mm), {args.frame} frame")
    say(f"  tip position  x {position[0] * 1000:9.3f}  y {position[1] * 1000:9.3f}  z {position[2] * 1000:9.3f} mm")
    say("  tip rotation  " + "\n                ".join(" ".join(f"{v:9.5f}" for v in row) for row in rotation))
    say(f"  backbone ({len(points)} points, mm):")
    for pt in points:
        say(f"    {pt[0] * 1000:9.3f} {pt[1] * 1000:9.3f} {pt[2] * 1000:9.3f}")
    return 0
