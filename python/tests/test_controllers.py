"""Controllers as numpy arrays, evaluated in batches, and the package's public face."""

from __future__ import annotations

import importlib.metadata
import os
import pathlib

import numpy as np
import pytest

import islands

ROOT = pathlib.Path(__file__).resolve().parents[2]
EVOLVED = ROOT / "benches" / "fixtures" / "evolved.json"
#: The paper's network: 4 hidden nodes, 14 inputs, recurrent. [paper]
GENES = 81


def random_weights(n, seed):
    return np.random.default_rng(seed).normal(0.0, 1.0, size=(n, GENES))


def test_a_controller_from_arrays_reads_back_as_them(tmp_path):
    names = islands.Controller.gene_names()
    assert len(names) == GENES
    assert names[0] == "bias -> hidden 0" and names[4] == "input 0 -> hidden 0"
    assert names[4 + 14] == "input 0 -> hidden 1" and names[-1] == "hidden 3 -> output"
    assert "hidden 2 (t-1) -> hidden 1" in names and names[-5] == "bias -> output"
    assert len(islands.Controller.gene_names({"hidden": 2, "recurrent": False})) == 2 + 28 + 3
    weights = random_weights(1, 1)[0]
    present = np.arange(GENES) % 3 != 0
    c = islands.Controller.from_arrays(weights, present)
    assert c.weights.dtype == np.float64 and c.present.dtype == np.bool_
    assert c.weights.tobytes() == weights.tobytes()
    assert (c.present == present).all()
    assert c.topology == {"hidden": 4, "recurrent": True, "edge_inputs": True, "split_hidden": False}
    c.save(tmp_path / "c.json")
    back = islands.Controller.load(tmp_path / "c.json")
    assert back.weights.tobytes() == weights.tobytes() and (back.present == present).all()
    # An evolved controller reads back as the arrays that rebuild it.
    evolved = islands.Controller.load(EVOLVED)
    again = islands.Controller.from_arrays(evolved.weights, evolved.present, evolved.topology)
    assert islands.evaluate([again], trials=3).tobytes() == islands.evaluate([evolved], trials=3).tobytes()


def test_evaluate_is_simulate_of_the_saved_controller(tmp_path):
    weights = random_weights(3, 2)
    controllers = [islands.Controller.from_arrays(w) for w in weights]
    controllers.append(islands.Controller.load(EVOLVED))
    positions = [8, 0, 5]
    fitness = islands.evaluate(controllers, positions=positions, trials=4, seed=7)
    assert fitness.shape == (4, 3) and fitness.dtype == np.float64
    for g, c in enumerate(controllers):
        c.save(tmp_path / f"{g}.json")
        for p, position in enumerate(positions):
            s = islands.simulate(position, controller=tmp_path / f"{g}.json", trials=4, seed=7)
            assert fitness[g, p] == s["mean"], (g, position)
    # The array of weights is the controllers made of them.
    as_array = islands.evaluate(weights, positions=positions, trials=4, seed=7)
    assert as_array.tobytes() == fitness[:3].tobytes()
    built = islands.evaluate(weights, positions=positions, trials=4, seed=7, world=islands.World())
    assert built.tobytes() == as_array.tobytes()
    # The evolved controller pushes the box; another seed gives other figures.
    assert fitness[3].min() > 100
    assert islands.evaluate(controllers, positions=positions, trials=4, seed=8)[3, 0] != fitness[3, 0]
    assert islands.evaluate(weights).shape == (3, 9)


def test_evaluate_does_not_depend_on_the_threads():
    weights = random_weights(20, 3)
    one = islands.evaluate(weights, trials=2, seed=4, threads=1)
    two = islands.evaluate(weights, trials=2, seed=4, threads=2)
    assert one.tobytes() == two.tobytes()


def test_bad_arrays_raise_naming_the_argument():
    w = random_weights(2, 4)
    with pytest.raises(ValueError, match=r"^weights of shape \(80,\): must be \(81,\)"):
        islands.Controller.from_arrays(w[0, :80])
    with pytest.raises(ValueError, match=r"^weights of shape \(2, 81\): must have 1 dimension$"):
        islands.Controller.from_arrays(w)
    bad = w[0].copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match=r"^weights\[3\] = NaN: must be finite$"):
        islands.Controller.from_arrays(bad)
    bad[3] = np.inf
    with pytest.raises(ValueError, match=r"^weights\[3\] = inf: must be finite$"):
        islands.Controller.from_arrays(bad)
    with pytest.raises(ValueError, match="^present of dtype int64: must be booleans"):
        islands.Controller.from_arrays(w[0], np.ones(GENES, dtype=np.int64))
    with pytest.raises(ValueError, match=r"^present of shape \(3,\)"):
        islands.Controller.from_arrays(w[0], [True] * 3)
    with pytest.raises(TypeError, match="^weights 'x': must be an array of real numbers$"):
        islands.Controller.from_arrays("x")
    with pytest.raises(ValueError, match="^topology .*hidden = 0: must be between 1 and 32$"):
        islands.Controller.from_arrays(w[0], topology={"hidden": 0})
    with pytest.raises(ValueError, match="^topology .*unknown field `wings`"):
        islands.Controller.from_arrays(w[0], topology={"wings": 2})
    bad = w.copy()
    bad[1, 4] = -np.inf
    with pytest.raises(ValueError, match=r"^genomes\[1\]\[4\] = -inf: must be finite$"):
        islands.evaluate(bad)
    with pytest.raises(ValueError, match=r"^genomes of shape \(2, 80\): must be \(genomes, 81\)"):
        islands.evaluate(w[:, :80])
    with pytest.raises(TypeError, match="^genomes 'abc': must be Controllers or an array"):
        islands.evaluate("abc")
    with pytest.raises(ValueError, match=r"^positions\[1\] = 9: must be a starting position \(0 to 8\)$"):
        islands.evaluate(w, positions=[0, 9])
    with pytest.raises(ValueError, match=r"^positions \[\]: must hold at least one position$"):
        islands.evaluate(w, positions=[])
    with pytest.raises(TypeError, match=r"^positions\[0\] 'a': must be an integer$"):
        islands.evaluate(w, positions="a")
    with pytest.raises(TypeError, match="^world 3: must be a path$"):
        islands.evaluate(w, world=3)
    with pytest.raises(ValueError, match="^trials 0: must be 1 to"):
        islands.evaluate(w, trials=0)
    with pytest.raises(ValueError, match="^seed -2: must be 0 to"):
        islands.evaluate(w, seed=-2)
    with pytest.raises(ValueError, match=r"^action \(11, 0\): speed 11 is outside -10..10$"):
        islands.Episode(islands.World(), 4, 1).step(11, 0)


def test_the_package_shows_only_its_public_names():
    public = {
        "BoxPushingEnv", "BoxPushingVectorEnv", "Controller", "Episode", "World",
        "evaluate", "evolve", "load", "report", "run", "simulate",
    }
    assert set(islands.__all__) == public
    assert dir(islands) == sorted(public | {"__version__"})
    assert all(hasattr(islands, name) for name in islands.__all__)
    assert islands.__version__ == importlib.metadata.version("islands")
    typed = pathlib.Path(islands.__file__).parent
    assert (typed / "py.typed").exists() and (typed / "_islands.pyi").exists()


@pytest.mark.skipif("ISLANDS_WHEEL" not in os.environ, reason="ISLANDS_WHEEL: tested from a wheel")
def test_the_tests_import_the_installed_wheel():
    assert "site-packages" in pathlib.Path(islands.__file__).parts
