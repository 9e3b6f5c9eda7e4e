"""Underwater tasks in dm_control's suite style: reach and pick_place, and the same through Gymnasium.

    env = mjsoft.envs.load("pick_place", seed=0)          # a dm_control.rl.control.Environment
    step = env.reset()
    step = env.step(action)                               # action: mjsoft.envs.base

- `physics.py`  ArmPhysics: dm_control Physics over an ArmSim, named readings, stepped through
                mjsoft.sim.rollout (the one rollout loop: checks and recording)
- `arena.py`    the task scenes (tank, gripper, object, cup, target) attached to the arm's MjSpec
- `base.py`     what every task shares (episode seeds, randomized arms, actions, success timing)
- `reach.py`, `pick_place.py`   the tasks (their docstrings state observation, action, reward,
                success, control rate and time limit)
- `tip_control.py`, `expert.py` the expert policies, from the project's models
- `episodes.py` run a policy for N seeded episodes, logging each to MCAP (mjsoft run-task)
- `gym.py`      Gymnasium environments mjsoft/Reach-v0 and mjsoft/PickPlace-v0 (extra [gym])
"""

from __future__ import annotations

from mjsoft.errors import UsageError
from mjsoft.spec.arm import ArmSpec

DEFAULT_ARMS = {"reach": "80-65-50", "pick_place": "spatial-2seg"}
TASK_NAMES = tuple(DEFAULT_ARMS)
POLICY_NAMES = ("expert", "random", "zero")  # mjsoft.envs.expert.make_policy


def task_class(task_name: str):
    from mjsoft.envs.pick_place import PickPlace
    from mjsoft.envs.reach import Reach

    classes = {"reach": Reach, "pick_place": PickPlace}
    name = task_name.replace("-", "_")
    if name not in classes:
        raise UsageError(f"task: must be one of {', '.join(TASK_NAMES)}, got {task_name!r}")
    return classes[name]


def make_task(task_name: str, arm: str | ArmSpec | None = None, medium: str = "water", seed=None,
              randomize_arm=False, **kwargs):
    """The task object of `task_name` over `arm` (a reference arm name, a TOML path or an ArmSpec).

    With the task's default arm the physics step is the task's `default_timestep` (checked for
    that arm) unless `timestep=` says otherwise; any other arm keeps its spec's step.
    """
    from mjsoft.spec.arm import MediumSpec
    from mjsoft.spec.reference import load_arm

    cls = task_class(task_name)
    if arm is None and cls.default_timestep is not None:
        kwargs.setdefault("timestep", cls.default_timestep)
    spec = arm if isinstance(arm, ArmSpec) else load_arm(arm or DEFAULT_ARMS[cls.name])
    if medium != spec.medium.kind:
        spec = spec.replace(medium=MediumSpec.named(medium))
    if cls.name == "pick_place" and not all(s.layout == "spatial" for s in spec.segments):
        raise UsageError(f"--arm: pick_place needs a spatial arm (three-chamber segments, e.g. spatial-2seg); "
                         f"{spec.name} is planar")
    return cls(spec, seed=seed, randomize_arm=randomize_arm, **kwargs)


def load(task_name: str, arm: str | ArmSpec | None = None, medium: str = "water", seed=None,
         randomize_arm=False, **kwargs):
    """A dm_control Environment of a task (see the task modules for what it observes and rewards).

    arm: a reference arm, a TOML path or an ArmSpec (default: 80-65-50 for reach, spatial-2seg
    for pick_place); medium: "water" or "air"; seed: the task's random stream (episode seeds);
    randomize_arm: True (mjsoft.spec.variation's default spread) or a Variation, a new arm each episode.
    """
    from mjsoft.envs.base import environment

    return environment(make_task(task_name, arm, medium, seed, randomize_arm, **kwargs))


__all__ = ["DEFAULT_ARMS", "POLICY_NAMES", "TASK_NAMES", "load", "make_task", "task_class"]
