"""Writes fixtures/models/gym-cartpole-v1-f32.friq and gym-acrobot-v1-f32.friq: the CartPole-v1 and
Acrobot-v1 controllers of docs/gymnasium.md (defaults, 1000 episodes; Acrobot with epsilon 0),
trained from Python on the real gymnasium, in f32 as a device runs them.

    python friq-py/examples/gymnasium_models.py fixtures/models
"""

import sys

import gymnasium as gym

import friq

out = sys.argv[1] if len(sys.argv) > 1 else "."
for env_id, settings in (("CartPole-v1", {}), ("Acrobot-v1", {"epsilon": 0.0})):
    env = gym.make(env_id)
    agent = friq.Agent.for_env(env, **settings)
    agent.fit(env, episodes=1000, seed=0, eval_every=25, eval_episodes=10)
    name = env_id.lower()
    print(env_id, agent.evaluate(env, episodes=100, seed=0)["mean_return"], agent.save(f"{out}/gym-{name}-f32.friq", scalar="f32"))
