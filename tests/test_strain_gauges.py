"""The strain-gauge model (mjsoft.sim.strain_gauges) against closed forms: the liquid-metal law, a
first-order lag, a play operator, its noise and drift statistics, its sampling, and the arm's
own geometry (an arc's side lengths)."""

import numpy as np
import pytest
from conftest import reference

from mjsoft.build.generator import arm_mjcf
from mjsoft.logs import LogReader, LogWriter, Recorder
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import CommandTable, rollout
from mjsoft.sim.strain_gauges import (
    CARBON_ELASTOMER,
    LIQUID_METAL,
    GaugeChannels,
    GaugeUnits,
    StrainGauges,
    StrainGaugeSpec,
    strains_of_states,
)
from mjsoft.spec.arm import SpecError

IDEAL = LIQUID_METAL.replace(noise=0.0, hysteresis=0.0, drift=0.0, lag=0.0)


def readings(spec, strains, dt=0.008, seed=0, units=None):
    """Feed (steps, n) strains at k dt; the sample (time, reading) seen after each feed."""
    n = strains.shape[1]
    channels = GaugeChannels(spec, units or GaugeUnits.ideal(n), np.random.default_rng(seed))
    out = [channels.feed(k * dt, e) for k, e in enumerate(strains)]
    return np.array([t for t, _ in out]), np.array([r for _, r in out])


def test_an_ideal_liquid_metal_gauge_reads_the_square_of_its_stretch():
    e = np.linspace(-0.25, 0.1, 50)[:, None]
    _, r = readings(IDEAL.replace(sample_rate=1 / 0.008), e)
    # An incompressible channel: R / R0 = (1 + e)^2.
    assert np.allclose(r[:, 0], (1 + e[:, 0]) ** 2 - 1, rtol=0, atol=1e-15)


def test_the_lag_is_first_order():
    spec = IDEAL.replace(lag=0.2, quadratic=0.0, gauge_factor=3.0, sample_rate=125.0)
    dt, steps = 0.008, 200
    e = np.full((steps, 1), 0.05)
    e[0] = 0.0  # settled at zero, then a step
    t, r = readings(spec, e, dt)
    expected = 3.0 * 0.05 * (1 - np.exp(-t / 0.2))
    assert np.allclose(r[:, 0], expected, rtol=0, atol=1e-12)


def test_hysteresis_is_a_play_of_its_width():
    h = 0.01
    spec = IDEAL.replace(hysteresis=h, quadratic=0.0, gauge_factor=1.0, sample_rate=125.0)
    up = np.linspace(0.0, 0.1, 101)
    e = np.concatenate([up, up[::-1][1:]])[:, None]
    channels = GaugeChannels(spec, GaugeUnits.ideal(1), np.random.default_rng(0))
    channels._play_start[:] = 0.0  # start in the middle of the loop, for the closed form
    r = np.array([channels.feed(k * 0.008, x)[1][0] for k, x in enumerate(e)])
    rising, falling = r[:101], r[100:][::-1]
    middle = slice(30, 70)
    # Rising, the reading trails by h/2; falling it leads by h/2: a loop h wide at every strain.
    assert np.allclose(rising[middle], up[middle] - h / 2, atol=1e-15)
    assert np.allclose(falling[middle], up[middle] + h / 2, atol=1e-15)
    # At the reversal it holds until the strain has come back by h.
    hold = np.flatnonzero(np.abs(r[100:] - r[100]) < 1e-15)
    assert len(hold) == 11  # 0.01 of strain at 0.001 a step: ten steps and the turn itself


def test_noise_and_drift_have_their_size_and_are_seeded():
    spec = LIQUID_METAL.replace(lag=0.0, hysteresis=0.0, sample_rate=125.0)
    e = np.zeros((20_000, 4))
    _, a = readings(spec, e, seed=7)
    _, b = readings(spec, e, seed=7)
    _, c = readings(spec, e, seed=8)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    offset = a.mean(axis=0)
    assert np.all(np.abs(offset) <= spec.gauge_factor * spec.drift)
    assert np.allclose(a.std(axis=0), spec.gauge_factor * spec.noise, rtol=0.03)
    # The drift is a constant of the run: the first and second halves agree to the noise's mean.
    assert np.allclose(a[:10_000].mean(0), a[10_000:].mean(0), atol=5 * spec.gauge_factor * spec.noise / 100)


def test_samples_are_taken_on_the_readout_grid():
    spec = IDEAL.replace(sample_rate=100.0)
    t, _ = readings(spec, np.zeros((30, 1)), dt=0.008)
    taken = np.unique(t)
    # The first step at or after each 10 ms instant: 125 Hz of steps give 100 Hz less none.
    assert np.allclose(taken[:10], [0.0, 0.016, 0.024, 0.032, 0.040, 0.056, 0.064, 0.072, 0.080, 0.096])


