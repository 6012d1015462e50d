"""Datasets written by real runs are Minari datasets: the folder layout, the exact key set,
attribute names and dtypes Minari's HDF5 storage reads and writes (checked against Minari's source,
commit 1880118a: minari/dataset/_storages/hdf5_storage.py, minari_storage.py, serialization.py,
utils.py, data_collector/callbacks/episode_metadata.py), read with h5py alone. The test that
Minari itself loads them is test_minari_load.py (skipped without the minari package)."""
import json
import os
import subprocess

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")
import il  # noqa: E402

POINT_MASS = """experiment: minari_pm
seed: 1
threads: 2
env: {plugin: point_mass, max_steps: 20}
stages: [demos]
demos:
  plugin: collect
  policy: {plugin: reach_controller}
  seeds: "0:3"
"""

# DAgger needs the torch plugins (mlp); the run is skipped when the build has none.
DAGGER = POINT_MASS.replace("stages: [demos]", "stages: [demos, dagger]") + """dagger:
  plugin: dagger
  dataset: "@demos/dataset"
  policy: {plugin: mlp, layers: [8]}
  expert: {plugin: reach_controller}
  rounds: 1
  episodes_per_round: 2
  seeds: "100:102"
  bc_epochs: 1
  epochs: 1
  val_fraction: 0.34
  eval_seeds: "1000:1001"
  shift_seeds: "2000:2001"
  evaluate_initial: false
  save_dataset: true
  reserve_episode_steps: 20
"""

CAR_RACING = """experiment: minari_cr
seed: 1
threads: 2
env: {plugin: car_racing, max_episode_steps: 12}
stages: [demos]
demos:
  plugin: collect
  policy: {plugin: car_racing_pilot}
  seeds: "0:2"
  parallel_envs: 2
"""

# What Minari writes (HDF5Storage.update_episodes + DataCollector's EpisodeMetadataCallback).
EPISODE_KEYS = {"observations", "actions", "rewards", "terminations", "truncations", "infos"}
EPISODE_ATTRS = {"id": np.int64, "seed": np.int64, "total_steps": np.int64, "rewards_sum": np.float64,
                 "rewards_mean": np.float64, "rewards_std": np.float64, "rewards_max": np.float64,
                 "rewards_min": np.float64}
# MinariStorage.new + update_metadata (create_dataset_from_buffers), plus our il_env / il_source.
METADATA_KEYS = {"total_episodes", "total_steps", "data_format", "jpeg_encoding", "observation_space",
                 "action_space", "dataset_id", "algorithm_name", "description", "minari_version", "dataset_size",
                 "il_env", "il_source"}


