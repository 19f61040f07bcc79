"""Batch runs: a configuration run to its end (:func:`simulate`), or many at once
(:func:`simulate_many`)."""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable
from typing import Any, Literal

import numpy as np

import motionforce._core as _core

from . import _progress
from .config import Config, located, shown
from .errors import ConfigError, MotionForceError
from .result import Result

MAX_THREADS = 1024
"""The most threads :func:`simulate_many` runs on (the core's limit)."""
CHUNK_PER_THREAD = 4
"""Runs per thread in each call of the core while :func:`simulate_many` draws a
progress bar: a chunk's slowest run holds the others' threads idle, so not 1."""


def _check_config(config: object, where: str) -> None:
    """A configuration must be a :class:`Config`: a file name or a dict is not one."""
    if not isinstance(config, Config):
        hint = (
            "; mf.scenario(name) or mf.Config.load(path) gives one"
            if isinstance(config, (str, dict))
            else ""
        )
        raise ConfigError.at(where, f"expected a Config, got {type(config).__name__}{hint}")


def warn_stiffness(result: Any, stacklevel: int = 2) -> None:
    """Issues ``result``'s :class:`~motionforce.StiffnessWarning`, if it has one
    (a :class:`Result`, or anything else, which has none), then its
    :class:`~motionforce.JointLimitWarning` of each joint (:func:`warn_limits`).
    ``stacklevel`` as for :func:`warnings.warn`, counted from the caller."""
    warning = getattr(result, "stiffness_warning", None)
    if warning is not None:
        warnings.warn(warning, stacklevel=stacklevel + 1)
    warn_limits(result, stacklevel=stacklevel + 1)


def warn_limits(result: Any, stacklevel: int = 2, skip: Iterable[str] = ()) -> list[str]:
    """Issues ``result``'s :class:`~motionforce.JointLimitWarning` of each joint
    not in ``skip``; returns the joints warned of."""
    skip = set(skip)
    warned = []
    for warning in getattr(result, "limit_warnings", ()):
        if warning.joint not in skip:
            warnings.warn(warning, stacklevel=stacklevel + 1)
            warned.append(warning.joint)
    return warned


def simulate(config: Config, progress: bool | None = None) -> Result:
    """Runs ``config`` in the Rust core (the GIL is released while it runs).

    ``progress`` draws a progress bar (tqdm) counting the steps: by default where
    someone sees it (stderr a terminal, or a Jupyter kernel), ``True`` always,
    ``False`` never.

    Raises :class:`~motionforce.ConfigError` (a ``ValueError``) for an invalid
    configuration, :class:`~motionforce.SingularMatrixError` or
    :class:`~motionforce.DivergenceError` for a run that fails; a failed run's
    exception carries the rows recorded before the failure as ``err.partial``,
    a :class:`Result`. A run whose step was too coarse for the loop's feedback
    somewhere issues one :class:`~motionforce.StiffnessWarning` (before the
    exception, for a run that fails later).
    """
    _check_config(config, "config")
    counter = _StepCounter() if _progress.wanted(progress) else None
    try:
        with located(config):
            arrays = _core.simulate(config._for_core(), config.python_plant(), counter)
    except MotionForceError as err:
        if isinstance(err.partial, Result):
            err.partial.config = config
            warn_stiffness(err.partial)
        raise
    except Exception as err:
        # an exception from a Python plant's callback: the core attached what
        # the run had recorded
        partial = getattr(err, "partial", None)
        if isinstance(partial, dict):
            err.partial = Result.from_arrays(partial, config)  # type: ignore[attr-defined]
            warn_stiffness(err.partial)  # type: ignore[attr-defined]
        raise
    finally:
        if counter is not None:
            counter.close()
    result = Result.from_arrays(arrays, config)
    warn_stiffness(result)
    return result


class _StepCounter:
    """The core's progress callback: a bar made at its first report, when the
    number of steps is known; the core reports after each chunk of steps and at
    the end of a run that finishes."""

    def __init__(self) -> None:
        self._bar: _progress.Bar | None = None

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = _progress.Bar(total, "simulate", "step")
        self._bar.update_to(done)

    def close(self) -> None:
        """Ends the bar's line."""
        if self._bar is not None:
            self._bar.close()


