"""Observation and action spaces.

With the ``gymnasium`` module importable these are ``gymnasium.spaces`` objects; without it,
the small compatible classes below (``shape``, ``dtype``, ``low``, ``high``, ``n``, ``sample()``,
``contains()`` / ``in``, ``seed()``).
"""
import numpy as np

try:
    import gymnasium as _gym
    import gymnasium.spaces as _gspaces
except ImportError:  # gymnasium is optional
    _gym = None
    _gspaces = None

HAVE_GYMNASIUM = _gym is not None


class Space:
    def __init__(self, shape, dtype, seed=None):
        self.shape = None if shape is None else tuple(int(s) for s in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class Box(Space):
    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        super().__init__(shape, dtype, seed)
        self.low = np.broadcast_to(np.asarray(low, dtype=dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=dtype), self.shape).copy()

    def sample(self):
        if self.dtype.kind in "iu":
            return self.np_random.integers(self.low, self.high.astype(np.int64) + 1, size=self.shape).astype(self.dtype)
        lo = np.where(np.isfinite(self.low), self.low, -1e3).astype(np.float64)
        hi = np.where(np.isfinite(self.high), self.high, 1e3).astype(np.float64)
        return self.np_random.uniform(lo, hi, size=self.shape).astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        lo = self.low.flat[0] if self.low.size and np.all(self.low == self.low.flat[0]) else self.low
        hi = self.high.flat[0] if self.high.size and np.all(self.high == self.high.flat[0]) else self.high
        return f"Box({lo}, {hi}, {self.shape}, {self.dtype})"

    def __eq__(self, o):
        return (isinstance(o, Box) and o.shape == self.shape and o.dtype == self.dtype
                and np.array_equal(o.low, self.low) and np.array_equal(o.high, self.high))


class Discrete(Space):
    def __init__(self, n, seed=None, start=0):
        super().__init__((), np.int64, seed)
        self.n = np.int64(n)
        self.start = np.int64(start)

    def sample(self):
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x):
        if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
            v = int(x)
        elif isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
            v = int(x)
        else:
            return False
        return bool(self.start <= v < self.start + self.n)

    def __repr__(self):
        return f"Discrete({self.n})"

    def __eq__(self, o):
        return isinstance(o, Discrete) and o.n == self.n and o.start == self.start


class MultiDiscrete(Space):
    def __init__(self, nvec, seed=None):
        self.nvec = np.asarray(nvec, dtype=np.int64)
        super().__init__(self.nvec.shape, np.int64, seed)

    def sample(self):
        return (self.np_random.random(self.nvec.shape) * self.nvec).astype(np.int64)

    def contains(self, x):
        x = np.asarray(x)
        return bool(x.shape == self.shape and x.dtype.kind in "iu" and np.all(x >= 0) and np.all(x < self.nvec))

    def __repr__(self):
        return f"MultiDiscrete({self.nvec})"


class Dict(Space):
    def __init__(self, spaces, seed=None):
        self.spaces = dict(spaces)
        super().__init__(None, None, seed)

    def seed(self, seed=None):
        super().seed(seed)
        for i, s in enumerate(self.spaces.values()):
            s.seed(None if seed is None else seed + i)
        return [seed]

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x):
        return isinstance(x, dict) and x.keys() == self.spaces.keys() and all(
            self.spaces[k].contains(v) for k, v in x.items())

    def __getitem__(self, k):
        return self.spaces[k]

    def keys(self):
        return self.spaces.keys()

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {s}" for k, s in self.spaces.items()) + ")"


def _ns():
    return _gspaces if HAVE_GYMNASIUM else None


def box(d):
    """A Box from the extension's description {shape, dtype, low, high}."""
    dtype = np.dtype(d["dtype"])
    low = np.asarray(d["low"]).astype(dtype)
    high = np.asarray(d["high"]).astype(dtype)
    if dtype.kind in "iu":  # uniform bounds as scalars: Box(0, 255, (96, 96, 3), uint8)
        if np.all(low == low.flat[0]) and np.all(high == high.flat[0]):
            low, high = low.flat[0], high.flat[0]
    cls = _gspaces.Box if HAVE_GYMNASIUM else Box
    return cls(low=low, high=high, shape=tuple(d["shape"]), dtype=dtype)


def action_space(d):
    if d["discrete"]:
        return (_gspaces.Discrete if HAVE_GYMNASIUM else Discrete)(int(d["n"]))
    return box(d)


def observation_space(parts, names, as_dict):
    by_name = {p["name"]: p for p in parts}
    if not as_dict:
        return box(by_name[names[0]])
    cls = _gspaces.Dict if HAVE_GYMNASIUM else Dict
    return cls({n: box(by_name[n]) for n in names})


def batch_space(space, n):
    """The space of n stacked samples (Gymnasium's batch_space when available)."""
    if HAVE_GYMNASIUM:
        from gymnasium.vector.utils import batch_space as bs
        return bs(space, n)
    if isinstance(space, Box):
        return Box(np.broadcast_to(space.low, (n,) + space.shape), np.broadcast_to(space.high, (n,) + space.shape),
                   (n,) + space.shape, space.dtype)
    if isinstance(space, Discrete):
        return MultiDiscrete(np.full(n, space.n))
    if isinstance(space, Dict):
        return Dict({k: batch_space(s, n) for k, s in space.spaces.items()})
    raise TypeError(f"cannot batch {space}")


class SeededBase:
    """What the fallback Env and VectorEnv bases share when gymnasium is absent: Gymnasium's
    np_random semantics (a generator seeded by reset(seed=...), or drawn from OS entropy on first
    use), ``unwrapped`` and the context-manager protocol."""

    metadata = {}
    render_mode = None
    spec = None
    _np_random = None
    _np_random_seed = None

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.default_rng()
            self._np_random_seed = -1
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    @property
    def np_random_seed(self):
        if self._np_random is None:
            self.np_random
        return self._np_random_seed

    @property
    def unwrapped(self):
        return self

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random = np.random.default_rng(seed)
            self._np_random_seed = seed

    def close(self, **kwargs):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False
