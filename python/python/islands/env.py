"""The paper's task as a Gymnasium environment: push the box up the corridor."""

from __future__ import annotations

import os
from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _islands

#: The largest sensor reading, and motor command. [ksim]
MAX_READING = 1023
MAX_MOTOR = 10

#: The seeds an episode started without one draws from: 0 to 2**63 - 1. [default]
SEEDS = 2**63


def observation_space() -> spaces.Box:
    """One robot's observation: its 8 readings, 0 to 1023 each."""
    return spaces.Box(0, MAX_READING, (8,))


def action_space() -> spaces.MultiDiscrete:
    """One robot's action: its two motor commands, left then right, -10 to 10 each."""
    return spaces.MultiDiscrete([2 * MAX_MOTOR + 1] * 2, start=[-MAX_MOTOR, -MAX_MOTOR])


def episode_seed(generator: np.random.Generator) -> int:
    """The seed of an episode started without one, drawn from the environment's generator."""
    return int(generator.integers(0, SEEDS))


def _action(action: Any) -> tuple[int, int]:
    """An action as (left, right), else TypeError or ValueError naming it (the range is the
    simulator's check)."""
    a = np.asarray(action)
    if a.dtype.kind not in "biuf":
        raise TypeError(f"action {action!r}: must be two integers (left, right)")
    if a.dtype.kind not in "iu":
        raise ValueError(f"action of dtype {a.dtype}: must be integers")
    if a.shape != (2,):
        raise ValueError(f"action of shape {a.shape}: must be (2,): left, right")
    return int(a[0]), int(a[1])


class BoxPushingEnv(gymnasium.Env):
    """The Khepera robot pushing the box, from one of the nine starting positions.

    - Observations: the 8 infrared readings, 0 to 1023 each (noise included), in KSim's
      sensor order; the last one, after the 100th step, is the final pose's without noise
      (no step follows that would draw it).
    - Actions: the two motor commands, left then right, each -10 to 10 (integers; anything
      else raises ``ValueError``, or ``TypeError`` for no numbers, and is no step).
    - Infos: ``fitness``, ``box_displacement`` and ``robot_to_box`` (mm), ``robot`` (x, y,
      heading: an array), ``box`` (its centre: an array) and ``steps``.
    - An episode is the paper's trial of 100 steps. Each step's reward is the change of the
      paper's fitness (box displacement minus half the robot-to-box distance, mm), counted
      from 0 before the first step, so an episode's return is the trial's fitness (up to the
      rounding of the sum).
    - ``reset(seed=S)`` starts the very trial that ``islands.simulate(position, ...,
      trials=1, seed=S)`` runs; with no seed, one is drawn from the environment's generator.

    - ``render_mode="rgb_array"``: ``render()`` returns the frame of the step now, an array
      of height x width x 3 bytes (RGB), one size for every frame of a world: the corridor
      with its bricks, the robot with its heading and its 8 sensors' fans shaded by their
      readings, the box, and the paths of both so far. A frame is a pure function of the
      episode's state, drawn as ``islands draw --gif`` draws its frames.

    ``position`` is the starting position (0 to 8), ``world`` a world file (TOML) in place of
    the default world.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": _islands.FRAMES_PER_SECOND}

    def __init__(
        self,
        position: int = 4,
        world: Optional[str | os.PathLike[str]] = None,
        render_mode: Optional[str] = None,
    ):
        super().__init__()
        if render_mode is not None and not isinstance(render_mode, str):
            raise TypeError(f"render_mode {render_mode!r}: must be a string or None")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: must be 'rgb_array' or None")
        self.render_mode = render_mode
        self.position = int(position)
        self.world = None if world is None else os.fspath(world)
        # Built once, for every episode; a bad world or position is refused now.
        self._world = _islands.World(self.world)
        _islands.Episode(self._world, self.position, 0)
        self.observation_space = observation_space()
        self.action_space = action_space()
        self._episode = None
        self._fitness = 0.0

    def _observation(self) -> np.ndarray:
        return np.asarray(self._episode.sensors(), dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        fitness, box_displacement, distance = self._episode.outcome()
        return {
            "fitness": fitness,
            "box_displacement": box_displacement,
            "robot_to_box": distance,
            "robot": np.array(self._episode.robot()),
            "box": np.array(self._episode.box_centre()),
            "steps": self._episode.steps,
        }

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:
            seed = episode_seed(self.np_random)
        self._episode = _islands.Episode(self._world, self.position, int(seed))
        self._fitness = 0.0
        return self._observation(), self._info()

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        if self._episode.done:
            raise RuntimeError("the episode is over: call reset()")
        self._episode.step(*_action(action))
        info = self._info()
        reward = info["fitness"] - self._fitness
        self._fitness = info["fitness"]
        return self._observation(), float(reward), self._episode.done, False, info

    def render(self) -> Optional[np.ndarray]:
        """The frame of the step now (``render_mode="rgb_array"``); None, with a warning,
        without a render mode."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() needs render_mode='rgb_array'")
            return None
        if self._episode is None:
            raise RuntimeError("call reset() before render()")
        return self._episode.frame()
