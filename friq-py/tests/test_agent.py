"""The library API on Gymnasium's own environments: building, training, acting, evaluating."""

import gymnasium as gym
import numpy as np
import pytest

import friq


def test_for_env_builds_the_spaces_of_each_classic_control_task(cartpole, mountain_car, acrobot):
    for env, states, actions in ((mountain_car, 2, 3), (cartpole, 4, 2), (acrobot, 6, 3)):
        agent = friq.Agent.for_env(env)
        # The initial rule base is the 2^(states + 1) corner rules.
        assert agent.rule_count == 2 ** (states + 1)
        assert agent.profile.count("[[state]]") == states
        assert f"max_steps = {env.spec.max_episode_steps}" in agent.profile
        a = agent.act(env.reset(seed=0)[0])
        assert isinstance(a, int) and env.action_space.contains(a)


def test_cartpole_velocities_get_the_documented_bounds(cartpole):
    agent = friq.Agent.for_env(cartpole)
    assert friq.KNOWN_BOUNDS["CartPole-v1"][1] == (-2.0, 2.0)
    grid = agent.profile.split("[[state]]")[2]
    assert "grid = [-2.0," in grid and "2.0]" in grid
    wider = friq.Agent.for_env(cartpole, bounds={1: (-5.0, 5.0)})
    assert "grid = [-5.0," in wider.profile.split("[[state]]")[2]
    # Outside its bounds an observation is clamped to the grid's ends, never an error.
    assert agent.act(np.array([0.0, 1e9, 0.0, -1e9], dtype=np.float32)) in (0, 1)


def test_fit_returns_a_history_and_learns_rules(cartpole):
    agent = friq.Agent.for_env(cartpole)
    seen = []
    history = agent.fit(cartpole, episodes=20, seed=1, callback=seen.append)
    assert len(history) == 20 and seen == history
    assert [h["episode"] for h in history] == list(range(1, 21))
    assert history[-1]["steps"] == sum(h["length"] for h in history)
    assert all(h["terminated"] != h["truncated"] or h["length"] == 500 for h in history)
    assert agent.rule_count > 32
    assert history[-1]["rules"] == agent.rule_count


def test_a_callback_returning_true_stops_the_run(cartpole):
    agent = friq.Agent.for_env(cartpole)
    history = agent.fit(cartpole, episodes=50, seed=1, callback=lambda row: row["episode"] == 3)
    assert len(history) == 3


def test_the_same_seed_gives_the_same_run_and_another_seed_another(cartpole):
    def run(seed):
        agent = friq.Agent.for_env(cartpole)
        history = agent.fit(cartpole, episodes=30, seed=seed)
        return [(h["return"], h["rules"]) for h in history], agent.rules()

    a, b, c = run(7), run(7), run(8)
    assert a == b
    assert a[0] != c[0]


def test_evaluate_reports_returns_lengths_and_success(mountain_car):
    agent = friq.Agent.for_env(mountain_car)
    score = agent.evaluate(mountain_car, episodes=3, seed=0)
    assert set(score) == {"mean_return", "std_return", "mean_length", "success_rate", "returns", "lengths"}
    assert score["returns"] == [-200.0] * 3
    # The untrained greedy car never reaches the flag in 200 steps: -1 per step.
    assert score["mean_return"] == -200.0 and score["std_return"] == 0.0
    assert score["mean_length"] == 200.0 and score["success_rate"] == 0.0


def test_keep_best_keeps_the_best_evaluated_rule_base(cartpole):
    agent = friq.Agent.for_env(cartpole)
    history = agent.fit(cartpole, episodes=30, seed=2, eval_every=5, eval_episodes=3)
    evaluated = [h for h in history if "eval_return" in h]
    assert [h["episode"] for h in evaluated] == [5, 10, 15, 20, 25, 30]
    best = max(evaluated, key=lambda h: h["eval_return"])
    assert agent.best_episode == best["episode"]
    assert agent.evaluate(cartpole, episodes=3, seed=10_000)["mean_return"] == best["eval_return"]


def test_a_box_action_space_acts_on_its_action_grid():
    env = gym.make("Pendulum-v1")
    agent = friq.Agent.for_env(env, action_values=[-2.0, -1.0, 0.0, 1.0, 2.0])
    agent.fit(env, episodes=2, seed=0)
    a = agent.act(env.reset(seed=0)[0])
    assert a.shape == (1,) and float(a[0]) in (-2.0, -1.0, 0.0, 1.0, 2.0)


def test_observations_as_lists_and_float64_arrays_act_alike(cartpole):
    agent = friq.Agent.for_env(cartpole)
    agent.fit(cartpole, episodes=10, seed=0)
    obs = cartpole.reset(seed=5)[0]
    assert agent.act(obs) == agent.act(obs.astype(np.float64)) == agent.act(list(map(float, obs)))


class OneStep(gym.Env):
    """One step from the state 0, reward 1, then terminated (or truncated)."""

    def __init__(self, truncate):
        self.observation_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(2)
        self.truncate = truncate

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action):
        obs = np.zeros(1, dtype=np.float32)
        return obs, 1.0, not self.truncate, self.truncate, {}


@pytest.mark.parametrize("truncate", [False, True])
def test_termination_is_not_bootstrapped_and_truncation_is(truncate):
    env = OneStep(truncate)
    # gamma 1, optimistic corners at 10, one grid cell per action, no exploration.
    agent = friq.Agent(env.observation_space, env.action_space, gamma=1.0, initial_q=10.0,
                       epsilon=0.0, alpha=0.5, grid=2)
    agent.fit(env, episodes=40, seed=0)
    q = [r[1] for r in agent.rules()]
    if truncate:
        # Bootstrapped from the state itself: Q = 1 + Q grows past the corners' 10.
        assert max(q) > 10.0
    else:
        # Terminal: Q moves to the reward 1 and no further.
        assert min(q) == pytest.approx(1.0, abs=1e-3)
        assert max(q) <= 10.0
