"""Runs from Python: the runner executable as a subprocess, and the plugin catalogue."""
import os
import subprocess
import tempfile

from . import _il
from ._paths import runner_path


class RunError(RuntimeError):
    """The runner failed; .returncode, .output (stdout and stderr) and .cmd say how."""

    def __init__(self, cmd, returncode, output):
        tail = "\n".join(output.strip().splitlines()[-20:])
        super().__init__(f"runner failed with exit code {returncode}: {' '.join(cmd)}\n{tail}")
        self.cmd, self.returncode, self.output = cmd, returncode, output


def run(spec, overrides=(), run_dir=None, *, plugin_path=None, quiet=True, timeout=None, cwd=None):
    """Runs an experiment spec as `runner run` does and returns the run directory.

    overrides: Hydra-style "key=value" strings ("bc.epochs=5", "seed=3").
    run_dir: where to write the run; default: the spec's results_dir/<experiment>/<run-id>
    (the runner picks a fresh one). quiet=False streams the runner's output.
    Raises RunError (a RuntimeError) with the runner's messages when the spec is invalid or a
    stage fails, and RuntimeError when the spec file does not exist."""
    spec = os.fspath(spec)
    if not os.path.isfile(os.path.join(cwd or ".", spec)):
        raise RuntimeError(f"{spec}: no such spec file")
    cmd = [runner_path(), "run", spec, *[str(o) for o in overrides]]
    if run_dir is not None:
        cmd += ["--run-dir", os.fspath(run_dir)]
    for d in plugin_path or ():
        cmd += ["--plugin-path", os.fspath(d)]
    if quiet:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout, cwd=cwd)
        out = p.stdout
    else:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, timeout=timeout, cwd=cwd)
        out = p.stdout
    if p.returncode != 0:
        raise RunError(cmd, p.returncode, out)
    if run_dir is not None:
        return os.path.abspath(os.path.join(cwd or ".", os.fspath(run_dir)))
    # The runner prints the run directory as its last line of standard output.
    lines = [ln.strip() for ln in out.splitlines() if ln.strip()]
    for ln in reversed(lines):
        d = os.path.join(cwd or ".", ln)
        if os.path.isdir(d):
            return os.path.abspath(d)
    raise RunError(cmd, 0, out + "\n(could not find the run directory in the output)")


def plugins(kind=None):
    """Every plugin in the search path: dicts with name, kind ("environment", "policy", ...),
    summary, details, file, outputs and params (name, type, default, doc, min, max, choices)."""
    out = _il.plugins(True)
    if kind is not None:
        out = [p for p in out if p["kind"] == kind or p["kind"].startswith(kind)]
    return out


def fresh_run_dir(prefix="il-run-"):
    """A new empty directory name (not created) under the system temp folder, for run(run_dir=...)."""
    return os.path.join(tempfile.mkdtemp(prefix=prefix), "run")
