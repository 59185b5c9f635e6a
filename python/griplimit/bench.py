"""Steps per second of the native vector environment from Python against `griplimit bench env`
(the same run file, instances, threads and scripted actions), the two measured in turn.

    python -m griplimit.bench --griplimit target/release/griplimit --rounds 3

Both sides step `--steps` vector steps after a reset with throttle 0.6 and a slow steering sweep;
the ratio is Python's steps/s over Rust's, per round and as the median.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time

import numpy as np

from .envs import GriplimitVectorEnv


def python_row(run_file: str, instances: int, threads: int, steps: int) -> float:
    """Vector steps of `instances` from Python; returns instance-steps per second."""
    venv = GriplimitVectorEnv(num_envs=instances, threads=threads, run_file=run_file)
    venv.reset(seed=0)
    i = np.arange(instances, dtype=np.float64)
    actions = np.empty((instances, 2))
    actions[:, 0] = 0.6
    t0 = time.perf_counter()
    for k in range(steps):
        actions[:, 1] = 0.15 * np.sin(k * 0.05 + i)
        venv.step(actions)
    wall = time.perf_counter() - t0
    venv.close()
    return instances * steps / wall


def rust_row(griplimit: str, run_file: str, instances: int, threads: int, steps: int) -> float:
    """`griplimit bench env`'s row for `instances` (its second row), steps/s."""
    out = subprocess.run(
        [griplimit, "bench", "env", "--config", run_file, "--steps", str(steps),
         "--instances", str(instances), "--threads", str(threads)],
        check=True, capture_output=True, text=True,
    ).stdout
    rows = [line.split() for line in out.splitlines() if re.match(r"^\s*\d+\s+\d+\s+\d+\s", line)]
    for r in rows:
        if int(r[0]) == instances and int(r[1]) == threads:
            return float(r[3])
    raise RuntimeError(f"no row for {instances} instances in `griplimit bench env`'s output:\n{out}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m griplimit.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--griplimit", default="target/release/griplimit", help="the griplimit binary")
    p.add_argument("--config", default="configs/train/paper.toml", help="run file ([env], [reward])")
    p.add_argument("--instances", type=int, default=24)
    p.add_argument("--threads", type=int, default=None, help="worker threads (default: one per core)")
    p.add_argument("--steps", type=int, default=200, help="vector steps per measurement")
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args(argv)
    import os

    threads = a.threads or len(os.sched_getaffinity(0))
    print(f"bench: {a.config}, {a.instances} instances, {threads} threads, {a.steps} vector steps, "
          f"{a.rounds} rounds (Rust, then Python, in turn)")
    print(f"{'round':>5} {'rust steps/s':>13} {'python steps/s':>15} {'python/rust':>12}")
    ratios = []
    for r in range(a.rounds):
        rust = rust_row(a.griplimit, a.config, a.instances, threads, a.steps)
        py = python_row(a.config, a.instances, threads, a.steps)
        ratios.append(py / rust)
        print(f"{r + 1:>5} {rust:>13.0f} {py:>15.0f} {py / rust:>12.3}", flush=True)
    print(f"median python/rust: {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.3f} to {max(ratios):.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
