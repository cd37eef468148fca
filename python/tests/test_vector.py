"""The native vector environment against Gymnasium's SyncVectorEnv of single environments."""

from __future__ import annotations

import functools

import gymnasium
import numpy as np
import pytest

import islands

ID = "islands/BoxPushing-v0"
#: Steps enough for at least three whole episodes of 100 steps each, with the next-step
#: autoreset's step between them, and a few steps of a fourth.
STEPS = 3 * 101 + 7


def actions(n, steps, seed=0):
    return np.random.default_rng(seed).integers(-10, 11, size=(steps, n, 2))


def run(env, seed, moves):
    """Everything the environment gives from reset(seed=seed) through the moves."""
    record = [env.reset(seed=seed)]
    for a in moves:
        record.append(env.step(a))
    return record


def assert_same(a, b, where=""):
    """Equal bit for bit: the same types, dtypes, shapes, keys and values."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), where
        for key in a:
            assert_same(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    else:
        a, b = np.asarray(a), np.asarray(b)
        assert a.dtype == b.dtype and a.shape == b.shape, (where, a.dtype, b.dtype)
        assert a.tobytes() == b.tobytes(), where


def test_make_vec_gives_the_native_vector_environment():
    env = gymnasium.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(env, islands.BoxPushingVectorEnv)
    assert isinstance(env, gymnasium.vector.VectorEnv)
    assert env.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    assert env.observation_space == gymnasium.vector.utils.batch_space(
        gymnasium.spaces.Box(0, 1023, (8,)), 3
    )
    assert env.action_space.shape == (3, 2)
    # Its default for make_vec.
    assert isinstance(gymnasium.make_vec(ID, num_envs=2), islands.BoxPushingVectorEnv)


def test_its_trajectories_are_the_single_environments_bit_for_bit():
    # One starting position for all, made by make_vec both ways.
    moves = actions(4, STEPS)
    sync = gymnasium.make_vec(ID, num_envs=4, vectorization_mode="sync", position=6)
    native = gymnasium.make_vec(ID, num_envs=4, vectorization_mode="vector_entry_point", position=6)
    want, got = run(sync, 21, moves), run(native, 21, moves)
    assert_same(got, want)
    # Three whole episodes in every environment, and a fourth begun.
    ends = np.array([r[2] for r in got[1:]])
    assert (ends.sum(axis=0) == 3).all()
    assert (got[-1][4]["steps"] == 7).all()
    # The episodes differ between environments (their seeds do).
    assert len({r.tobytes() for r in got[50][0]}) == 4


def test_a_position_each_and_a_list_of_seeds():
    positions = [0, 2, 5, 8, 4]
    moves = actions(5, STEPS, seed=1)
    sync = gymnasium.vector.SyncVectorEnv(
        [functools.partial(gymnasium.make, ID, position=p) for p in positions]
    )
    native = islands.BoxPushingVectorEnv(5, position=positions)
    seeds = [9, 4, 4, 0, 2**40]
    assert_same(run(native, seeds, moves), run(sync, seeds, moves))


def test_results_do_not_depend_on_the_threads():
    # Enough environments that the steps are spread over the threads.
    n, moves = 300, actions(300, 120, seed=2)
    one = islands.BoxPushingVectorEnv(n, position=3, threads=1)
    two = islands.BoxPushingVectorEnv(n, position=3, threads=2)
    assert one.threads == 1 and two.threads == 2
    assert_same(run(one, 5, moves), run(two, 5, moves))


def test_bad_input_raises_naming_the_argument_and_does_nothing():
    env = islands.BoxPushingVectorEnv(3, position=[1, 2, 3])
    twin = islands.BoxPushingVectorEnv(3, position=[1, 2, 3])
    env.reset(seed=1)
    twin.reset(seed=1)
    good = np.array([[10, 9], [3, -4], [0, 10]])
    bad = good.copy()
    bad[1] = (20, 20)
    with pytest.raises(ValueError, match=r"^actions\[1\] \(20, 20\): speed 20 is outside -10..10$"):
        env.step(bad)
    with pytest.raises(ValueError, match=r"actions of shape \(3, 3\): must be \(3, 2\)"):
        env.step(np.zeros((3, 3), dtype=int))
    with pytest.raises(ValueError, match=r"actions of shape \(2, 2\)"):
        env.step(good[:2])
    with pytest.raises(ValueError, match="actions of dtype float64: must be integers"):
        env.step(good.astype(float))
    with pytest.raises(TypeError, match="actions 'go': must be an array of integers"):
        env.step("go")
    # Nothing was done: the environment steps on as its twin, which saw none of it.
    assert_same(env.step(good), twin.step(good))
    with pytest.raises(ValueError, match="^num_envs 0: must be 1 to"):
        islands.BoxPushingVectorEnv(0)
    with pytest.raises(TypeError, match="^num_envs 2.5: must be an integer$"):
        islands.BoxPushingVectorEnv(2.5)
    with pytest.raises(ValueError, match=r"^position \[1, 2\]: must be one starting position or 3 of them$"):
        islands.BoxPushingVectorEnv(3, position=[1, 2])
    with pytest.raises(ValueError, match=r"^position\[2\] = 9: must be a starting position \(0 to 8\)$"):
        islands.BoxPushingVectorEnv(3, position=[1, 2, 9])
    with pytest.raises(TypeError, match=r"^position\[0\] 'a': must be an integer$"):
        islands.BoxPushingVectorEnv(1, position="a")
    with pytest.raises(ValueError, match="^threads 0: must be 1 to"):
        islands.BoxPushingVectorEnv(2, threads=0)
    with pytest.raises(ValueError, match="^seed -1: must be 0 to"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match=r"^seed \[1, 2\]: must be one integer or 3 of them$"):
        env.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="reset_mask is not supported"):
        env.reset(options={"reset_mask": np.ones(3, dtype=np.bool_)})
    with pytest.raises(RuntimeError, match="reset"):
        islands.BoxPushingVectorEnv(2).step(np.zeros((2, 2), dtype=int))


def test_the_single_environment_refuses_actions_outside_its_space():
    env = islands.BoxPushingEnv(position=4)
    env.reset(seed=3)
    with pytest.raises(ValueError, match=r"^action \(20, 20\): speed 20 is outside -10..10$"):
        env.step((20, 20))
    with pytest.raises(ValueError, match=r"action \(0, -11\)"):
        env.step(np.array([0, -11]))
    with pytest.raises(ValueError, match="action of dtype float64: must be integers"):
        env.step(np.array([1.5, 2.0]))
    with pytest.raises(ValueError, match=r"action of shape \(3,\)"):
        env.step([1, 2, 3])
    with pytest.raises(TypeError, match="action 'ab'"):
        env.step("ab")
    # None of it was a step.
    assert env.step((10, 10))[4]["steps"] == 1


def test_changing_the_arrays_it_gives_changes_nothing():
    env, twin = islands.BoxPushingVectorEnv(2), islands.BoxPushingVectorEnv(2)
    env.reset(seed=8)
    twin.reset(seed=8)
    for a in actions(2, 5, seed=3):
        observation, reward, terminated, truncated, info = env.step(a)
        for array in (observation, reward, terminated, truncated, info["robot"]):
            array[...] = 1
        twin.step(a)
    a = np.full((2, 2), 10)
    assert_same(env.step(a), twin.step(a))
