"""EnvPool-style vector environments: N copies of an env plugin stepped in C++ (il::VecEnv on the
framework's thread pool) with the GIL released, Gymnasium 1.x VectorEnv semantics.

Buffer contract: observations, rewards, terminated and truncated are numpy arrays viewing buffers
allocated once when the vector env is made. Every reset()/step() overwrites them in place and
returns the same array objects, so keep a copy (np.copy, or make_vec(..., copy=True)) of anything
you store across steps. The buffers stay valid after close().

Autoreset (Gymnasium's default, AutoresetMode.NEXT_STEP): the step at which copy i's episode ends
returns that episode's final observation and final info (no "final_obs"/"final_info" keys: in
next-step mode Gymnasium has none); the next step ignores copy i's action, resets it and returns
the first observation of the new episode with reward 0 and terminated = truncated = False
(``vec.was_reset[i]`` is True for that step). Learners drop those reset transitions.

Seeds: reset(seed=s) seeds copy i with s + i (Gymnasium's rule), reset(seed=[s0, s1, ...]) each
copy with its own (None: continue that copy's stream), reset() continues every copy's stream
(the first unseeded reset draws a seed). Autoresets continue each copy's own stream, so results
depend only on the seeds, never on thread timing.
"""
import numpy as np

from . import _il
from . import spaces as _spaces
from .env import _obs_parts, _render_modes, _seed_value, params_json, resolve

if _spaces.HAVE_GYMNASIUM:
    import gymnasium as _gym
    from gymnasium.vector import AutoresetMode as _AutoresetMode

    _Base = _gym.vector.VectorEnv
    _NEXT_STEP = _AutoresetMode.NEXT_STEP
else:
    _NEXT_STEP = "next_step"

    class _Base(_spaces.SeededBase):
        """Stand-in for gymnasium.vector.VectorEnv."""

        def close(self, **kwargs):
            self.close_extras(**kwargs)
            self.closed = True

        def close_extras(self, **kwargs):
            pass


class VectorEnv(_Base):
    def __init__(self, env_id="CarRacing-v3", num_envs=1, num_threads=None, *, obs=None, copy=False,
                 render_mode=None, **params):
        plugin, defaults, canonical = resolve(env_id)
        defaults.update(params)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: supported modes are None and 'rgb_array'")
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        threads = 0 if num_threads is None else int(num_threads)
        if num_threads is not None and threads < 1:
            raise ValueError(f"num_threads must be a positive int or None, got {num_threads!r}")
        pjson = params_json(plugin, defaults)
        probe = _il.EnvCore(plugin, pjson, [], True)  # the parts, before choosing which to produce
        part_names = [p["name"] for p in probe.observation_space]
        probe.close()
        names, as_dict = _obs_parts(obs, part_names)
        self._core = _il.VecCore(plugin, pjson, int(num_envs), threads, names)
        self._plugin = plugin
        self._params = defaults
        self._names = names
        self._as_dict = as_dict
        self._copy = bool(copy)
        self.num_envs = int(num_envs)
        self.num_threads = self._core.num_threads
        self.obs_mode = "dict" if as_dict else names[0]
        self.render_mode = render_mode
        modes = _render_modes(plugin, pjson)
        if render_mode is not None and render_mode not in modes:
            raise ValueError(f"render_mode={render_mode!r}: the {plugin} env has no rgb_array view")
        self.metadata = {"autoreset_mode": _NEXT_STEP, "render_modes": modes,
                         "render_fps": 50 if plugin == "car_racing" else 30}
        self.single_observation_space = _spaces.observation_space(self._core.observation_space, names, as_dict)
        self.single_action_space = _spaces.action_space(self._core.action_space)
        self.observation_space = _spaces.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = _spaces.batch_space(self.single_action_space, self.num_envs)
        self.env_id = f"il/{canonical}"
        # The views (see the module's buffer contract).
        views = {n: self._core.part_view(n) for n in names}
        self._obs = views if as_dict else views[names[0]]
        self._rewards = self._core.rewards_view()
        self._terminated = self._core.flags_view("terminated")
        self._truncated = self._core.flags_view("truncated")
        self._was_reset = self._core.flags_view("was_reset")
        self._seeded = False
        self.closed = False

    @property
    def plugin(self):
        return self._plugin

    @property
    def was_reset(self):
        """bool[N]: copy i was (auto)reset by the last step (its transition is not a real one)."""
        return self._was_reset

    def _out(self, x):
        if not self._copy:
            return x
        return {k: v.copy() for k, v in x.items()} if isinstance(x, dict) else x.copy()

    def reset(self, *, seed=None, options=None):
        """(obs, infos): every copy reset; see the module doc for seeds."""
        if isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [_seed_value(None if s is None else s, "reset") for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset: {len(seeds)} seeds for {self.num_envs} copies")
            super().reset(seed=None)
        else:
            base = _seed_value(seed, "reset")
            super().reset(seed=base)
            if base is None and not self._seeded:
                base = int(self.np_random.integers(0, 2**62))
            seeds = [None] * self.num_envs if base is None else [base + i for i in range(self.num_envs)]
        self._seeded = True
        self._core.reset(seeds)
        return self._out(self._obs), self._core.infos()

    def step(self, actions):
        """(obs, rewards float64[N], terminated bool[N], truncated bool[N], infos).

        actions: [N, *action_shape] (any numeric dtype) or [N] ints for Discrete. Infos: Gymnasium's
        vector layout, {key: float64[N], "_key": bool[N] (which copies set it)}."""
        self._core.step(actions)
        return (self._out(self._obs), self._out(self._rewards), self._out(self._terminated),
                self._out(self._truncated), self._core.infos())

    def finished_episodes(self):
        """Episodes ended since the last call: [{env, reward, length, terminated, final_info}]
        (like Gymnasium's RecordEpisodeStatistics)."""
        return self._core.take_finished()

    def render(self):
        """A tuple of each copy's 600x400 RGB view when render_mode="rgb_array", else None."""
        if self.render_mode is None:
            return None
        return tuple(self._core.render(i) for i in range(self.num_envs))

    def close_extras(self, **kwargs):
        if not self._core.closed:
            self._core.close()

    def close(self, **kwargs):
        if getattr(self, "closed", False):
            return
        self.close_extras(**kwargs)
        self.closed = True

    def __repr__(self):
        return f"<il.VectorEnv {self.env_id} num_envs={self.num_envs} obs={self.obs_mode!r}>"


def make_vec(env_id="CarRacing-v3", num_envs=1, num_threads=None, *, obs=None, copy=False, render_mode=None,
             **params):
    """num_envs copies of an env plugin stepped in C++ on num_threads threads (default: one per
    copy up to the machine's cores). obs as in il.make; copy=True returns fresh arrays instead of
    the views the next step overwrites."""
    return VectorEnv(env_id, num_envs, num_threads, obs=obs, copy=copy, render_mode=render_mode, **params)
