"""il.make: Gymnasium's Env API on the car_racing and point_mass plugins."""
import numpy as np
import pytest


def test_make_reset_step_types(il):
    env = il.make("CarRacing-v3")
    obs, info = env.reset(seed=0)
    assert obs.shape == (96, 96, 3) and obs.dtype == np.uint8
    assert isinstance(info, dict)
    assert obs in env.observation_space
    out = env.step(np.array([0.0, 1.0, 0.0], dtype=np.float32))
    assert isinstance(out, tuple) and len(out) == 5
    obs, reward, terminated, truncated, info = out
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert isinstance(info, dict) and info["tiles_visited"] == 2.0
    assert obs in env.observation_space
    assert env.action_space.shape == (3,) and env.action_space.dtype == np.float32
    assert np.array_equal(env.action_space.low, [-1, 0, 0]) and np.array_equal(env.action_space.high, [1, 1, 1])
    assert env.spec.id == "il/CarRacing-v3"
    assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] == 50
    env.close()


def test_observations_are_fresh_arrays(il):
    env = il.make("CarRacing-v3")
    o0, _ = env.reset(seed=0)
    keep = o0.copy()
    env.step([0.0, 1.0, 0.0])
    assert np.array_equal(o0, keep)


def test_same_seed_same_observation_and_track(il):
    a, b = il.make("car_racing", obs="dict"), il.make("car_racing", obs="dict")
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=7)
    assert all(np.array_equal(oa[k], ob[k]) for k in oa)
    assert a.trace("episode")["track"] == b.trace("episode")["track"]
    oc, _ = a.reset(seed=8)
    assert a.trace("episode")["track"] != b.trace("episode")["track"]
    # reset() continues the stream: same sequence of tracks after the same seed
    a.reset(seed=7), b.reset(seed=7)
    a.reset(), b.reset()
    assert a.trace("episode")["track"] == b.trace("episode")["track"]
    # and the first unseeded reset is random (not a fixed default)
    c, d = il.make("car_racing", obs="state"), il.make("car_racing", obs="state")
    c.reset(), d.reset()
    assert c.trace("episode")["track"] != d.trace("episode")["track"]


def test_np_random_reseeded(il):
    env = il.make("point_mass")
    env.reset(seed=3)
    x = env.np_random.random()
    env.reset(seed=3)
    assert env.np_random.random() == x


def test_obs_modes(il):
    s = il.make("car_racing", obs="state")
    o, _ = s.reset(seed=0)
    assert o.shape == (35,) and o.dtype == np.float32 and o in s.observation_space
    d = il.make("car_racing", obs="dict")
    o2, _ = d.reset(seed=0)
    assert set(o2) == {"pixels", "state"} and np.array_equal(o2["state"], o)
    assert o2 in d.observation_space
    with pytest.raises(ValueError, match="obs='depth'"):
        il.make("car_racing", obs="depth")


def test_state_only_matches_dict_state(il):
    s, d = il.make("car_racing", obs="state"), il.make("car_racing", obs="dict")
    s.reset(seed=2), d.reset(seed=2)
    for k in range(20):
        a = np.array([0.1 * (k % 3 - 1), 0.7, 0.0], dtype=np.float32)
        os_, rs, *_ = s.step(a)
        od, rd, *_ = d.step(a)
        assert np.array_equal(os_, od["state"]) and rs == rd


def test_discrete_variant(il):
    env = il.make("CarRacing-v3", continuous=False)
    assert env.action_space.n == 5
    env.reset(seed=0)
    for a in [3, np.int64(3), np.array(3), 0]:
        _, r, *_ = env.step(a)
        assert isinstance(r, float)
    for bad in [5, -1, 1.5, 10**30]:
        with pytest.raises(ValueError, match="invalid discrete action"):
            env.step(bad)


