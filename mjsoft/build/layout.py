"""Where every plate, actuator site and lump of mass sits on the straight arm, from the spec.

Pure geometry, no MuJoCo: the MJCF generator turns this into bodies, and the tests compare
the compiled model's masses against the spec through it. The arm frame has its origin at
the base plate and z along the arm; planar arms bend in the x-z plane.

Body layout (one plate = one body). The joints between plates k-1 and k sit at the middle
of that interval, so each plate sees the same half-link on either side and the plates lie on
a circle when the joint angles are equal (constant curvature). The last plate of a segment
also carries the rigid dead section (spacer) and the first plate of the next segment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mjsoft.build.names import body_name
from mjsoft.spec.arm import ArmSpec, SegmentSpec


@dataclass(frozen=True)
class Component:
    """A rigid lump of mass lumped into one body: inertia about its own COM, arm-frame axes."""

    kind: str  # plate | tube | fitting | body | backbone | dead | tip
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    volume: float  # displaced medium volume (air inside tubes counts as displaced)
    shape: str = "none"  # box (full lx, ly, lz) | cylinder (radius, length) | sphere (radius) | none
    size: tuple[float, ...] = ()
    actuator: int = -1  # which actuator a tube or fitting belongs to


@dataclass(frozen=True)
class Station:
    """A plate: segment index, plate index within the segment, arm-frame z of its centre."""

    segment: int
    plate: int
    z: float


@dataclass
class BodyLayout:
    name: str
    origin_z: float  # joint location in the straight arm frame
    segment: int  # segment whose joints move this body; -1 for the base body
    stations: list[Station] = field(default_factory=list)
    components: list[Component] = field(default_factory=list)

    @property
    def mass(self) -> float:
        return sum(c.mass for c in self.components)

    @property
    def volume(self) -> float:
        return sum(c.volume for c in self.components)

    def added_mass(self, rho: float) -> float:
        """Mass of medium this body drags along when it moves sideways (strip theory).

        rho pi r^2 per length for the cylinders that form its hull (the elastomer body and dead
        sections where there is a body, else the actuator tubes: the potential-flow added mass of
        a circular cylinder in cross flow, and a backbone rod's beside them) and rho V / 2 for a
        spherical tip payload. Thin plates moving edge-on add next to nothing and are left out.
        """
        hull = [c for c in self.components if c.kind in ("body", "dead") and c.shape == "cylinder"]
        if not any(c.kind == "body" for c in self.components):
            hull = ([c for c in self.components if c.kind in ("tube", "backbone")]
                    + [c for c in hull if c.kind == "dead"])
        added = sum(rho * math.pi * c.size[0] ** 2 * c.size[1] for c in hull)
        return added + sum(rho * c.volume / 2 for c in self.components if c.kind == "tip")

    def com(self) -> np.ndarray:
        return sum(c.mass * c.com for c in self.components) / self.mass

    def inertia_about_com(self) -> np.ndarray:
        """Full 3x3 inertia about the body COM (parallel-axis sum of the components)."""
        com = self.com()
        total = np.zeros((3, 3))
        for c in self.components:
            r = c.com - com
            total += c.inertia + c.mass * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
        return total


# --- inertia of simple shapes, about their own COM, z along the arm -------------------------


def box_inertia(mass: float, lx: float, ly: float, lz: float) -> np.ndarray:
    return mass / 12.0 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])


def tube_inertia(mass: float, r_out: float, r_in: float, length: float) -> np.ndarray:
    """Hollow (or solid, r_in = 0) cylinder along z."""
    rr = r_out**2 + r_in**2
    ixx = mass * (3.0 * rr + length**2) / 12.0
    return np.diag([ixx, ixx, mass * rr / 2.0])


def _component(kind, mass, com, inertia, volume, shape="none", size=(), actuator=-1) -> Component:
    return Component(kind, float(mass), np.asarray(com, dtype=float), np.asarray(inertia, dtype=float),
                     float(volume), shape, tuple(float(v) for v in size), actuator)


# --- per-segment geometry ---------------------------------------------------------------------


def actuator_xy(seg: SegmentSpec) -> np.ndarray:
    """(n_actuators, 2) positions of the actuator centre lines in the plate plane."""
    radius = seg.offset
    return np.array([[radius * math.cos(a), radius * math.sin(a)] for a in seg.actuator_angles()])


def plate_cross_section(seg: SegmentSpec) -> tuple[str, tuple[float, float]]:
    """('box', (lx, ly)) for planar bars, ('disc', (diameter, 0)) for spatial discs."""
    span = seg.width + 2.0 * seg.plate.margin
    if seg.layout == "planar":
        return "box", (span, seg.plate.depth)
    return "disc", (span, 0.0)


def segment_starts(spec: ArmSpec) -> list[float]:
    """Arm-frame z of each segment's first plate."""
    starts, z = [], 0.0
    for seg in spec.segments:
        starts.append(z)
        z += seg.length + seg.dead_length
    return starts


def _plate_component(seg: SegmentSpec, z: float) -> Component:
    """A plate, less the holes its actuator tubes pass through (the tubes' span counts them).

    With an elastomer body the plates are slices of it: they may add mass but no volume.
    """
    shape, (a, b) = plate_cross_section(seg)
    t = seg.plate.thickness
    if shape == "box":
        volume = a * b * t
        inertia_shape = ("box", (a, b, t))
    else:
        volume = math.pi * a**2 / 4 * t
        inertia_shape = ("cylinder", (a / 2, t))
    if seg.actuator.wall_thickness > 0:
        volume -= seg.n_actuators * math.pi * (seg.actuator.outer_diameter / 2) ** 2 * t
    mass = seg.plate.density * volume
    inertia = box_inertia(mass, a, b, t) if shape == "box" else tube_inertia(mass, a / 2, 0.0, t)
    displaced = 0.0 if seg.body is not None else volume
    return _component("plate", mass, [0, 0, z], inertia, displaced, *inertia_shape)


def _span_components(seg: SegmentSpec, z0: float, z1: float, xy: np.ndarray) -> list[Component]:
    """Actuator tubes and the elastomer body between arm-frame z0 and z1 (lumped into one plate)."""
    length = z1 - z0
    if length <= 0:
        return []
    zc = 0.5 * (z0 + z1)
    out = []
    act = seg.actuator
    r_in, r_out = act.inner_diameter / 2, act.outer_diameter / 2
    if act.wall_thickness > 0:
        for k, (x, y) in enumerate(xy):
            wall = act.wall_density * math.pi * (r_out**2 - r_in**2) * length
            sheath = act.sheath_linear_density * length
            mass = wall + sheath
            inertia = tube_inertia(wall, r_out, r_in, length) + tube_inertia(sheath, r_out, r_out, length)
            out.append(_component("tube", mass, [x, y, zc], inertia, math.pi * r_out**2 * length,
                                  "cylinder", (r_out, length), k))
    if seg.backbone is not None:
        r_rod = seg.backbone.diameter / 2
        mass = seg.backbone.density * math.pi * r_rod**2 * length
        out.append(_component("backbone", mass, [0, 0, zc], tube_inertia(mass, r_rod, 0.0, length),
                              math.pi * r_rod**2 * length, "cylinder", (r_rod, length)))
    if seg.body is not None:
        r_body = seg.body.diameter / 2
        solid = seg.body.density * math.pi * r_body**2 * length
        void = seg.body.density * math.pi * r_in**2 * length
        inertia = tube_inertia(solid, r_body, 0.0, length)
        for x, y in xy:  # remove the chamber voids (parallel axis about the body axis)
            d2 = x * x + y * y
            inertia = inertia - (tube_inertia(void, r_in, 0.0, length)
                                 + void * (d2 * np.eye(3) - np.outer([x, y, 0], [x, y, 0])))
        mass = solid - len(xy) * void
        out.append(_component("body", mass, [0, 0, zc], inertia, math.pi * r_body**2 * length,
                              "cylinder", (r_body, length)))
    return out


def _dead_component(seg: SegmentSpec, z0: float) -> list[Component]:
    if seg.dead_length <= 0:
        return []
    length, zc = seg.dead_length, z0 + seg.dead_length / 2
    if seg.body is not None:
        r = seg.body.diameter / 2
        volume = math.pi * r**2 * length
        mass = seg.body.density * volume
        return [_component("dead", mass, [0, 0, zc], tube_inertia(mass, r, 0.0, length), volume,
                           "cylinder", (r, length))]
    shape, (a, b) = plate_cross_section(seg)
    if shape == "box":
        volume = a * b * length
        mass = seg.plate.density * volume
        return [_component("dead", mass, [0, 0, zc], box_inertia(mass, a, b, length), volume,
                           "box", (a, b, length))]
    volume = math.pi * a**2 / 4 * length
    mass = seg.plate.density * volume
    return [_component("dead", mass, [0, 0, zc], tube_inertia(mass, a / 2, 0.0, length), volume,
                       "cylinder", (a / 2, length))]


def _station_components(seg: SegmentSpec, station: Station, start: float) -> list[Component]:
    """Everything lumped into one plate: the plate, half an interval of tube/body either side, fittings."""
    d = seg.plate_spacing
    xy = actuator_xy(seg)
    z0 = max(start, station.z - d / 2)
    z1 = min(start + seg.length, station.z + d / 2)
    comps = [_plate_component(seg, station.z)] + _span_components(seg, z0, z1, xy)
    if station.plate in (0, seg.plates - 1) and seg.actuator.fitting_mass > 0:
        for k, (x, y) in enumerate(xy):
            comps.append(_component("fitting", seg.actuator.fitting_mass, [x, y, station.z], np.zeros((3, 3)), 0.0,
                                    actuator=k))
    return comps


def arm_layout(spec: ArmSpec) -> list[BodyLayout]:
    """The bodies of the arm in tree order (each is the child of the one before)."""
    starts = segment_starts(spec)
    bodies: list[BodyLayout] = []
    base = BodyLayout(body_name(0, 0), 0.0, -1)
    bodies.append(base)
    for i, seg in enumerate(spec.segments):
        d, start = seg.plate_spacing, starts[i]
        if i == 0:
            station = Station(0, 0, 0.0)
            base.stations.append(station)
            base.components.extend(_station_components(seg, station, start))
        for j in range(1, seg.plates):
            body = BodyLayout(body_name(i, j), start + (j - 0.5) * d, i)
            station = Station(i, j, start + j * d)
            body.stations.append(station)
            body.components.extend(_station_components(seg, station, start))
            if j == seg.plates - 1:
                body.components.extend(_dead_component(seg, start + seg.length))
                if i + 1 < spec.n_segments:
                    nxt = spec.segments[i + 1]
                    first = Station(i + 1, 0, starts[i + 1])
                    body.stations.append(first)
                    body.components.extend(_station_components(nxt, first, starts[i + 1]))
            bodies.append(body)
    if spec.tip is not None:
        radius = (3.0 * spec.tip.volume / (4.0 * math.pi)) ** (1.0 / 3.0)
        z = spec.rest_length + radius
        inertia = 0.4 * spec.tip.mass * radius**2 * np.eye(3)
        bodies[-1].components.append(_component("tip", spec.tip.mass, [0, 0, z], inertia, spec.tip.volume,
                                                "sphere" if radius > 0 else "none", (radius,)))
    return bodies


def total_mass(spec: ArmSpec) -> float:
    return sum(b.mass for b in arm_layout(spec))


def total_volume(spec: ArmSpec) -> float:
    return sum(b.volume for b in arm_layout(spec))
