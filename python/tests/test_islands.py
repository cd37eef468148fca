"""The Python package against the library and the command line."""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import threading

import gymnasium
import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env

import islands

ROOT = pathlib.Path(__file__).resolve().parents[2]
TINY = ROOT / "tests" / "fixtures" / "tiny-experiment.toml"


def returned(env, seed, act):
    """The return of one episode from `reset(seed=seed)`, and the robot's path."""
    observation, info = env.reset(seed=seed)
    total, path, done = 0.0, [info["robot"]], False
    while not done:
        observation, reward, done, truncated, info = env.step(act(observation))
        assert not truncated
        total += reward
        path.append(info["robot"])
    return total, info, path


@pytest.fixture(scope="module")
def evolved(tmp_path_factory):
    path = tmp_path_factory.mktemp("evolved") / "best.json"
    report = islands.evolve(path, population=12, births=30, seed=3)
    return path, report


def test_simulate_summarises_trials():
    s = islands.simulate(4, constant=(10, 10), trials=50, seed=2)
    assert set(s) == {"position", "trials", "mean", "sd", "min", "max", "box_displacement_mean"}
    assert s["position"] == 4 and s["trials"] == 50
    assert s["min"] <= s["mean"] <= s["max"] and s["sd"] > 0
    # The same arguments, the same figures; another seed, others.
    assert islands.simulate(4, constant=(10, 10), trials=50, seed=2) == s
    assert islands.simulate(4, constant=(10, 10), trials=50, seed=3) != s


@pytest.mark.skipif("ISLANDS_BIN" not in os.environ, reason="ISLANDS_BIN names the binary")
def test_simulate_is_the_command_lines(evolved):
    path, _ = evolved
    for args, kwargs in [
        (["--constant", "10,8"], {"constant": (10, 8)}),
        (["--controller", str(path)], {"controller": path}),
    ]:
        out = subprocess.run(
            [os.environ["ISLANDS_BIN"], "simulate", "--position", "5", "--trials", "300",
             "--seed", "9", "--json", *args],
            check=True, capture_output=True, text=True,
        ).stdout
        assert islands.simulate(5, trials=300, seed=9, **kwargs) == json.loads(out)


def test_the_environment_passes_gymnasiums_checks():
    env = gymnasium.make("islands/BoxPushing-v0", position=2)
    check_env(env.unwrapped)
    assert env.observation_space == gymnasium.spaces.Box(0, 1023, (8,))
    assert env.action_space == gymnasium.spaces.MultiDiscrete([21, 21], start=[-10, -10])


@pytest.mark.parametrize("position", [0, 5, 7])
def test_an_episode_is_the_trial_simulate_runs(position):
    env = islands.BoxPushingEnv(position=position)
    total, info, path = returned(env, 11, lambda _: np.array([10, 7]))
    trial = islands.simulate(position, constant=(10, 7), trials=1, seed=11)
    assert info["fitness"] == trial["mean"]
    assert total == pytest.approx(trial["mean"], abs=1e-9)
    assert len(path) == 101 and info["steps"] == 100
    # The robot moved, and the same seed gives the same episode.
    assert (path[0] != path[-1]).any()
    assert np.array_equal(returned(env, 11, lambda _: np.array([10, 7]))[2], path)


def test_an_evolved_controller_drives_the_environment(evolved):
    path, report = evolved
    assert report["births"] == 30 and len(report["per_instance"]) == 9
    controller = islands.Controller.load(path)
    env = islands.BoxPushingEnv(position=6)

    def act(observation):
        return np.array(controller.act(observation.tolist()))

    controller.reset()
    total, info, _ = returned(env, 4, act)
    trial = islands.simulate(6, controller=path, trials=1, seed=4)
    assert info["fitness"] == trial["mean"]
    assert total == pytest.approx(trial["mean"], abs=1e-9)


def test_run_and_load(tmp_path):
    out = tmp_path / "tiny"
    markdown = islands.run(TINY, out=out, quiet=True)
    assert "Table 1" in markdown
    assert islands.report(out) == markdown
    frame = islands.load(out)
    assert isinstance(frame, pd.DataFrame)
    assert {"arm", "run", "position", "fitness", "protocol", "births", "episodes"} <= set(frame.columns)
    # Every finished run has a row on each of the 9 positions.
    runs = frame.groupby(["arm", "run"]).size()
    assert (runs == 9).all() and len(runs) == 5
    assert set(frame["protocol"]) == {"standard", "islands", "seeded"}
    assert np.isfinite(frame["fitness"]).all()
    # Resuming runs nothing new and gives the same report.
    assert islands.run(TINY, out=out, quiet=True) == markdown


def test_bad_input_raises_with_the_command_lines_message(tmp_path):
    with pytest.raises(ValueError, match=r"^'9' is not a starting position \(0 to 8\)$"):
        islands.simulate(9, constant=(10, 10))
    with pytest.raises(ValueError, match="speed 11 is outside -10..10"):
        islands.simulate(4, constant=(11, 0))
    with pytest.raises(ValueError, match="constant"):
        islands.simulate(4)
    missing = tmp_path / "missing.toml"
    with pytest.raises(OSError, match="missing.toml"):
        islands.simulate(4, constant=(10, 10), world=missing)
    bad = tmp_path / "bad.toml"
    bad.write_text("box_radius = -3.0\n")
    with pytest.raises(ValueError, match=r"bad.toml: box_radius = -3"):
        islands.BoxPushingEnv(world=bad)
    with pytest.raises(ValueError, match="unknown"):
        bad.write_text("no_such_key = 1\n")
        islands.simulate(4, constant=(10, 10), world=bad)
    with pytest.raises(OSError):
        islands.report(tmp_path / "nothing-here")
    with pytest.raises(ValueError, match="population size = 1: must be"):
        islands.evolve(tmp_path / "x.json", population=1)
    with pytest.raises(ValueError, match="no such directory"):
        islands.evolve(tmp_path / "no" / "x.json")
    with pytest.raises(ValueError, match="trials -1: must be"):
        islands.simulate(4, constant=(10, 10), trials=-1)
    with pytest.raises(ValueError, match="seed"):
        islands.evolve(tmp_path / "x.json", seed=-3)
    with pytest.raises(ValueError, match="threads 0"):
        islands.run(TINY, out=tmp_path / "t", threads=0)
    with pytest.raises(ValueError, match="8 readings"):
        islands.Controller.load(ROOT / "benches" / "fixtures" / "evolved.json").act([0] * 7)


def test_ctrl_c_stops_a_long_call(tmp_path):
    # Python's own Ctrl-C handler, even where the shell started this process with SIGINT
    # ignored (a background job of a script does).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # A target far beyond any fitness, so that nothing but Ctrl-C ends it within the
            # second; some 15 seconds of births, so that a Ctrl-C missed fails the test.
            islands.evolve(tmp_path / "x.json", births=20_000, target=1e9)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert not (tmp_path / "x.json").exists()
