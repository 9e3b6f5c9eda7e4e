"""The tasks' targets: expert success rates and the speed of a pick_place environment step.

    python benchmarks/bench_envs.py [--episodes-pick 50] [--episodes-reach 50] [--speed-steps 500]

Prints, next to issue 14's targets:
- pick_place success over N seeded episodes with the expert, each a new object position and a
  randomized arm (mjsoft.spec.variation's default spread) [>= 90 %];
- reach success the same way [>= 95 %];
- the CPU time of a pick_place environment step (one 40 ms control period, contacts on, the
  expert's actions replayed so the arm moves and touches the object) and its real-time factor
  [>= 20x on one core]. CPU time (process_time) rather than wall time: the machine is shared.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import mujoco
import numpy as np

import mjsoft.envs as envs
from mjsoft.envs import arena
from mjsoft.envs.base import CONTROL_PERIOD, environment
from mjsoft.envs.episodes import run_episodes, summary
from mjsoft.envs.expert import make_policy


def success(task_name: str, episodes: int, seed: int) -> dict:
    task = envs.make_task(task_name, seed=seed, randomize_arm=True)
    start = time.process_time()
    out = summary(run_episodes(task, "expert", episodes, seed=seed, log_dir=None))
    out["cpu_s"] = time.process_time() - start
    return out


def step_speed(steps: int, seed: int = 0, rounds: int = 3) -> tuple[list[float], list[float]]:
    """CPU seconds per environment step of pick_place under the expert's recorded actions, and
    per control period of MuJoCo alone (mj_step on the same controls from the same state): the
    difference is the Python of a step (the rollout loop, the task's checks, the observation)."""
    task = envs.make_task("pick_place", seed=seed)
    env = environment(task)
    policy = make_policy("expert", task, env.action_spec())
    task.seed_next_episode(seed)
    step, actions = env.reset(), []
    while not step.last() and len(actions) < steps:
        action = policy(step)
        actions.append(action)
        step = env.step(action)
    costs, physics_costs = [], []
    for _ in range(rounds):
        task.seed_next_episode(seed)
        env.reset()
        start = time.process_time()
        for action in actions:
            env.step(action)
        costs.append((time.process_time() - start) / len(actions))
        task.seed_next_episode(seed)
        env.reset()
        m, d = env.physics.arm.model, env.physics.arm.data
        arm = env.physics.arm_actuators
        suction = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, arena.SUCTION)
        n = int(round(CONTROL_PERIOD / m.opt.timestep))
        start = time.process_time()
        for action in actions:
            d.ctrl[arm] = np.clip(action[:-1], 0.0, 1.0) * env.physics.ratings
            d.ctrl[suction] = action[-1]
            mujoco.mj_step(m, d, nstep=n)
        physics_costs.append((time.process_time() - start) / len(actions))
    return costs, physics_costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes-pick", type=int, default=50)
    parser.add_argument("--episodes-reach", type=int, default=50)
    parser.add_argument("--speed-steps", type=int, default=500)
    parser.add_argument("--seed", type=int, default=1000)
    args = parser.parse_args()

    costs, physics_costs = step_speed(args.speed_steps)
    rtf = [CONTROL_PERIOD / c for c in costs]
    print(f"pick_place env step (40 ms, contacts on): {min(costs) * 1e3:.2f}-{max(costs) * 1e3:.2f} ms CPU, "
          f"real-time factor {min(rtf):.1f}-{max(rtf):.1f}x   [target >= 20x]")
    share = [p / c for p, c in zip(physics_costs, costs)]
    print(f"  of which MuJoCo alone (mj_step, same controls): {min(physics_costs) * 1e3:.2f}-"
          f"{max(physics_costs) * 1e3:.2f} ms ({min(share) * 100:.0f}-{max(share) * 100:.0f} %); the rest is Python")
    for name, n in (("reach", args.episodes_reach), ("pick_place", args.episodes_pick)):
        if n <= 0:
            continue
        out = success(name, n, args.seed)
        times = [e["seconds_to_success"] for e in out["episodes"] if e["success"]]
        target = 0.95 if name == "reach" else 0.90
        extra = ""
        if name == "pick_place":
            dist = np.array([e["object_to_cup_m"] for e in out["episodes"]])
            extra = f", object to cup median {np.median(dist) * 1000:.1f} mm"
        print(f"{name}: expert success {out['success_rate'] * 100:.1f} % over {n} seeded episodes "
              f"(randomized arms), time to success median {np.median(times) if times else float('nan'):.2f} s"
              f"{extra}, {out['cpu_s']:.0f} s CPU   [target >= {target * 100:.0f} %]")


if __name__ == "__main__":
    main()
