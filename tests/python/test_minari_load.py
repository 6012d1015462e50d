"""Minari itself reads what our runs write: minari.load_dataset on an exported dataset and
minari.MinariDataset on a stage's own folder, episodes iterated, spaces compared. Needs the
minari package (pure Python, not in Debian; with gymnasium, numpy, h5py): skipped without it.
By hand with a source checkout: PYTHONPATH=build/python:<Minari>:<Gymnasium> /usr/bin/python3 -m
pytest tests/python/test_minari_load.py."""
import json
import os
import subprocess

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
