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
per segment (None: P_qs alone) and the calibration that picks their load states.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

from mjsoft.control.controller import Controller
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


CONTROLLERS: dict[str, ControllerEntry] = {}
LOAD_MODELS: dict[str, LoadModelEntry] = {}


def register_controller(name: str, summary: str, build, replace: bool = False) -> None:
    if name in CONTROLLERS and not replace:
        raise ValueError(f"controller {name!r} is registered already")
    CONTROLLERS[name] = ControllerEntry(name, summary, build)


def register_load_model(name: str, summary: str, build, replace: bool = False) -> None:
    if name in LOAD_MODELS and not replace:
        raise ValueError(f"load model {name!r} is registered already")
    LOAD_MODELS[name] = LoadModelEntry(name, summary, build)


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


def _quasistatic(spec, goal, setup):
    common, own = _split_options(setup.options)
    _refuse_options("quasistatic", own)
    return Quasistatic(spec, goal, hardware=setup.hardware, seed=setup.seed, **common)


def _quasistatic_load(spec, goal, setup):
    common, own = _split_options(setup.options)
    model = own.pop("model", None)
    model_options = {k[6:]: own.pop(k) for k in list(own) if k.startswith("model.")}
    _refuse_options("quasistatic-load", own, "model, model.*, loop, loop.*")
    if model is None or model not in LOAD_MODELS:
        known = ", ".join(sorted(LOAD_MODELS)) or "none registered: the learned load models come with issue 12"
        raise SpecError(f"controllers.quasistatic-load.model: give model=NAME (known: {known}), got {model!r}")
    models, calibrate = LOAD_MODELS[model].build(spec, model_options)
    # 001 calibrates once per arm and keeps the result: one calibration per arm and load model
    # for the whole comparison.
    key = ("calibration", model, json.dumps(model_options, sort_keys=True, default=str), spec_hash(spec))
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


register_controller("curvature-pi", "the baseline: PI on motion-capture curvature, then the pressure loop",
                    _curvature("pi"))
register_controller("curvature-onoff", "on-off on motion-capture curvature (001's board), then the pressure loop",
                    _curvature("on-off"))
register_controller("quasistatic", "P_qs(kappa_goal) per segment, then the pressure loop (no load, no mocap)",
                    _quasistatic)
register_controller("quasistatic-load", "P_qs + P_load(s_hat, kappa_goal) with a load model (model=NAME) "
                    "in the state one calibration chose", _quasistatic_load)
register_controller("lstm-inverse", "003's LSTM inverse model (model=DIR) on tip goals of a three-muscle arm; "
                    "feedback=tip closes the loop on the motion-capture tip", _lstm_inverse)


__all__ = ["CONTROLLERS", "ControllerEntry", "LOAD_MODELS", "LoadModelEntry", "Setup", "label", "make_controller",
           "parse_controllers", "register_controller", "register_load_model"]
