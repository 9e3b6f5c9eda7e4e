"""Sweep protocol, sampling and noise (mjsoft.experiments.sweeps, mjsoft.sim.schedules.Ramp)."""

from __future__ import annotations

import numpy as np
import pytest

from mjsoft.build.generator import arm_mjcf
from mjsoft.experiments.sweeps import (
    NO_NOISE,
    SensorNoise,
    SweepProtocol,
    run_sweep,
    sample_steps,
    samples_from_log,
    samples_from_states,
)
from mjsoft.logs import LogReader, LogWriter
from mjsoft.logs.replay import check
from mjsoft.sim.arm_sim import SimulationUnstable
from mjsoft.sim.schedules import Ramp
from mjsoft.spec.actuator import free_strain
from mjsoft.spec.arm import MediumSpec, SimulationSpec, SpecError, from_table
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import PSI


def in_air(name, **changes):
    return load_arm(name).replace(medium=MediumSpec.named("air"), **changes)


# --- the schedule ---------------------------------------------------------------------------------


def test_ramp_commands_follow_the_piecewise_schedule():
    ramp = Ramp(peak=10.0, ramp_time=2.0, hold_time=1.0, down=True, rest_time=0.5)
    t = np.array([0.0, 0.5, 1.0, 2.5, 3.0, 3.5, 4.5, 5.5, 9.0])
    expected = [0.0, 0.0, 2.5, 10.0, 10.0, 10.0, 5.0, 0.0, 0.0]
    assert np.allclose(ramp.commands(t), expected, atol=1e-12)
    assert ramp.command(4.5) == pytest.approx(5.0)
    assert ramp.duration == pytest.approx(5.5)
    assert ramp.active == (0.5, 5.5)
    up_only = Ramp(peak=10.0, ramp_time=2.0, down=False)
    assert np.allclose(up_only.commands([1.0, 2.0, 7.0]), [5.0, 10.0, 10.0])


def test_protocol_reads_from_a_table_with_units_and_names_bad_fields():
    p = from_table(SweepProtocol, {"ramp_time": "8 s", "peak": "12 psi", "samples": 100, "down": True}, "protocol")
    assert p.ramp_time == 8.0 and p.samples == 100 and p.down
    assert p.ramp(12 * PSI).peak == pytest.approx(12 * PSI)
    with pytest.raises(SpecError, match=r"protocol.peak: 82737.1 Pa \(12 psi\) is above the actuator's pressure rating"):
        p.ramp(10 * PSI)
    assert SweepProtocol().ramp(5.0).peak == 5.0  # peak 0: the actuator's rating
    with pytest.raises(SpecError, match=r"protocol.samples: expected an integer"):
        from_table(SweepProtocol, {"samples": 10.5}, "protocol")
    with pytest.raises(SpecError, match=r"protocol.samples: must be an integer >= 2"):
        from_table(SweepProtocol, {"samples": 1}, "protocol")
    with pytest.raises(SpecError, match=r"protocol.ramp_tme: unknown field \(did you mean 'ramp_time'"):
        from_table(SweepProtocol, {"ramp_tme": 3}, "protocol")
    with pytest.raises(SpecError, match=r"noise.marker"):
        from_table(SensorNoise, {"marker": "1 psi"}, "noise")


def test_samples_are_evenly_spaced_to_within_a_step_and_refuse_what_does_not_fit():
    ramp = SweepProtocol(rest_time=1.0, ramp_time=8.0, samples=100).ramp(1.0)
    total, steps = sample_steps(ramp, 0.008, 100)
    assert total == 1125 and steps[0] == 125 and steps[-1] == 1125
    gaps = np.diff(steps)
    assert gaps.min() >= 10 and gaps.max() <= 11  # 1000 steps / 99 intervals
    with pytest.raises(SpecError, match="protocol.samples"):
        sample_steps(SweepProtocol(ramp_time=0.1, samples=100).ramp(1.0), 0.008, 100)


# --- physics and sampling of one sweep -------------------------------------------------------------


def discretized_free_bend(seg, f: float) -> tuple[float, float, float]:
    """Hinge angle, fitted curvature and arc length of an unloaded segment of mjsoft's plate chain
    with actuator 0 at free strain f and actuator 1 at rest length (no force in either).

    The geometry of mjsoft.build.layout / mjsoft.build.generator, worked out by hand: plates a = h/2 either side of
    each joint (h the plate spacing), a slide e then a hinge theta at the joint, and each actuator,
    at x = s d (s = +1 for actuator 0, -1 for actuator 1), a fixed tendon changing length by
    e - s d theta per interval: e - d theta = h f and e + d theta = 0. Equal intervals put the
    plates on a circle, with a chord c = |(a sin theta, a + e + a cos theta)| per interval angle
    theta, so the circle fit gives 2 sin(theta/2) / c exactly.
    """
    d, n = seg.offset, seg.plates - 1
    h = seg.length / n
    a = h / 2
    theta, e = -h * f / (2 * d), h * f / 2
    kappa = 2 * np.sin(theta / 2) / np.hypot(a * np.sin(theta), a + e + a * np.cos(theta))
    return float(theta), float(kappa), float(n * theta / kappa)


