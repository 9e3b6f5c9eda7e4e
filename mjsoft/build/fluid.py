"""Fluid loads of an arm's bodies: drag coefficients from their textbook sources, and the drag
boxes that carry them into MuJoCo.

Pure geometry and closed forms, no MuJoCo. The generator gives every wetted body one or two
weightless proxy bodies whose inertia is a box of the sizes below; MuJoCo's inertia-box fluid
model then applies, along each axis i of the box, F_i = -1/2 rho (a_j a_k) |v_i| v_i (and the
matching quadratic torques). Along the arm's axis and across it these are the cross-flow
principle of a slender body (Hoerner, Fluid-Dynamic Drag, 1965, ch. 3: the normal force of a
yawed cylinder depends on the normal velocity only, F_n = 1/2 rho C_n D l |u_n| u_n) and a
tangential skin friction F_t = 1/2 rho C_t (pi D l) |u_t| u_t: the drag areas of a box are

    a_y a_z = N_x,   a_x a_z = N_y,   a_x a_y = A       (x, y across the arm; z along it)

for the normal drag areas N_x, N_y (C_D times frontal area) and the axial drag area A, which
fixes its three sizes. MuJoCo's ellipsoid model cannot give this: its drag acts along the
relative velocity with a projected area that grows as sin(angle), so the normal force of an
inclined cylinder grows as sin rather than sin^2 and a current pushes a trailing arm's pieces
along the flow instead of normal to them (measured in benchmarks/bench_water.py).

One box drags component by component: a flow at 45 degrees between its x and y axes meets
2^-1/2 of the drag of a flow along either. A round hull (the spatial arm's body) therefore gets
two boxes turned 45 degrees about its axis, sharing the drag areas; their sum is round to 1 %
(`ROUND_HULL_SPREAD`).

Coefficients (all at the Reynolds number of `medium.reference_speed` on the component's size):
- circular cylinder across the flow, 2D: C_D = 1 + 10 Re^(-2/3) (White, Viscous Fluid Flow, 3rd
  ed., 2006, the curve fit given with Eq. 3-225, 1 < Re < 2e5), times the finite-length factor of
  White, Fluid Mechanics (7th ed., 2011), Table 7.3 (right circular cylinder in cross flow,
  Re ~ 1e5: C_D = 0.64, 0.68, 0.72, 0.74, 0.82, 0.91, 0.98, 1.20 at L/D = 1, 2, 3, 5, 10, 20,
  40, infinity), interpolated in D/L; both ends free (the mount is too small to act as an end
  plate);
- skin friction along a cylinder: the laminar flat-plate mean C_f = 1.328 Re_L^-1/2 (Blasius;
  Schlichting, Boundary-Layer Theory, ch. 7) on the wetted perimeter pi D, Re_L on the
  cylinder's length;
- sphere (the tip payload): C_D = 24/Re + 6/(1 + Re^1/2) + 0.4 (White, Viscous Fluid Flow,
  Eq. 3-225, 0 < Re < 2e5), through MuJoCo's ellipsoid model on the sphere geom;
- flat plate normal to the flow (plates and spacers broadside): White, Fluid Mechanics, Table
  7.3 (C_D = 1.18, 1.2, 1.3, 1.5, 2.0 at b/h = 1, 5, 10, 20, infinity), interpolated in h/b;
- a bar met end-on (a plate edge-on along its span): the blunt cylinder in axial flow of the same
  table (C_D = 1.15, 0.90, 0.85, 0.87, 0.99 at L/D = 0.5, 1, 2, 4, 8) on its end face.
Shielding between neighbouring pieces (tandem tubes, stacked plates) is not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# White, Fluid Mechanics, Table 7.3: (L/D, C_D) of a right circular cylinder in cross flow.
FINITE_CYLINDER = ((1.0, 0.64), (2.0, 0.68), (3.0, 0.72), (5.0, 0.74), (10.0, 0.82), (20.0, 0.91),
                   (40.0, 0.98), (math.inf, 1.20))
# Same table: (b/h, C_D) of a rectangular flat plate normal to the flow.
FLAT_PLATE_NORMAL = ((1.0, 1.18), (5.0, 1.2), (10.0, 1.3), (20.0, 1.5), (math.inf, 2.0))
# Same table: (L/D, C_D) of a blunt circular cylinder in axial flow (on its end face).
AXIAL_CYLINDER = ((0.5, 1.15), (1.0, 0.90), (2.0, 0.85), (4.0, 0.87), (8.0, 0.99))

# Two boxes turned 45 degrees about the axis (a round hull): along-flow drag of the pair per unit
# drag area of each, over every direction across the axis; the mean is used, the spread is +-0.6 %.
_AZIMUTHS = np.linspace(0.0, math.pi / 2, 721)
_PAIR = (np.abs(np.cos(_AZIMUTHS)) ** 3 + np.abs(np.sin(_AZIMUTHS)) ** 3
         + np.abs(np.cos(_AZIMUTHS - math.pi / 4)) ** 3 + np.abs(np.sin(_AZIMUTHS - math.pi / 4)) ** 3)
ROUND_HULL_FACTOR = float(np.mean(_PAIR))
ROUND_HULL_SPREAD = float(np.ptp(_PAIR) / 2 / np.mean(_PAIR))


def reynolds(speed: float, size: float, density: float, viscosity: float) -> float:
    return density * speed * size / viscosity if viscosity > 0 else math.inf


def _interpolate_in_inverse(table, ratio: float) -> float:
    """Linear interpolation of a (ratio, value) table in 1/ratio (ratio -> infinity is 1/ratio = 0)."""
    points = sorted((1.0 / r, v) for r, v in table)
    x = 1.0 / ratio
    if x <= points[0][0]:
        return points[0][1]
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return points[-1][1]


def cylinder_drag_2d(re: float) -> float:
    """C_D of an infinitely long circular cylinder across the flow (White's curve fit)."""
    return 1.0 + 10.0 * re ** (-2.0 / 3.0) if math.isfinite(re) else 1.0


def finite_length_factor(length_over_diameter: float) -> float:
    """C_D(L/D) / C_D(infinity) of a circular cylinder with both ends free (White, Table 7.3)."""
    return _interpolate_in_inverse(FINITE_CYLINDER, length_over_diameter) / FINITE_CYLINDER[-1][1]


def cylinder_normal_drag(re: float, length_over_diameter: float) -> float:
    """C_n of a finite cylinder across the flow, on D x L: the 2D curve times the finite-length factor."""
    return cylinder_drag_2d(re) * finite_length_factor(length_over_diameter)


def skin_friction(re_length: float) -> float:
    """Mean laminar skin-friction coefficient over a length (Blasius: 1.328 Re_L^-1/2)."""
    return 1.328 / math.sqrt(re_length) if math.isfinite(re_length) and re_length > 0 else 0.0


def sphere_drag(re: float) -> float:
    """C_D of a sphere (White's curve fit) on its frontal area pi R^2."""
    if not math.isfinite(re):
        return 0.4
    return 24.0 / re + 6.0 / (1.0 + math.sqrt(re)) + 0.4


def flat_plate_normal_drag(aspect: float) -> float:
    """C_D of a rectangular plate normal to the flow, aspect = long side / short side (>= 1)."""
    return _interpolate_in_inverse(FLAT_PLATE_NORMAL, max(aspect, 1.0))


def axial_cylinder_drag(length_over_diameter: float) -> float:
    """C_D of a blunt cylinder (or bar) met end-on, on its end face (White, Table 7.3)."""
    xs, ys = zip(*AXIAL_CYLINDER)
    return float(np.interp(length_over_diameter, xs, ys))


def cross_flow_force(axes, lengths, flow, diameter: float, normal_drag: float, friction: float,
                     density: float) -> np.ndarray:
    """Force of a uniform flow on straight cylinder pieces (unit axes, lengths) by the cross-flow
    principle: each piece's normal drag 1/2 rho C_n D l |u_n| u_n on the flow's component normal
    to it, plus its skin friction 1/2 rho C_f pi D l |u_t| u_t along it."""
    flow = np.asarray(flow, dtype=float)
    total = np.zeros(3)
    for axis, length in zip(axes, lengths):
        u_t = (flow @ axis) * np.asarray(axis)
        u_n = flow - u_t
        total += 0.5 * density * length * diameter * (normal_drag * np.linalg.norm(u_n) * u_n
                                                      + friction * math.pi * np.linalg.norm(u_t) * u_t)
    return total


def rotating_cylinder_drag(density: float, normal_drag: float, diameter: float, length: float) -> float:
    """K of the drag moment M = -K |w| w on a cylinder turning about one end: the cross-flow drag
    of each strip at r, 1/2 rho C_n D |w r| w r, times r, integrated over the length:
    K = 1/2 rho C_n D L^4 / 4."""
    return 0.5 * density * normal_drag * diameter * length**4 / 4


def morison_pendulum(times: np.ndarray, start: float, inertia: float, restoring: float,
                     drag_moment: float) -> np.ndarray:
    """Angle at `times` of a body swinging about a fixed axis from rest at `start` under Morison's
    equation, I th'' = -restoring sin th - K |th'| th' (I with the added inertia; restoring = net
    weight in the medium times the lever of its centre; K: rotating_cylinder_drag)."""
    from scipy.integrate import solve_ivp

    def rate(t, y):
        return [y[1], (-restoring * math.sin(y[0]) - drag_moment * abs(y[1]) * y[1]) / inertia]

    return solve_ivp(rate, (0.0, float(times[-1])), [start, 0.0], t_eval=times, rtol=1e-9, atol=1e-12).y[0]


def swing_peaks(angles: np.ndarray) -> np.ndarray:
    """The maxima of a swing, in order (its amplitude after each full swing)."""
    i = np.flatnonzero((angles[1:-1] > angles[:-2]) & (angles[1:-1] >= angles[2:])) + 1
    return angles[i]


@dataclass(frozen=True)
class Medium:
    """What the coefficients need of the medium: density, dynamic viscosity, the speed they are taken at."""

    density: float
    viscosity: float
    speed: float

    def re(self, size: float) -> float:
        return reynolds(self.speed, size, self.density, self.viscosity)


@dataclass(frozen=True)
class DragAreas:
    """Quadratic drag of a body along its axes: F_i = -1/2 rho area_i |v_i| v_i (m^2 each), acting at `centre`.

    x and y are across the arm, z along it (the arm frame); `centre` is a point in the arm frame.
    """

    normal_x: float
    normal_y: float
    axial: float
    centre: np.ndarray

    def __add__(self, other: "DragAreas") -> "DragAreas":
        weight = self.normal_x + self.normal_y, other.normal_x + other.normal_y
        total = sum(weight)
        centre = (weight[0] * self.centre + weight[1] * other.centre) / total if total > 0 else self.centre
        return DragAreas(self.normal_x + other.normal_x, self.normal_y + other.normal_y, self.axial + other.axial,
                         centre)


def cylinder_areas(diameter: float, length: float, hull_length: float, centre, medium: Medium) -> DragAreas:
    """A piece `length` long of a circular cylinder `hull_length` long in all, along the arm."""
    normal = cylinder_normal_drag(medium.re(diameter), hull_length / diameter) * diameter * length
    axial = skin_friction(medium.re(hull_length)) * math.pi * diameter * length
    return DragAreas(normal, normal, axial, np.asarray(centre, dtype=float))


def bar_areas(lx: float, ly: float, lz: float, centre) -> DragAreas:
    """A rectangular bar (a plate or spacer: lx x ly across the arm, lz along it).

    Each face meets the flow as a flat plate normal to it, except a face whose bar runs
    along the flow for more than its own width, which is met end-on (the axial-cylinder value).
    """
    def face(width: float, height: float, depth: float) -> float:
        long, short = max(width, height), min(width, height)
        if depth > short:
            return axial_cylinder_drag(depth / math.sqrt(width * height)) * width * height
        return flat_plate_normal_drag(long / short) * width * height

    return DragAreas(face(ly, lz, lx), face(lx, lz, ly), face(lx, ly, lz), np.asarray(centre, dtype=float))


@dataclass(frozen=True)
class DragBox:
    """One proxy: full sizes (x, y, z) of the box whose inertia-box drag gives `areas`, turned `angle` about z."""

    size: tuple[float, float, float]
    centre: np.ndarray
    angle: float


def box_sizes(normal_x: float, normal_y: float, axial: float) -> tuple[float, float, float]:
    """The box (a_x, a_y, a_z) with a_y a_z = normal_x, a_x a_z = normal_y, a_x a_y = axial."""
    if min(normal_x, normal_y, axial) <= 0:
        raise ValueError(f"drag areas must be positive, got {normal_x:g}, {normal_y:g}, {axial:g}")
    return (math.sqrt(normal_y * axial / normal_x), math.sqrt(normal_x * axial / normal_y),
            math.sqrt(normal_x * normal_y / axial))


def drag_boxes(areas: DragAreas, round_hull: bool) -> list[DragBox]:
    """The proxies of one body: one box, or for a round hull two turned 45 degrees sharing the drag."""
    if not round_hull:
        return [DragBox(box_sizes(areas.normal_x, areas.normal_y, areas.axial), areas.centre, 0.0)]
    normal = 0.5 * (areas.normal_x + areas.normal_y) / ROUND_HULL_FACTOR
    size = box_sizes(normal, normal, areas.axial / 2)
    return [DragBox(size, areas.centre, 0.0), DragBox(size, areas.centre, math.pi / 4)]


# --- the drag of a laid-out body ---------------------------------------------------------------

# A cylinder longer than this is split into pieces with a drag box each, so that a long rigid body
# (the rigid comparison arm) gets the moment of its distributed drag about a pivot: one box at its
# middle gives 5/8 of it (sum of piece^3 terms against the integral), five pieces 98 %.
MAX_PIECE = 0.06


@dataclass(frozen=True)
class Hull:
    """What the drag of a body's components depends on beyond their own shapes."""

    medium: Medium
    # Length of the continuous cylinder each diameter belongs to (its L in L/D and Re_L), m.
    lengths: dict[float, float]

    def cylinder_length(self, diameter: float, piece: float) -> float:
        return max(self.lengths.get(round(diameter, 9), piece), piece)


def component_areas(comp, hull: Hull) -> list[DragAreas]:
    """Drag areas of one layout component (mjsoft.build.layout.Component); long cylinders in pieces."""
    if comp.shape == "cylinder" and comp.kind in ("tube", "backbone", "body", "dead"):
        radius, length = comp.size
        n = max(1, math.ceil(length / MAX_PIECE - 1e-9))
        piece = length / n
        full = hull.cylinder_length(2 * radius, length)
        return [cylinder_areas(2 * radius, piece, full,
                               comp.com + [0.0, 0.0, (k + 0.5) * piece - length / 2], hull.medium)
                for k in range(n)]
    if comp.shape == "box":
        return [bar_areas(*comp.size, comp.com)]
    if comp.shape == "cylinder":  # a disc (plate of a round segment without a body): a bar of its outline
        radius, thickness = comp.size
        bar = bar_areas(2 * radius, 2 * radius, thickness, comp.com)
        return [DragAreas(bar.normal_x, bar.normal_y, bar.axial * math.pi / 4, bar.centre)]
    return []


def body_drag(components, hull: Hull) -> list[DragAreas]:
    """The drag of one body: its short components together at their centroid, long cylinders in pieces."""
    short, pieces = [], []
    for comp in components:
        areas = component_areas(comp, hull)
        (pieces if len(areas) > 1 else short).extend(areas)
    out = [sum(short[1:], short[0])] if short else []
    return out + pieces
