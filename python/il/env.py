"""Gymnasium's Env API for any environment plugin of the framework.

``il.make("CarRacing-v3")`` is the framework's ``car_racing`` plugin with Gymnasium's defaults and
pybox2d's arithmetic (the same poses, rewards and pixel-exact 96x96x3 frames as Gymnasium); ``il.make("car_racing", obs="state")``, ``il.make("point_mass")``
and every other env plugin work the same way, plugin parameters as keyword arguments.
"""
import json

import numpy as np

from . import _il
from . import spaces as _spaces

if _spaces.HAVE_GYMNASIUM:
    import gymnasium as _gym
    from gymnasium.envs.registration import EnvSpec as _EnvSpec

    _Base = _gym.Env
else:
    _gym = None

    class _Base(_spaces.SeededBase):
        """Stand-in for gymnasium.Env."""

        metadata = {"render_modes": []}

    class _EnvSpec:
        """The fields of gymnasium.envs.registration.EnvSpec that code reads."""

        def __init__(self, id, entry_point=None, kwargs=None, max_episode_steps=None, nondeterministic=False,
                     **_):
            self.id = id
            self.entry_point = entry_point
            self.kwargs = dict(kwargs or {})
            self.max_episode_steps = max_episode_steps
            self.nondeterministic = nondeterministic
            self.reward_threshold = None
            self.order_enforce = True
            self.disable_env_checker = False

        def __repr__(self):
            return f"EnvSpec(id={self.id!r}, kwargs={self.kwargs!r})"


# Gymnasium ids -> (plugin, parameters, metadata). CarRacing-v3 is the plugin with Gymnasium's
# defaults (continuous, lap_complete_percent 0.95, no domain randomisation, 1000-step limit) and
# pybox2d's arithmetic (physics="pybox2d": every pose equals Gymnasium's to the bit); the plugin's
# own default, used by the shipped specs, is Box2D 2.4.1's (docs/car_racing.md §10.7).
ALIASES = {
    "CarRacing-v3": ("car_racing", {"physics": "pybox2d"}),
}
_RENDER_FPS = {"car_racing": 50}


def resolve(env_id):
    """(plugin, default params, canonical id) of an id such as "CarRacing-v3" or "il/point_mass"."""
    if not isinstance(env_id, str):
        raise TypeError(f"env id must be a string, got {type(env_id).__name__}")
    name = env_id[3:] if env_id.startswith("il/") else env_id
    if name in ALIASES:
        plugin, params = ALIASES[name]
        return plugin, dict(params), name
    return name, {}, name


def _plain(v):
    """Plugin parameter values as JSON (numpy scalars and arrays included)."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def params_json(plugin, params):
    try:
        return json.dumps({"plugin": plugin, **{k: _plain(v) for k, v in params.items()}}, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ValueError(f"il.make('{plugin}'): parameters must be numbers, booleans, strings or lists: {e}") from None


def _obs_parts(obs, part_names):
    """(parts to produce, as_dict) for an obs= choice."""
    if obs is None:
        obs = "pixels" if "pixels" in part_names else (part_names[0] if len(part_names) == 1 else "dict")
    if obs == "dict":
        return list(part_names), True
    if isinstance(obs, (list, tuple)):
        return list(obs), True
    if obs not in part_names:
        raise ValueError(f"obs={obs!r}: expected 'dict' or one of the observation parts {part_names}")
    return [obs], False


_RENDER_MODES = {}


def _render_modes(plugin, pjson):
    """["rgb_array"] if the plugin's env has a view (probed once per plugin on a fresh copy)."""
    if plugin not in _RENDER_MODES:
        probe = _il.EnvCore(plugin, pjson, [], True)
        probe.reset(0)
        _RENDER_MODES[plugin] = ["rgb_array"] if probe.render() is not None else []
        probe.close()
    return list(_RENDER_MODES[plugin])


def _seed_value(seed, who):
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"{who}: seed must be an int or None, got {seed!r}")
    seed = int(seed)
    if seed < 0 or seed >= 2**64:
        raise ValueError(f"{who}: seed must be in [0, 2**64), got {seed}")
    return seed


class Env(_Base):
    """One environment plugin instance behind Gymnasium's Env API.

    Observations are fresh numpy arrays (never overwritten later). Actions: a float array of the
    action space's shape (any numeric dtype; float32 is used), or an int for Discrete spaces.
    Info values are floats (booleans as 0.0/1.0), as the framework's env reports them.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, env_id="CarRacing-v3", obs=None, render_mode=None, **params):
        plugin, defaults, canonical = resolve(env_id)
        defaults.update(params)
        self._plugin = plugin
        self._params = defaults
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: supported modes are None and 'rgb_array'")
        self._core = _il.EnvCore(plugin, params_json(plugin, defaults), [], True)
        names, as_dict = _obs_parts(obs, [p["name"] for p in self._core.observation_space])
        self._core.set_parts(names, as_dict)
        self.render_mode = render_mode
        modes = _render_modes(plugin, params_json(plugin, defaults))
        if render_mode is not None and render_mode not in modes:
            raise ValueError(f"render_mode={render_mode!r}: the {plugin} env has no rgb_array view")
        self.metadata = {"render_modes": modes, "render_fps": _RENDER_FPS.get(plugin, 30)}
        self.observation_space = _spaces.observation_space(self._core.observation_space, names, as_dict)
        self.action_space = _spaces.action_space(self._core.action_space)
        self.obs_mode = "dict" if as_dict else names[0]
        self.spec = _EnvSpec(id=f"il/{canonical}", entry_point="il.env:Env",
                             kwargs={"env_id": canonical, "obs": obs, **params}, nondeterministic=False)
        self._seeded = False

    @property
    def plugin(self):
        return self._plugin

    @property
    def params(self):
        return dict(self._params)

    def reset(self, *, seed=None, options=None):
        """(obs, info). reset(seed=s) re-seeds the env (same s: same track, same observation);
        reset() continues its random stream (the first unseeded reset draws a seed from np_random)."""
        seed = _seed_value(seed, "reset")
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"reset: options must be a dict or None, got {type(options).__name__}")
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63 - 1))
        self._seeded = True
        return self._core.reset(seed)

    def step(self, action):
        """(obs, reward, terminated, truncated, info)."""
        return self._core.step(action)

    def render(self):
        """The 600x400 RGB view (uint8 [400, 600, 3]) when render_mode="rgb_array", else None."""
        if self.render_mode is None:
            return None
        return self._core.render()

    def close(self):
        if not self._core.closed:
            self._core.close()

    @property
    def closed(self):
        return self._core.closed

    def trace(self, what="step"):
        """The env's trace data (runner trace): what="episode" (e.g. the track) or "step"."""
        return json.loads(self._core.trace_json(what))

    def __repr__(self):
        return f"<il.Env {self.spec.id} obs={self.obs_mode!r}>"


def make(env_id="CarRacing-v3", *, obs=None, render_mode=None, **params):
    """An environment plugin with Gymnasium's Env API.

    env_id: "CarRacing-v3" (the car_racing plugin with Gymnasium's defaults), or any env plugin's
    name ("car_racing", "point_mass", ...), optionally prefixed "il/".
    obs: "pixels" (CarRacing's default: Gymnasium's observation), "state", another part's name,
    or "dict" (all parts in a dict). Default: "pixels" if the env has it, else its only part.
    params: the plugin's parameters (continuous=False, domain_randomize=True, ...); an unknown
    name or a bad value raises ValueError with the framework's message.
    """
    return Env(env_id, obs=obs, render_mode=render_mode, **params)
