"""The tasks as Gymnasium environments: mjsoft/Reach-v0 and mjsoft/PickPlace-v0 (pip install 'mjsoft[gym]').

    import gymnasium, mjsoft.envs.gym
    env = gymnasium.make("mjsoft/PickPlace-v0")
    obs, info = env.reset(seed=3)

A thin adapter over the dm_control environment (mjsoft.envs.load), not Shimmy: Shimmy's
dm_control wrapper imports Gymnasium's MuJoCo renderer (and registers every dm_control suite
environment) on import, and this adapter is a page. Observations are a Dict of float32 Boxes,
the same keys as the dm_control observation; the action is a float32 Box [0, 1]^n.
`reset(seed=s)` runs the episode of seed s (the same layout and arm as `mjsoft run-task
--seed s`). An episode ends `terminated` on success, `truncated` at the time limit.
info: {"success", "seconds_to_success", "episode_seed"} (and "slips" for pick_place).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mjsoft.envs import make_task
from mjsoft.envs.base import environment

ENV_IDS = {"mjsoft/Reach-v0": "reach", "mjsoft/PickPlace-v0": "pick_place"}


class ArmTaskEnv(gym.Env):
    """Gymnasium view of a mjsoft task (mjsoft.envs.reach / pick_place)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task: str = "reach", arm=None, medium: str = "water", randomize_arm: bool = False,
                 render_mode: str | None = None):
        self.task = make_task(task, arm, medium, seed=None, randomize_arm=randomize_arm)
        self.env = environment(self.task)
        self.render_mode = render_mode
        a = self.env.action_spec()
        self.action_space = spaces.Box(low=a.minimum.astype(np.float32), high=a.maximum.astype(np.float32),
                                       dtype=np.float32)
        self.observation_space = spaces.Dict({
            key: spaces.Box(-np.inf, np.inf, shape=spec.shape, dtype=np.float32)
            for key, spec in self.env.observation_spec().items()})

    def _obs(self, time_step) -> dict:
        return {k: np.asarray(v, dtype=np.float32) for k, v in time_step.observation.items()}

    def _info(self) -> dict:
        info = {"success": self.task.success, "seconds_to_success": self.task.seconds_to_success,
                "episode_seed": self.task.episode_seed}
        if hasattr(self.task, "slips"):
            info["slips"] = self.task.slips
        return info

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        # Without a seed, the next episode seed comes from Gymnasium's np_random (seeded once by
        # the first reset(seed=...)), so a seeded sequence of resets is reproducible.
        self.task.seed_next_episode(seed if seed is not None else int(self.np_random.integers(0, 2**31 - 1)))
        return self._obs(self.env.reset()), self._info()

    def step(self, action):
        time_step = self.env.step(action)
        terminated = bool(time_step.last() and self.task.success)
        truncated = bool(time_step.last() and not terminated)
        return self._obs(time_step), float(time_step.reward or 0.0), terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self.env.physics.render(height=480, width=640)


def register() -> None:
    """Register mjsoft/Reach-v0 and mjsoft/PickPlace-v0 (done on import; idempotent)."""
    for env_id, task in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ArmTaskEnv, kwargs={"task": task},
                         max_episode_steps=None)


register()
