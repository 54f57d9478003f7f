#!/usr/bin/python3
"""Python module benchmarks (docs/results.md "Python module"). Usage:
    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--steps N] [--trials T] [--model CKPT] [--rpn BIN]

1. Step overhead: the same primitive doorkey-d6 steps (actions cycling forward, left, forward,
   right, toggle; reset on termination) timed in a C++ loop (rpn._core._bench_cpp_steps) and
   through env.step from Python, both in CPU time of the thread (the machine is shared); the
   difference per step is what Python adds.
2. Evaluation: rpn.evaluate("doorkey-d6", MODEL or "oracle") against `rpn eval` on the same
   seeds: identical numbers (checked), episodes per CPU-second of each (the evaluation's own CPU
   time, timing.cpu_seconds of the results; also the rpn eval process's user+sys time, which
   includes its start-up).
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import rpn


def step_overhead(steps, repeats=5):
    actions = [2, 0, 2, 1, 5]
    task = "doorkey-d6"
    cpp, py = [], []
    for _ in range(repeats):
        cpp.append(rpn._core._bench_cpp_steps(task, actions, steps, 0) / steps)
        env = rpn.make(task)
        env.reset(seed=0)
        seed = 0
        step = env.step
        t0 = time.thread_time()
        for i in range(steps):
            obs, reward, terminated, truncated, info = step(actions[i % 5])
            if terminated or truncated:
                seed += 1
                env.reset(seed=seed)
        py.append((time.thread_time() - t0) / steps)
    c, p = min(cpp), min(py)
    return {"cpp_us": c * 1e6, "python_us": p * 1e6, "overhead_us": (p - c) * 1e6}


def evaluate(trials, seeds, binary, model, repeats=3):
    """Best of `repeats` alternating runs of each side (the machine is shared)."""
    planner = ["--model", model] if model else ["--planner", "oracle"]
    py_cpu, cli_cpu, proc_cpu, same = [], [], [], True
    for _ in range(repeats):
        r = rpn.evaluate("doorkey-d6", model or "oracle", trials=trials, seeds=seeds, seed=0)
        py_cpu.append(r["timing"]["cpu_seconds"])
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "e.json")
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([binary, "eval", "--task", "doorkey-d6", *planner, "--trials",
                            str(trials), "--seeds", str(seeds), "--seed", "0", "--out", out],
                           check=True, capture_output=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            with open(out) as f:
                cli = json.load(f)
        cli_cpu.append(cli["timing"]["cpu_seconds"])
        proc_cpu.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
        same = same and all(r[k] == cli[k] for k in ("success_rate", "outcomes_hash", "per_seed"))
    episodes = trials * seeds
    return {"episodes": episodes, "python_eps_per_cpu_s": episodes / min(py_cpu),
            "cli_eps_per_cpu_s": episodes / min(cli_cpu),
            "cli_process_eps_per_cpu_s": episodes / min(proc_cpu), "identical_numbers": same,
            "success": r["success_rate"]["mean"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200000)
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--model", help="checkpoint for the evaluation (default: the oracle)")
    ap.add_argument("--rpn", default=os.path.join(os.path.dirname(rpn.__file__), "..", "..", "rpn"))
    a = ap.parse_args()
    s = step_overhead(a.steps)
    print(f"doorkey-d6 primitive step: C++ {s['cpp_us']:.3f} us, Python env.step "
          f"{s['python_us']:.3f} us, overhead {s['overhead_us']:.3f} us per step (best of 5 x "
          f"{a.steps} steps)")
    e = evaluate(a.trials, a.seeds, a.rpn, a.model)
    print(f"doorkey-d6 {'oracle' if not a.model else a.model} evaluation, {e['episodes']} episodes: rpn.evaluate "
          f"{e['python_eps_per_cpu_s']:.0f} episodes/CPU-s, rpn eval {e['cli_eps_per_cpu_s']:.0f} "
          f"episodes/CPU-s, best of 3 each (ratio {e['python_eps_per_cpu_s'] / e['cli_eps_per_cpu_s']:.3f}; the "
          f"evaluation's own CPU time, timing.cpu_seconds; the rpn eval process including its "
          f"start-up: {e['cli_process_eps_per_cpu_s']:.0f}); success {e['success']:.3f}; "
          f"identical numbers: {e['identical_numbers']}")
    return 0 if e["identical_numbers"] else 1


if __name__ == "__main__":
    sys.exit(main())
