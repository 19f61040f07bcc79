"""Cost of a live change of a gain or a reference key from Python:
`Simulator.set(...)` and `StandaloneController.set(...)` on the paper's
holonomic scenario, against the cost of one step.

    python benches/bench_live_set.py [--calls 20000] [--repeat 5]

Each figure is the median over `--repeat` batches of `--calls` calls, in one
process. Each call alternates between two values, so that every call changes
something. Reading `config` afterwards (which brings it up to date) is timed
separately.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import motionforce as mf


def per_call(fn: Callable[[int], object], calls: int, repeat: int) -> float:
    fn(0)
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for k in range(calls):
            fn(k)
        samples.append((time.perf_counter() - start) / calls)
    return statistics.median(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    cfg = mf.scenario("paper-holonomic").replace(control_period=1e-4, duration=1000.0)
    sim = mf.Simulator(cfg)
    ctrl = mf.StandaloneController(cfg)
    gains = ([1.0], [2.0])
    offsets = ([0.0], [0.1])
    k = {"calls": args.calls, "repeat": args.repeat}

    def step(_: int) -> None:
        sim.step()

    def sim_gain(i: int) -> None:
        sim.set("controller.K_I", gains[i & 1])

    def sim_reference(i: int) -> None:
        sim.set("reference.offset", offsets[i & 1])

    def ctrl_gain(i: int) -> None:
        ctrl.set("controller.K_I", gains[i & 1])

    def sim_set_and_read(i: int) -> None:
        sim.set("controller.K_I", gains[i & 1])
        _ = sim.config

    rows = [
        ("Simulator.step() (1e-4 s period)", per_call(step, **k)),
        ('Simulator.set("controller.K_I", ...)', per_call(sim_gain, **k)),
        ('Simulator.set("reference.offset", ...)', per_call(sim_reference, **k)),
        ('StandaloneController.set("controller.K_I", ...)', per_call(ctrl_gain, **k)),
        ("Simulator.set(...) then reading .config", per_call(sim_set_and_read, **k)),
    ]
    for name, seconds in rows:
        print(f"{name:52s} {seconds * 1e6:9.2f} us")


if __name__ == "__main__":
    main()
