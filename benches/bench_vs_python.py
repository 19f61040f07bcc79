"""motionforce against the same closed loop written in NumPy and in Numba, in one process.

    python benches/bench_vs_python.py [--duration 10.0] [--repeat 5] [--numpy-duration 1.0]

Runs the paper's holonomic scenario sampled at 10 kHz with one RK4 plant step per period
(dt = control_period = 1e-4, every instant recorded) through ``motionforce.simulate``, the
NumPy loop and the Numba loop of ``benches/reference_loops.py``; checks that the three give
the same trajectory, then prints the median wall time per run and per step of each and
their ratios to motionforce. The NumPy loop runs a shorter duration, since it is slow;
it is compared on the common prefix and its time is taken per step. Numba is optional
(``pip install numba``): without it that column is skipped.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import motionforce as mf

# The reference loops live beside this script, which is run as a file, not as a package.
sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference_loops as ref  # noqa: E402

TOLERANCE = 1e-8  # max |difference| of q and tau allowed between any two implementations


def interleaved_seconds(
    runs: dict[str, Callable[[], object]], repeat: int
) -> dict[str, list[float]]:
    """Seconds of each run in each of ``repeat`` rounds, each round running every one once.

    Interleaved so that a change in what else the shared machine is doing falls on all
    of them alike, and each round's ratios compare runs made moments apart.
    """
    for run in runs.values():
        run()  # warm up: caches, allocator, and numba's compilation when not done yet
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    return times


def motionforce_loop(duration: float):
    cfg = mf.scenario("paper-holonomic").replace(
        duration=duration,
        mode="sampled",
        control_period=ref.PERIOD,
        dt=ref.PERIOD,
        integrator="rk4",
        record_every=1,
        # what the reference loops record: t, q, tau, lam at every instant
        signals=["q", "tau", "lam"],
    )

    def run():
        r = mf.simulate(cfg)
        return r.t, r.q, r.tau, r.lam

    return run


def check_agreement(runs: dict[str, tuple]) -> None:
    """Prints and asserts max |q| and |tau| differences to motionforce on the shared rows."""
    base = runs["motionforce"]
    for name, arrays in runs.items():
        if name == "motionforce":
            continue
        rows = len(arrays[0])
        if rows > len(base[0]):
            raise AssertionError(f"{name} recorded {rows} rows, motionforce {len(base[0])}")
        diffs = ref.max_differences(arrays, base)
        print(
            f"{name:>6s} vs motionforce over {rows} rows (t <= {arrays[0][-1]:g} s): "
            f"max |dq| {diffs['q']:.2e}, max |dtau| {diffs['tau']:.2e}, "
            f"max |dlam| {diffs['lam']:.2e}"
        )
        # Same instants exactly: both count k * period.
        assert diffs["t"] == 0.0, f"{name}: the recorded instants differ"
        assert diffs["q"] < TOLERANCE, f"{name}: q differs by {diffs['q']:.3e}"
        assert diffs["tau"] < TOLERANCE, f"{name}: tau differs by {diffs['tau']:.3e}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time (s)")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per implementation")
    parser.add_argument(
        "--numpy-duration",
        type=float,
        default=1.0,
        help="simulated time of the NumPy loop (s), at most --duration",
    )
    args = parser.parse_args()
    np_duration = min(args.numpy_duration, args.duration)

    loops: dict[str, tuple[float, Callable[[], tuple]]] = {
        "motionforce": (args.duration, motionforce_loop(args.duration)),
        "numpy": (np_duration, lambda: ref.numpy_loop(np_duration)),
    }
    if ref.HAVE_NUMBA:
        start = time.perf_counter()
        ref.numba_loop(ref.PERIOD)  # compile outside the timings
        print(f"numba {ref.numba.__version__}: compiled in {time.perf_counter() - start:.1f} s")
        loops["numba"] = (args.duration, lambda: ref.numba_loop(args.duration))
    else:
        print("numba is not installed (pip install numba): skipping the Numba loop")

    check_agreement({name: run() for name, (_, run) in loops.items()})

    print(
        f"\nsampled 10 kHz, RK4, dt = {ref.PERIOD:g} s, every instant recorded; "
        f"median of {args.repeat} interleaved rounds"
    )
    times = interleaved_seconds({name: run for name, (_, run) in loops.items()}, args.repeat)
    per_step = {}
    for name, (duration, _) in loops.items():
        steps = ref.steps_for(duration)
        per_step[name] = [sec / steps for sec in times[name]]
        seconds = statistics.median(times[name])
        print(
            f"{name:>11s}: {seconds * 1e3:10.2f} ms per {duration:g} s run ({steps} steps), "
            f"{seconds / steps * 1e9:9.1f} ns per step"
        )
    for name in per_step:
        if name != "motionforce":
            # The ratio within each round, then the median and range over the rounds.
            ratios = sorted(
                a / b for a, b in zip(per_step[name], per_step["motionforce"], strict=True)
            )
            print(
                f"{name}/motionforce per step: {statistics.median(ratios):.2f}x "
                f"(rounds {ratios[0]:.2f}x to {ratios[-1]:.2f}x)"
            )


if __name__ == "__main__":
    main()
