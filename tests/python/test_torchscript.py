"""A trained torch policy: il.load_policy (the C++ policy), the C++ evaluator and its TorchScript export in
Python's torch act alike. Needs the torch build (IL_WITH_TORCH=ON: mlp, bc, torchscript_export) and
python3-torch; skipped otherwise."""
import json
import os
import subprocess

import numpy as np
import pytest


def test_torchscript_export_matches_the_cpp_policy(il, tmp_path):
    try:
        import torch
    except ImportError:
        pytest.skip("torch not importable (apt-get install python3-torch)")
    names = set(il._il.plugins(False))
    if not {"mlp", "bc", "collect", "reach_controller"} <= names:
        pytest.skip("the torch plugins (mlp, bc) are not built (IL_WITH_TORCH=OFF)")
    runner = il._paths.runner_path()
    export = os.path.join(os.path.dirname(runner), "torchscript_export")
    if not os.path.exists(export):
        pytest.skip(f"{export} not built")
    spec = tmp_path / "spec.yaml"
    spec.write_text("experiment: ts\nseed: 0\nenv: {plugin: point_mass, max_steps: 50}\nstages: [collect, bc]\n"
                    "collect: {plugin: collect, policy: {plugin: reach_controller}, seeds: '0:4'}\n"
                    "bc: {plugin: bc, dataset: '@collect/dataset', policy: {plugin: mlp}, epochs: 2}\n")
    run_dir = il.run(str(spec), run_dir=tmp_path / "run")
    ckpt = os.path.join(run_dir, "bc", "policy")
    pt = str(tmp_path / "policy.pt")
    subprocess.run([export, ckpt, pt], check=True, stdout=subprocess.DEVNULL)

    policy = il.load_policy(ckpt)
    env = il.make("point_mass", max_steps=50)
    obs, total, states = env.reset(seed=1000)[0], 0.0, []
    while True:
        states.append(obs)
        obs, r, term, trunc, _ = env.step(policy.act(obs))
        total += r
        if term or trunc:
            break
    X = np.stack(states)
    with torch.no_grad():
        ts = torch.jit.load(pt)(torch.from_numpy(X)).numpy()
    np.testing.assert_allclose(policy.act(X), ts, rtol=0, atol=1e-6)
    out = subprocess.run([runner, "evaluate", "--policy", ckpt, "--env", "point_mass", "--env-param", "max_steps=50",
                          "--seeds", "1000"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                         check=True).stdout
    want = json.loads(out)["per_episode"][0]
    assert len(states) == want["length"] and total == pytest.approx(want["reward"], abs=1e-6)
