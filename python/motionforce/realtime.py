"""Pacing a simulator against a clock: simulated real time at 1-10 kHz.

The loop sleeps until shortly before each deadline, then spins to it, steps,
and measures. Deadlines are ``start + k * period`` from the integer step count,
so they never drift; a step that overruns does not move the later deadlines
(the loop catches up) and counts as a miss. The clock is injectable, so the
pacing logic is tested with a fake clock, deterministically.

Limits: the rate is at most :data:`MAX_RATE` (1 MHz: a period under a
microsecond is below what the sleep-and-spin loop can hold), and a run takes at
most :data:`MAX_STEPS` (10 million) steps, since the compute time and the jitter
of every step are kept (16 bytes a step, 160 MB at the limit). Out-of-range
arguments raise :class:`motionforce.ConfigError` (a ``ValueError``) naming them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from . import _progress
from .config import shown
from .errors import ConfigError

MAX_RATE = 1e6
"""The highest pacing rate (Hz)."""
MAX_STEPS = 10_000_000
"""The most steps one paced run takes."""


def check_rate(rate: float, name: str = "rate") -> float:
    """``rate`` as a float, if finite, > 0 and at most :data:`MAX_RATE`."""
    rate = _number(rate, name)
    if not (math.isfinite(rate) and rate > 0):
        raise ConfigError.at(name, f"{rate:g}: must be finite and > 0")
    if rate > MAX_RATE:
        raise ConfigError.at(name, f"{rate:g}: at most {MAX_RATE:g} Hz")
    return rate


def check_steps(steps: int, name: str = "steps") -> int:
    """``steps`` if it is a whole number from 1 to :data:`MAX_STEPS`."""
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)):
        raise ConfigError.at(name, f"expected a whole number, got {steps!r}")
    if not 1 <= steps <= MAX_STEPS:
        raise ConfigError.at(name, f"{steps}: must be from 1 to {MAX_STEPS}")
    return int(steps)


def steps_for(rate: float, duration: float, names: tuple[str, str] = ("rate", "duration")) -> int:
    """The number of steps of ``duration`` seconds at ``rate`` Hz, checked: both
    finite and > 0, the rate at most :data:`MAX_RATE`, at least one step and at
    most :data:`MAX_STEPS`. ``names`` name the two in errors (the command line
    passes its flags)."""
    rate = check_rate(rate, names[0])
    duration = _number(duration, names[1])
    if not (math.isfinite(duration) and duration > 0):
        raise ConfigError.at(names[1], f"{duration:g}: must be finite and > 0")
    count = duration * rate
    if not count < MAX_STEPS + 0.5:
        # compared as a float: a count past 1e308 overflows to infinity, which no int holds
        shown = str(round(count)) if math.isfinite(count) else "more than 1e308"
        raise ConfigError.at(
            names[1],
            f"{duration:g} s at {rate:g} Hz is {shown} steps; at most {MAX_STEPS} "
            f"(the timing of every step is kept)",
        )
    steps = round(count)
    if steps < 1:
        raise ConfigError.at(
            names[1], f"{duration:g} s at {rate:g} Hz is no step; needs at least one period"
        )
    return steps


def plant_step(dt: float, period: float) -> float:
    """The plant's substep (s) for a control ``period`` (s) in the sampled mode:
    ``dt`` if it divides the period, else the largest step below it that does
    (the period itself if ``dt`` is longer)."""
    substeps = max(1, math.ceil(period / dt - 1e-9))
    return dt if math.isclose(substeps * dt, period, rel_tol=1e-9) else period / substeps


def _number(value: float, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise ConfigError.at(name, f"expected a number, got {shown(value)}")
    try:
        return float(value)
    except OverflowError:
        raise ConfigError.at(name, f"{shown(value)}: too large for a float") from None


class Clock(Protocol):
    """What the pacing loop needs of a clock: seconds, monotonic."""

    def now(self) -> float:
        """The time now (s), from an arbitrary origin; it never goes back."""
        ...

    def sleep(self, seconds: float) -> None:
        """Returns after ``seconds`` (s) or later."""
        ...


class WallClock:
    """``time.perf_counter`` and ``time.sleep``."""

    now = staticmethod(time.perf_counter)
    """``time.perf_counter()`` (s)."""
    sleep = staticmethod(time.sleep)
    """``time.sleep(seconds)``."""


@dataclass(repr=False)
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
        """The period asked for (s), ``1 / rate``."""
        return 1.0 / self.rate

    def __repr__(self) -> str:
        c = self.stats(self.compute)
        j = self.stats(self.jitter)
        return (
            f"RealtimeReport({self.steps} steps at {self.rate:g} Hz in {self.wall:.3f} s; "
            f"compute p99 {c[1] * 1e6:.2f} us, jitter p99 {j[1] * 1e6:.2f} us, "
            f"{self.misses} misses)"
        )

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
        """The report as the ``realtime`` command prints it: rate, steps and wall
        time; median, p99 and largest compute time and wake-up jitter per step (us);
        deadline misses."""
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
    """Calls ``step()`` ``steps`` times (1 to :data:`MAX_STEPS`) at ``rate`` Hz (at
    most :data:`MAX_RATE`) against ``clock``.

    Sleeps until ``spin`` seconds before each deadline (the OS wakes a sleeper
    late by tens of microseconds), then spins. ``progress(k, steps, misses)`` is
    called about every ``progress_every`` seconds of clock time.
    """
    if clock is None:
        clock = WallClock()
    elif not (callable(getattr(clock, "now", None)) and callable(getattr(clock, "sleep", None))):
        raise ConfigError.at(
            "clock", f"{shown(clock)}: expected a clock, with now() (s) and sleep(seconds)"
        )
    rate = check_rate(rate)
    steps = check_steps(steps)
    for name, value in (("spin", spin), ("progress_every", progress_every)):
        if not (math.isfinite(_number(value, name)) and value >= 0):
            raise ConfigError.at(name, f"{value:g}: must be finite and >= 0")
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


def realtime(
    sim: object,
    rate: float,
    duration: float,
    clock: Clock | None = None,
    progress: bool | None = None,
) -> RealtimeReport:
    """Paces ``sim.step`` (a :class:`motionforce.Simulator` whose control period is
    ``1 / rate``) for ``duration`` seconds against ``clock`` (default: the wall
    clock), and reports compute time, jitter and misses. ``duration * rate`` is
    rounded to a whole number of steps, at least 1 and at most :data:`MAX_STEPS`.

    Checked before the first step (:class:`motionforce.ConfigError`): the rate is
    the simulator's control rate, and the simulator has that many steps left of
    its configured duration (else it would stop part way with an InputError).

    ``progress`` draws a progress bar (tqdm) of the steps and misses, about four
    times a second: by default (``None``) where someone sees it (stderr is a
    terminal, or a Jupyter kernel runs), always with ``True``, never with
    ``False``.

    A run whose control period was too coarse for the loop's feedback somewhere
    issues its :class:`~motionforce.StiffnessWarning` once the paced steps end
    (also when a step fails: before its exception)."""
    from .stepping import Simulator

    steps = steps_for(rate, duration)
    rate = float(rate)
    if not isinstance(sim, Simulator):
        raise ConfigError.at("sim", f"expected a motionforce.Simulator, got {type(sim).__name__}")
    period = sim.config.control_period
    if not math.isclose(rate * period, 1.0, rel_tol=1e-9):
        raise ConfigError.at(
            "rate",
            f"{rate:g} Hz: the simulator steps one control period, {period:g} s, a step "
            f"({1 / period:g} Hz); pace it at that rate or build it with "
            f"control_period = 1/rate",
        )
    left = sim.total_steps - sim.steps_taken
    if steps > left:
        raise ConfigError.at(
            "duration",
            f"{duration:g} s at {rate:g} Hz is {steps} steps; the simulator has {left} of its "
            f"{sim.total_steps} left (its configured duration, {sim.config.duration:g} s)",
        )
    bar = _progress.bar(steps, "realtime", "step", progress)
    draw = None if bar is None else (lambda k, _, misses: bar.update_to(k, f"misses {misses}"))
    try:
        report = pace(sim.step, rate, steps, clock, progress=draw)
        if bar is not None:
            bar.update_to(steps, f"misses {report.misses}")
    finally:
        if bar is not None:
            bar.close()  # what is printed next (an error, "interrupted") gets its own line
        # after the paced steps, not inside them: the check costs no step its time
        sim.warn_stiffness_once()
    return report
