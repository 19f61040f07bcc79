"""The exception hierarchy: every error motionforce raises is a MotionForceError.

The Rust core maps each of its errors to one of these classes in one place
(``rust/py/errors.rs``); the Python layer raises the same classes.
"""

from __future__ import annotations

from typing import Any


class MotionForceError(Exception):
    """Base class of every motionforce error.

    ``partial`` holds what a failed run recorded before it failed (a
    :class:`motionforce.Result`), or ``None``.
    """

    _partial: Any = None

    @property
    def partial(self) -> Any:
        # The core attaches the signals as a dict of arrays; they become a Result
        # on first access, so that every path (simulate, Simulator.step) hands
        # back the same type.
        if isinstance(self._partial, dict):
            from .result import Result

            self._partial = Result.from_arrays(self._partial)
        return self._partial

    @partial.setter
    def partial(self, value: Any) -> None:
        self._partial = value


class ConfigError(MotionForceError, ValueError):
    """A configuration value is invalid. ``field`` is its dotted key path
    (``controller.K``), ``reason`` what is wrong with it."""

    field: str = ""
    reason: str = ""
    line: int | None = None
    """The line of the key in the TOML file it came from, where known."""

    @classmethod
    def at(cls, field: str, reason: str) -> ConfigError:
        err = cls(f"{field}: {reason}")
        err.field = field
        err.reason = reason
        return err


class InputError(MotionForceError, ValueError):
    """An argument passed at run time has the wrong type or value: an array (to a
    Simulator or a StandaloneController) of the wrong shape, dtype or with a
    non-finite value, a count of steps that is no whole number, a file path that
    is none. ``field`` names the argument."""

    field: str = ""
    reason: str = ""

    @classmethod
    def at(cls, field: str, reason: str) -> InputError:
        err = cls(f"{field}: {reason}")
        err.field = field
        err.reason = reason
        return err


class ConstraintDriftError(InputError):
    """A measured state given to a :class:`motionforce.StandaloneController` with
    ``on_drift = "raise"`` lies off the constraint by more than
    ``controller.drift_tol``: ``drift`` is how far (see the README), ``tol`` the
    tolerance, ``t`` the time (s). The controller's states are left as they were."""

    t: float = float("nan")
    drift: float = float("nan")
    tol: float = float("nan")


class SingularMatrixError(MotionForceError, ArithmeticError):
    """A matrix that must be invertible was singular during a run; ``matrix``
    names it, ``t`` is the simulation time (s)."""

    matrix: str = ""
    t: float = float("nan")


class DivergenceError(MotionForceError, ArithmeticError):
    """A run's state became non-finite or exceeded ``max_state``; ``t`` is the
    time (s), ``quantity`` the offending value, ``partial`` the signals
    recorded up to it."""

    t: float = float("nan")
    quantity: str = ""


class NotRecordedError(MotionForceError, AttributeError):
    """A :class:`motionforce.Result` was asked for a signal its run did not
    record (see ``Config.signals``); ``signal`` names it."""

    signal: str = ""


class FileError(MotionForceError, OSError):
    """A file could not be read or written: missing, a directory, unreadable, not
    UTF-8 text, not in the format its name says, or in a folder that does not
    exist. ``path`` names the file."""

    path: str = ""

    @classmethod
    def at(cls, path: str | object, reason: str) -> FileError:
        err = cls(f"{path}: {reason}")
        err.path = str(path)
        return err


class AllocationError(MotionForceError, MemoryError):
    """Memory for a run's record or another buffer could not be had, or the request
    exceeds a stated limit. ``bytes`` is the size asked for (0 where unknown)."""

    bytes: int = 0


class MotionForceWarning(UserWarning):
    """Base class of every warning motionforce issues."""


class ConstraintDriftWarning(MotionForceWarning):
    """A measured state given to a :class:`motionforce.StandaloneController` (with
    the default ``on_drift = "warn"``) lies off the constraint by more than
    ``controller.drift_tol``; the torque was computed from the state on the
    constraint that the plant reads off the measurement."""
