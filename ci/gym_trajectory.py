#!/usr/bin/env python3
"""Writes fixtures/gym/mountain_car_v0_trajectory.csv: episodes of Gymnasium's real MountainCar-v0
(with its 200-step limit), one row per reset and per step, for tests/tests/gym_mountain_car.rs to
replay on friq's gym_mountain_car plant and compare bit for bit.

Usage: python3 ci/gym_trajectory.py [OUT.csv]   (needs `pip install gymnasium`)

Each seed runs three episodes, from `reset(seed=...)` and two further `reset()`s, under three action rules so that the wall,
the goal and the time limit all occur: uniformly random actions (numpy's Generator of the seed),
a pump (push along the velocity) and a wall run (push left 40 steps, then pump). Floats are
Python's shortest round-trip repr: the float64 state, and the float32 observation.
"""

import csv
import sys

import gymnasium as gym
import numpy as np

SEEDS = [0, 1, 2, 3, 42, 123, 2024, 31337]
RULES = ["random", "pump", "wall"]


def action_of(rule, rng, step, obs):
    if rule == "random":
        return int(rng.integers(3))
    if rule == "wall" and step < 40:
        return 0
    return 2 if obs[1] >= 0 else 0


def main(out):
    env = gym.make("MountainCar-v0")
    header = ["seed", "rule", "step", "action", "position", "velocity",
              "obs_position", "obs_velocity", "reward", "terminated", "truncated"]
    rows = []
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        for i, rule in enumerate(RULES):
            # The seed's first reset seeds the environment, the next ones go on from it.
            obs, _ = env.reset(seed=seed) if i == 0 else env.reset()
            x, v = env.unwrapped.state
            rows.append([seed, rule, 0, "", repr(float(x)), repr(float(v)),
                         repr(obs[0].item()), repr(obs[1].item()), "", "", ""])
            step = 0
            while True:
                step += 1
                action = action_of(rule, rng, step, obs)
                obs, reward, terminated, truncated, _ = env.step(action)
                x, v = env.unwrapped.state
                rows.append([seed, rule, step, action, repr(float(x)), repr(float(v)),
                             repr(obs[0].item()), repr(obs[1].item()),
                             repr(float(reward)), int(terminated), int(truncated)])
                if terminated or truncated:
                    break
    with open(out, "w", newline="") as f:
        f.write(f"# Gymnasium {gym.__version__}, numpy {np.__version__}: "
                "written by ci/gym_trajectory.py\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "fixtures/gym/mountain_car_v0_trajectory.csv")
