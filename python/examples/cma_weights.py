"""An outside optimiser drives the simulator: pycma's CMA-ES evolves the 81 weights of the
paper's network (every gene present), a candidate's fitness the mean of one trial on each of
the 9 starting positions, all of a generation evaluated in one call (``islands.evaluate``).

    pip install "./python[examples]"
    python python/examples/cma_weights.py                       # one short run
    python python/examples/cma_weights.py --episodes 120000 --runs 10 --comparison-world

With ``--comparison-world`` the runs are in the world of docs/COMPARISON.md (the first
calibration's best, candidate 32 of calibration/random-search.json). Each run's result is
its final mean, scored as the comparison scores its arms' champions: over 100 fresh trials
a position. CMA-ES here is pycma's defaults with a start of our choosing, not a tuned rival.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import tempfile
import time
from dataclasses import dataclass

import cma
import numpy as np

import islands

#: The paper's network: 4 hidden nodes, 14 inputs, recurrent connections. [paper]
GENES = len(islands.Controller.gene_names())
#: The starting positions. [paper]
POSITIONS = range(9)
#: CMA-ES starts from all weights 0 (both motors still) with a step of 0.5, half the
#: paper's initial weight range. [default]
SIGMA0 = 0.5
#: The trials a position of the final score, as Table 1's. [paper]
FINAL_TRIALS = 100
#: The comparison study's world: candidate 32 of the first calibration. [default]
CALIBRATION = pathlib.Path(__file__).resolve().parents[2] / "calibration" / "random-search.json"
COMPARISON_CANDIDATE = 32


def generation_seed(seed: int, generation: int) -> int:
    """The seed of a generation's trials: every run and generation its own."""
    return (seed << 32) + generation


def fresh_seed(seed: int) -> int:
    """The seed of a run's fresh trials, which no generation's trials share."""
    return (seed << 32) + 2**31


@dataclass
class Run:
    first_best: np.ndarray  # the first generation's best weights, by its own trials
    mean: np.ndarray  # the final mean of the search distribution
    episodes: int
    generations: int


def optimise(episodes: int, seed: int, world=None) -> Run:
    """CMA-ES on the weights until the next generation would pass ``episodes`` episodes.
    ``seed`` (at least 1: pycma takes 0 for the clock) seeds pycma and the trials."""
    world = islands.World(world)  # built once, for every generation
    es = cma.CMAEvolutionStrategy(
        np.zeros(GENES),
        SIGMA0,
        {"seed": seed, "verbose": -9, "verb_log": 0, "verb_disp": 0},
    )
    spent, generation, first_best = 0, 0, None
    while spent + es.popsize * len(POSITIONS) <= episodes:
        candidates = np.array(es.ask())
        fitness = islands.evaluate(
            candidates, positions=POSITIONS, seed=generation_seed(seed, generation), world=world
        ).mean(axis=1)
        if first_best is None:
            first_best = candidates[np.argmax(fitness)]
        es.tell(list(candidates), list(-fitness))  # pycma minimises
        spent += fitness.size * len(POSITIONS)
        generation += 1
    return Run(first_best, np.array(es.mean), spent, generation)


def score(weights: np.ndarray, trials: int, seed: int, world=None) -> np.ndarray:
    """The weights' mean fitness on each position over ``trials`` fresh trials."""
    return islands.evaluate(weights[None, :], positions=POSITIONS, trials=trials, seed=seed, world=world)[0]


def comparison_world(path: pathlib.Path) -> pathlib.Path:
    """Writes the comparison study's world (a world file, TOML) to ``path``."""
    world = json.loads(CALIBRATION.read_text())["candidates"][COMPARISON_CANDIDATE]["world"]

    def value(v):
        return json.dumps(v) if isinstance(v, str) else str(v).lower() if isinstance(v, bool) else repr(v)

    lines = [f"{k} = {value(v)}" for k, v in world.items() if not isinstance(v, dict)]
    for k, table in world.items():
        if isinstance(table, dict):
            lines += [f"[{k}]"] + [f"{kk} = {value(vv)}" for kk, vv in table.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20_000, help="episodes a run (default 20,000)")
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--seed", type=int, default=1, help="run r has seed SEED + r")
    parser.add_argument("--world", help="a world file (default: the default world)")
    parser.add_argument("--comparison-world", action="store_true", help="docs/COMPARISON.md's world")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        world = args.world
        if args.comparison_world:
            world = comparison_world(pathlib.Path(scratch) / "comparison.toml")
        finals = []
        for r in range(args.runs):
            seed = args.seed + r
            start = time.perf_counter()
            run = optimise(args.episodes, seed, world)
            final = score(run.mean, FINAL_TRIALS, fresh_seed(seed), world)
            finals.append(final)
            print(
                f"run {r}: seed {seed}, {run.generations} generations, {run.episodes} episodes, "
                f"{time.perf_counter() - start:.1f} s; final mean over {FINAL_TRIALS} trials a "
                f"position: {final.mean():.1f} ({' '.join(f'{f:.1f}' for f in final)})",
                flush=True,
            )
        finals = np.array(finals)
        overall = finals.mean(axis=1)
        print(f"{args.runs} runs, {os.cpu_count()} cores: overall {overall.mean():.1f} (sd "
              f"{overall.std(ddof=1) if args.runs > 1 else 0:.1f}); by position "
              f"{' '.join(f'{m:.1f}' for m in finals.mean(axis=0))}")


if __name__ == "__main__":
    main()
