"""The Rust side's share of the time per environment step (docs/gymnasium.md), in CPU time of
this thread, so that other processes on the machine do not count:

    python friq-py/examples/rust_share.py MODEL ENV [--episodes 100] [--set 'SETTINGS']

Resumes training from MODEL (Agent.load) for `episodes` episodes in Agent.fit's loop and times
the calls into the extension (Session.begin, Session.step) against the whole loop; the cost of
the timer calls themselves, measured first, is taken off both.
"""

import argparse
import json
import time

import gymnasium as gym

import friq


def timer_cost(n=200_000):
    clock = time.thread_time
    inside = 0.0
    began = clock()
    for _ in range(n):
        t = clock()
        inside += clock() - t
    return (clock() - began) / n


def main():
    p = argparse.ArgumentParser()
    p.add_argument("model")
    p.add_argument("env")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--set", default="{}")
    a = p.parse_args()
    env = gym.make(a.env)
    agent = friq.Agent.load(a.model, env, **json.loads(a.set))
    s = agent._session
    rules = agent.rule_count
    cost = timer_cost()
    clock = time.thread_time
    inside, calls = 0.0, 0
    began = clock()
    for i in range(a.episodes):
        obs, _ = env.reset(seed=50_000 + i)
        t = clock()
        act = s.begin(obs)
        inside += clock() - t
        calls += 1
        while True:
            obs, r, term, trunc, _ = env.step(act)
            t = clock()
            act = s.step(float(r), obs, bool(term))
            inside += clock() - t
            calls += 1
            if term or trunc:
                break
    total = clock() - began
    rust = max(inside - calls * cost, 0.0)
    print(json.dumps({
        "env": a.env, "model": a.model, "rules": rules, "rules_after": agent.rule_count, "steps": calls - a.episodes,
        "us_per_step": round((total - calls * cost) / (calls - a.episodes) * 1e6, 2),
        "rust_us_per_step": round(rust / (calls - a.episodes) * 1e6, 2),
        "rust_share": round(rust / (total - calls * cost), 3),
    }))


if __name__ == "__main__":
    main()