def run_spec(tmp_path, text, name):
    spec = tmp_path / f"{name}.yaml"
    spec.write_text(text)
    run = tmp_path / name
    r = subprocess.run([il._paths.runner_path(), str(spec), "--run-dir", str(run)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0 and "unknown plugin" in r.stdout:
        why = next(line for line in r.stdout.splitlines() if "unknown plugin" in line)
        pytest.skip(f"the build lacks a plugin of this run: {why.split(': error: ')[-1][:120]}")
    assert r.returncode == 0, r.stdout
    return run


def box_check(space, data, rows):
    """A Minari Box (serialize_space) and the data stored for it: full nested bounds, dtype, shape."""
    assert set(space) == {"type", "dtype", "shape", "low", "high"}
    assert space["type"] == "Box"
    low = np.array(space["low"], dtype=space["dtype"])
    high = np.array(space["high"], dtype=space["dtype"])
    assert low.shape == tuple(space["shape"]) and high.shape == tuple(space["shape"])
    assert data.dtype == np.dtype(space["dtype"]), (data.dtype, space["dtype"])
    assert data.shape == (rows, *space["shape"])
    assert np.all(data >= low) and np.all(data <= high)


def check_minari_dataset(folder, labels_apart=False):
    assert sorted(os.listdir(folder)) == ["data"]
    data = folder / "data"
    assert sorted(os.listdir(data)) == ["main_data.hdf5", "metadata.json"]
    with open(data / "metadata.json") as f:
        meta = json.load(f)  # Python's json reads the Infinity bounds, as Minari does
    assert set(meta) == METADATA_KEYS
    assert meta["data_format"] == "hdf5" and meta["jpeg_encoding"] is False
    assert isinstance(meta["observation_space"], str) and isinstance(meta["action_space"], str)
    assert meta["minari_version"] == "0.5.3"
    obs_space = json.loads(meta["observation_space"])
    act_space = json.loads(meta["action_space"])
    assert obs_space["type"] == "Dict" and set(obs_space) == {"type", "subspaces"}
    with h5py.File(data / "main_data.hdf5", "r") as f:
        assert set(f.keys()) == {f"episode_{i}" for i in range(meta["total_episodes"])}
        assert len(f.attrs) == 0
        steps = 0
        for i in range(meta["total_episodes"]):
            g = f[f"episode_{i}"]
            assert set(g.keys()) == EPISODE_KEYS
            assert {k: type(v) for k, v in g.attrs.items()} == EPISODE_ATTRS
            assert g.attrs["id"] == i
            T = int(g.attrs["total_steps"])
            steps += T
            assert set(g["observations"].keys()) == set(obs_space["subspaces"])
            for part, sub in obs_space["subspaces"].items():
                box_check(sub, g["observations"][part], T + 1)
            box_check(act_space, g["actions"], T)
            assert g["rewards"].dtype == np.float64 and g["rewards"].shape == (T,)
            for k in ("terminations", "truncations"):
                assert g[k].dtype == np.bool_ and g[k].shape == (T,)  # h5py's bool enum
                t = g[k].id.get_type()
                assert t.get_class() == h5py.h5t.ENUM and t.get_super().get_size() == 1
                assert [t.get_member_name(j) for j in range(t.get_nmembers())] == [b"FALSE", b"TRUE"]
            assert bool(g["terminations"][-1] or g["truncations"][-1])
            assert np.isclose(g.attrs["rewards_sum"], g["rewards"][()].sum())
            assert isinstance(g["infos"], h5py.Group)
            if labels_apart:
                assert set(g["infos"].keys()) == {"expert_actions"}
                e = g["infos"]["expert_actions"]
                assert e.dtype == np.float32 and e.shape == (T + 1, *act_space["shape"])
                assert np.all(np.isnan(e[-1])) and not np.any(np.isnan(e[:-1]))
            else:
                assert len(g["infos"].keys()) == 0
        assert steps == meta["total_steps"]
    return meta


def test_collect_writes_a_minari_dataset(tmp_path):
    run = run_spec(tmp_path, POINT_MASS, "pm")
    state = json.loads((run / "state.json").read_text())
    assert state["stages"]["demos"]["outputs"]["dataset"] == "demos/dataset"
    meta = check_minari_dataset(run / "demos" / "dataset")
    assert meta["dataset_id"] == "point_mass/demos-v0" and meta["algorithm_name"] == "collect"
    assert meta["total_episodes"] == 3
    # il.Dataset reads it, with the executed actions as the labels.
    with il.Dataset(run / "demos" / "dataset") as ds:
        assert ds.minari and len(ds) == 3 and ds.dataset_id == "point_mass/demos-v0"
        X, y = ds.transitions("state")
        assert X.shape[0] == y.shape[0] == meta["total_steps"]
        np.testing.assert_array_equal(ds[0].actions, ds[0].labels)


def test_dagger_keeps_executed_actions_and_expert_labels_apart(tmp_path):
    run = run_spec(tmp_path, DAGGER, "dagger")
    check_minari_dataset(run / "demos" / "dataset")
    meta = check_minari_dataset(run / "dagger" / "dagger_dataset", labels_apart=True)
    assert meta["algorithm_name"] == "dagger" and meta["total_episodes"] == 2
    with il.Dataset(run / "dagger" / "dagger_dataset") as ds:
        ep = ds[0]
        assert ep.labels.shape == ep.actions.shape
        assert not np.array_equal(ep.labels, ep.actions)  # the learner drove, the expert labelled


def test_car_racing_pixels_are_stored_raw_and_chunked(tmp_path):
    run = run_spec(tmp_path, CAR_RACING, "cr")
    meta = check_minari_dataset(run / "demos" / "dataset")
    pixels = json.loads(meta["observation_space"])["subspaces"]["pixels"]
    assert pixels["dtype"] == "uint8" and pixels["shape"] == [96, 96, 3]
    state = json.loads(meta["observation_space"])["subspaces"]["state"]
    assert np.isinf(np.array(state["low"], dtype=np.float32)).any()  # Infinity bounds survive
    with h5py.File(run / "demos" / "dataset" / "data" / "main_data.hdf5", "r") as f:
        px = f["episode_0/observations/pixels"]
        assert px.compression == "gzip" and px.chunks[0] <= 16


def test_export_dataset_converts_an_old_single_file_run(tmp_path):
    old = POINT_MASS.replace('  seeds: "0:3"', '  seeds: "0:3"\n  minari: false')
    run = run_spec(tmp_path, old, "old")
    assert (run / "demos" / "dataset.h5").is_file()
    root = tmp_path / "root"
    r = subprocess.run([il._paths.runner_path(), "export-dataset", str(run / "demos"), "--format", "minari",
                        "--id", "point_mass/reach-v0", "--out", str(root)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    assert r.returncode == 0, r.stdout
    meta = check_minari_dataset(root / "point_mass" / "reach-v0")
    assert meta["dataset_id"] == "point_mass/reach-v0"
    with il.Dataset(run / "demos" / "dataset.h5") as a, il.Dataset(root / "point_mass" / "reach-v0") as b:
        for x, y in zip(a.transitions("state"), b.transitions("state")):
            np.testing.assert_array_equal(x, y)
