"""The spec: units at the edges, validation that names the field, TOML round trip."""


import pytest
from conftest import MODELS, reference

from mjsoft.spec.arm import (
    SpecError,
    load_spec,
    save_spec,
    spec_from_dict,
    spec_hash,
    spec_to_dict,
    spec_to_toml,
)
from mjsoft.spec.reference import REFERENCE_ARMS
from mjsoft.spec.units import PSI, UnitError, parse_pressure, to_si


def test_units_convert_by_name():
    assert to_si("80 mm", "length") == pytest.approx(0.08)
    assert to_si("12 psi", "pressure") == pytest.approx(12 * 6894.757293168361)
    assert parse_pressure("8psi") == pytest.approx(8 * PSI)
    assert parse_pressure("50 kPa") == pytest.approx(50e3)
    assert to_si(0.25, "length") == 0.25
    assert to_si("1.5e-3 m", "length") == pytest.approx(1.5e-3)


def test_units_refuse_the_wrong_kind():
    with pytest.raises(UnitError, match="width: unit 'psi' is not a length unit"):
        to_si("80 psi", "length", "width")
    with pytest.raises(UnitError, match="cannot read"):
        to_si("eighty mm", "length")


@pytest.mark.parametrize("name", REFERENCE_ARMS)
def test_reference_specs_load_and_round_trip(name, tmp_path):
    spec = reference(name)
    save_spec(spec, tmp_path / "x.toml")
    again = load_spec(tmp_path / "x.toml")
    assert again == spec
    assert spec_hash(again) == spec_hash(spec)


def test_reference_numbers_from_001():
    """001 section IV: 240 mm segments, six plates, 6 mm bore, 1.5 mm wall, 0-12 psi."""
    for name, widths in [("80-65-50", (80, 65, 50)), ("80-65-35", (80, 65, 35)), ("80-50-35", (80, 50, 35))]:
        spec = reference(name)
        assert [round(s.width * 1000) for s in spec.segments] == list(widths)
        for seg in spec.segments:
            assert seg.length == pytest.approx(0.240)
            assert seg.plates == 6 and seg.n_actuators == 2
            assert seg.actuator.inner_diameter == pytest.approx(0.006)
            assert seg.actuator.wall_thickness == pytest.approx(0.0015)
            assert seg.actuator.pressure_rating == pytest.approx(12 * PSI)
            assert seg.actuator.kind == "contracting"


def test_spatial_reference_from_004():
    spec = reference("spatial-2seg")
    assert spec.n_segments == 2
    assert all(s.n_actuators == 3 and s.actuator.kind == "extending" for s in spec.segments)
    assert 0.200 <= spec.rest_length <= 0.270
    assert all(s.width == pytest.approx(0.034) for s in spec.segments)


def base_dict():
    return {
        "name": "t",
        "actuator": {"kind": "contracting", "effective_area": "1 cm^2", "zero_force_strain": 0.3,
                     "passive_stiffness": 14.0, "damping_time": "20 ms", "pressure_rating": "12 psi",
                     "pressure_lag": "0.1 s", "inner_diameter": "6 mm", "wall_thickness": "1.5 mm",
                     "wall_density": 1070},
        "plate": {"thickness": "3 mm", "depth": "12 mm", "margin": "6 mm", "density": 1240},
        "segments": [{"width": "80 mm", "length": "240 mm", "plates": 6, "layout": "planar"},
                     {"width": "50 mm", "length": "240 mm", "plates": 6, "layout": "planar"}],
    }


def test_shared_tables_are_defaults_each_segment_may_override():
    data = base_dict()
    data["segments"][1]["actuator"] = {"pressure_rating": "10 psi"}
    spec = spec_from_dict(data)
    assert spec.segments[0].actuator.pressure_rating == pytest.approx(12 * PSI)
    assert spec.segments[1].actuator.pressure_rating == pytest.approx(10 * PSI)
    assert spec.segments[1].actuator.effective_area == pytest.approx(1e-4)
    assert spec.medium.density == 1000.0 and spec.medium.kind == "water"
    air = spec_from_dict({**base_dict(), "medium": "air"})
    assert air.medium.density == pytest.approx(1.204)


