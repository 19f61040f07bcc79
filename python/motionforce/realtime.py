"""Pacing a simulator against a clock: simulated real time at 1-10 kHz.

The loop sleeps until shortly before each deadline, then spins to it, steps,
and measures. Deadlines are ``start + k * period`` from the integer step count,
so they never drift; a step that overruns does not move the later deadlines
(the loop catches up) and counts as a miss. The clock is injectable, so the
pacing logic is tested with a fake clock, deterministically.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np


class Clock(Protocol):
    """What the pacing loop needs of a clock: seconds, monotonic."""

    def now(self) -> float: ...

    def sleep(self, seconds: float) -> None: ...


class WallClock:
    """``time.perf_counter`` and ``time.sleep``."""

    now = staticmethod(time.perf_counter)
    sleep = staticmethod(time.sleep)


@dataclass
class RealtimeReport:
    """What a paced run measured. Times in seconds."""

    rate: float
    """Steps per second asked for (Hz)."""
    steps: int
    """Steps taken."""
    compute: np.ndarray
    """Compute time of each step (s): from waking to the step's return."""
    jitter: np.ndarray
    """Wake-up lateness of each step (s): waking time minus its deadline."""
    misses: int
    """Steps that finished after the next step's deadline."""
    wall: float
    """Wall time of the whole run (s)."""

    @property
    def period(self) -> float:
        return 1.0 / self.rate

    def stats(self, values: np.ndarray) -> tuple[float, float, float]:
        """(median, p99, max) of ``values``."""
        if values.size == 0:
            return (float("nan"),) * 3
        return (
            float(np.median(values)),
            float(np.percentile(values, 99)),
            float(np.max(values)),
        )

    def summary(self) -> str:
        c = self.stats(self.compute)
        j = self.stats(self.jitter)
        us = 1e6
        return (
            f"{self.steps} steps at {self.rate:g} Hz in {self.wall:.3f} s wall\n"
            f"  compute per step: median {c[0] * us:.2f} us, p99 {c[1] * us:.2f} us, "
            f"max {c[2] * us:.2f} us ({100 * c[1] / self.period:.1f} % of the period at p99)\n"
            f"  wake-up jitter:   median {j[0] * us:.2f} us, p99 {j[1] * us:.2f} us, "
            f"max {j[2] * us:.2f} us\n"
            f"  deadline misses:  {self.misses}"
        )


def pace(
    step: Callable[[], object],
    rate: float,
    steps: int,
    clock: Clock | None = None,
    spin: float = 2e-4,
    progress: Callable[[int, int, int], None] | None = None,
    progress_every: float = 0.25,
) -> RealtimeReport:
    """Calls ``step()`` ``steps`` times at ``rate`` Hz against ``clock``.

    Sleeps until ``spin`` seconds before each deadline (the OS wakes a sleeper
    late by tens of microseconds), then spins. ``progress(k, steps, misses)`` is
    called about every ``progress_every`` seconds of clock time.
    """
    clock = clock or WallClock()
    if not (rate > 0 and np.isfinite(rate)):
        raise ValueError(f"rate: {rate}: must be finite and > 0")
    period = 1.0 / rate
    compute = np.empty(steps)
    jitter = np.empty(steps)
    misses = 0
    start = clock.now() + period
    next_report = start + progress_every
    for k in range(steps):
        deadline = start + k * period
        remaining = deadline - clock.now()
        if remaining > spin:
            clock.sleep(remaining - spin)
        wake = clock.now()
        while wake < deadline:
            wake = clock.now()
        step()
        done = clock.now()
        jitter[k] = wake - deadline
        compute[k] = done - wake
        if done > deadline + period:
            misses += 1
        if progress is not None and done >= next_report:
            progress(k + 1, steps, misses)
            next_report = done + progress_every
    wall = clock.now() - (start - period)
    return RealtimeReport(rate, steps, compute, jitter, misses, wall)


def progress_line(k: int, steps: int, misses: int) -> None:
    """A live progress line on stderr."""
    sys.stderr.write(f"\r  step {k}/{steps} ({100 * k / steps:5.1f} %), misses {misses}   ")
    sys.stderr.flush()
    if k == steps:
        sys.stderr.write("\n")


def realtime(
    sim: object,
    rate: float,
    duration: float,
    clock: Clock | None = None,
    progress: bool = False,
) -> RealtimeReport:
    """Paces ``sim.step`` (a :class:`motionforce.Simulator` whose control period is
    ``1 / rate``) for ``duration`` seconds against ``clock`` (default: the wall
    clock), and reports compute time, jitter and misses."""
    steps = int(round(duration * rate))
    step = sim.step  # type: ignore[attr-defined]
    report = pace(step, rate, steps, clock, progress=progress_line if progress else None)
    if progress:
        progress_line(steps, steps, report.misses)
    return report
