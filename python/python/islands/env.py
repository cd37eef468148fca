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


class BoxPushingEnv(gymnasium.Env):
    """The Khepera robot pushing the box, from one of the nine starting positions.

    - Observations: the 8 infrared readings, 0 to 1023 each (noise included), in KSim's
      sensor order; the last one, after the 100th step, is the final pose's without noise
      (no step follows that would draw it).
    - Actions: the two motor commands, left then right, each -10 to 10.
    - An episode is the paper's trial of 100 steps. Each step's reward is the change of the
      paper's fitness (box displacement minus half the robot-to-box distance, mm), counted
      from 0 before the first step, so an episode's return is the trial's fitness (up to the
      rounding of the sum).
    - ``reset(seed=S)`` starts the very trial that ``islands.simulate(position, ...,
      trials=1, seed=S)`` runs; with no seed, one is drawn from the environment's generator.

    ``position`` is the starting position (0 to 8), ``world`` a world file (TOML) in place of
    the default world.
    """

    metadata = {"render_modes": []}

    def __init__(self, position: int = 4, world: Optional[str | os.PathLike[str]] = None):
        super().__init__()
        self.position = int(position)
        self.world = None if world is None else os.fspath(world)
        # Built once, for every episode; a bad world or position is refused now.
        self._world = _islands.World(self.world)
        _islands.Episode(self._world, self.position, 0)
        self.observation_space = spaces.Box(0, MAX_READING, (8,))
        self.action_space = spaces.MultiDiscrete(
            [2 * MAX_MOTOR + 1] * 2, start=[-MAX_MOTOR, -MAX_MOTOR]
        )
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
            "robot": self._episode.robot(),
            "box": self._episode.box_centre(),
            "steps": self._episode.steps,
        }

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        self._episode = _islands.Episode(self._world, self.position, int(seed))
        self._fitness = 0.0
        return self._observation(), self._info()

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        if self._episode.done:
            raise RuntimeError("the episode is over: call reset()")
        left, right = (int(a) for a in np.asarray(action).reshape(2))
        self._episode.step(left, right)
        info = self._info()
        reward = info["fitness"] - self._fitness
        self._fitness = info["fitness"]
        return self._observation(), float(reward), self._episode.done, False, info
