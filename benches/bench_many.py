"""`motionforce.simulate_many`: the speed-up of running on all cores, and the
peak memory of many runs.

    python benches/bench_many.py [--runs 40] [--memory-runs 1000]

Speed-up: `--runs` runs of the paper's holonomic scenario (10 s, continuous,
RK4, dt = 1e-4, recording every 100th step), each with its own integral gain,
on 1 thread and on every core, median of 3, in one process. Memory:
`--memory-runs` runs of 10 s in sampled mode at 1 kHz recording every 100th
period, in a fresh child process, its peak resident set (ru_maxrss) against
a child that only imports motionforce.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

import motionforce as mf


def configs(n: int) -> list[mf.Config]:
    base = mf.scenario("paper-holonomic").replace(duration=10.0, record_every=100)
    return [base.with_value("controller.K_I", [0.5 + i / n]) for i in range(n)]


def median_time(cfgs: list[mf.Config], threads: int | None) -> float:
    samples = []
    for _ in range(3):
        start = time.perf_counter()
        mf.simulate_many(cfgs, threads=threads)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


CHILD = """
import resource, sys, motionforce as mf
n = int(sys.argv[1])
if n:
    base = mf.scenario("paper-holonomic").replace(
        duration=10.0, mode="sampled", control_period=1e-3, record_every=100)
    results = mf.simulate_many(
        [base.with_value("controller.K_I", [0.5 + i / n]) for i in range(n)])
    assert len(results) == n
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def child_peak_kib(n: int) -> int:
    out = subprocess.run([sys.executable, "-c", CHILD, str(n)], capture_output=True, text=True)
    out.check_returncode()
    return int(out.stdout.strip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--memory-runs", type=int, default=1000)
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    cfgs = configs(args.runs)
    one = median_time(cfgs, 1)
    every = median_time(cfgs, None)
    print(
        f"{args.runs} runs of 10 s: 1 thread {one:.3f} s, {cores} threads {every:.3f} s, "
        f"speed-up {one / every:.2f}x"
    )
    base = child_peak_kib(0)
    peak = child_peak_kib(args.memory_runs)
    rows = 10.0 / 1e-3 / 100 + 1
    print(
        f"{args.memory_runs} runs of 10 s ({rows:.0f} rows each): peak RSS {peak / 1024:.1f} MiB, "
        f"{(peak - base) / 1024:.1f} MiB above an idle interpreter with motionforce "
        f"({base / 1024:.1f} MiB)"
    )


if __name__ == "__main__":
    main()
