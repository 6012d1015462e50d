"""il: the imitation-learning framework from Python.

    import il
    env = il.make("CarRacing-v3")            # Gymnasium's Env API, pixel-exact CarRacing-v3
    obs, info = env.reset(seed=0)
    vec = il.make_vec("CarRacing-v3", num_envs=8)   # EnvPool-style, stepped in C++
    pilot = il.load_policy("car_racing_pilot")
    run_dir = il.run("configs/point_mass.yaml", overrides=["seed=1"])
    df = il.read_metrics(run_dir)

Environments, vector envs and policies are the framework's plugins (see il.plugins()); docs/python.md
has the details. With gymnasium importable, spaces are gymnasium.spaces, the envs subclass
gymnasium.Env / gymnasium.vector.VectorEnv and gymnasium.make("il/CarRacing-v3") works.
"""
from . import _il
from ._paths import plugin_dirs as _plugin_dirs

_il.set_plugin_path(_plugin_dirs())

from .spaces import HAVE_GYMNASIUM  # noqa: E402
from .env import Env, make  # noqa: E402
from .vector import VectorEnv, make_vec  # noqa: E402
from .policy import Policy, load_policy  # noqa: E402
from .data import Dataset, Episode, read_metrics  # noqa: E402
from .runs import RunError, plugins, run, fresh_run_dir  # noqa: E402

__version__ = _il.__version__
summarize = _il.summarize
welch_difference = _il.welch_difference

__all__ = ["summarize", "welch_difference", "make", "make_vec", "Env", "VectorEnv", "load_policy", "Policy", "Dataset", "Episode", "read_metrics",
           "run", "RunError", "plugins", "fresh_run_dir", "set_plugin_path", "plugin_path", "HAVE_GYMNASIUM"]


def set_plugin_path(dirs):
    """Replaces the plugin search path (objects already made keep working)."""
    _il.set_plugin_path([str(d) for d in dirs])


def plugin_path():
    return _il.plugin_path()


def _register_gymnasium():
    """gymnasium.make("il/CarRacing-v3"), gymnasium.make("il/car_racing"), gymnasium.make("il/point_mass")
    and gymnasium.make_vec("il/CarRacing-v3", num_envs=N, vectorization_mode="vector_entry_point")."""
    import gymnasium

    ids = {"CarRacing-v3"}
    ids.update(n for n in _il.plugins(False) if n in ("car_racing", "point_mass"))
    for name in sorted(ids):
        gid = f"il/{name}"
        if gid in gymnasium.registry:
            continue
        gymnasium.register(id=gid, entry_point="il.env:Env", vector_entry_point="il.vector:VectorEnv",
                           kwargs={"env_id": name}, nondeterministic=False, disable_env_checker=False)


if HAVE_GYMNASIUM:
    _register_gymnasium()
