"""Minari itself reads what our runs write: minari.load_dataset on an exported dataset and
minari.MinariDataset on a stage's own folder, episodes iterated, spaces compared. Needs the
minari package (pure Python, not in Debian; with gymnasium, numpy, h5py): skipped without it.
By hand with source checkouts: PYTHONPATH=build/python:<Minari>:<Gymnasium>:<dir> /usr/bin/python3
-m pytest tests/python/test_minari_load.py, where <dir> holds minari-<version>.dist-info/METADATA
(Minari asks importlib.metadata for its own version at import) and python3-pil, python3-cloudpickle
are installed (Debian packages Minari's HDF5 storage and Gymnasium import)."""
import json
import os
import subprocess
import warnings

import numpy as np
import pytest

try:
    import minari
    import gymnasium
except Exception as e:  # ImportError, or a dependency of theirs that is missing
    pytest.skip(f"minari / gymnasium not importable ({type(e).__name__}: {e}); Minari loading not tested",
                allow_module_level=True)

import il  # noqa: E402
from test_minari_layout import CAR_RACING, DAGGER, POINT_MASS, run_spec  # noqa: E402


def export(run, stage, dataset_id, root):
    r = subprocess.run([il._paths.runner_path(), "export-dataset", str(run / stage), "--id", dataset_id, "--out",
                        str(root)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert r.returncode == 0, r.stdout


def check_against_ours(mds, ours_path):
    with il.Dataset(ours_path) as ours:
        assert mds.total_episodes == len(ours)
        assert mds.total_steps == ours.total_steps
        assert isinstance(mds.observation_space, gymnasium.spaces.Dict)
        assert set(mds.observation_space.spaces) == set(ours.parts)
        assert isinstance(mds.action_space, gymnasium.spaces.Box)
        for ep, mine in zip(mds.iterate_episodes(), ours):
            assert len(ep) == mine.length
            for part in ours.parts:
                np.testing.assert_array_equal(ep.observations[part], mine.observations[part])
                sub = mds.observation_space[part]
                for t in range(len(ep) + 1):
                    assert sub.contains(ep.observations[part][t])
            np.testing.assert_array_equal(ep.actions, mine.actions)
            np.testing.assert_array_equal(ep.rewards, mine.rewards)
            assert ep.terminations.dtype == np.bool_ and ep.truncations.dtype == np.bool_
            for t in range(len(ep)):
                assert mds.action_space.contains(ep.actions[t])
            assert isinstance(ep.infos, dict)
            if "expert_actions" in ep.infos:
                np.testing.assert_array_equal(ep.infos["expert_actions"][:-1], mine.labels)


def test_minari_loads_exported_point_mass_demos(tmp_path, monkeypatch):
    run = run_spec(tmp_path, POINT_MASS, "pm")
    root = tmp_path / "minari_root"
    export(run, "demos", "point_mass/reach-v0", root)
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    assert "point_mass/reach-v0" in minari.list_local_datasets()
    mds = minari.load_dataset("point_mass/reach-v0")
    assert mds.spec.dataset_id == "point_mass/reach-v0"
    check_against_ours(mds, run / "demos" / "dataset")
    # The stage's own folder is a Minari dataset too.
    check_against_ours(minari.MinariDataset(str(run / "demos" / "dataset" / "data")), run / "demos" / "dataset")


def test_minari_reads_dagger_expert_labels_from_infos(tmp_path):
    run = run_spec(tmp_path, DAGGER, "dagger")
    data = run / "dagger" / "dagger_dataset"
    mds = minari.MinariDataset(str(data / "data"))
    ep = next(iter(mds.iterate_episodes()))
    assert ep.infos["expert_actions"].shape == (len(ep) + 1, *mds.action_space.shape)
    check_against_ours(mds, data)


def test_minari_reads_car_racing_pixels(tmp_path):
    run = run_spec(tmp_path, CAR_RACING, "cr")
    meta = json.loads((run / "demos" / "dataset" / "data" / "metadata.json").read_text())
    assert meta["jpeg_encoding"] is False
    from minari.dataset._storages import hdf5_storage
    if "jpeg_encoding" not in hdf5_storage.HDF5Storage.__init__.__code__.co_varnames:
        pytest.skip(f"minari {minari.__version__} JPEG-decodes every uint8 image space (no jpeg_encoding option): "
                    "raw pixel observations need a Minari newer than 0.5.3")
    check_against_ours(minari.MinariDataset(str(run / "demos" / "dataset" / "data")), run / "demos" / "dataset")


def test_our_reader_reads_datasets_minari_wrote(tmp_path, monkeypatch):
    """Minari's own writer (create_dataset_from_buffers): a Dict of float64 and uint8 Boxes with
    infinite bounds, and a plain Box with Discrete actions. runner export-dataset reads them with
    the C++ loader and writes them again; Minari reads both and they agree."""
    from minari.data_collector import EpisodeBuffer
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "made"))
    spaces = gymnasium.spaces
    rng = np.random.default_rng(0)
    obs_space = spaces.Dict({"state": spaces.Box(-np.inf, np.inf, (3,), np.float64),
                             "cam": spaces.Box(0, 255, (4, 4), np.uint8)})
    bufs = [EpisodeBuffer(seed=e, observations={"state": rng.normal(size=(6 + e, 3)),
                                                "cam": rng.integers(0, 255, (6 + e, 4, 4), dtype=np.uint8)},
                          actions=rng.uniform(-1, 1, (5 + e, 2)).astype(np.float32), rewards=list(rng.normal(size=5 + e)),
                          terminations=[False] * (4 + e) + [True], truncations=[False] * (5 + e)) for e in range(3)]
    plain = [EpisodeBuffer(seed=7, observations=rng.uniform(-2, 2, (4, 2)).astype(np.float32), actions=[0, 2, 1],
                           rewards=[1.0, 0.0, 1.0], terminations=[False, False, True], truncations=[False] * 3)]
    info = dict(algorithm_name="random", author="t", author_email="t", code_permalink="t", description="t")
    with warnings.catch_warnings():  # Minari warns about the optional metadata it lacks
        warnings.simplefilter("ignore")
        minari.create_dataset_from_buffers("made/dict-v0", bufs, observation_space=obs_space,
                                           action_space=spaces.Box(-1, 1, (2,), np.float32), **info)
        minari.create_dataset_from_buffers("made/plain-v0", plain, observation_space=spaces.Box(-2, 2, (2,), np.float32),
                                           action_space=spaces.Discrete(3), **info)
    for name in ("dict", "plain"):
        r = subprocess.run([il._paths.runner_path(), "export-dataset", str(tmp_path / "made" / "made" / f"{name}-v0"),
                            "--id", f"again/{name}-v0", "--out", str(tmp_path / "again")], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        assert r.returncode == 0, r.stdout
        a = minari.load_dataset(f"made/{name}-v0")
        b = minari.MinariDataset(str(tmp_path / "again" / "again" / f"{name}-v0" / "data"))
        assert b.total_episodes == a.total_episodes and b.total_steps == a.total_steps
        for x, y in zip(a.iterate_episodes(), b.iterate_episodes()):
            if name == "dict":
                np.testing.assert_allclose(x.observations["state"], y.observations["state"], rtol=1e-6)  # as float32
                np.testing.assert_array_equal(x.observations["cam"], y.observations["cam"])
            else:  # a plain Box becomes the part "observation"
                np.testing.assert_array_equal(x.observations, y.observations["observation"])
            np.testing.assert_array_equal(x.actions, y.actions)
            np.testing.assert_array_equal(x.rewards, y.rewards)
            np.testing.assert_array_equal(x.terminations, y.terminations)
