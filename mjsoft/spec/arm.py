"""The arm specification: one dataclass tree that every generator, model and task reads.

All values are SI. A TOML file may write a quantity with a unit ("80 mm", "12 psi"); the
loader converts it by name through `mjsoft.spec.units` and nowhere else. Every check names the
field it failed on, e.g. ``segments[1].width: must be > 0 m, got -0.05``.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import tomli_w

from mjsoft.errors import MjsoftError
from mjsoft.spec.units import SI_UNIT, UnitError, to_si

SCHEMA_VERSION = 1
# Above this gauge pressure a rating is implausible for a soft (elastomer) actuator: the ones this
# testbed models are rated 0.8-0.9 bar, and a unit slip ("12 bar" for "12 psi") lands far above
# it. A spec whose rating is meant to be higher says so (ActuatorSpec.allow_high_rating).
SOFT_RATING_LIMIT = 2e5  # Pa (2 bar)


class SpecError(MjsoftError, ValueError):
    """An invalid spec value; the message is one line naming the field."""


# --- field declarations --------------------------------------------------------------------
# Each field carries its physical dimension (for unit conversion) and a check. The loader and
# `validate` read these, so a new field is declared once, here, with its rule beside it.


def quantity(dim: str, check: str = "", default: Any = dataclasses.MISSING, doc: str = ""):
    meta = {"dim": dim, "check": check, "doc": doc}
    if default is dataclasses.MISSING:
        return field(metadata=meta)
    return field(default=default, metadata=meta)


def choice(options: tuple[str, ...], default: Any = dataclasses.MISSING, doc: str = ""):
    meta = {"choices": options, "doc": doc}
    if default is dataclasses.MISSING:
        return field(metadata=meta)
    return field(default=default, metadata=meta)


def _check(path: str, value: float, rule: str, dim: str) -> None:
    unit = SI_UNIT.get(dim, "")
    unit_text = f" {unit}" if unit else ""
    if not math.isfinite(value):
        raise SpecError(f"{path}: must be a finite number, got {value!r}")
    if rule == ">0" and not value > 0:
        raise SpecError(f"{path}: must be > 0{unit_text}, got {value:g}")
    if rule == ">=0" and not value >= 0:
        raise SpecError(f"{path}: must be >= 0{unit_text}, got {value:g}")
    if rule == "(0,1)" and not 0 < value < 1:
        raise SpecError(f"{path}: must be between 0 and 1, got {value:g}")


# --- the spec -------------------------------------------------------------------------------


@dataclass(frozen=True)
class ActuatorSpec:
    """One pneumatic actuator (planar arms) or chamber (spatial arm).

    Pressure force, positive when it extends the actuator, affine in strain e = l/l0 - 1:
        contracting:  F = -P * effective_area * (1 + e / zero_force_strain)
        extending:    F = +P * effective_area * (1 - e / zero_force_strain)
    i.e. the force falls linearly to zero at the free stroke `zero_force_strain`. This is the
    form MuJoCo's affine actuator gain can express; the quasistatic model uses the same one.
    Passive elastomer force: F_E = -passive_stiffness * (e + damping_time * de/dt).
    """

    kind: str = choice(("contracting", "extending"), doc="inflation shortens or lengthens it")
    effective_area: float = quantity("area", ">0", doc="pressure force per pressure at rest length")
    zero_force_strain: float = quantity("", "(0,1)", doc="strain magnitude at which pressure force vanishes")
    passive_stiffness: float = quantity("stiffness", ">=0", doc="elastomer force per unit strain (EA)")
    damping_time: float = quantity("time", ">=0",
                                   doc="Kelvin-Voigt time: damping force = stiffness * time * strain rate")
    pressure_rating: float = quantity("pressure", ">0", doc="maximum gauge pressure")
    pressure_lag: float = quantity("time", ">0", doc="time constant from commanded to actual pressure")
    inner_diameter: float = quantity("length", ">0", doc="bore of the tube or chamber")
    wall_thickness: float = quantity("length", ">=0", 0.0, doc="tube wall (0: chamber is a void in the body)")
    wall_density: float = quantity("density", ">=0", 0.0)
    sheath_linear_density: float = quantity("linear_density", ">=0", 0.0, doc="braided sheath mass per length")
    fitting_mass: float = quantity("mass", ">=0", 0.0, doc="connector mass at each end of the actuator")
    allow_high_rating: bool = field(default=False, metadata={
        "doc": "accept a pressure_rating above 2 bar (implausible for a soft actuator, so refused unless this "
               "says it is meant)", "omit_at_default": True})

    @property
    def sign(self) -> float:
        return 1.0 if self.kind == "extending" else -1.0

    @property
    def outer_diameter(self) -> float:
        return self.inner_diameter + 2.0 * self.wall_thickness


@dataclass(frozen=True)
class PlateSpec:
    """A radial support plate. Planar: a bar of length width + 2*margin; spatial: a disc.

    The actuator tubes pass through holes in it. On a segment with an elastomer body the plates
    are slices of that body: their density adds mass, but they displace nothing of their own.
    """

    thickness: float = quantity("length", ">0", doc="along the arm")
    depth: float = quantity("length", ">0", doc="across the bending plane (planar); ignored for discs")
    margin: float = quantity("length", ">=0", doc="beyond the actuator centres (planar) or disc rim")
    density: float = quantity("density", ">=0")


@dataclass(frozen=True)
class BodySpec:
    """A continuous elastomer body around the chambers (the spatial arm); absent on planar arms."""

    diameter: float = quantity("length", ">0")
    density: float = quantity("density", ">=0")
    bending_stiffness: float = quantity("bending_stiffness", ">=0", doc="EI of the body, chambers unpressurized")
    axial_stiffness: float = quantity("stiffness", ">=0", doc="EA of the body")
    damping_time: float = quantity("time", ">=0", 0.0, doc="Kelvin-Voigt time of the body elastomer")


@dataclass(frozen=True)
class BackboneSpec:
    """A central rod that bends but does not stretch (003's inextensible backbone).

    The segment keeps its length: its plates have no axial slide between them, so contracting
    actuators bend it and cannot shorten it. The rod's bending stiffness adds to the body's.
    """

    diameter: float = quantity("length", ">0", doc="of the rod, on the segment's axis")
    density: float = quantity("density", ">=0", doc="of the rod's material")
    bending_stiffness: float = quantity("bending_stiffness", ">=0", doc="EI of the rod")
    damping_time: float = quantity("time", ">=0", 0.0, doc="Kelvin-Voigt time of its bending")


@dataclass(frozen=True)
class SegmentSpec:
    width: float = quantity("length", ">0", doc="planar: actuator centre spacing; spatial: diameter")
    length: float = quantity("length", ">0", doc="bending length, first to last plate")
    plates: int = quantity("", ">0", doc="plates along the bending length, both ends included")
    layout: str = choice(("planar", "spatial"), doc="two actuators at +-offset, or three at 120 degrees")
    actuator: ActuatorSpec = field(metadata={"doc": "the segment's actuators"})
    plate: PlateSpec = field(metadata={"doc": "the segment's plates"})
    actuator_offset: float = quantity("length", ">=0", 0.0, doc="0: width/2 (planar); chamber circle radius (spatial)")
    dead_length: float = quantity("length", ">=0", 0.0,
                                  doc="rigid section after the last plate (spacer, connector), of the plate's "
                                      "cross-section and material (the body's, where there is one)")
    body: BodySpec | None = field(default=None, metadata={"doc": "continuous body (spatial arm)"})
    backbone: BackboneSpec | None = field(default=None, metadata={"doc": "inextensible central rod: the segment "
                                                                          "bends but keeps its length"})

    @property
    def extensible(self) -> bool:
        """Whether the segment can change length (an axial slide between its plates)."""
        return self.backbone is None

    @property
    def offset(self) -> float:
        """Distance of each actuator from the centre line."""
        if self.actuator_offset > 0:
            return self.actuator_offset
        return self.width / 2.0

    @property
    def n_actuators(self) -> int:
        return 2 if self.layout == "planar" else 3

    @property
    def plate_spacing(self) -> float:
        return self.length / (self.plates - 1)

    def actuator_angles(self) -> tuple[float, ...]:
        """Angle of each actuator about the arm axis, from the local x axis.

        Planar: actuator 0 on +x, actuator 1 on -x. Spatial: chamber 1 at 90 degrees and the
        others 120 degrees on, as in 004 eq. 11 (cos(pi/2 - phi), cos(7pi/6 - phi), ...).
        """
        if self.layout == "planar":
            return (0.0, math.pi)
        return tuple(math.pi / 2 + k * 2 * math.pi / 3 for k in range(3))


@dataclass(frozen=True)
class TipSpec:
    """A payload at the tip (a gripper or tool), lumped as a sphere of the given volume."""

    mass: float = quantity("mass", ">0")
    volume: float = quantity("volume", ">=0", 0.0, doc="displaced volume (buoyancy, drag)")


@dataclass(frozen=True)
class MediumSpec:
    kind: str = choice(("water", "air"), "water")
    density: float = quantity("density", ">=0", 1000.0)
    viscosity: float = quantity("viscosity", ">=0", 0.0009)
    current: tuple[float, float, float] = quantity("velocity", "", (0.0, 0.0, 0.0), doc="uniform flow, world frame")
    added_mass: bool = field(default=True, metadata={"doc": "carry the strip-theory added mass MuJoCo's fluid "
                                                            "model leaves out"})
    fluid_forces: bool = field(default=True, metadata={"doc": "drag (cross-flow and skin friction of the hull, "
                                                              "sphere drag of the tip: mjsoft.build.fluid); off by "
                                                              "default in air, buoyancy stays"})
    reference_speed: float = quantity("velocity", ">0", 0.2,
                                      doc="flow speed at which the Reynolds-number-dependent drag coefficients "
                                          "are taken (mjsoft.build.fluid)")

    @classmethod
    def named(cls, kind: str) -> "MediumSpec":
        """Water or air with their standard properties (MEDIA)."""
        if kind not in MEDIA:
            raise SpecError(f"medium.kind: must be one of {', '.join(MEDIA)}, got {kind!r}")
        return cls(kind=kind, **MEDIA[kind])


# In air the drag and lift on these arms are negligible (a quasi-static sweep of 80-65-50 changes
# its base curvature by under 5e-4 1/m, tests/test_physics.py) and cost a fifth of each step, so
# air leaves them out unless a spec turns them on; buoyancy and added mass are kept (free).
MEDIA = {
    "water": {"density": 1000.0, "viscosity": 0.0009, "fluid_forces": True},
    "air": {"density": 1.204, "viscosity": 1.81e-5, "fluid_forces": False},
}


@dataclass(frozen=True)
class BaseSpec:
    position: tuple[float, float, float] = quantity("length", "", (0.0, 0.0, 1.0), doc="mount point, world frame")
    pointing: str = choice(("down", "up"), "down", doc="direction the arm leaves the mount")


def pointing_quat(pointing: str) -> list[float]:
    """World orientation (w, x, y, z) of the arm frame: 'down' turns the arm's +z onto world -z (about x)."""
    return [0.0, 1.0, 0.0, 0.0] if pointing == "down" else [1.0, 0.0, 0.0, 0.0]


@dataclass(frozen=True)
class SimulationSpec:
    timestep: float = quantity("time", ">0", 0.004)
    integrator: str = choice(("euler", "implicitfast", "implicit", "discrete", "rk4"), "implicitfast")


@dataclass(frozen=True)
class ArmSpec:
    name: str
    segments: tuple[SegmentSpec, ...]
    medium: MediumSpec = field(default_factory=MediumSpec)
    gravity: bool = True
    base: BaseSpec = field(default_factory=BaseSpec)
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    tip: TipSpec | None = None

    def __post_init__(self):
        validate(self)

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def rest_length(self) -> float:
        return sum(s.length + s.dead_length for s in self.segments)

    def replace(self, **changes) -> "ArmSpec":
        return dataclasses.replace(self, **changes)


# --- validation -----------------------------------------------------------------------------


def validate(obj: Any, path: str = "") -> None:
    """Check every field of a spec tree; raise SpecError naming the first bad one."""
    if isinstance(obj, ArmSpec):
        if not obj.name:
            raise SpecError("name: must not be empty")
        if len(obj.segments) == 0:
            raise SpecError("segments: an arm needs at least one segment")
    for f in fields(obj):
        value = getattr(obj, f.name)
        fpath = f"{path}.{f.name}" if path else f.name
        meta = f.metadata
        if "choices" in meta and value not in meta["choices"]:
            raise SpecError(f"{fpath}: must be one of {', '.join(meta['choices'])}, got {value!r}")
        if "dim" in meta:
            if f.name == "plates":
                if not isinstance(value, int) or value < 2:
                    raise SpecError(f"{fpath}: must be an integer >= 2, got {value!r}")
                continue
            if isinstance(value, tuple):
                # tuple[float, float, float] is a vector; tuple[float, ...] a list of one or more.
                if f.type.endswith("...]"):
                    if not value:
                        raise SpecError(f"{fpath}: give at least one value")
                elif len(value) != 3:
                    raise SpecError(f"{fpath}: must have 3 components, got {len(value)}")
                for i, v in enumerate(value):
                    _check(f"{fpath}[{i}]", v, meta["check"], meta["dim"])
            else:
                _check(fpath, value, meta["check"], meta["dim"])
        if dataclasses.is_dataclass(value):
            validate(value, fpath)
        if f.name == "segments":
            for i, seg in enumerate(value):
                validate(seg, f"segments[{i}]")
    if isinstance(obj, SegmentSpec):
        _validate_segment(obj, path)
    if isinstance(obj, ActuatorSpec) and obj.pressure_rating > SOFT_RATING_LIMIT and not obj.allow_high_rating:
        where = f"{path}.pressure_rating" if path else "pressure_rating"
        raise SpecError(f"{where}: {obj.pressure_rating:g} Pa ({obj.pressure_rating / 1e5:g} bar) is above "
                        f"{SOFT_RATING_LIMIT / 1e5:g} bar, more than a soft actuator is rated for (a unit slip, "
                        f"bar for psi?); if it is meant, set allow_high_rating = true beside it")


def _validate_segment(seg: SegmentSpec, path: str) -> None:
    if seg.layout == "spatial" and seg.actuator_offset <= 0:
        raise SpecError(f"{path}.actuator_offset: a spatial segment needs its chamber circle radius > 0 m, "
                        f"got {seg.actuator_offset:g}")
    if seg.layout == "spatial" and seg.offset + seg.actuator.outer_diameter / 2 > seg.width / 2 + 1e-12:
        raise SpecError(f"{path}.actuator_offset: chambers at {seg.offset:g} m with diameter "
                        f"{seg.actuator.outer_diameter:g} m do not fit in a {seg.width:g} m body")
    if seg.layout == "planar" and seg.offset <= seg.actuator.outer_diameter / 2:
        raise SpecError(f"{path}.width: actuators {seg.actuator.outer_diameter:g} m thick overlap at an offset of "
                        f"{seg.offset:g} m")
    if seg.backbone is not None and seg.backbone.diameter / 2 > seg.offset - seg.actuator.outer_diameter / 2 + 1e-12:
        raise SpecError(f"{path}.backbone.diameter: a {seg.backbone.diameter:g} m rod does not fit between "
                        f"actuators {seg.actuator.outer_diameter:g} m thick at {seg.offset:g} m from the centre")
    if seg.body is not None and seg.body.diameter < 2 * seg.offset:
        raise SpecError(f"{path}.body.diameter: {seg.body.diameter:g} m does not enclose chambers at "
                        f"{seg.offset:g} m")


# --- loading and saving ---------------------------------------------------------------------


def _unknown(path: str, key: str, allowed: list[str]) -> SpecError:
    hint = difflib.get_close_matches(key, allowed, n=1)
    suffix = f" (did you mean {hint[0]!r}?)" if hint else f" (known: {', '.join(allowed)})"
    where = f"{path}.{key}" if path else key
    return SpecError(f"{where}: unknown field{suffix}")


def from_table(cls, data: Any, path: str):
    """Build any spec-style dataclass (fields declared with `quantity`/`choice`) from a TOML table."""
    if not isinstance(data, dict):
        raise SpecError(f"{path}: expected a table, got {data!r}")
    names = [f.name for f in fields(cls)]
    for key in data:
        if key not in names:
            raise _unknown(path, key, names)
    kwargs = {}
    for f in fields(cls):
        fpath = f"{path}.{f.name}" if path else f.name
        if f.name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise SpecError(f"{fpath}: missing (required)")
            continue
        kwargs[f.name] = _convert(f, data[f.name], fpath)
    return cls(**kwargs)


def _convert(f: dataclasses.Field, raw: Any, path: str) -> Any:
    meta = f.metadata
    try:
        if "dim" in meta:
            if f.name == "plates":
                if isinstance(raw, bool) or not isinstance(raw, int):
                    raise SpecError(f"{path}: must be an integer >= 2, got {raw!r}")
                return raw
            if f.type.startswith("tuple"):
                if not isinstance(raw, (list, tuple)):
                    raise SpecError(f"{path}: expected a list of 3 values, got {raw!r}")
                return tuple(to_si(v, meta["dim"], f"{path}[{i}]") for i, v in enumerate(raw))
            if meta["dim"] == "":
                if isinstance(raw, bool) or not isinstance(raw, (int, float)):
                    raise SpecError(f"{path}: expected a number, got {raw!r}")
                return float(raw)
            return to_si(raw, meta["dim"], path)
        if "choices" in meta:
            if not isinstance(raw, str):
                raise SpecError(f"{path}: must be one of {', '.join(meta['choices'])}, got {raw!r}")
            return raw
    except UnitError as exc:
        raise SpecError(str(exc)) from None
    if f.type == "bool":
        if not isinstance(raw, bool):
            raise SpecError(f"{path}: expected true or false, got {raw!r}")
        return raw
    if f.type == "int":
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise SpecError(f"{path}: expected an integer, got {raw!r}")
        return raw
    if f.type == "str":
        if not isinstance(raw, str):
            raise SpecError(f"{path}: expected a string, got {raw!r}")
        return raw
    nested = {"ActuatorSpec": ActuatorSpec, "PlateSpec": PlateSpec, "BodySpec | None": BodySpec,
              "BackboneSpec | None": BackboneSpec,
              "TipSpec | None": TipSpec,
              "MediumSpec": MediumSpec, "BaseSpec": BaseSpec, "SimulationSpec": SimulationSpec}
    if f.type in nested:
        return from_table(nested[f.type], raw, path)
    raise SpecError(f"{path}: cannot read {raw!r}")  # pragma: no cover - every field type is handled above


def spec_from_dict(data: dict) -> ArmSpec:
    """Build an ArmSpec from a TOML-shaped dict.

    Top-level `actuator` and `plate` tables are defaults that each segment may override key by key.
    `medium` may be the string "water" or "air", or a table whose `kind` fills in density and viscosity.
    """
    data = dict(data)
    version = data.pop("schema_version", SCHEMA_VERSION)
    if version != SCHEMA_VERSION:
        raise SpecError(f"schema_version: this mjsoft reads version {SCHEMA_VERSION}, got {version!r}")
    shared = {key: data.pop(key) for key in ("actuator", "plate") if key in data}
    for key, value in shared.items():
        if not isinstance(value, dict):
            raise SpecError(f"{key}: expected a table, got {value!r}")
    segments = data.get("segments")
    if not isinstance(segments, list) or not segments:
        raise SpecError("segments: an arm needs at least one [[segments]] table")
    merged = []
    for i, seg in enumerate(segments):
        if not isinstance(seg, dict):
            raise SpecError(f"segments[{i}]: expected a table, got {seg!r}")
        seg = dict(seg)
        for key, default in shared.items():
            own = seg.get(key, {})
            if not isinstance(own, dict):
                raise SpecError(f"segments[{i}].{key}: expected a table, got {own!r}")
            seg[key] = {**default, **own}
        merged.append(seg)
    medium = data.get("medium", "water")
    if isinstance(medium, str):
        medium = {"kind": medium}
    if isinstance(medium, dict):
        kind = medium.get("kind", "water")
        medium = {**MEDIA.get(kind, {}), **medium}
    data["medium"] = medium
    names = [f.name for f in fields(ArmSpec)]
    for key in data:
        if key not in names:
            raise _unknown("", key, names + ["actuator", "plate", "schema_version"])
    if "name" not in data:
        raise SpecError("name: missing (required)")
    if not isinstance(data["name"], str):
        raise SpecError(f"name: expected a string, got {data['name']!r}")
    seg_objs = tuple(from_table(SegmentSpec, seg, f"segments[{i}]") for i, seg in enumerate(merged))
    kwargs: dict[str, Any] = {"name": data["name"], "segments": seg_objs}
    for f in fields(ArmSpec):
        if f.name in ("name", "segments") or f.name not in data:
            continue
        kwargs[f.name] = _convert(f, data[f.name], f.name)
    return ArmSpec(**kwargs)


def load_toml(path: str | Path, build, what: str = "spec"):
    """Read a TOML file and `build(data)` from it; every error, of reading or of a field, names the file."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SpecError(f"{path}: no such {what} file") from None
    except IsADirectoryError:
        raise SpecError(f"{path}: is a folder, not a {what} file") from None
    except OSError as exc:
        raise SpecError(f"{path}: cannot read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not valid TOML ({exc})") from None
    try:
        return build(data)
    except SpecError as exc:
        raise SpecError(f"{path}: {exc}") from None


def load_spec(path: str | Path) -> ArmSpec:
    """Read a spec from TOML. Errors name the file and the field."""
    return load_toml(path, spec_from_dict)


def spec_to_dict(spec: ArmSpec) -> dict:
    """Plain, fully explicit SI dict (no shared defaults), the canonical form for hashing and saving."""
    def kept(obj, f) -> bool:
        # None is absence; a field added later marked omit_at_default leaves out its default, so
        # that adding it changed no existing spec's hash.
        value = getattr(obj, f.name)
        return value is not None and not (f.metadata.get("omit_at_default") and value == f.default)

    def plain(obj):
        if dataclasses.is_dataclass(obj):
            return {f.name: plain(getattr(obj, f.name)) for f in fields(obj) if kept(obj, f)}
        if isinstance(obj, tuple):
            return [plain(v) for v in obj]
        return obj

    out = {"schema_version": SCHEMA_VERSION}
    out.update(plain(spec))
    return out


def save_spec(spec: ArmSpec, path: str | Path) -> None:
    Path(path).write_text(spec_to_toml(spec))


def spec_to_toml(spec: ArmSpec) -> str:
    return tomli_w.dumps(spec_to_dict(spec))


def spec_hash(spec: ArmSpec) -> str:
    """Stable content hash of a spec (SI values), for manifests and cache keys."""
    canonical = json.dumps(spec_to_dict(spec), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def describe_fields(cls=ArmSpec, prefix: str = "") -> list[tuple[str, str, str]]:
    """(field path, SI unit, doc) for every field, for `mjsoft spec --fields` and the README."""
    rows = []
    for f in fields(cls):
        name = f"{prefix}{f.name}"
        meta = f.metadata
        unit = SI_UNIT.get(meta.get("dim", ""), "")
        sub = {"segments": SegmentSpec, "actuator": ActuatorSpec, "plate": PlateSpec, "body": BodySpec,
               "backbone": BackboneSpec,
               "medium": MediumSpec, "base": BaseSpec, "simulation": SimulationSpec, "tip": TipSpec}.get(f.name)
        if sub is not None:
            label = f"{name}[]" if f.name == "segments" else name
            rows.extend(describe_fields(sub, label + "."))
            continue
        if "choices" in meta:
            unit = "|".join(meta["choices"])
        rows.append((name, unit, meta.get("doc", "")))
    return rows
