"""Island-based evolutionary learning of neural controllers for a simulated Khepera robot.

The simulator, the evolutionary algorithm and the experiments of the ``islands`` command-line
tool, from Python:

- :func:`simulate`, :func:`evolve`, :func:`run` and :func:`report` do what the commands of
  the same names do, with the same results for the same arguments;
- :class:`BoxPushingEnv`, a Gymnasium environment of the paper's task (registered as
  ``islands/BoxPushing-v0``), and :class:`Controller`, an evolved network to drive it;
- :func:`load`, a results directory's final fitnesses as a pandas DataFrame.

Errors raise ``ValueError`` (bad input) or ``OSError`` (a file or directory the system
refused), with the command line's one-line message. Long calls release the GIL and stop on
Ctrl-C with ``KeyboardInterrupt``; results are written atomically, and a rerun resumes.
"""

from __future__ import annotations

import json
import operator
import os
from typing import Iterable, Optional, Tuple

import gymnasium

from . import _islands
from ._islands import Controller, Episode, World
from .env import BoxPushingEnv
from .results import load

__all__ = [
    "BoxPushingEnv",
    "Controller",
    "Episode",
    "World",
    "evolve",
    "load",
    "report",
    "run",
    "simulate",
]



def _path(p):
    return None if p is None else os.fspath(p)


def _whole(name, value, lo, hi):
    """`value` as an int in lo..=hi, else ValueError naming it (as the library's checks do)."""
    if value is None:
        return None
    value = operator.index(value)
    if not lo <= value <= hi:
        raise ValueError(f"{name} {value}: must be {lo} to {hi}")
    return value


U64 = 2**64 - 1


def simulate(
    position: int,
    constant: Optional[Tuple[int, int]] = None,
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
    return json.loads(
        _islands.simulate_json(
            _whole("position", position, -(2**63), 2**63 - 1),
            constant,
            _path(controller),
            _whole("trials", trials, 0, U64),
            _whole("seed", seed, 0, U64),
            _path(world),
        )
    )


def evolve(
    out,
    positions: Iterable[int] = range(9),
    population: int = 90,
    births: int = 4410,
    target: float = 325.0,
    seed: int = 1,
    threads: Optional[int] = None,
    world=None,
    quiet: bool = True,
) -> dict:
    """Evolve a controller on starting positions with the paper's algorithm (its defaults are
    the paper's), save the best to ``out`` (a controller file) and return what
    ``islands evolve`` prints: ``births``, ``episodes``, ``overall`` and ``per_instance`` (for
    each position: ``instance``, ``fitness`` and ``trials``)."""
    return json.loads(
        _islands.evolve_json(
            _path(out),
            [_whole("position", p, -(2**63), 2**63 - 1) for p in positions],
            _whole("population", population, 0, U64),
            _whole("births", births, 0, U64),
            float(target),
            _whole("seed", seed, 0, U64),
            _whole("threads", threads, 1, 2**16 - 1),
            _path(world),
            quiet,
        )
    )


def run(
    experiment=None,
    out=None,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    quiet: bool = False,
) -> str:
    """Run every run of an experiment file (the paper's Table 1 if ``None``, as
    ``islands reproduce``) into ``out`` (default: ``results/`` and the file's name, or
    ``results/table1``), keeping finished runs, then report it; returns the report's
    Markdown. Results do not depend on ``threads``."""
    if out is None:
        stem = "table1" if experiment is None else os.path.splitext(os.path.basename(os.fspath(experiment)))[0]
        out = os.path.join("results", stem)
    return _islands.run(
        _path(experiment),
        _path(out),
        _whole("runs", runs, 1, 2**32 - 1),
        _whole("seed", seed, 0, U64),
        _whole("threads", threads, 1, 2**16 - 1),
        quiet,
    )


def report(dir) -> str:
    """Write a results directory's report (Table 1 beside the paper's, the figures) and
    return its Markdown."""
    return _islands.report(_path(dir))


gymnasium.register(id="islands/BoxPushing-v0", entry_point="islands.env:BoxPushingEnv")
