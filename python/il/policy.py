"""Policies: any policy plugin (scripted ones such as car_racing_pilot, or any plugin with its
parameters) or a policy checkpoint directory, acting on numpy batches."""
import json
import os

import numpy as np

from . import _il
from .env import Env, params_json, resolve
from .vector import VectorEnv


class Policy:
    """act(obs_batch, deterministic=True) -> actions: float32 [N, action_dim] (int64 [N] for a
    Discrete action space); one observation without the batch axis gives one action.
    obs_batch is the policy's observation part (``observation_part``, e.g. "state") as an array,
    or a dict holding it (an env made with obs="dict")."""

    def __init__(self, core, source):
        self._core = core
        self.source = source
        self.observation_part = core.observation_part

    def act(self, obs, deterministic=True):
        return self._core.act(obs, bool(deterministic))

    __call__ = act

    def seed(self, seed):
        self._core.seed(int(seed))

    def save(self, directory):
        """Writes a checkpoint directory (policy.json and the policy's files)."""
        self._core.save(os.fspath(directory))

    @property
    def component(self):
        return self._core.component

    def __repr__(self):
        return f"<il.Policy {self.source} reads {self.observation_part!r}>"


def _spaces_json(env, policy_name):
    if isinstance(env, (Env, VectorEnv)):
        return env._core.spaces_json
    if isinstance(env, str):
        plugin, params, _ = resolve(env)
        return _il.env_spaces_json(plugin, params_json(plugin, params))
    if env is None:
        # A scripted policy named after its env (car_racing_pilot -> car_racing).
        envs = [n for n in _il.plugins(False) if policy_name.startswith(n + "_")]
        for name in sorted(envs, key=len, reverse=True):
            try:
                return _il.env_spaces_json(name, params_json(name, {}))
            except (RuntimeError, ValueError):
                continue
        raise ValueError(f"il.load_policy('{policy_name}'): pass env= (an il env, or an env id) "
                         "so the policy knows the spaces it acts in")
    raise TypeError(f"env must be an il env, an env id or None, got {type(env).__name__}")


def load_policy(source, env=None, **params):
    """A policy from a checkpoint directory (written by a training stage or Policy.save) or from a
    policy plugin's name with its parameters as keyword arguments. env: the env the plugin acts in
    (an il env or an env id; default for a scripted `<env>_...` plugin: that env). A missing plugin
    or checkpoint raises RuntimeError, a bad parameter ValueError."""
    source = os.fspath(source)
    if os.path.isdir(source) or os.sep in source or source.startswith("."):
        if params:
            raise ValueError("parameters are stored in the checkpoint; pass none with a checkpoint directory")
        return Policy(_il.load_checkpoint(source), source)
    return Policy(_il.make_policy(source, params_json(source, params), _spaces_json(env, source)), source)