# (edit to the base dict, expected start of the one-line message)
INVALID = [
    (lambda d: d["segments"][1].update(width=-0.05), "segments[1].width: must be > 0 m, got -0.05"),
    (lambda d: d["segments"][0].update(width="80 psi"), "segments[0].width: unit 'psi' is not a length unit"),
    (lambda d: d["segments"][0].update(width="wide"), "segments[0].width: cannot read 'wide'"),
    (lambda d: d["segments"][0].update(plates=1), "segments[0].plates: must be an integer >= 2, got 1"),
    (lambda d: d["segments"][0].update(plates=2.5), "segments[0].plates: must be an integer >= 2, got 2.5"),
    (lambda d: d["segments"][0].update(layout="radial"), "segments[0].layout: must be one of planar, spatial"),
    (lambda d: d["segments"][0].update(widht=0.08), "segments[0].widht: unknown field (did you mean 'width'?)"),
    (lambda d: d["segments"][0].pop("length"), "segments[0].length: missing (required)"),
    (lambda d: d["segments"][0].update(layout="spatial"), "segments[0].actuator_offset: a spatial segment needs"),
    (lambda d: d["segments"][1].update(width="5 mm"), "segments[1].width: actuators 0.009 m thick overlap"),
    (lambda d: d["actuator"].update(zero_force_strain=1.2), "segments[0].actuator.zero_force_strain: must be between 0 and 1"),
    (lambda d: d["actuator"].update(pressure_rating=0), "segments[0].actuator.pressure_rating: must be > 0 Pa, got 0"),
    (lambda d: d["actuator"].update(pressure_rating="12 bar"),
     "segments[0].actuator.pressure_rating: 1.2e+06 Pa (12 bar) is above 2 bar"),
    (lambda d: d["segments"][1].update(actuator={"pressure_rating": "3 bar", "allow_high_rating": "yes"}),
     "segments[1].actuator.allow_high_rating: expected true or false"),
    (lambda d: d["actuator"].update(kind="twisting"), "segments[0].actuator.kind: must be one of contracting, extending"),
    (lambda d: d["actuator"].update(pressure_lag="-1 s"), "segments[0].actuator.pressure_lag: must be > 0 s, got -1"),
    (lambda d: d["plate"].update(density=-3), "segments[0].plate.density: must be >= 0 kg/m^3, got -3"),
    (lambda d: d.update(medium={"kind": "oil"}), "medium.kind: must be one of water, air"),
    (lambda d: d.update(medium={"kind": "water", "current": [0.1, 0]}), "medium.current: must have 3 components"),
    (lambda d: d.update(simulation={"timestep": 0}), "simulation.timestep: must be > 0 s, got 0"),
    (lambda d: d.update(simulation={"integrator": "verlet"}), "simulation.integrator: must be one of"),
    (lambda d: d.update(gravity="yes"), "gravity: expected true or false"),
    (lambda d: d.update(segments=[]), "segments: an arm needs at least one"),
    (lambda d: d.pop("name"), "name: missing (required)"),
    (lambda d: d.update(colour="red"), "colour: unknown field"),
    (lambda d: d.update(base={"pointing": "sideways"}), "base.pointing: must be one of down, up"),
    (lambda d: d["segments"][0].update(length=float("nan")), "segments[0].length: must be a finite number"),
]


@pytest.mark.parametrize("edit,message", INVALID)
def test_invalid_fields_give_one_line_naming_the_field(edit, message):
    data = base_dict()
    edit(data)
    with pytest.raises(SpecError) as info:
        spec_from_dict(data)
    text = str(info.value)
    assert text.startswith(message), text
    assert "\n" not in text


def test_a_rating_above_the_soft_limit_needs_the_override():
    data = base_dict()
    data["segments"][1]["actuator"] = {"pressure_rating": "3 bar"}
    with pytest.raises(SpecError, match=r"segments\[1\].actuator.pressure_rating: 300000 Pa \(3 bar\) is above 2 bar"):
        spec_from_dict(data)
    data["segments"][1]["actuator"]["allow_high_rating"] = True
    spec = spec_from_dict(data)
    assert spec.segments[1].actuator.pressure_rating == 3e5 and spec.segments[0].actuator.pressure_rating == 12 * PSI
    assert "allow_high_rating = true" in spec_to_toml(spec)


def test_file_errors_name_the_file(tmp_path):
    with pytest.raises(SpecError, match="no such spec file"):
        load_spec(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(SpecError, match=r"bad.toml: not valid TOML"):
        load_spec(bad)
    wrong = tmp_path / "wrong.toml"
    wrong.write_text((MODELS / "80.toml").read_text().replace('width = "80 mm"', 'width = "-80 mm"'))
    with pytest.raises(SpecError, match=r"wrong.toml: segments\[0\].width: must be > 0 m, got -0.08"):
        load_spec(wrong)


def test_spec_hash_changes_with_content_and_only_with_content(tmp_path):
    spec = reference("80")
    other = spec.replace(gravity=False)
    assert spec_hash(spec) != spec_hash(other)
    # The same arm written out fully explicit (no shared [actuator] table) and read back: same hash.
    save_spec(spec, tmp_path / "explicit.toml")
    again = load_spec(tmp_path / "explicit.toml")
    assert again == spec and spec_hash(again) == spec_hash(spec)
    # A field added later, at its default, leaves every older spec's hash as it was; set, it counts.
    assert "allow_high_rating" not in spec_to_toml(spec)
    data = spec_to_dict(spec)
    data["segments"][0]["actuator"]["allow_high_rating"] = False
    assert spec_hash(spec_from_dict(data)) == spec_hash(spec)
    data["segments"][0]["actuator"]["allow_high_rating"] = True
    assert spec_hash(spec_from_dict(data)) != spec_hash(spec)
    assert spec.rest_length == pytest.approx(0.24 + spec.segments[0].dead_length)
