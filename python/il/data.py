"""Reading the framework's files: HDF5 demonstration datasets (framework/include/il/dataset.h,
Minari-like layout) with h5py, and a run's metrics.jsonl."""
import json
import os

import numpy as np

FORMAT = "il-dataset-1"


class Episode(dict):
    """One episode: observations {part: [T+1, ...]} (the T states acted in, then the final state),
    actions [T, dim] (the labels), rewards [T], terminations [T], truncations [T], optional
    actions_taken, and the metadata seed, length, return, terminated, truncated (also attributes)."""

    def __getattr__(self, k):
        try:
            return self[k]
        except KeyError:
            raise AttributeError(k) from None


class Dataset:
    """A dataset file written by the collect/DAgger stages. ds[i] -> Episode (numpy arrays), len(ds),
    iteration, ds.observation_space / ds.action_space (as JSON-decoded dicts), ds.env (YAML text),
    ds.transitions(part) -> (observations [N, ...], actions [N, dim]) over all episodes."""

    def __init__(self, path, parts=None):
        try:
            import h5py
        except ImportError:
            raise ImportError("il.Dataset needs h5py (Debian: apt-get install python3-h5py)") from None
        self.path = os.fspath(path)
        if not os.path.exists(self.path):
            raise RuntimeError(f"{self.path}: no such dataset file")
        try:
            self._f = h5py.File(self.path, "r")
        except OSError as e:
            raise RuntimeError(f"{self.path}: not an HDF5 file: {e}") from None
        a = self._f.attrs
        fmt = a.get("format")
        fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
        if fmt != FORMAT:
            self._f.close()
            raise RuntimeError(f"{self.path}: not a dataset of this framework (format {fmt!r}, expected {FORMAT!r})")

        def text(k):
            v = a.get(k, "")
            return v.decode() if isinstance(v, bytes) else str(v)

        self.observation_space = json.loads(text("observation_space") or "null")
        self.action_space = json.loads(text("action_space") or "null")
        self.env = text("env")
        self.source = text("source")
        self.seeds = np.asarray(a.get("seeds", []), dtype=np.int64)
        self._keys = sorted(k for k in self._f.keys() if k.startswith("episode_"))
        self.parts = list(parts) if parts is not None else (
            list(self._f[self._keys[0]]["observations"].keys()) if self._keys else [])

    def __len__(self):
        return len(self._keys)

    @property
    def total_steps(self):
        return int(sum(int(self._f[k].attrs["length"]) for k in self._keys))

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        g = self._f[self._keys[i]]
        at = g.attrs
        ep = Episode(
            observations={p: g["observations"][p][()] for p in self.parts},
            actions=g["actions"][()],
            rewards=g["rewards"][()],
            terminations=g["terminations"][()].astype(bool),
            truncations=g["truncations"][()].astype(bool),
            seed=int(at["seed"]), length=int(at["length"]), terminated=bool(at["terminated"]),
            truncated=bool(at["truncated"]))
        ep["return"] = float(at["return"])
        if "actions_taken" in g:
            ep["actions_taken"] = g["actions_taken"][()]
        return ep

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def transitions(self, part):
        """All acted-in observations of a part and their action labels, concatenated."""
        obs, act = [], []
        for k in self._keys:
            g = self._f[k]
            obs.append(g["observations"][part][:-1])
            act.append(g["actions"][()])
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
        return f"<il.Dataset {self.path}: {len(self)} episodes, parts {self.parts}>"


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
