"""The cost of one `StandaloneController.update(...)` from Python, call by call,
over a million calls: median, 99.9th percentile and slowest, for the paper's arm
and trolley. Each call is timed with `time.perf_counter_ns()` around it; the two
clock reads alone are printed first (they are included in every figure).

    python benches/bench_latency.py [--calls 1000000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import motionforce as mf


def report(what: str, ns: np.ndarray) -> None:
    ns = np.sort(ns)
    p999 = ns[round((len(ns) - 1) * 0.999)]
    print(f"{what:48s} median {np.median(ns):7.0f} ns   p99.9 {p999:7d} ns   max {ns[-1]:9d} ns")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=1_000_000)
    args = parser.parse_args()
    calls = args.calls
    clock = time.perf_counter_ns
    ns = np.empty(calls, dtype=np.int64)
    for k in range(calls):
        start = clock()
        ns[k] = clock() - start
    report("two clock reads (included below)", ns)
    cases = [
        ("paper-holonomic", [1.0, np.pi / 2], [0.3, 0.0], [10.0]),
        ("paper-nonholonomic", [0.0, 4.0, 0.785], [0.0, 0.0, 0.0], [0.0]),
    ]
    for name, q, qdot, lam in cases:
        cfg = mf.scenario(name)
        cfg.controller.on_drift = "ignore"
        ctrl = mf.StandaloneController(cfg)
        q, qdot, lam = np.array(q), np.array(qdot), np.array(lam)
        update = ctrl.update
        for k in range(calls):
            t = k * 1e-3
            start = clock()
            update(t, q, qdot, lam)
            ns[k] = clock() - start
        report(f"{name}: update", ns)


if __name__ == "__main__":
    main()
