"""Controllers by name, so that a task file or `mjsoft compare --controllers` can pick them.

    make_controller("quasistatic", spec, goal, Setup(hardware, seed, {"loop": "pi"}))

Each entry builds a controller from the arm spec, a goal and a `Setup`: the hardware, the run's
seed, options (from `NAME:key=value` on the command line or a task's [options.NAME] table)
and a cache that one comparison shares across its runs (a calibration runs once per arm).
Options every controller takes: `loop` ("on-off" or "pi", the pressure loop) and `loop.KEY`
(its parameters, mjsoft.control.valves); every other key is one of the law's parameters
(mjsoft.control.laws), with a unit where it has one ("0.05 1/m").

Later issues add theirs with `register_controller(name, summary, build)`; load models for
quasistatic-load (001's network, curve and surface fits: issue 12) with
`register_load_model(name, summary, build)`, where build(spec, options) returns one load model
per segment (None: P_qs alone) and the calibration that picks their load states; calibrations
that quasistatic-load can take in place of its load model's (`calibration=NAME`,
`calibration.KEY=VALUE`) with `register_calibration(name, summary, build)`, build(spec, options)
returning a Calibration.

The strain-gauge controllers (`gauges-pi`, `gauges-onoff`: mjsoft.control.gauge_feedback) take,
besides the law's parameters, `gauge=liquid-metal|carbon-elastomer`, `gauge.FIELD=VALUE`,
`units=N` and `calibration.FIELD=VALUE` (`gauge_calibration`); the gauges are calibrated once per
arm for a whole comparison. The calibration `lstm-gauges` is 001's LSTM load-state calibration
on those gauges (mjsoft.experiments.gauge_classify.GaugeLoadCalibration).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from mjsoft.control.controller import Controller
from mjsoft.control.curvature_sensing import CalibrationProtocol, GaugeCalibration, calibrate
from mjsoft.control.gauge_feedback import GaugeCurvatureFeedback
from mjsoft.control.goals import Goal
from mjsoft.control.hardware import Hardware
from mjsoft.control.laws import (
    CurvatureFeedback,
    CurvatureOnOffParams,
    CurvaturePIParams,
    Quasistatic,
    QuasistaticLoad,
)
from mjsoft.control.load import Calibration, LoadCalibration, LoadModel
from mjsoft.sim.strain_gauges import StrainGaugeSpec, preset
from mjsoft.spec.arm import ArmSpec, SpecError, from_table, spec_hash


@dataclass
class Setup:
    """What a controller is built with besides the arm and the goal."""

    hardware: Hardware = field(default_factory=Hardware)
    seed: Any = 0
    options: dict = field(default_factory=dict)
    cache: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ControllerEntry:
    name: str
    summary: str
    build: Callable[[ArmSpec, Goal | None, Setup], Controller]


@dataclass(frozen=True)
class LoadModelEntry:
    name: str
    summary: str
    build: Callable[[ArmSpec, dict], tuple[Sequence[LoadModel | None], Calibration]]


@dataclass(frozen=True)
class CalibrationEntry:
    name: str
    summary: str
    build: Callable[[ArmSpec, dict], Calibration]


CONTROLLERS: dict[str, ControllerEntry] = {}
LOAD_MODELS: dict[str, LoadModelEntry] = {}
CALIBRATIONS: dict[str, CalibrationEntry] = {}


def register_controller(name: str, summary: str, build, replace: bool = False) -> None:
    if name in CONTROLLERS and not replace:
        raise ValueError(f"controller {name!r} is registered already")
    CONTROLLERS[name] = ControllerEntry(name, summary, build)


def register_load_model(name: str, summary: str, build, replace: bool = False) -> None:
    if name in LOAD_MODELS and not replace:
        raise ValueError(f"load model {name!r} is registered already")
    LOAD_MODELS[name] = LoadModelEntry(name, summary, build)


def register_calibration(name: str, summary: str, build, replace: bool = False) -> None:
    """A calibration quasistatic-load can take instead of its load model's own (calibration=NAME):
    build(spec, options) -> a Calibration (mjsoft.control.load)."""
    if name in CALIBRATIONS and not replace:
        raise ValueError(f"calibration {name!r} is registered already")
    CALIBRATIONS[name] = CalibrationEntry(name, summary, build)


def make_controller(name: str, spec: ArmSpec, goal: Goal | None = None, setup: Setup | None = None) -> Controller:
    """The controller registered as `name`, for `spec`, aiming at `goal`."""
    if name not in CONTROLLERS:
        raise SpecError(f"controller {name!r}: unknown (known: {', '.join(sorted(CONTROLLERS))})")
    return CONTROLLERS[name].build(spec, goal, setup if setup is not None else Setup())


def parse_controllers(text: str) -> list[tuple[str, dict]]:
    """'quasistatic,curvature-pi:kp=0.3:loop=pi' -> [(name, options), ...]; values stay strings
    unless they read as numbers (units are converted where the field is known)."""
    out = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            raise SpecError(f"--controllers: empty name in {text!r}")
        name, *pairs = item.split(":")
        options = {}
        for pair in pairs:
            key, sep, value = pair.partition("=")
            if not sep or not key:
                raise SpecError(f"--controllers: {pair!r} in {item!r} is not KEY=VALUE")
            options[key.strip()] = _number(value.strip())
        out.append((name.strip(), options))
    return out


def label(name: str, options: dict) -> str:
    """How a configured controller is named in tables and logs: the name, then its options."""
    return name + "".join(f":{k}={v}" for k, v in sorted(options.items()))


def _number(text: str):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _split_options(options: dict) -> tuple[dict, dict]:
    """(the keyword arguments every controller takes: loop, loop_params; the law's own options)."""
    common, own, loop_params = {}, {}, {}
    for key, value in options.items():
        if key == "loop":
            common["loop"] = value
        elif key.startswith("loop."):
            loop_params[key[5:]] = value
        else:
            own[key] = value
    if loop_params:
        common["loop_params"] = loop_params
    return common, own


def _refuse_options(name: str, own: dict, known: str = "loop, loop.*") -> None:
    if own:
        raise SpecError(f"controllers.{name}.{next(iter(own))}: unknown option (known: {known})")


def _curvature(mode: str):
    name, params_cls = ("curvature-pi", CurvaturePIParams) if mode == "pi" else ("curvature-onoff",
                                                                                 CurvatureOnOffParams)

    def build(spec, goal, setup):
        common, own = _split_options(setup.options)
        params = from_table(params_cls, own, f"controllers.{name}")
        return CurvatureFeedback(spec, goal, mode=mode, hardware=setup.hardware, seed=setup.seed, params=params,
                                 **common)
    return build


def gauge_calibration(spec: ArmSpec, options: dict, path: str, cache: dict | None = None) -> GaugeCalibration:
    """The calibrated gauges an option table describes, calibrated once per arm (and cached).

    Options (each removed from `options`): gauge = liquid-metal | carbon-elastomer (the preset,
    mjsoft.sim.strain_gauges), gauge.FIELD = VALUE (one of StrainGaugeSpec's fields), units = N
    (the seed of the physical sensors, default 0), calibration.FIELD = VALUE (CalibrationProtocol).
    The calibration sweep's own noise is seeded from the units seed (a sweep of those sensors).
    """
    name = options.pop("gauge", "liquid-metal")
    changes = {k[6:]: options.pop(k) for k in list(options) if k.startswith("gauge.")}
    gauge = StrainGaugeSpec.from_table(changes, preset(name), f"{path}.gauge")
    units = options.pop("units", 0)
    if isinstance(units, bool) or not isinstance(units, int) or units < 0:
        raise SpecError(f"{path}.units: the seed of the physical sensors, an integer >= 0, got {units!r}")
    protocol = from_table(CalibrationProtocol, {k[12:]: options.pop(k) for k in list(options)
                                                if k.startswith("calibration.")}, f"{path}.calibration")
    key = ("gauges", spec_hash(spec), json.dumps(gauge.describe(), sort_keys=True), units, repr(protocol))
    if cache is not None and key in cache:
        return cache[key]
    result = calibrate(spec, gauge, units, seed=np.random.SeedSequence(units, spawn_key=(GAUGE_CALIBRATION_KEY,)),
                       protocol=protocol)
    if cache is not None:
        cache[key] = result
    return result


# The calibration sweep's noise stream: spawned from the units seed under this key, apart from
# every run's (compare spawns run seeds from the task seed under goal indices).
GAUGE_CALIBRATION_KEY = 1 << 30


def _gauges(mode: str):
    name, params_cls = ("gauges-pi", CurvaturePIParams) if mode == "pi" else ("gauges-onoff", CurvatureOnOffParams)

    def build(spec, goal, setup):
        common, own = _split_options(setup.options)
        gauges = {k: own.pop(k) for k in list(own)
                  if k in ("gauge", "units") or k.startswith(("gauge.", "calibration."))}
        params = from_table(params_cls, own, f"controllers.{name}")  # a bad option fails before the sweep
        calibration = gauge_calibration(spec, gauges, f"controllers.{name}", setup.cache)
        return GaugeCurvatureFeedback(spec, goal, calibration=calibration, mode=mode, hardware=setup.hardware,
                                      seed=setup.seed, params=params, **common)
    return build


def _quasistatic(spec, goal, setup):
    common, own = _split_options(setup.options)
    _refuse_options("quasistatic", own)
    return Quasistatic(spec, goal, hardware=setup.hardware, seed=setup.seed, **common)


def _quasistatic_load(spec, goal, setup):
    common, own = _split_options(setup.options)
    model = own.pop("model", None)
    model_options = {k[6:]: own.pop(k) for k in list(own) if k.startswith("model.")}
    chosen = own.pop("calibration", None)
    calibration_options = {k[12:]: own.pop(k) for k in list(own) if k.startswith("calibration.")}
    _refuse_options("quasistatic-load", own, "model, model.*, calibration, calibration.*, loop, loop.*")
    if model is None or model not in LOAD_MODELS:
        known = ", ".join(sorted(LOAD_MODELS)) or "none registered: the learned load models come with issue 12"
        raise SpecError(f"controllers.quasistatic-load.model: give model=NAME (known: {known}), got {model!r}")
    models, calibrate = LOAD_MODELS[model].build(spec, model_options)
    if chosen is not None:
        if chosen not in CALIBRATIONS:
            raise SpecError(f"controllers.quasistatic-load.calibration: unknown {chosen!r} "
                            f"(known: {', '.join(sorted(CALIBRATIONS))})")
        calibrate = CALIBRATIONS[chosen].build(spec, calibration_options)
    elif calibration_options:
        raise SpecError(f"controllers.quasistatic-load.calibration.{next(iter(calibration_options))}: "
                        f"give calibration=NAME with it")
    # 001 calibrates once per arm and keeps the result: one calibration per arm, load model and
    # calibration for the whole comparison.
    key = ("calibration", model, json.dumps(model_options, sort_keys=True, default=str), chosen,
           json.dumps(calibration_options, sort_keys=True, default=str), spec_hash(spec))
    if key not in setup.cache:
        setup.cache[key] = calibrate(spec)
    calibration = setup.cache[key]
    if calibration is not None and not isinstance(calibration, LoadCalibration):
        raise TypeError(f"load model {model!r}: its calibration returned {type(calibration).__name__}, "
                        f"not LoadCalibration")
    return QuasistaticLoad(spec, goal, load_models=models, calibration=calibration, hardware=setup.hardware,
                           seed=setup.seed, **common)


def _lstm_inverse(spec, goal, setup):
    """003's inverse model as the controller: model=DIR (a checkpoint of the inverse map),
    feedback=none|tip, gain, limit (m)."""
    from mjsoft.control.tracking import InverseTracker
    from mjsoft.learning.checkpoint import load_checkpoint
    from mjsoft.spec.units import to_si

    own = dict(setup.options)
    path = own.pop("model", None)
    feedback = own.pop("feedback", "none")
    gain = float(own.pop("gain", 0.5))
    limit = to_si(own.pop("limit", 0.02), "length", "controllers.lstm-inverse.limit")
    _refuse_options("lstm-inverse", own, "model, feedback, gain, limit")
    if path is None:
        raise SpecError("controllers.lstm-inverse.model: give model=DIR, a checkpoint of the inverse map "
                        "(mjsoft experiment kinematics writes one: RUN/models/inverse)")
    key = ("kinematic-model", str(path))
    if key not in setup.cache:  # one load per comparison
        setup.cache[key] = load_checkpoint(path)
    model = setup.cache[key]
    if getattr(model, "kind", None) != "kinematics" or model.kmap.name != "inverse":
        raise SpecError(f"controllers.lstm-inverse.model: {path} is not a checkpoint of the inverse map")
    return InverseTracker(spec, model, goal=goal, feedback=feedback, gain=gain, limit=limit,
                          hardware=setup.hardware, seed=setup.seed)


def _lstm_gauges(spec, options):
    from mjsoft.experiments.gauge_classify import GaugeLoadCalibration

    options = dict(options)
    run = options.pop("run", None)
    seed = options.pop("seed", 0)
    log_dir = options.pop("log_dir", "logs")
    if not isinstance(run, str):
        raise SpecError("controllers.quasistatic-load.calibration.run: the folder of `mjsoft experiment gauges` "
                        "(its lstm/ and gauges.json)")
    if options:
        raise SpecError(f"controllers.quasistatic-load.calibration.{next(iter(options))}: unknown option "
                        f"(known: run, seed, log_dir)")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"controllers.quasistatic-load.calibration.seed: an integer >= 0, got {seed!r}")
    return GaugeLoadCalibration(run, seed=seed, log_dir=str(log_dir))


