"""Cost of one `Simulator.step()` and of one `StandaloneController.update(...)`
called from Python, for the paper's holonomic scenario at a 1e-4 s period.

    python benches/bench_step.py [--calls 200000] [--repeat 7]

Each figure is the median over `--repeat` timed batches of `--calls` calls, in
one process; the ratio to the period says how much of a 10 kHz budget one call
takes. Then `--calls` recorded steps of a fresh simulator are timed one by one: the
median, the 99.9th percentile and the slowest, the figures a loop paced against a
clock cares about (the slowest includes the steps whose record first writes fresh
memory). Wall-clock pacing is measured by `motionforce realtime`, not here.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import motionforce as mf


def per_call(fn, calls: int, repeat: int) -> float:
    fn()
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - start) / calls)
    return statistics.median(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    period = 1e-4
    cfg = mf.scenario("paper-holonomic").replace(
        mode="sampled",
        control_period=period,
        dt=period,
        record_every=1,
        duration=period * (args.calls * (args.repeat + 1) + 10),
    )
    sim = mf.Simulator(cfg)
    step = per_call(sim.step, args.calls, args.repeat)
    nothing = mf.Simulator(cfg.replace(record_every=10**9))
    step_unrecorded = per_call(nothing.step, args.calls, args.repeat)

    ctrl = mf.StandaloneController(cfg)
    q, qd, lam = np.array([1.0, np.pi / 2]), np.zeros(2), np.array([8.0])
    t = 0.0

    def update() -> None:
        ctrl.update(t, q, qd, lam)

    upd = per_call(update, args.calls, args.repeat)

    # One step at a time, from a fresh simulator with room for every row.
    fresh = mf.Simulator(cfg)
    each = np.empty(args.calls)
    clock = time.perf_counter
    for i in range(args.calls):
        start = clock()
        fresh.step()
        each[i] = clock() - start
    for label, cost in [
        ("Simulator.step(), recording every step", step),
        ("Simulator.step(), not recording", step_unrecorded),
        ("StandaloneController.update(...)", upd),
    ]:
        print(f"{label:42s} median {cost * 1e9:8.1f} ns ({100 * cost / period:5.2f} % of 1e-4 s)")
    print(
        f"{args.calls} recorded steps timed one by one: median {np.median(each) * 1e6:.2f} us, "
        f"p99.9 {np.percentile(each, 99.9) * 1e6:.1f} us, slowest {each.max() * 1e6:.1f} us"
    )


if __name__ == "__main__":
    main()
