"""The environment's frames: render_mode="rgb_array", Gymnasium's RecordVideo, and the frames
that `islands draw --gif` writes."""

from __future__ import annotations

import os
import subprocess
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

import islands

#: The default world's frame: its corridor and margin, 320 x 960 mm at 0.6 pixels a mm.
SHAPE = (576, 192, 3)


def made(seed=None, position=2):
    env = gymnasium.make("islands/BoxPushing-v0", position=position, render_mode="rgb_array")
    if seed is not None:
        env.reset(seed=seed)
    return env


def episode_frames(env, seed, action=(10, 8)):
    """The frames of one episode from `reset(seed=seed)`: one before the first step, one
    after each."""
    env.reset(seed=seed)
    frames, done = [env.render()], False
    while not done:
        _, _, done, _, _ = env.step(np.array(action))
        frames.append(env.render())
    return frames


def test_render_returns_the_frame_of_the_step_now():
    env = made(seed=3)
    assert env.metadata["render_modes"] == ["rgb_array"]
    assert env.metadata["render_fps"] == 25
    first = env.render()
    assert isinstance(first, np.ndarray) and first.shape == SHAPE and first.dtype == np.uint8
    # Rendering again, or from a copy, changes nothing; a step moves the robot.
    assert np.array_equal(env.render(), first)
    env.step(np.array([10, 10]))
    moved = env.render()
    assert moved.shape == SHAPE and not np.array_equal(moved, first)
    # The floor's corner and the wall at the far end.
    assert tuple(first[0, 0]) == (0xFA, 0xFA, 0xFA)
    assert tuple(first[15, SHAPE[1] // 2]) == (0x77, 0x77, 0x77)


def test_a_frame_is_a_pure_function_of_the_episodes_state():
    a, b, other = made(), made(), made()
    ours, theirs = episode_frames(a, 7), episode_frames(b, 7)
    assert len(ours) == 101
    for step, (x, y) in enumerate(zip(ours, theirs)):
        assert np.array_equal(x, y), f"step {step}"
    # Another seed's noise takes another path; and rendering does not change the episode.
    assert not np.array_equal(episode_frames(other, 8)[-1], ours[-1])
    plain = gymnasium.make("islands/BoxPushing-v0", position=2)
    observation, _ = plain.reset(seed=7)
    a.reset(seed=7)
    for _ in range(100):
        a.render()
        seen, *_ = a.step(np.array([10, 8]))
        observation, *_ = plain.step(np.array([10, 8]))
        assert np.array_equal(seen, observation)


def test_record_video_writes_an_episode_a_frame_a_step(tmp_path):
    videos = tmp_path / "videos"
    env = RecordVideo(made(), str(videos), episode_trigger=lambda _: True, disable_logger=True)
    env.reset(seed=4)
    done = False
    while not done:
        _, _, done, _, _ = env.step(np.array([10, 9]))
    # The frames recorded are the frames of the episode, exactly (the video is lossy).
    recorded = list(env.recorded_frames)
    want = episode_frames(made(), 4, action=(10, 9))
    assert len(recorded) == len(want) == 101
    assert all(np.array_equal(r, w) for r, w in zip(recorded, want))
    env.close()
    (video,) = videos.glob("*.mp4")
    from moviepy import VideoFileClip

    with VideoFileClip(str(video)) as clip:
        assert tuple(clip.size) == (SHAPE[1], SHAPE[0])
        assert clip.fps == 25
        assert sum(1 for _ in clip.iter_frames()) == 101


def test_the_command_lines_animation_has_the_same_frames(tmp_path):
    # Position 0 of `draw` draws its noise from the seed's child 0, as reset(seed=...) does.
    gif = tmp_path / "trial.gif"
    subprocess.run(
        [os.environ["ISLANDS_BIN"], "draw", "--gif", str(gif), "--positions", "0",
         "--constant", "10,9", "--seed", "6"],
        check=True, capture_output=True,
    )
    want = episode_frames(made(position=0), 6, action=(10, 9))
    from PIL import Image, ImageSequence

    with Image.open(gif) as animation:
        frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(animation)]
    assert len(frames) == len(want)
    for step, (got, w) in enumerate(zip(frames, want)):
        # Quantised to a palette of its own: within a unit on average, mostly exact.
        off = np.abs(got.astype(int) - w.astype(int))
        assert off.mean() < 1 and (off == 0).mean() > 0.9, f"step {step}"


def test_bad_render_modes_are_refused_and_no_mode_renders_nothing():
    with pytest.raises(ValueError, match="render_mode 'human'"):
        islands.BoxPushingEnv(render_mode="human")
    with pytest.raises(TypeError, match="render_mode 3"):
        islands.BoxPushingEnv(render_mode=3)
    with pytest.raises(RuntimeError, match="reset"):
        islands.BoxPushingEnv(render_mode="rgb_array").render()
    env = islands.BoxPushingEnv()
    env.reset(seed=1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.render() is None
    assert any("render_mode" in str(w.message) for w in caught)