def test_parameters_pass_through(il):
    env = il.make("CarRacing-v3", max_episode_steps=3, domain_randomize=True, lap_complete_percent=0.5)
    assert env.params["max_episode_steps"] == 3
    env.reset(seed=0)
    flags = [env.step([0, 0, 0])[3] for _ in range(3)]
    assert flags == [False, False, True]
    pm = il.make("point_mass", max_steps=5, dt=0.05)
    pm.reset(seed=0)
    assert [pm.step([0.0, 0.0])[3] for _ in range(5)][-1] is True


def test_bad_parameters_are_value_errors(il):
    with pytest.raises(ValueError, match="foo: unknown parameter for plugin 'car_racing'"):
        il.make("car_racing", foo=1)
    with pytest.raises(ValueError, match=r"lap_complete_percent: expected a number in \[0, 1\]"):
        il.make("car_racing", lap_complete_percent=2.0)
    with pytest.raises(ValueError, match="continuous"):
        il.make("car_racing", continuous="maybe")
    with pytest.raises(RuntimeError, match="unknown plugin 'car_racin'.*did you mean 'car_racing'"):
        il.make("car_racin")


def test_bad_actions_are_value_errors(il):
    env = il.make("CarRacing-v3")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action has 2 values, expected 3"):
        env.step(np.zeros(2, dtype=np.float32))
    with pytest.raises(ValueError, match=r"action\[1\] is nan"):
        env.step(np.array([0, np.nan, 0], dtype=np.float32))
    with pytest.raises(ValueError, match=r"action\[0\] is inf"):
        env.step([np.inf, 0, 0])
    with pytest.raises(ValueError, match="dtype"):
        env.step(np.array(["a", "b", "c"]))
    with pytest.raises(ValueError, match="dtype object"):
        env.step({"steer": 0})
    with pytest.raises(ValueError, match=r"shape \(1, 3\)"):
        env.step(np.zeros((1, 3), dtype=np.float32))
    # float64 and int actions are converted
    env.step(np.array([0.0, 1.0, 0.0]))
    env.step([0, 1, 0])


def test_step_before_reset_and_after_close(il):
    env = il.make("point_mass")
    with pytest.raises(RuntimeError, match="before reset"):
        env.step([0.0, 0.0])
    env.reset(seed=0)
    env.close()
    env.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        env.step([0.0, 0.0])
    with pytest.raises(RuntimeError, match="closed"):
        env.reset(seed=0)


def test_render(il):
    env = il.make("CarRacing-v3", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8 and frame.std() > 0
    assert il.make("CarRacing-v3").render() is None  # render_mode None
    assert il.make("point_mass").metadata["render_modes"] == []
    with pytest.raises(ValueError, match="no rgb_array view"):
        il.make("point_mass", render_mode="rgb_array")
    with pytest.raises(ValueError, match="render_mode='human'"):
        il.make("CarRacing-v3", render_mode="human")


def test_point_mass(il):
    env = il.make("point_mass")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (6,) and obs in env.observation_space
    assert env.action_space.shape == (2,)
    total = 0.0
    for _ in range(200):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        total += r
        assert obs in env.observation_space
        if term or trunc:
            break
    assert term or trunc


def test_spaces_sample_and_contains(il):
    env = il.make("car_racing", obs="dict", continuous=False)
    env.action_space.seed(0)
    a = env.action_space.sample()
    assert a in env.action_space and 7 not in env.action_space
    s = env.observation_space.sample()
    assert s in env.observation_space


def test_plugins_lists_schemas(il):
    ps = {p["name"]: p for p in il.plugins()}
    assert ps["car_racing"]["kind"] == "environment"
    params = {q["name"]: q for q in ps["car_racing"]["params"]}
    assert params["lap_complete_percent"]["default"] == 0.95
    assert params["continuous"]["default"] is True
    assert params["max_episode_steps"]["default"] == 1000
    assert ps["car_racing_pilot"]["kind"] == "policy"
    assert [p["name"] for p in il.plugins("environment")] == sorted(
        n for n, p in ps.items() if p["kind"] == "environment")
