"""A MountainCar-v0 model trained in Python records friq's gym_mountain_car plant, and `friq eval`
replays it on Gymnasium's starts with the returns of Python's `evaluate` on Gymnasium itself."""

import csv
import subprocess

import pytest

import friq

pytestmark = pytest.mark.skipif(
    "gym_mountain_car" not in friq.builtin_profiles(), reason="no gym_mountain_car plant in this build"
)


def test_friq_eval_gives_the_returns_of_gymnasium(mountain_car, friq_bin, tmp_path):
    agent = friq.Agent.for_env(mountain_car)
    agent.fit(mountain_car, episodes=60, seed=0)
    path = tmp_path / "mc.friq"
    agent.save(str(path))
    assert friq.Model.load(str(path)).plant == "gym_mountain_car"
    n = 20
    score = agent.evaluate(mountain_car, episodes=n, seed=0)
    # The same starts, exactly: Gymnasium's state after reset(seed=i), in float64.
    starts = tmp_path / "starts.csv"
    with open(starts, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["position", "velocity"])
        for i in range(n):
            mountain_car.reset(seed=i)
            w.writerow([repr(float(x)) for x in mountain_car.unwrapped.state])
    out_csv = tmp_path / "eval.csv"
    out = subprocess.run(
        [friq_bin, "eval", str(path), "--starts", str(starts), "--csv", str(out_csv)],
        capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr
    with open(out_csv) as f:
        rows = list(csv.DictReader(f))
    assert [float(r["return"]) for r in rows] == score["returns"]
    assert [int(r["steps"]) for r in rows] == score["lengths"]