def test_the_physical_sensors_come_from_their_own_seed():
    a, b = GaugeUnits.draw(CARBON_ELASTOMER, 6, 3), GaugeUnits.draw(CARBON_ELASTOMER, 6, 3)
    assert np.array_equal(a.gain, b.gain) and np.array_equal(a.zero, b.zero)
    assert np.all(np.abs(a.gain - 1) <= CARBON_ELASTOMER.gauge_factor_spread)
    assert np.all(np.abs(a.zero) <= CARBON_ELASTOMER.zero_spread)
    assert not np.array_equal(a.gain, GaugeUnits.draw(CARBON_ELASTOMER, 6, 4).gain)


@pytest.mark.parametrize("changes,message", [
    ({"noise": -1e-3}, "gauge.noise: must be >= 0"),
    ({"sample_rate": 0.0}, "gauge.sample_rate: must be > 0 Hz"),
    ({"lag": float("nan")}, "gauge.lag: must be a finite number"),
])
def test_bad_parameters_are_refused_naming_the_field(changes, message):
    with pytest.raises(SpecError, match=message):
        LIQUID_METAL.replace(**changes)


def test_a_table_changes_a_preset_with_units():
    spec = StrainGaugeSpec.from_table({"lag": "50 ms", "noise": 2e-3}, CARBON_ELASTOMER)
    assert spec.lag == 0.05 and spec.noise == 2e-3 and spec.gauge_factor == CARBON_ELASTOMER.gauge_factor
    with pytest.raises(SpecError, match=r"gauge.nois: unknown field \(did you mean 'noise'"):
        StrainGaugeSpec.from_table({"nois": 1e-3})


def test_the_gauges_read_the_sides_of_an_arc():
    """Without gravity a pressurized segment is a circular arc: its sides at +-o are s (1 -+ kappa o)
    long, so the gauges' strains give its curvature back, kappa_g = (e_b - e_a) / ((2 + e_a + e_b) o).
    On the plate chain (hinges turning theta per interval of length d) a side's fibre is what its
    fixed tendon measures, d - x theta per interval, so kappa_g = theta / d, while the arc fitted
    through the plate centres (the midpoints of the hinge polygon's edges) has
    kappa = 2 tan(theta / 2) / d: kappa_g = kappa theta / (2 tan(theta / 2))."""
    spec = reference("80-65-50").replace(gravity=False)
    sim = ArmSim(spec)
    gauges = StrainGauges(sim, IDEAL, GaugeUnits.ideal(sim.n_actuators), np.random.default_rng(0))
    assert np.array_equal(gauges.strains(), np.zeros(6))  # the straight reference pose
    sim.set_pressure(0, 0, spec.segments[0].actuator.pressure_rating * 0.7)
    sim.settle()
    e = gauges.strains()
    assert np.allclose(gauges.update()[1], (1 + e) ** 2 - 1, atol=1e-15)
    shapes = sim.segment_shapes()
    o = spec.segments[0].offset
    ea, eb = e[sim.actuator_index(0, 0)], e[sim.actuator_index(0, 1)]
    kappa = (eb - ea) / ((2 + ea + eb) * o)
    theta = shapes.curvature[0] * shapes.arc_length[0] / (spec.segments[0].plates - 1)
    assert kappa == pytest.approx(shapes.curvature[0] * theta / (2 * np.tan(theta / 2)), rel=1e-4)
    assert kappa != pytest.approx(shapes.curvature[0], rel=3e-4)  # theta is large enough to tell
    assert (2 + ea + eb) / 2 * sim.tendon_rest_lengths()[0] == pytest.approx(shapes.arc_length[0], rel=2e-3)
    assert np.abs(e[2:]).max() < 1e-3 < 0.1 < abs(ea)  # the unpressurized segments stay nearly straight


def test_a_logged_state_stream_gives_the_strains_the_run_had(tmp_path):
    spec = reference("80-65-35")
    sim = ArmSim(spec)
    dt, steps = sim.model.opt.timestep, 150
    commands = np.zeros((steps + 1, sim.n_actuators))
    commands[:, sim.actuator_index(1, 0)] = np.linspace(0, spec.segments[1].actuator.pressure_rating, steps + 1)
    writer = LogWriter(tmp_path / "run.mcap", spec=spec, mjcf=arm_mjcf(spec), command="test")
    online = []
    rollout(sim, CommandTable(commands, range(sim.n_actuators), sim.n_actuators, dt), steps=steps,
            recorder=Recorder(sim, writer), sample_at=range(steps + 1),
            on_sample=lambda j: online.append(sim.tendon_lengths() / sim.tendon_rest_lengths() - 1))
    writer.close()
    states = LogReader(tmp_path / "run.mcap").states()
    times, replayed = strains_of_states(ArmSim(spec), states.state, states.state_spec)
    assert len(replayed) == steps + 1
    assert np.allclose(times, np.arange(steps + 1) * dt, atol=1e-12)
    assert np.allclose(replayed, np.array(online), rtol=0, atol=1e-13)