def _run_many(
    tables: list[Any], threads: int | None, plants: list[Any], progress: bool | None
) -> list[Any]:
    """The core's ``simulate_many`` over ``tables`` (the configurations' tables
    as the core reads them): in one call, or with a progress
    bar in chunks of :data:`CHUNK_PER_THREAD` runs per thread."""
    bar = _progress.bar(len(tables), "simulate_many", "run", progress)
    if bar is None:
        return _core.simulate_many(tables, threads, plants if any(plants) else None)
    chunk = CHUNK_PER_THREAD * (threads or os.cpu_count() or 1)
    outs: list[Any] = []
    try:
        for start in range(0, len(tables), chunk):
            part = plants[start : start + chunk]
            outs += _core.simulate_many(
                tables[start : start + chunk], threads, part if any(part) else None
            )
            bar.update_to(len(outs))
            if any(isinstance(o, BaseException) and not isinstance(o, Exception) for o in outs):
                break  # Ctrl-C in a Python plant: no further chunk; simulate_many raises it
    finally:
        bar.close()
    return outs


def simulate_many(
    configs: Iterable[Config],
    threads: int | None = None,
    errors: Literal["raise", "return"] = "raise",
    progress: bool | None = None,
) -> list[Result | Exception]:
    """Runs many configurations in parallel in the Rust core (a rayon pool of
    ``threads`` threads, default one per core; the GIL is released) and returns
    their results in order, each identical to the last bit to :func:`simulate` of
    the same configuration, whatever the thread count.

    A bad configuration raises :class:`~motionforce.ConfigError` naming it
    (``configs[3].dt``) before anything runs. A run that fails is, with
    ``errors="return"``, its exception in place (``err.partial`` holds what it
    recorded; for a Python plant, the exception its callback raised); with
    ``errors="raise"`` (the default) the first such exception is
    raised once all runs have ended. Ctrl-C stops every run, and a
    ``BaseException`` that is not an ``Exception`` (``KeyboardInterrupt``,
    ``SystemExit``) raised in a Python plant's callback propagates as itself.
    ``threads`` is 1 to 1024 (``ConfigError`` otherwise). Each run whose step was
    too coarse for the loop's feedback issues its :class:`~motionforce.StiffnessWarning`,
    in the order of the runs.

    ``progress`` draws a progress bar (tqdm) counting the runs done: by default
    (``None``) where someone sees it (stderr is a terminal, or a Jupyter kernel
    runs), always with ``True``, never with ``False``. With a bar the runs go to
    the core in chunks of a few per thread, so that it can count them; the
    results are the same.
    """
    if not isinstance(errors, str) or errors not in ("raise", "return"):
        raise ConfigError.at("errors", f"{errors!r}: one of 'raise', 'return'")
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1
    ):
        raise ConfigError.at("threads", f"{threads!r}: a whole number >= 1, or None (one per core)")
    if threads is not None and threads > MAX_THREADS:  # as the core says it, before the core
        raise ConfigError.at(
            "threads", f"{shown(threads)}: at most {MAX_THREADS} threads (None: one per core)"
        )
    if isinstance(configs, Config) or not isinstance(configs, Iterable):
        raise ConfigError.at(
            "configs",
            f"expected a list of Config, got {type(configs).__name__}"
            + ("; simulate(config) runs one" if isinstance(configs, Config) else ""),
        )
    configs = list(configs)
    for i, cfg in enumerate(configs):
        _check_config(cfg, f"configs[{i}]")
    plants = [c.python_plant() for c in configs]
    tables = []
    for i, c in enumerate(configs):
        try:
            tables.append(c._for_core())
        except ConfigError as err:
            raise ConfigError.at(f"configs[{i}].{err.field}", err.reason) from None
    outs = _run_many(tables, None if threads is None else int(threads), plants, progress)
    results: list[Result | Exception] = []
    for out in outs:
        # A KeyboardInterrupt, SystemExit or other BaseException raised in a
        # Python plant's callback is no run's failure: it goes on as itself.
        if isinstance(out, BaseException) and not isinstance(out, Exception):
            raise out
    for cfg, out in zip(configs, outs, strict=True):
        if isinstance(out, Exception):
            # a library error, or the exception a Python plant's callback raised;
            # either carries what the run recorded
            partial = getattr(out, "partial", None)
            if isinstance(partial, dict):
                out.partial = Result.from_arrays(partial, cfg)  # type: ignore[attr-defined]
            elif isinstance(partial, Result):
                partial.config = cfg
            warn_stiffness(getattr(out, "partial", None))
            results.append(out)
        else:
            result = Result.from_arrays(out, cfg)
            warn_stiffness(result)
            results.append(result)
    if errors == "raise":
        for r in results:
            if isinstance(r, Exception):
                raise r
    return results
