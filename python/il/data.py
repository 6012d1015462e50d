"""Reading the framework's files: demonstration datasets (framework/sdk/include/il/dataset.h) with
h5py, in Minari's layout or the single-file layout of earlier versions, and a run's metrics.jsonl."""
import json
import os

import numpy as np

FORMAT = "il-dataset-1"  # the single-file layout's tag


class Episode(dict):
    """One episode: observations {part: [T+1, ...]} (the T states acted in, then the final state),
    actions [T, ...] (what was executed, Minari's meaning), labels [T, ...] (the expert's actions,
    what BC trains on: the same as actions unless the dataset keeps them apart, as DAgger's does),
    rewards [T], terminations [T], truncations [T] (bool), and seed, length, terminated, truncated,
    return (also attributes)."""

    def __getattr__(self, k):
        try:
            return self[k]
        except KeyError:
            raise AttributeError(k) from None


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


class Dataset:
    """A dataset written by the collect/DAgger stages: a Minari dataset folder (or its data/ folder)
    or an old single-file dataset. ds[i] -> Episode (numpy arrays), len(ds), iteration,
    ds.observation_space / ds.action_space (Minari's space JSON as dicts; for old files our own),
    ds.env (YAML text), ds.metadata (Minari's metadata.json; {} for old files),
    ds.transitions(part) -> (observations [N, ...], labels [N, ...]) over all episodes."""

    def __init__(self, path, parts=None):
        try:
            import h5py
        except ImportError:
            raise ImportError("il.Dataset needs h5py (Debian: apt-get install python3-h5py)") from None
        self.path = os.fspath(path)
        if not os.path.exists(self.path):
            raise RuntimeError(f"{self.path}: no such dataset")
        data_dir = None
        if os.path.isdir(self.path):
            for d in (os.path.join(self.path, "data"), self.path):
                if os.path.exists(os.path.join(d, "metadata.json")):
                    data_dir = d
                    break
            if data_dir is None:
                raise RuntimeError(f"{self.path}: a directory, but not a Minari dataset (no data/metadata.json)")
        elif os.path.basename(self.path) == "main_data.hdf5" and os.path.exists(
                os.path.join(os.path.dirname(self.path), "metadata.json")):
            data_dir = os.path.dirname(self.path)
        self.minari = data_dir is not None
        file = os.path.join(data_dir, "main_data.hdf5") if self.minari else self.path
        try:
            self._f = h5py.File(file, "r")
        except OSError as e:
            raise RuntimeError(f"{file}: not an HDF5 file: {e}") from None
        if self.minari:
            self._open_minari(data_dir)
        else:
            self._open_old()
        self.parts = list(parts) if parts is not None else self._stored

    def _open_minari(self, data_dir):
        with open(os.path.join(data_dir, "metadata.json")) as f:
            self.metadata = json.load(f)  # Python's json reads the Infinity bounds of the spaces
        m = self.metadata
        self.observation_space = json.loads(m["observation_space"])
        self.action_space = json.loads(m["action_space"])
        self.env = m.get("il_env", "")
        self.source = m.get("il_source", "")
        self.dataset_id = m.get("dataset_id")
        self._keys = [f"episode_{i}" for i in range(int(m["total_episodes"]))]
        self._dict = self.observation_space["type"] == "Dict"
        self._stored = list(self.observation_space["subspaces"]) if self._dict else ["observation"]
        self.seeds = np.asarray([int(self._f[k].attrs.get("seed", 0)) for k in self._keys], dtype=np.int64)

    def _open_old(self):
        a = self._f.attrs
        fmt = _text(a.get("format", ""))
        if fmt != FORMAT:
            self._f.close()
            raise RuntimeError(f"{self.path}: not a dataset of this framework (format {fmt!r}, expected {FORMAT!r})")
        spaces = json.loads(_text(a.get("spaces", "null")) or "null") or {}
        self.metadata = {}
        self.observation_space = spaces.get("observation_space")
        self.action_space = spaces.get("action_space")
        self.env = _text(a.get("env", ""))
        self.source = _text(a.get("source", ""))
        self.dataset_id = None
        self.seeds = np.asarray(a.get("seeds", []), dtype=np.int64)
        self._keys = sorted(k for k in self._f.keys() if k.startswith("episode_"))
        self._stored = [p for p in _text(a.get("observation_parts", "")).split(",") if p]

    def __len__(self):
        return len(self._keys)

    @property
    def total_steps(self):
        key = "total_steps" if self.minari else "length"
        return int(sum(int(self._f[k].attrs[key]) for k in self._keys))

    def _observations(self, g, part):
        return g["observations"][part][()] if (not self.minari or self._dict) else g["observations"][()]

    def _actions(self, g):
        """(executed actions, labels) of an episode group."""
        if self.minari:
            actions = g["actions"][()]
            infos = g["infos"] if "infos" in g else {}
            return actions, (infos["expert_actions"][:-1] if "expert_actions" in infos else actions)
        labels = g["actions"][()]
        return (g["actions_taken"][()] if "actions_taken" in g else labels), labels

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        g = self._f[self._keys[i]]
        at = g.attrs
        actions, labels = self._actions(g)
        rewards = g["rewards"][()]
        term = g["terminations"][()].astype(bool)
        trunc = g["truncations"][()].astype(bool)
        ep = Episode(observations={p: self._observations(g, p) for p in self.parts}, actions=actions,
                     labels=labels, rewards=rewards, terminations=term, truncations=trunc,
                     seed=int(at.get("seed", 0)), length=len(rewards),
                     terminated=bool(len(term) and term[-1]), truncated=bool(len(trunc) and trunc[-1]))
        ep["return"] = float(rewards.sum())
        return ep

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def transitions(self, part):
        """All acted-in observations of a part and their labels, concatenated (for BC)."""
        obs, act = [], []
        for k in self._keys:
            g = self._f[k]
            obs.append(self._observations(g, part)[:-1])
            act.append(self._actions(g)[1])
        if not obs:
            return np.zeros((0,)), np.zeros((0,))
        return np.concatenate(obs), np.concatenate(act)

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()

    def __repr__(self):
        layout = "Minari" if self.minari else "single-file"
        return f"<il.Dataset {self.path} ({layout}): {len(self)} episodes, parts {self.parts}>"


def read_metrics(run_dir, as_frame=None):
    """The records of run_dir/metrics.jsonl (one dict per line: stage, step, metric values): a
    pandas DataFrame when pandas is importable (as_frame=None) or requested (True), else a list."""
    path = os.path.join(os.fspath(run_dir), "metrics.jsonl")
    if not os.path.exists(path):
        raise RuntimeError(f"{path}: no such file (is {run_dir} a run directory?)")
    records = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError as e:
                raise RuntimeError(f"{path}:{n}: not JSON: {e}") from None
    if as_frame is False:
        return records
    try:
        import pandas as pd
    except ImportError:
        if as_frame:
            raise ImportError("read_metrics(as_frame=True) needs pandas (apt-get install python3-pandas)") from None
        return records
    return pd.DataFrame.from_records(records)
