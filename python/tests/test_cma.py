"""An outside optimiser drives the simulator: pycma's CMA-ES on the paper's network's weights
(the example python/examples/cma_weights.py)."""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pytest

pytest.importorskip("cma")

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "cma_weights.py"
#: 20 generations of pycma's default 17 candidates on 9 positions: a second or so.
EPISODES = 20 * 17 * 9
#: Fresh trials a position of the comparison.
TRIALS = 10


def example():
    spec = importlib.util.spec_from_file_location("cma_weights", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # for its dataclass
    spec.loader.exec_module(module)
    return module


def test_cma_es_improves_the_weights_and_repeats_at_one_seed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # pycma writes nothing here (verb_log 0): checked below
    cma_weights = example()
    run = cma_weights.optimise(EPISODES, seed=3)
    assert run.generations == 20 and run.episodes == EPISODES
    fresh = cma_weights.fresh_seed(3)
    first = cma_weights.score(run.first_best, TRIALS, fresh)
    final = cma_weights.score(run.mean, TRIALS, fresh)
    assert final.mean() > first.mean() + 50, (first.mean(), final.mean())
    again = cma_weights.optimise(EPISODES, seed=3)
    assert again.mean.tobytes() == run.mean.tobytes()
    assert again.first_best.tobytes() == run.first_best.tobytes()
    assert list(tmp_path.iterdir()) == []