register_calibration("lstm-gauges", "001's LSTM load-state calibration on the arm's strain gauges instead of "
                     "motion capture (calibration.run=DIR of `mjsoft experiment gauges`)", _lstm_gauges)

register_controller("curvature-pi", "the baseline: PI on motion-capture curvature, then the pressure loop",
                    _curvature("pi"))
register_controller("curvature-onoff", "on-off on motion-capture curvature (001's board), then the pressure loop",
                    _curvature("on-off"))
register_controller("gauges-pi", "PI on the curvature of the arm's strain gauges (calibrated once by a sweep), "
                    "then the pressure loop; options gauge=, gauge.*, units=, calibration.*", _gauges("pi"))
register_controller("gauges-onoff", "on-off on the strain gauges' curvature, then the pressure loop", _gauges("on-off"))
register_controller("quasistatic", "P_qs(kappa_goal) per segment, then the pressure loop (no load, no mocap)",
                    _quasistatic)
register_controller("quasistatic-load", "P_qs + P_load(s_hat, kappa_goal) with a load model (model=NAME) "
                    "in the state one calibration chose", _quasistatic_load)
register_controller("lstm-inverse", "003's LSTM inverse model (model=DIR) on tip goals of a three-muscle arm; "
                    "feedback=tip closes the loop on the motion-capture tip", _lstm_inverse)


__all__ = ["CALIBRATIONS", "CONTROLLERS", "CalibrationEntry", "ControllerEntry", "GAUGE_CALIBRATION_KEY", "LOAD_MODELS",
           "LoadModelEntry", "Setup", "gauge_calibration", "label", "make_controller", "parse_controllers",
           "register_calibration", "register_controller", "register_load_model"]
