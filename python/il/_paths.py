"""Where the package finds the framework's plugins and the runner.

Plugins: the directories in $IL_PLUGIN_PATH (colon-separated), then the plugin folder of the
install this module belongs to (<libdir>/il/plugins, found relative to the module's file), or, when
the module runs from a build tree (PYTHONPATH=build/python), that build's plugins/ folder.
The runner: $IL_RUNNER, else the install's bin/runner, else the build tree's.
"""
import os

from . import _il

_HERE = os.path.dirname(os.path.abspath(_il.__file__))


def _installed(rel):
    p = os.path.normpath(os.path.join(_HERE, rel))
    return p if os.path.exists(p) else None


def plugin_dirs():
    dirs = [d for d in os.environ.get("IL_PLUGIN_PATH", "").split(":") if d]
    own = _installed(_il.INSTALL_PLUGIN_DIR)
    if own is None and os.path.isdir(_il.BUILD_PLUGIN_DIR):
        own = _il.BUILD_PLUGIN_DIR
    if own is not None:
        dirs.append(own)
    return dirs


def runner_path():
    env = os.environ.get("IL_RUNNER")
    if env:
        return env
    own = _installed(_il.INSTALL_RUNNER)
    if own is not None:
        return own
    if os.path.exists(_il.BUILD_RUNNER):
        return _il.BUILD_RUNNER
    raise RuntimeError("il: the runner executable was not found (looked for "
                       f"{os.path.normpath(os.path.join(_HERE, _il.INSTALL_RUNNER))} and {_il.BUILD_RUNNER}); "
                       "build it (cmake --build build --target runner) or set IL_RUNNER")
