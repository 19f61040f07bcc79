"""Median wall time of `motionforce.simulate` on the paper's holonomic scenario.

    python benches/bench_simulate.py [--repeat 15]

Prints the median and the cost per RK4 step for both loop modes (10 s at
dt = 1e-4, decimated recording), measured in one process, one after the other.
"""

from __future__ import annotations

import argparse
import statistics
import time

import motionforce as mf


def median_seconds(cfg: mf.Config, repeat: int) -> float:
    mf.simulate(cfg)  # warm up
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        mf.simulate(cfg)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    base = mf.scenario("paper-holonomic").replace(duration=10.0, record_every=100)
    steps = round(base.duration / base.dt)
    for label, cfg in [
        ("continuous", base),
        ("sampled 1 kHz", base.replace(mode="sampled", control_period=1e-3)),
    ]:
        t = median_seconds(cfg, args.repeat)
        per_step = t / steps * 1e9
        print(f"{label:14s} median {t * 1e3:8.2f} ms per 10 s run, {per_step:7.1f} ns per step")


if __name__ == "__main__":
    main()
