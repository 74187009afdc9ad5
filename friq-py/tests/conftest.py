"""Shared fixtures: Gymnasium's environments and the `friq` binary of the same build."""

import os
import pathlib
import shutil

import gymnasium as gym
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def friq_bin():
    """The `friq` command line: $FRIQ_BIN, else the test command's build (target/ci/friq)."""
    path = os.environ.get("FRIQ_BIN") or str(ROOT / "target" / "ci" / "friq")
    if not os.path.exists(path):
        path = shutil.which("friq")
    if path is None:
        pytest.fail("no friq binary: build it (cargo build --profile ci) or set FRIQ_BIN")
    return path


@pytest.fixture
def cartpole():
    env = gym.make("CartPole-v1")
    yield env
    env.close()


@pytest.fixture
def mountain_car():
    env = gym.make("MountainCar-v0")
    yield env
    env.close()


@pytest.fixture
def acrobot():
    env = gym.make("Acrobot-v1")
    yield env
    env.close()
