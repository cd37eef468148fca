"""The compiled module: the library's commands, its simulator and its controllers (see the
package's modules for the documented interface)."""

import os
from typing import Any, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "FRAMES_PER_SECOND",
    "Controller",
    "Episode",
    "Episodes",
    "World",
    "evaluate",
    "evolve_json",
    "report",
    "results",
    "run",
    "simulate_json",
]

_Path = Union[str, os.PathLike[str]]

#: Frames a second of a trial's frames, as a video or an animation shows them.
FRAMES_PER_SECOND: int

#: Every episode's state after a call of ``Episodes``: readings (N x 8), rewards, whether
#: over, fitness, box displacement, robot-to-box distance, robot pose (N x 3), box centre
#: (N x 2), steps taken.
_State = tuple[
    npt.NDArray[np.float32],
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
]

def simulate_json(
    position: int,
    constant: Optional[tuple[int, int]] = None,
    controller: Optional[_Path] = None,
    trials: int = 100,
    seed: int = 1,
    world: Optional[_Path] = None,
) -> str: ...
def evolve_json(
    out: _Path,
    positions: Sequence[int],
    population: int,
    births: int,
    target: float,
    seed: int,
    threads: Optional[int],
    world: Optional[_Path],
    quiet: bool,
) -> str: ...
def run(
    experiment: Optional[_Path],
    out: _Path,
    runs: Optional[int],
    seed: Optional[int],
    threads: Optional[int],
    quiet: bool,
) -> str: ...
def report(dir: _Path) -> str: ...
def results(dir: _Path) -> list[tuple[str, int, int, float, int, str, int, int, int]]: ...
def evaluate(
    genomes: Any,
    positions: Sequence[int],
    trials: int,
    seed: int,
    world: Optional[Union[_Path, World]],
    threads: Optional[int],
) -> npt.NDArray[np.float64]: ...

@final
class World:
    def __new__(cls, path: Optional[_Path] = None) -> World: ...

@final
class Episode:
    def __new__(cls, world: World, position: int, seed: int) -> Episode: ...
    def sensors(self) -> list[int]: ...
    def step(self, left: int, right: int) -> bool: ...
    @property
    def steps(self) -> int: ...
    @property
    def done(self) -> bool: ...
    def outcome(self) -> tuple[float, float, float]: ...
    def robot(self) -> tuple[float, float, float]: ...
    def box_centre(self) -> tuple[float, float]: ...
    def frame(self) -> npt.NDArray[np.uint8]: ...

@final
class Controller:
    @staticmethod
    def load(path: _Path) -> Controller: ...
    @staticmethod
    def from_arrays(
        weights: npt.ArrayLike,
        present: Optional[npt.ArrayLike] = None,
        topology: Optional[dict[str, Any]] = None,
    ) -> Controller: ...
    @staticmethod
    def gene_names(topology: Optional[dict[str, Any]] = None) -> list[str]: ...
    @property
    def weights(self) -> npt.NDArray[np.float64]: ...
    @property
    def present(self) -> npt.NDArray[np.bool_]: ...
    @property
    def topology(self) -> dict[str, Any]: ...
    def save(self, path: _Path) -> None: ...
    def reset(self) -> None: ...
    def act(self, observation: Sequence[float]) -> tuple[int, int]: ...

@final
class Episodes:
    def __new__(
        cls, world: World, positions: Sequence[int], threads: Optional[int] = None
    ) -> Episodes: ...
    def __len__(self) -> int: ...
    @property
    def threads(self) -> int: ...
    def reset(self, starts: Sequence[tuple[int, int]]) -> _State: ...
    def step(self, actions: npt.ArrayLike, starts: Sequence[tuple[int, int]]) -> _State: ...