@pytest.mark.parametrize("arm", ["80", "35"])
def test_quasistatic_end_of_a_sweep_matches_the_unloaded_closed_form(arm):
    # One segment without gravity, held at the peak: actuator 0 sits at its free strain f
    # (F_P + F_E = 0), actuator 1 at rest length. A continuum segment then bends to
    # kappa = -f / (w (1 + f/2)) with centre-line length L (1 + f/2). mjsoft's segment is a chain
    # of plates whose actuators change length exactly as the continuum's fibres do (per interval,
    # slide - x * bend), but whose plates, fitted with a circle, give tan(theta/2) / (theta/2) of
    # the continuum's curvature (theta the hinge angle): 0.12 % for 80 mm, 0.64 % for 35 mm at
    # 12 psi. So the sweep must match the chain's own closed form (to the settling left after
    # the hold) and differ from the continuum by that much.
    spec = in_air(arm, gravity=False)
    seg = spec.segments[0]
    s = run_sweep(spec, [0], SweepProtocol(rest_time=0.2, ramp_time=3.0, hold_time=3.0, samples=40), NO_NOISE, 0)
    p = s.pressure[-1, 0]
    f = free_strain(p, seg.actuator)
    assert p == pytest.approx(seg.actuator.pressure_rating, rel=1e-6)  # lag has caught up after the hold
    theta, kappa_chain, arc_chain = discretized_free_bend(seg, f)
    assert s.curvature_true[-1, 0] == pytest.approx(kappa_chain, rel=1e-6)
    assert s.arc_length_true[-1, 0] == pytest.approx(arc_chain, rel=1e-6)
    kappa_continuum = -f / (2 * seg.offset * (1 + f / 2))
    discretization = np.tan(theta / 2) / (theta / 2) - 1
    assert s.curvature_true[-1, 0] / kappa_continuum - 1 == pytest.approx(discretization, rel=0.1)
    assert s.arc_length_true[-1, 0] == pytest.approx(seg.length * (1 + f / 2), rel=discretization)
    # The command is the schedule; on a ramp of rate r the first-order supply lag tau leaves the
    # actual pressure r * tau behind, plus r * dt / 2 because each step holds the command it starts
    # with (the command sampled at t is the one held over the coming step).
    ramp = SweepProtocol(rest_time=0.2, ramp_time=3.0, hold_time=3.0).ramp(seg.actuator.pressure_rating)
    assert np.allclose(s.command[:, 0], ramp.commands(s.time), rtol=0, atol=1e-6 * p)
    mid = np.flatnonzero((s.time > 1.5) & (s.time < 3.0))
    rate = seg.actuator.pressure_rating / 3.0
    lag = seg.actuator.pressure_lag + spec.simulation.timestep / 2
    assert np.allclose(s.command[mid, 0] - s.pressure[mid, 0], rate * lag, rtol=0.005)


def test_noise_has_the_stated_size():
    spec = in_air("80-65-50")
    noise = SensorNoise(marker=0.15e-3, pressure=250.0, pressure_offset=350.0)
    protocol = SweepProtocol(rest_time=0.5, ramp_time=3.0, samples=100)
    residual_p, residual_k, offsets = [], [], []
    for seed in range(4):
        s = run_sweep(spec, [0], protocol, noise, seed)
        e = s.sensor - s.pressure
        offsets.append(e.mean(axis=0))
        residual_p.append(e - e.mean(axis=0))
        residual_k.append(s.curvature - s.curvature_true)
    residual_p, residual_k, offsets = np.concatenate(residual_p), np.concatenate(residual_k), np.array(offsets)
    assert residual_p.std() == pytest.approx(250.0, rel=0.06)
    assert np.all(np.abs(offsets) <= 350.0 + 4 * 250.0 / np.sqrt(100))
    # Least squares on plates at z_j: for a nearly straight segment the fitted curvature is twice the
    # quadratic coefficient of x(z), whose variance is sigma^2 [(Z^T Z)^-1]_22 with Z = [1, z, z^2].
    z = np.linspace(0.0, spec.segments[0].length, spec.segments[0].plates)
    zz = np.stack([np.ones_like(z), z, z * z], axis=1)
    expected = 2 * 0.15e-3 * np.sqrt(np.linalg.inv(zz.T @ zz)[2, 2])
    assert residual_k.std(axis=0) == pytest.approx([expected] * 3, rel=0.12)
    clean = run_sweep(spec, [0], protocol, NO_NOISE, 0)
    assert np.array_equal(clean.sensor, clean.pressure) and np.array_equal(clean.curvature, clean.curvature_true)


