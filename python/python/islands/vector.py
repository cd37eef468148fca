"""The paper's task as a native Gymnasium vector environment: every episode stepped in Rust."""

from __future__ import annotations

import operator
import os
from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _args, _islands
from .env import action_space, episode_seed, observation_space

#: The info keys of a step or a reset, each an array over the environments (with its
#: ``_key`` mask, as Gymnasium's vector environments give them).
INFO_KEYS = ("fitness", "box_displacement", "robot_to_box", "robot", "box", "steps")


#: The most environments one vector environment steps: a million robots, beyond which
#: memory, not speed, would be the bound. [default]
MAX_ENVS = 2**20


def _positions(value: Union[int, Sequence[int]], num_envs: int) -> list[int]:
    """One starting position for all environments, or one each, as a list of ints (their
    range is the simulator's check)."""
    try:
        return [operator.index(value)] * num_envs
    except TypeError:
        pass
    positions = _args.positions("position", value)
    if len(positions) != num_envs:
        raise ValueError(
            f"position {positions!r}: must be one starting position or {num_envs} of them"
        )
    return positions


class BoxPushingVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` robots pushing their boxes, stepped together in Rust: each step of all
    the episodes is one call, run over the worker threads without the GIL, numpy arrays in
    and out. ``gymnasium.make_vec("islands/BoxPushing-v0", num_envs=N)`` makes one (its
    ``vectorization_mode="vector_entry_point"``).

    Each environment is a :class:`~islands.BoxPushingEnv`, step for step and bit for bit,
    and the whole is what Gymnasium's ``SyncVectorEnv`` of them gives, faster:

    - observations ``(N, 8)`` float32, rewards ``(N,)`` float64, terminations and
      truncations ``(N,)`` bool (an episode ends after its 100th step and is never
      truncated); the infos are the single environment's, each an array over the
      environments with its ``_key`` mask (read-only, all true: every environment has every
      key);
    - Gymnasium's next-step autoreset (``AutoresetMode.NEXT_STEP``): the step after an
      episode's last starts it afresh (its action ignored), with reward 0;
    - ``reset(seed=S)`` seeds environment i with ``S + i`` (or with the i-th of a list of
      seeds), and an episode started afresh draws its seed from environment i's generator,
      as the single environment's ``reset()`` does. So environment i's episodes are those
      of ``BoxPushingEnv`` reset with seed ``S + i`` and then autoreset.

    ``position`` is one starting position (0 to 8) for all, or a list of ``num_envs``;
    ``world`` a world file (TOML); ``threads`` the worker threads (default: one per core),
    used from 128 environments up. The results do not depend on the threads.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        position: Union[int, Sequence[int]] = 4,
        world: Optional[str | os.PathLike[str]] = None,
        threads: Optional[int] = None,
    ):
        super().__init__()
        self.num_envs = _args.whole("num_envs", num_envs, 1, MAX_ENVS)
        self.positions = _positions(position, self.num_envs)
        threads = _args.whole("threads", threads, 1, 2**16 - 1)
        self.world = None if world is None else os.fspath(world)
        self._episodes = _islands.Episodes(_islands.World(self.world), self.positions, threads)
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        # Environment i's generator, as BoxPushingEnv's np_random: made at its first reset.
        self._generators: list[Optional[np.random.Generator]] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._started = False
        self._mask = np.ones(self.num_envs, dtype=np.bool_)
        self._mask.flags.writeable = False

    @property
    def threads(self) -> int:
        """The threads the episodes are stepped on: below 128 environments the calling
        thread alone (handing out the work would cost more than it saves), else the worker
        threads."""
        return self._episodes.threads

    def _seeds(self, seed: Union[int, Sequence[Optional[int]], None]) -> list[Optional[int]]:
        if seed is None:
            return [None] * self.num_envs
        try:
            s = operator.index(seed)
        except TypeError:
            pass
        else:
            return [_args.whole("seed", s + i, 0, _args.U64) for i in range(self.num_envs)]
        if isinstance(seed, (str, bytes)) or not isinstance(seed, Sequence):
            raise TypeError(f"seed {seed!r}: must be an integer or a list of them")
        if len(seed) != self.num_envs:
            raise ValueError(f"seed {list(seed)!r}: must be one integer or {self.num_envs} of them")
        return [_args.whole(f"seed[{i}]", s, 0, _args.U64) for i, s in enumerate(seed)]

    def _generator(self, i: int) -> np.random.Generator:
        if self._generators[i] is None:
            self._generators[i], _ = seeding.np_random()
        return self._generators[i]  # type: ignore[return-value]

    def _info(self, state: tuple) -> dict[str, Any]:
        info: dict[str, Any] = {}
        for key, value in zip(INFO_KEYS, state):
            info[key] = value
            info[f"_{key}"] = self._mask
        return info

    def reset(
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[dict[str, Any]] = None,
    ):
        """Starts every episode afresh (environment i from seed ``S + i`` for ``seed=S``);
        returns the observations and the infos."""
        if options and "reset_mask" in options:
            raise ValueError(
                f"options {options!r}: reset_mask is not supported (the next-step autoreset "
                "starts finished episodes)"
            )
        starts = []
        for i, s in enumerate(self._seeds(seed)):
            # As BoxPushingEnv.reset: a seed given seeds the generator and the episode.
            if s is None:
                s = episode_seed(self._generator(i))
            else:
                self._generators[i], _ = seeding.np_random(s)
            starts.append((i, s))
        observation, _, _, *info = self._episodes.reset(starts)
        self._autoreset[:] = False
        self._started = True
        return observation, self._info(info)

    def step(self, actions):
        """A step of every environment with its row of ``actions`` (``(N, 2)`` integers,
        -10 to 10); an environment whose episode ended at the last step starts afresh
        instead."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        starts = []
        if self._autoreset.any():
            starts = [
                (int(i), episode_seed(self._generator(int(i))))
                for i in np.flatnonzero(self._autoreset)
            ]
        observation, reward, terminated, *info = self._episodes.step(actions, starts)
        self._autoreset = terminated.copy()  # the caller may change the array it gets
        truncated = np.zeros(self.num_envs, dtype=np.bool_)
        return observation, reward, terminated, truncated, self._info(info)
