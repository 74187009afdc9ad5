"""Models: save, `friq inspect` (the binary), load, resume; errors as the CLI words them."""

import re
import subprocess

import numpy as np
import pytest

import friq


def observations(env, n, seed):
    """Observations of random-action episodes, and random points of the observation box."""
    rng = np.random.default_rng(seed)
    out = []
    obs, _ = env.reset(seed=seed)
    while len(out) < n:
        out.append(obs)
        obs, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            obs, _ = env.reset()
    low = np.maximum(env.observation_space.low, -5.0)
    high = np.minimum(env.observation_space.high, 5.0)
    out += [rng.uniform(low, high).astype(np.float32) for _ in range(n)]
    return out


@pytest.fixture
def trained(cartpole):
    agent = friq.Agent.for_env(cartpole)
    agent.fit(cartpole, episodes=40, seed=3)
    return agent


def test_a_saved_model_loads_in_friq_inspect_and_acts_as_the_agent(trained, cartpole, friq_bin, tmp_path):
    path = tmp_path / "cartpole.friq"
    alias = trained.save(str(path))
    out = subprocess.run([friq_bin, "inspect", str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert alias in out.stdout
    assert f"\nrules: {trained.rule_count}\n" in out.stdout, out.stdout[:2000]
    assert "external" in out.stdout
    model = friq.Model.load(str(path), cartpole.action_space)
    assert model.rule_count == trained.rule_count and model.plant == "external"
    assert model.states == 4 and model.scalar == "f64"
    obs = observations(cartpole, 300, seed=4)
    assert [model.act(o) for o in obs] == [trained.act(o) for o in obs]


@pytest.mark.parametrize("scalar", ["f32", "i32f32"])
def test_other_scalars_save_and_load(trained, cartpole, scalar, tmp_path, friq_bin):
    path = tmp_path / f"cartpole-{scalar}.friq"
    trained.save(str(path), scalar=scalar)
    out = subprocess.run([friq_bin, "inspect", str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    model = friq.Model.load(str(path))
    assert model.scalar == scalar
    obs = observations(cartpole, 100, seed=5)
    agree = np.mean([model.act(o, in_scalar=True) == trained.act(o) for o in obs])
    assert agree > 0.9


def test_a_loaded_agent_resumes_with_the_same_rules_and_decisions(trained, cartpole, tmp_path):
    path = tmp_path / "cartpole.friq"
    trained.save(str(path))
    resumed = friq.Agent.load(str(path), cartpole)
    assert resumed.rules() == trained.rules()
    obs = observations(cartpole, 200, seed=6)
    assert [resumed.act(o) for o in obs] == [trained.act(o) for o in obs]
    before = resumed.rule_count
    resumed.fit(cartpole, episodes=10, seed=9)
    assert resumed.rule_count >= before


def test_acrobot_models_have_six_states(acrobot, tmp_path, friq_bin):
    agent = friq.Agent.for_env(acrobot)
    agent.fit(acrobot, episodes=2, seed=0)
    path = tmp_path / "acrobot.friq"
    agent.save(str(path))
    out = subprocess.run([friq_bin, "inspect", str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    model = friq.Model.load(str(path))
    assert model.states == 6
    obs = observations(acrobot, 100, seed=7)
    assert [model.act(o) for o in obs] == [agent.act(o) for o in obs]


def cli_error(friq_bin, *args):
    out = subprocess.run([friq_bin, *args], capture_output=True, text=True)
    assert out.returncode != 0
    return out.stderr.strip()


def test_a_bad_setting_raises_the_clis_message(cartpole, friq_bin, tmp_path):
    with pytest.raises(friq.ConfigError) as e:
        friq.Agent.for_env(cartpole, alpha=2.0)
    message = str(e.value)
    assert "alpha" in message and "\n" not in message
    # The same profile through the CLI: the same line, the file name aside.
    profile = friq.Agent.for_env(cartpole).profile.replace("alpha = 0.3", "alpha = 2.0")
    path = tmp_path / "settings"
    path.write_text(profile)
    cli = cli_error(friq_bin, "train", "--config", str(path))
    assert message.replace("settings:", f"{path}:", 1) in cli


def test_a_missing_model_raises_the_clis_message(friq_bin, tmp_path):
    path = str(tmp_path / "missing.friq")
    with pytest.raises(friq.FriqIOError) as e:
        friq.Model.load(path)
    assert str(e.value) in cli_error(friq_bin, "inspect", path)


def test_a_corrupt_model_raises_a_model_error(tmp_path, friq_bin):
    path = tmp_path / "bad.friq"
    path.write_bytes(b"FRIQ" + bytes(40))
    with pytest.raises(friq.ModelError) as e:
        friq.Model.load(str(path))
    assert str(e.value) in cli_error(friq_bin, "inspect", str(path))


def test_unknown_settings_and_spaces_are_usage_errors(cartpole):
    with pytest.raises(friq.UsageError, match="unknown setting `alpah`"):
        friq.Agent.for_env(cartpole, alpah=0.1)
    import gymnasium as gym

    with pytest.raises(friq.UsageError, match="1-D Box"):
        friq.Agent(gym.spaces.Discrete(3), gym.spaces.Discrete(2))
    with pytest.raises(friq.RunError):
        friq.Agent.for_env(cartpole).act([0.0, float("nan"), 0.0, 0.0])
    with pytest.raises(friq.RunError):
        friq.Agent.for_env(cartpole).act([0.0, 0.0])


def test_a_profile_by_name_or_file_with_overrides(mountain_car, tmp_path):
    agent = friq.Agent.for_env(mountain_car, profile="tuned", epsilon=0.0)
    assert "epsilon = 0.0" in agent.profile and "alpha = 0.3" in agent.profile
    # The tuned profile's own 10 x 6 grid, as the state counts match.
    assert agent.profile.count("-1.5, -1.295") == 1
    path = tmp_path / "p.toml"
    path.write_text(agent.profile)
    again = friq.Agent.for_env(mountain_car, profile=str(path))
    assert again.profile == agent.profile
    with pytest.raises(friq.FriqIOError):
        friq.Agent.for_env(mountain_car, profile=str(tmp_path / "none.toml"))


def test_expert_rules_as_a_list_or_a_file_join_the_initial_rule_base(mountain_car, tmp_path):
    rules = [{"position": -0.3, "velocity": 0.0, "action": 2, "q_init": 5.0}]
    agent = friq.Agent.for_env(mountain_car, expert=rules)
    provenance = [r[2] for r in agent.rules()]
    assert provenance.count("expert:0") == 1 and len(provenance) == 9
    path = tmp_path / "expert.toml"
    path.write_text("[[rule]]\nposition = -0.3\nvelocity = 0.0\naction = 1.0\nq_init = 5.0\n")
    from_file = friq.Agent.for_env(mountain_car, expert=str(path))
    assert from_file.rules() == agent.rules()
    path.write_text("[[rule]]\nposition = -0.3\nspeed = 0.0\naction = 1.0\n")
    with pytest.raises(friq.ConfigError, match=r"expert.toml:3:1: rule 1: unknown field `speed`"):
        friq.Agent.for_env(mountain_car, expert=str(path))