def test_same_seed_same_sweep_and_logging_changes_nothing(tmp_path):
    spec = in_air("80-65-35")
    protocol = SweepProtocol(rest_time=0.5, ramp_time=2.0, samples=30)
    a = run_sweep(spec, [0], protocol, SensorNoise(), 7)
    b = run_sweep(spec, [0], protocol, SensorNoise(), 7)
    assert a.equal(b)
    assert not a.equal(run_sweep(spec, [0], protocol, SensorNoise(), 8))
    path = tmp_path / "sweep.mcap"
    with LogWriter(path, spec=spec, mjcf=arm_mjcf(spec), command="test", config={}, seed=7) as writer:
        logged = run_sweep(spec, [0], protocol, SensorNoise(), 7, writer=writer)
    assert logged.equal(a)  # the Recorder and its forward passes do not touch the trajectory
    assert samples_from_log(path).equal(a)  # the log holds the samples bit for bit
    # The state stream holds every step, 0..312, and the samples follow from it alone.
    state = LogReader(path).arrays("/mujoco/state")
    assert np.allclose(state["time"], np.arange(313) * 0.008, rtol=0, atol=1e-12)
    steps = np.rint(a.time / 0.008).astype(int)
    assert np.array_equal(state["act"][steps], a.pressure)
    # Each row's controls are the command that drove the step into it: the sample's command one row on.
    assert np.array_equal(state["ctrl"][steps[:-1] + 1], a.command[:-1])
    assert samples_from_states(path, [0], protocol, SensorNoise(), 7).equal(a)
    assert not samples_from_states(path, [0], protocol, SensorNoise(), 8).equal(a)
    # ...and the state stream follows from the attached spec and the logged controls (replay --check).
    result = check(path)
    assert result.model_identical and result.rows == 313 and result.largest == 0.0


def test_all_segments_together_bend_every_segment():
    spec = in_air("80-65-50")
    s = run_sweep(spec, [0, 1, 2], SweepProtocol(rest_time=0.5, ramp_time=2.0, samples=20), NO_NOISE, 0)
    assert np.all(s.command[-1, [0, 2, 4]] > 0) and np.all(s.command[-1, [1, 3, 5]] == 0)
    assert np.all(s.curvature_true[-1] > 0.5)


def test_an_unstable_sweep_raises_naming_when_and_its_log_keeps_the_states(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working directory
    # RK4 at the reference 8 ms step: explicit in the joint damping, whose rate on the light plates
    # (c/m ~ 4,200 1/s) is far beyond its stability limit (2.8 / dt = 350 1/s): it diverges at once.
    spec = in_air("80-65-50", simulation=SimulationSpec(timestep=0.008, integrator="rk4"))
    path = tmp_path / "unstable.mcap"
    writer = LogWriter(path, spec=spec, mjcf=arm_mjcf(spec), command="test")
    with pytest.raises(SimulationUnstable, match=r"mjWARN_BADQACC between t = 0.000 and 0.248 s"):
        run_sweep(spec, [0], SweepProtocol(rest_time=0.5, ramp_time=2.0, samples=20), NO_NOISE, 0, writer=writer)
    writer.close()
    # The log holds every step up to the check that caught it (the 32nd state): the first at rest,
    # the last diverged. How a diverged state prints is MuJoCo's business (NaN on 4.0, ~1e148 on
    # 4.1), so "diverged" is read as "not below 1e10", which a NaN fails too.
    state = LogReader(path).arrays("/mujoco/state")
    assert np.allclose(state["time"], np.arange(32) * 0.008, rtol=0, atol=1e-12)
    assert np.all(state["qvel"][0] == 0.0)
    assert not np.all(np.abs(state["qvel"][-1]) < 1e10)


def test_bad_segment_or_actuator_is_named():
    spec = in_air("80-65-50")
    with pytest.raises(SpecError, match="segments: 80-65-50 has segments 0..2, got 3"):
        run_sweep(spec, [3], SweepProtocol(), NO_NOISE, 0)
    with pytest.raises(SpecError, match="protocol.actuator"):
        run_sweep(spec, [0], SweepProtocol(actuator=2), NO_NOISE, 0)
