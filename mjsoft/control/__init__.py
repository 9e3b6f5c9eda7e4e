"""Controllers: a goal and an observation in, a pressure command per actuator out (001 IV-A, IV-C, IV-D).

    from mjsoft.control import Goal, make_controller
    controller = make_controller("quasistatic", spec, Goal(curvature=(1.0, 0.5, 0.0)))
    rollout(sim, controller, 10.0)

Modules: hardware (sensors, motion capture, valve board timing), valves (the pressure loop),
goals (curvature or tip goals, IK), safety (the bounds on every command), controller (the one
interface), laws (curvature feedback, quasistatic, quasistatic plus load), load (the load-model
protocol and calibration), registry (controllers by name), log (their MCAP channels).
"""

from mjsoft.control.controller import Controller
from mjsoft.control.goals import Goal, ResolvedGoal
from mjsoft.control.hardware import DATASET_NOISE, Hardware, Readings
from mjsoft.control.laws import CurvatureFeedback, Quasistatic, QuasistaticLoad
from mjsoft.control.load import Calibration, LoadCalibration, LoadModel
from mjsoft.control.registry import Setup, make_controller, register_controller, register_load_model

__all__ = ["Calibration", "Controller", "CurvatureFeedback", "DATASET_NOISE", "Goal", "Hardware", "LoadCalibration",
           "LoadModel", "Quasistatic", "QuasistaticLoad", "Readings", "ResolvedGoal", "Setup", "make_controller",
           "register_controller", "register_load_model"]
