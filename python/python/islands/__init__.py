"""Island-based evolutionary learning of neural controllers for a simulated Khepera robot.

The simulator, the evolutionary algorithm and the experiments of the ``islands`` command-line
tool, from Python:

- :func:`simulate`, :func:`evolve`, :func:`run` and :func:`report` do what the commands of
  the same names do, with the same results for the same arguments;
- :class:`BoxPushingEnv`, a Gymnasium environment of the paper's task (registered as
  ``islands/BoxPushing-v0``), and :class:`BoxPushingVectorEnv`, many of them stepped
  together in Rust (``gymnasium.make_vec``);
- :class:`Controller`, a network to drive the robot: evolved, or made from numpy arrays of
  its genes; :func:`evaluate`, the fitness of many of them at once, for an outside
  optimiser;
- :func:`load`, a results directory's final fitnesses as a pandas DataFrame.

Errors raise ``ValueError`` (bad input) or ``OSError`` (a file or directory the system
refused), with the command line's one-line message. Long calls release the GIL and stop on
Ctrl-C with ``KeyboardInterrupt``; results are written atomically, and a rerun resumes.
"""

from __future__ import annotations

import json as _json
import operator as _operator
import os as _os
from importlib.metadata import version as _version
from typing import Any as _Any
from typing import Iterable as _Iterable
from typing import Optional as _Optional
from typing import Tuple as _Tuple

import gymnasium as _gymnasium
import numpy as _np

from . import _islands
from ._args import U64 as _U64
from ._args import path as _path
from ._args import positions as _positions
from ._args import whole as _whole
from ._islands import Controller, Episode, World
from .env import BoxPushingEnv
from .results import load
from .vector import BoxPushingVectorEnv

__version__: str = _version("islands")

__all__ = [
    "BoxPushingEnv",
    "BoxPushingVectorEnv",
    "Controller",
    "Episode",
    "World",
    "evaluate",
    "evolve",
    "load",
    "report",
    "run",
    "simulate",
]


def __dir__() -> list[str]:
    return sorted([*__all__, "__version__"])


def simulate(
    position: int,
    constant: _Optional[_Tuple[int, int]] = None,
    controller=None,
    trials: int = 100,
    seed: int = 1,
    world=None,
) -> dict:
    """Trials of constant motor commands ``(left, right)`` or of a controller file from one
    starting position (0 to 8), summarised: the dict ``islands simulate --json`` prints for
    the same arguments (``position``, ``trials``, ``mean``, ``sd``, ``min``, ``max``,
    ``box_displacement_mean``). Trial i draws its noise from the seed's child i."""
    if constant is not None:
        constant = tuple(_whole("speed", c, -(2**31), 2**31 - 1) for c in constant)
    return _json.loads(
        _islands.simulate_json(
            _whole("position", position, -(2**63), 2**63 - 1),
            constant,
            _path(controller, "controller"),
            _whole("trials", trials, 0, _U64),
            _whole("seed", seed, 0, _U64),
            _path(world, "world"),
        )
    )


def evolve(
    out,
    positions: _Iterable[int] = range(9),
    population: int = 90,
    births: int = 4410,
    target: float = 325.0,
    seed: int = 1,
    threads: _Optional[int] = None,
    world=None,
    quiet: bool = True,
) -> dict:
    """Evolve a controller on starting positions with the paper's algorithm (its defaults are
    the paper's), save the best to ``out`` (a controller file) and return what
    ``islands evolve`` prints: ``births``, ``episodes``, ``overall`` and ``per_instance`` (for
    each position: ``instance``, ``fitness`` and ``trials``)."""
    return _json.loads(
        _islands.evolve_json(
            _path(out, "out"),
            [_whole("position", p, -(2**63), 2**63 - 1) for p in positions],
            _whole("population", population, 0, _U64),
            _whole("births", births, 0, _U64),
            float(target),
            _whole("seed", seed, 0, _U64),
            _whole("threads", threads, 1, 2**16 - 1),
            _path(world, "world"),
            quiet,
        )
    )


def run(
    experiment=None,
    out=None,
    runs: _Optional[int] = None,
    seed: _Optional[int] = None,
    threads: _Optional[int] = None,
    quiet: bool = False,
) -> str:
    """Run every run of an experiment file (the paper's Table 1 if ``None``, as
    ``islands reproduce``) into ``out`` (default: ``results/`` and the file's name, or
    ``results/table1``), keeping finished runs, then report it; returns the report's
    Markdown. Results do not depend on ``threads``."""
    if out is None:
        stem = "table1" if experiment is None else _os.path.splitext(_os.path.basename(_os.fspath(experiment)))[0]
        out = _os.path.join("results", stem)
    return _islands.run(
        _path(experiment, "experiment"),
        _path(out, "out"),
        _whole("runs", runs, 1, 2**32 - 1),
        _whole("seed", seed, 0, _U64),
        _whole("threads", threads, 1, 2**16 - 1),
        quiet,
    )


def evaluate(
    genomes: _Any,
    positions: _Iterable[int] = range(9),
    trials: int = 1,
    seed: int = 1,
    world=None,
    threads: _Optional[int] = None,
) -> _np.ndarray:
    """The fitness of many controllers at once, for an optimiser of one's own: an array of
    genomes x positions, each the mean fitness of ``trials`` trials from that position,
    which is ``simulate(position, controller=PATH, trials=trials, seed=seed)["mean"]`` for
    the controller saved to ``PATH`` (:meth:`Controller.save`). ``genomes`` are
    :class:`Controller` objects, or a 2-D array of the paper's network's weights (genomes x
    81, in the order of :meth:`Controller.gene_names`, every gene present). The pairs run in
    parallel in Rust, and the figures do not depend on ``threads``. ``world`` is a world file
    or a :class:`World`; built once, a World saves the few milliseconds of building one a
    call."""
    return _islands.evaluate(
        genomes,
        _positions("positions", positions),
        _whole("trials", trials, 0, _U64),
        _whole("seed", seed, 0, _U64),
        world if isinstance(world, World) else _path(world, "world"),
        _whole("threads", threads, 1, 2**16 - 1),
    )


def report(dir) -> str:
    """Write a results directory's report (Table 1 beside the paper's, the figures) and
    return its Markdown."""
    return _islands.report(_path(dir, "dir"))


_gymnasium.register(
    id="islands/BoxPushing-v0",
    entry_point="islands.env:BoxPushingEnv",
    vector_entry_point="islands.vector:BoxPushingVectorEnv",
)
