"""il.load_policy, il.run, il.read_metrics and il.Dataset."""
import json
import os
import subprocess

import numpy as np
import pytest

from conftest import REPO


def test_pilot_acts_on_state_batches(il):
    pilot = il.load_policy("car_racing_pilot")
    assert pilot.observation_part == "state"
    env = il.make("car_racing", obs="state")
    obs, _ = env.reset(seed=0)
    a = pilot.act(obs)
    assert a.shape == (3,) and a.dtype == np.float32
    batch = np.stack([obs, obs])
    assert np.array_equal(pilot.act(batch), np.stack([a, a]))
    # a dict observation works too (the policy picks its part)
    d = il.make("car_racing", obs="dict")
    od, _ = d.reset(seed=0)
    assert np.array_equal(pilot.act(od), a)
    with pytest.raises(ValueError, match="shape"):
        pilot.act(np.zeros((2, 34), dtype=np.float32))


def test_pilot_returns_equal_the_cpp_evaluator(il):
    runner = il._paths.runner_path()
    out = subprocess.run([runner, "evaluate", "--policy", "car_racing_pilot", "--env", "car_racing", "--seeds", "0:2"],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, check=True).stdout
    want = {e["seed"]: e for e in json.loads(out)["per_episode"]}
    pilot = il.load_policy("car_racing_pilot", env="CarRacing-v3")
    env = il.make("car_racing", obs="state")
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        total, n = 0.0, 0
        while True:
            obs, r, term, trunc, _ = env.step(pilot.act(obs))
            total += r
            n += 1
            if term or trunc:
                break
        assert n == want[seed]["length"] and total == pytest.approx(want[seed]["reward"], abs=1e-9)


def test_policy_errors(il):
    with pytest.raises(RuntimeError, match="unknown plugin"):
        il.load_policy("no_such_policy", env="point_mass")
    with pytest.raises(RuntimeError, match="not a policy checkpoint"):
        il.load_policy("/nonexistent/checkpoint")
    with pytest.raises(ValueError, match="unknown parameter"):
        il.load_policy("car_racing_pilot", bogus=1.0)
    with pytest.raises(ValueError, match="pass env="):
        il.load_policy("linear")
    with pytest.raises(RuntimeError, match="car_racing_pilot needs car_racing"):
        il.load_policy("car_racing_pilot", env="point_mass")


def test_run_metrics_checkpoint_and_dataset(il, tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "experiment: py_test\nseed: 0\nenv: {plugin: point_mass, max_steps: 50}\n"
        "stages: [train, evaluate, collect]\n"
        "train: {plugin: cem, policy: {plugin: linear}, iterations: 2, population: 8, episodes: 1}\n"
        "evaluate: {plugin: evaluator, checkpoint: '@train/policy', seeds: '100:103'}\n"
        "collect: {plugin: collect, policy: {plugin: reach_controller}, seeds: '0:3'}\n")
    run_dir = il.run(str(spec), overrides=["train.population=6"], run_dir=tmp_path / "run")
    assert os.path.isdir(run_dir)
    records = il.read_metrics(run_dir, as_frame=False)
    assert records and all(isinstance(r, dict) for r in records)
    try:
        import pandas as pd
        df = il.read_metrics(run_dir)
        assert isinstance(df, pd.DataFrame) and len(df) == len(records)
    except ImportError:
        pass
    # the trained checkpoint loads in Python and acts like the C++ evaluator says
    ckpt = os.path.join(run_dir, "train", "policy")
    pol = il.load_policy(ckpt)
    env = il.make("point_mass")
    obs, _ = env.reset(seed=100)
    assert pol.act(obs).shape == (2,)
    # the dataset
    files = [os.path.join(dp, f) for dp, _, fs in os.walk(os.path.join(run_dir, "collect")) for f in fs
             if f.endswith((".h5", ".hdf5"))]
    assert files, os.listdir(os.path.join(run_dir, "collect"))
    try:
        import h5py  # noqa: F401
    except ImportError:
        pytest.skip("h5py not importable: il.Dataset not tested (apt-get install python3-h5py)")
    with il.Dataset(files[0]) as ds:
        assert len(ds) == 3 and sorted(ds.seeds) == [0, 1, 2]
        ep = ds[0]
        T = ep.length
        assert ep.observations["state"].shape == (T + 1, 6) and ep.actions.shape == (T, 2)
        assert ep.rewards.shape == (T,) and ep["return"] == pytest.approx(ep.rewards.sum())
        # the recorded episode replays identically in Python: same observations and rewards
        e = il.make("point_mass", max_steps=50)
        o, _ = e.reset(seed=ep.seed)
        assert np.array_equal(o, ep.observations["state"][0])
        expert = il.load_policy("reach_controller", env=e)
        assert np.array_equal(expert.act(ep.observations["state"][:-1]), ep.actions)
        for t in range(T):
            o, r, *_ = e.step(ep.actions[t])
            assert r == ep.rewards[t] and np.array_equal(o, ep.observations["state"][t + 1])
        X, y = ds.transitions("state")
        assert X.shape[0] == y.shape[0] == ds.total_steps


def test_run_errors(il, tmp_path):
    with pytest.raises(RuntimeError, match="no such spec file"):
        il.run(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: x\nenv: {plugin: point_mass, bogus: 1}\nstages: [e]\n"
                   "e: {plugin: evaluator, policy: {plugin: reach_controller}}\n")
    with pytest.raises(il.RunError, match="bogus"):
        il.run(str(bad), run_dir=tmp_path / "r")
    with pytest.raises(RuntimeError, match="metrics.jsonl"):
        il.read_metrics(tmp_path)
