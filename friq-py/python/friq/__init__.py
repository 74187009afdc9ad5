"""friq: FRIQ-learning (Q-learning with a sparse fuzzy rule base evaluated by FIVE) for
Gymnasium environments, with models that friq's command line and firmware run.

>>> import gymnasium as gym, friq
>>> env = gym.make("CartPole-v1")
>>> agent = friq.Agent.for_env(env)
>>> history = agent.fit(env, episodes=200, seed=0)
>>> agent.evaluate(env, episodes=100, seed=0)["mean_return"]   # doctest: +SKIP
>>> agent.save("cartpole.friq")                                 # doctest: +SKIP
"""

from ._friq import (
    HOST_MAX_STATES,
    RULE_CAPACITY,
    ConfigError,
    FriqError,
    FriqIOError,
    ModelError,
    Rules,
    RunError,
    UsageError,
    builtin_profiles,
)
from ._agent import Agent, Model
from ._profile import DEFAULTS, KNOWN_BOUNDS, KNOWN_NAMES

__all__ = [
    "Agent",
    "Model",
    "Rules",
    "DEFAULTS",
    "KNOWN_BOUNDS",
    "KNOWN_NAMES",
    "HOST_MAX_STATES",
    "RULE_CAPACITY",
    "FriqError",
    "ConfigError",
    "ModelError",
    "UsageError",
    "RunError",
    "FriqIOError",
    "builtin_profiles",
]
__version__ = "0.1.0"
