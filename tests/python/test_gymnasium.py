"""The Gymnasium adapter against a real gymnasium (skipped when it is not importable)."""
import warnings

import numpy as np
import pytest

from conftest import gymnasium_or_skip


@pytest.mark.parametrize("kwargs", [
    dict(env_id="CarRacing-v3", render_mode="rgb_array"),
    dict(env_id="CarRacing-v3", continuous=False),
    dict(env_id="car_racing", obs="state"),
    dict(env_id="car_racing", obs="dict"),
    dict(env_id="point_mass"),
])
def test_check_env_passes(il, kwargs):
    gym = gymnasium_or_skip()
    from gymnasium.utils.env_checker import check_env
    env = il.make(kwargs.pop("env_id"), **kwargs)
    assert isinstance(env, gym.Env)
    assert isinstance(env.observation_space, gym.spaces.Space) and isinstance(env.action_space, gym.spaces.Space)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the state's infinite bounds draw a warning
        check_env(env)


def test_gymnasium_make_and_make_vec(il):
    gym = gymnasium_or_skip()
    env = gym.make("il/CarRacing-v3")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (96, 96, 3)
    assert np.array_equal(obs, il.make("CarRacing-v3").reset(seed=0)[0])
    env.step(env.action_space.sample())
    pm = gym.make("il/point_mass", max_steps=10)
    pm.reset(seed=0)
    v = gym.make_vec("il/CarRacing-v3", num_envs=2, vectorization_mode="vector_entry_point", obs="state")
    assert isinstance(v, gym.vector.VectorEnv)
    assert v.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    o, _ = v.reset(seed=0)
    assert o.shape == (2, 35)
    v.step(v.action_space.sample())


def test_vector_env_is_a_gymnasium_vector_env(il):
    gym = gymnasium_or_skip()
    v = il.make_vec("point_mass", num_envs=3)
    assert isinstance(v, gym.vector.VectorEnv)
    assert v.action_space == gym.vector.utils.batch_space(v.single_action_space, 3)
    v.reset(seed=0)
    obs, *_ = v.step(v.action_space.sample())
    assert obs in v.observation_space
