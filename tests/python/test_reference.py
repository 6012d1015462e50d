"""Frames and rewards from Python equal the Gymnasium CarRacing-v3 recordings (tests/data/car_racing_v3):
every recorded frame pixel-exact outside the score glyphs, every reward of the 300-step open-loop drive
to the bit, and the tile counts, as the C++ tests compare them (tests/car_racing/test_env_plugin.cpp).
il.make("CarRacing-v3") steps the car in pybox2d's arithmetic, so the car is where Gymnasium's is."""
import os

import numpy as np
import pytest

from conftest import REF, diff_outside_score, read_png, reference, schedule_action


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_frames_rewards_and_tiles_equal_the_recording(il, seed):
    traj = reference(seed)
    env = il.make("CarRacing-v3")
    obs, info = env.reset(seed=seed)
    assert info == {}
    frames = os.path.join(REF, f"seed_{seed}", "frames")
    assert diff_outside_score(obs, read_png(os.path.join(frames, "reset.png"))) == 0
    compared = 0
    for k, want in enumerate(traj["steps"]):
        obs, reward, terminated, truncated, info = env.step(schedule_action(traj, k))
        png = os.path.join(frames, f"step_{k:03d}.png")
        if os.path.exists(png):
            assert diff_outside_score(obs, read_png(png)) == 0, k
            compared += 1
        assert reward == want["reward"], k
        assert int(info["tiles_visited"]) == want["tile_visited_count"], k
        assert terminated == want["terminated"] and truncated == want["truncated"], k
    assert compared == 7  # steps 0, 1, 10, 50, 100, 200, 299
    assert env.trace("step")["reward_accumulated"] == traj["steps"][-1]["reward_accumulated"]


def test_track_equals_the_recording(il):
    import json
    with open(os.path.join(REF, "seed_0", "track.json")) as f:
        want = json.load(f)
    env = il.make("car_racing", obs="state")
    env.reset(seed=0)
    got = env.trace("episode")
    assert got["num_tiles"] == want["num_tiles"]
    assert got["track"] == want["track"]
