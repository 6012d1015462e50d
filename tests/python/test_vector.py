"""il.make_vec: the EnvPool-style vector env (il::VecEnv), Gymnasium 1.x next-step autoreset."""
import threading

import numpy as np
import pytest

GAS = np.array([0.0, 1.0, 0.0], dtype=np.float32)


def test_shapes_dtypes_and_spaces(il):
    v = il.make_vec("CarRacing-v3", num_envs=3, num_threads=2)
    obs, infos = v.reset(seed=0)
    assert obs.shape == (3, 96, 96, 3) and obs.dtype == np.uint8
    assert isinstance(infos, dict)
    assert obs in v.observation_space and obs[0] in v.single_observation_space
    assert v.single_action_space.shape == (3,) and v.action_space.shape == (3, 3)
    obs, rew, term, trunc, infos = v.step(np.tile(GAS, (3, 1)))
    assert rew.dtype == np.float64 and rew.shape == (3,)
    assert term.dtype == np.bool_ and trunc.dtype == np.bool_ and term.shape == (3,)
    assert infos["tiles_visited"].shape == (3,) and infos["_tiles_visited"].all()
    assert v.num_envs == 3 and v.num_threads == 2
    v.close()
    v.close()
    with pytest.raises(RuntimeError, match="closed"):
        v.step(np.tile(GAS, (3, 1)))


def test_copies_equal_single_envs_with_seed_plus_i(il):
    v = il.make_vec("car_racing", num_envs=3, obs="dict")
    envs = [il.make("car_racing", obs="dict") for _ in range(3)]
    obs, _ = v.reset(seed=10)
    for i, e in enumerate(envs):
        o, _ = e.reset(seed=10 + i)
        assert np.array_equal(obs["pixels"][i], o["pixels"]) and np.array_equal(obs["state"][i], o["state"])
    rng = np.random.default_rng(0)
    for _ in range(10):
        a = rng.uniform([-1, 0, 0], [1, 1, 1], size=(3, 3)).astype(np.float32)
        obs, rew, *_ = v.step(a)
        for i, e in enumerate(envs):
            o, r, *_ = e.step(a[i])
            assert r == rew[i] and np.array_equal(obs["pixels"][i], o["pixels"])


def test_seed_list_and_continuation(il):
    v = il.make_vec("car_racing", num_envs=2, obs="state")
    obs, _ = v.reset(seed=[5, 9])
    for i, s in enumerate([5, 9]):
        assert np.array_equal(obs[i], il.make("car_racing", obs="state").reset(seed=s)[0])
    # reset() continues each copy's stream: the same as a single env's reset() after reset(seed=s)
    obs, _ = v.reset()
    for i, s in enumerate([5, 9]):
        e = il.make("car_racing", obs="state")
        e.reset(seed=s)
        assert np.array_equal(obs[i], e.reset()[0])
    with pytest.raises(ValueError, match="3 seeds for 2 copies"):
        v.reset(seed=[1, 2, 3])


def test_buffer_contract_views_and_copy(il):
    v = il.make_vec("car_racing", num_envs=2, obs="state")
    o0, _ = v.reset(seed=0)
    keep = o0.copy()
    o1, r1, *_ = v.step(np.tile(GAS, (2, 1)))
    assert o1 is o0 and not np.array_equal(o0, keep)  # the same buffer, overwritten
    c = il.make_vec("car_racing", num_envs=2, obs="state", copy=True)
    p0, _ = c.reset(seed=0)
    p1, *_ = c.step(np.tile(GAS, (2, 1)))
    assert p1 is not p0 and np.array_equal(p0, keep) and np.array_equal(p1, o1)
    v.close()
    assert o1.sum() == o1.sum()  # views stay valid after close()


def test_next_step_autoreset(il):
    n = 2
    v = il.make_vec("car_racing", num_envs=n, obs="state", max_episode_steps=3)
    v.reset(seed=0)
    acts = np.tile(GAS, (n, 1))
    for k in range(3):
        obs, rew, term, trunc, infos = v.step(acts)
    assert trunc.all() and not term.any()
    assert "lap_finished" in infos and infos["_lap_finished"].all()  # the final info
    final = obs.copy()
    eps = v.finished_episodes()
    assert sorted(e["env"] for e in eps) == [0, 1] and all(e["length"] == 3 for e in eps)
    obs, rew, term, trunc, infos = v.step(acts)
    assert (rew == 0).all() and not term.any() and not trunc.any() and v.was_reset.all()
    for i in range(n):  # the new episode's first observation: the copy's stream continued
        e = il.make("car_racing", obs="state", max_episode_steps=3)
        e.reset(seed=i)
        for _ in range(3):
            last = e.step(GAS)[0]
        assert np.array_equal(final[i], last)
        assert np.array_equal(obs[i], e.reset()[0])
    obs, rew, *_ = v.step(acts)
    assert not v.was_reset.any() and (rew != 0).all()


def test_discrete_vector(il):
    v = il.make_vec("CarRacing-v3", num_envs=2, continuous=False, obs="state")
    v.reset(seed=0)
    assert v.single_action_space.n == 5
    v.step(np.array([3, 0]))
    with pytest.raises(ValueError, match="copy 1: invalid discrete action"):
        v.step(np.array([3, 5]))


def test_bad_vector_actions(il):
    v = il.make_vec("point_mass", num_envs=2)
    with pytest.raises(RuntimeError, match="before reset"):
        v.step(np.zeros((2, 2)))
    v.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2,\), expected \(2, 2\)"):
        v.step(np.zeros(2))
    with pytest.raises(ValueError, match=r"copy 0: action\[1\] is nan"):
        v.step(np.array([[0, np.nan], [0, 0]]))
    with pytest.raises(ValueError, match="num_envs"):
        il.make_vec("point_mass", num_envs=0)
    with pytest.raises(ValueError, match="unknown parameter"):
        il.make_vec("point_mass", num_envs=2, bogus=1)


def test_steps_release_the_gil(il):
    # Two vector envs stepped from two Python threads give the same results as stepped alone.
    def drive(out, seed):
        v = il.make_vec("car_racing", num_envs=2, obs="state")
        v.reset(seed=seed)
        total = 0.0
        for _ in range(50):
            total += v.step(np.tile(GAS, (2, 1)))[1].sum()
        out[seed] = total
    alone, both = {}, {}
    drive(alone, 0), drive(alone, 1)
    ts = [threading.Thread(target=drive, args=(both, s)) for s in (0, 1)]
    [t.start() for t in ts]
    [t.join() for t in ts]
    assert alone == both
