#!/usr/bin/python3
"""Steps/s of the Python package il against `runner bench` for the same configurations; prints JSON.

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python.py [--envs 4 --threads 2 --repeats 3]

Configurations (CarRacing-v3 = the car_racing plugin, random actions from the action space):
  single_state   il.make("car_racing", obs="state") in a Python loop  vs  runner bench --envs 1 --obs state
  single_pixels  il.make("CarRacing-v3")                              vs  runner bench --envs 1 --obs pixels
  vector_pixels  il.make_vec(num_envs=N, num_threads=T)               vs  runner bench --envs N --threads T --obs pixels
  vector_state   the same with obs="state"
Each figure is the best of --repeats runs, Python and runner interleaved (the machine may be shared).
ratio = python / runner; overhead_pct = 100 * (1 - ratio). Goals: overhead <= 10 % for the
vector env with pixels, <= 25 % for a single state-only env. Anchors: Gymnasium CarRacing-v3 155 steps/s
on this machine type; EnvPool-class C++ envs ~1,600 with frames.
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

import il


def random_actions(space, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(space.low, space.high, size=(n,) + space.shape).astype(np.float32)


def bench_single(obs, steps, seed):
    env = il.make("car_racing", obs=obs)
    acts = random_actions(env.action_space, 4096, seed)
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    t0 = time.perf_counter()
    for k in range(steps):
        _, _, term, trunc, _ = step(acts[k & 4095])
        if term or trunc:
            reset()
    dt = time.perf_counter() - t0
    env.close()
    return steps / dt


def bench_vector(obs, envs, threads, steps, seed):
    vec = il.make_vec("car_racing", num_envs=envs, num_threads=threads, obs=obs)
    single = vec.single_action_space
    acts = random_actions(single, 256 * envs, seed).reshape(256, envs, -1)
    vec.reset(seed=seed)
    step = vec.step
    iters = max(1, steps // envs)
    t0 = time.perf_counter()
    for k in range(iters):
        step(acts[k & 255])
    dt = time.perf_counter() - t0
    vec.close()
    return iters * envs / dt


def bench_runner(obs, envs, threads, steps, seed):
    cmd = [il._paths.runner_path(), "bench", "car_racing", "--obs", obs, "--envs", str(envs), "--threads", str(threads),
           "--steps", str(steps), "--resets", "5", "--seed", str(seed),
           "--actions", "uniform"]  # the workload of the Python loops: uniform over the action space
    out = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, check=True).stdout
    rows = [json.loads(line) for line in out.splitlines() if line.strip().startswith("{")]
    return rows[-1]["steps_per_s"], " ".join(cmd[1:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=4, help="vector env copies")
    ap.add_argument("--threads", type=int, default=min(4, os.cpu_count() or 1), help="vector env threads")
    ap.add_argument("--state-steps", type=int, default=20000, help="steps per state-only measurement")
    ap.add_argument("--pixel-steps", type=int, default=3000, help="steps per pixels measurement")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", help="configurations to run (default: all)")
    a = ap.parse_args()
    threads = min(a.threads, a.envs)
    configs = {
        "single_state": ("state", 1, 1, a.state_steps),
        "single_pixels": ("pixels", 1, 1, a.pixel_steps),
        "vector_pixels": ("pixels", a.envs, threads, a.pixel_steps),
        "vector_state": ("state", a.envs, threads, a.state_steps),
    }
    results = {}
    for name, (obs, envs, thr, steps) in configs.items():
        if a.only and name not in a.only:
            continue
        py, cpp, cmd = 0.0, 0.0, ""
        for r in range(a.repeats):
            if name.startswith("single"):
                py = max(py, bench_single(obs, steps, a.seed + r))
            else:
                py = max(py, bench_vector(obs, envs, thr, steps, a.seed + r))
            c, cmd = bench_runner(obs, envs, thr, steps, a.seed + r)
            cpp = max(cpp, c)
        results[name] = {"obs": obs, "envs": envs, "threads": thr, "steps": steps,
                         "python_steps_per_s": round(py, 1), "runner_steps_per_s": round(cpp, 1),
                         "ratio": round(py / cpp, 4), "overhead_pct": round(100 * (1 - py / cpp), 2),
                         "runner_command": cmd}
    print(json.dumps({
        "benchmark": "il Python package vs runner bench (car_racing = CarRacing-v3)",
        "python": sys.version.split()[0], "machine": platform.machine(), "cpus": os.cpu_count(),
        "repeats": a.repeats, "results": results,
        "goals": {"vector_pixels_overhead_pct_max": 10, "single_state_overhead_pct_max": 25},
        "anchors_steps_per_s": {"gymnasium_car_racing_v3": 155, "envpool_class_cpp_with_frames": 1600},
    }, indent=2))


if __name__ == "__main__":
    main()
