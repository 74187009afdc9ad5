"""Trains and evaluates friq on Gymnasium's classic-control tasks (docs/gymnasium.md).

    python friq-py/examples/gymnasium_table.py CartPole-v1 --episodes 600 --eval-every 25 \
        --set '{"epsilon": 0.05}' --model cartpole.friq

Prints one JSON line: the settings, environment steps of training, rules, training wall time,
the mean return over 100 evaluation episodes (env.reset(seed=i), i = 0..99, greedy), and the
Rust share of the time per environment step in a timed training episode loop.
"""

import argparse
import json
import time

import gymnasium as gym
import numpy as np

import friq


class Counted(gym.Wrapper):
    """Counts every environment step (training and keep-best evaluation alike)."""

    steps = 0

    def step(self, action):
        self.steps += 1
        return self.env.step(action)


def mountain_car_starts(share, seed):
    """Exploring starts on MountainCar-v0: with probability `share` an episode starts anywhere
    in the state box (position in [-1.2, 0.5), velocity in [-0.07, 0.07]) instead of at
    Gymnasium's start; the dynamics stay Gymnasium's."""
    rng = np.random.default_rng(seed)

    def reset(env, episode_seed):
        obs, _ = env.reset(seed=episode_seed)
        if rng.random() < share:
            state = np.array([rng.uniform(-1.2, 0.5), rng.uniform(-0.07, 0.07)])
            env.unwrapped.state = state
            obs = state.astype(np.float32)
        return obs

    return reset


def rust_share(agent, env, episodes, seed):
    """Trains `episodes` more episodes in the loop of Agent.fit, timing the calls into the
    extension (begin, step) against the whole loop; returns (share, steps)."""
    s = agent._session
    clock = time.perf_counter
    inside = 0.0
    steps = 0
    began = clock()
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        t = clock()
        a = s.begin(obs)
        inside += clock() - t
        while True:
            obs, r, term, trunc, _ = env.step(a)
            t = clock()
            a = s.step(float(r), obs, bool(term))
            inside += clock() - t
            steps += 1
            if term or trunc:
                break
    return inside / (clock() - began), steps


def main():
    p = argparse.ArgumentParser()
    p.add_argument("env")
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-every", type=int, default=25)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--set", default="{}", help="settings as JSON")
    p.add_argument("--model", default=None)
    p.add_argument("--share-episodes", type=int, default=20)
    p.add_argument("--explore", type=float, default=0.0,
                   help="MountainCar-v0: share of episodes from exploring starts")
    a = p.parse_args()
    settings = json.loads(a.set)
    env = gym.make(a.env)
    counted = Counted(gym.make(a.env))
    agent = friq.Agent.for_env(counted, **settings)
    began = time.perf_counter()
    history = agent.fit(counted, episodes=a.episodes, seed=a.seed, eval_every=a.eval_every,
                        eval_episodes=a.eval_episodes,
                        reset=mountain_car_starts(a.explore, a.seed) if a.explore else None)
    wall = time.perf_counter() - began
    rules = agent.rule_count
    score = agent.evaluate(env, episodes=100, seed=0)
    if a.model:
        agent.save(a.model)
    # On the trained rule base (its size sets the cost of a step), after the model is saved.
    share, share_steps = rust_share(agent, env, a.share_episodes, 50_000)
    print(json.dumps({
        "env": a.env, "settings": settings, "episodes": a.episodes, "seed": a.seed,
        "eval_every": a.eval_every, "eval_episodes": a.eval_episodes, "explore": a.explore,
        "train_steps": history[-1]["steps"], "all_steps": counted.steps,
        "best_episode": getattr(agent, "best_episode", None),
        "rules": rules, "train_wall_s": round(wall, 2),
        **{k: round(v, 3) for k, v in score.items() if not isinstance(v, list)},
        "rust_share": round(share, 3), "share_steps": share_steps,
    }))


if __name__ == "__main__":
    main()
