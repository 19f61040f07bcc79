"""`motionforce.simulate_many`: the speed-up of running on all cores, and the
peak memory of many runs.

    python benches/bench_many.py [--runs 40] [--rounds 7] [--memory-runs 1000]

Speed-up: `--runs` runs of the paper's holonomic scenario (10 s, continuous,
RK4, dt = 1e-4, recording every 100th step), each with its own integral gain,
on 1 thread and on every core, in one process: `--rounds` rounds (default 7),
each timing both once, one after the other, so that a slow spell of the shared
machine falls on both; the speed-up is the median of the rounds' ratios, with
their range. Memory:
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


def seconds(cfgs: list[mf.Config], threads: int | None) -> float:
    start = time.perf_counter()
    mf.simulate_many(cfgs, threads=threads)
    return time.perf_counter() - start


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
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--memory-runs", type=int, default=1000)
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    cfgs = configs(args.runs)
    ones, everys = [], []
    for _ in range(max(args.rounds, 1)):
        ones.append(seconds(cfgs, 1))
        everys.append(seconds(cfgs, None))
    ratios = [a / b for a, b in zip(ones, everys, strict=True)]
    print(
        f"{args.runs} runs of 10 s, median of {len(ratios)} rounds: 1 thread "
        f"{statistics.median(ones):.3f} s, {cores} threads {statistics.median(everys):.3f} s, "
        f"speed-up {statistics.median(ratios):.2f}x (rounds {min(ratios):.2f}x to "
        f"{max(ratios):.2f}x)"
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
