"""Run a policy on a task for N seeded episodes, each logged to MCAP; the summary `mjsoft run-task` prints.

Episode k has seed `seed + k`: its layout (and, with a randomized arm, its arm) come from that
seed alone, so any one episode can be rerun by itself. Each episode's log has the task scene's
exact model (model.mjb), so `mjsoft replay --check` re-simulates it, object and gripper included.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mjsoft.envs.base import environment
from mjsoft.envs.expert import make_policy
from mjsoft.logs import LogWriter, Recorder


@dataclass(frozen=True)
class EpisodeResult:
    seed: int
    success: bool
    seconds_to_success: float | None
    object_to_cup_m: float | None  # pick_place only
    final_distance_m: float | None  # reach only: tip to target at the end
    slips: int | None
    steps: int
    log: str | None

    def as_json(self) -> dict:
        out = {"seed": self.seed, "success": self.success, "seconds_to_success": self.seconds_to_success,
               "object_to_cup_m": self.object_to_cup_m}
        if self.final_distance_m is not None:
            out["final_distance_m"] = self.final_distance_m
        if self.slips is not None:
            out["slips"] = self.slips
        out["log"] = self.log
        return out


def run_episodes(task, policy_name: str, episodes: int, seed: int = 0, log_dir: str | Path | None = "logs",
                 progress=None, on_episode=None) -> list[EpisodeResult]:
    """Run `episodes` episodes of `task` (an ArmTask) with the named policy; logs under `log_dir`."""
    env = environment(task)
    policy = make_policy(policy_name, task, env.action_spec(), seed)
    results = []
    for k in range(episodes):
        episode_seed = seed + k
        task.seed_next_episode(episode_seed)
        step = env.reset()
        writer = recorder = None
        if log_dir is not None:
            sim = env.physics.arm
            path = Path(log_dir) / f"run-task-{task.name}-{policy_name}-seed{episode_seed}.mcap"
            writer = LogWriter(path, spec=sim.spec, mjcf=task.scene_xml(), command="run-task", seed=episode_seed,
                               config={"task": task.name, "policy": policy_name, "arm": task.nominal.name,
                                       "randomized_arm": task.variation is not None, "layout": repr(task.layout)},
                               model=sim.model)
            recorder = Recorder(sim, writer)
        env.physics.recorder = recorder
        steps = 0
        try:
            while not step.last():
                step = env.step(policy(step))
                steps += 1
        except BaseException:
            if writer is not None:
                writer.abandon()
            raise
        finally:
            env.physics.recorder = None
        result = EpisodeResult(
            seed=episode_seed, success=task.success, seconds_to_success=task.seconds_to_success,
            object_to_cup_m=task.object_to_cup(env.physics) if task.name == "pick_place" else None,
            final_distance_m=task.distance(env.physics) if task.name == "reach" else None,
            slips=getattr(task, "slips", None), steps=steps,
            log=None if writer is None else str(writer.close({"success": task.success,
                                                              "seconds_to_success": task.seconds_to_success})))
        results.append(result)
        if on_episode is not None:
            on_episode(result)
        if progress is not None:
            progress(k + 1, episodes)
    return results


def summary(results: list[EpisodeResult]) -> dict:
    """The run-task JSON: {"success_rate": x, "episodes": [...]}."""
    n = len(results)
    return {"success_rate": sum(r.success for r in results) / n if n else 0.0,
            "episodes": [r.as_json() for r in results]}
