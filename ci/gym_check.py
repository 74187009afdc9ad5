#!/usr/bin/env python3
"""Judges a friq MountainCar-v0 model on Gymnasium's own environment: for each seed s of
0..N-1, `reset(seed=s)` gives the start; `friq run MODEL --start X,0 --actions` gives the
controller's actions from it; those actions are stepped in the real MountainCar-v0 (with its
200-step limit), which must end exactly where friq's run ended. Prints the mean return over the
seeds as Gymnasium counts it, and writes the starts as a CSV for `friq eval --starts FILE`.

Usage: python3 ci/gym_check.py MODEL.friq [N=100] [STARTS.csv] [FRIQ=target/release/friq]
(needs `pip install gymnasium`; docs/gymnasium.md uses it).
"""

import statistics
import subprocess
import sys

import gymnasium as gym


def friq_actions(friq, model, start):
    out = subprocess.run([friq, "run", model, "--start", f"{start!r},0", "--actions"],
                         capture_output=True, text=True, check=True).stdout
    line = next(l for l in out.splitlines() if l.startswith("actions: "))
    return [int(c) for c in line.split(": ", 1)[1].strip()]


def main():
    model = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    csv_out = sys.argv[3] if len(sys.argv) > 3 else None
    friq = sys.argv[4] if len(sys.argv) > 4 else "target/release/friq"
    env = gym.make("MountainCar-v0")
    returns, starts = [], []
    for seed in range(n):
        env.reset(seed=seed)
        start = float(env.unwrapped.state[0])
        starts.append(start)
        actions = friq_actions(friq, model, start)
        total, ended = 0.0, False
        for i, a in enumerate(actions):
            _, reward, terminated, truncated, _ = env.step(a)
            total += reward
            ended = terminated or truncated
            if ended:
                assert i == len(actions) - 1, f"seed {seed}: Gymnasium ended at step {i + 1}"
                break
        assert ended, f"seed {seed}: friq ended after {len(actions)} steps, Gymnasium did not"
        returns.append(total)
    print(f"seeds 0..{n - 1}: mean return {statistics.mean(returns):.2f}, "
          f"std {statistics.pstdev(returns):.2f}, worst {min(returns):.0f}, "
          f"solved (mean >= -110): {statistics.mean(returns) >= -110}")
    if csv_out:
        with open(csv_out, "w") as f:
            f.write("position,velocity\n")
            for s in starts:
                f.write(f"{s!r},0\n")


if __name__ == "__main__":
    main()
