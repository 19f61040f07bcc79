"""The exception hierarchy: every error motionforce raises is a MotionForceError.

The Rust core maps each of its errors to one of these classes in one place
(``rust/py/errors.rs``); the Python layer raises the same classes.
"""

from __future__ import annotations

from typing import Any


class MotionForceError(Exception):
    """Base class of every motionforce error.

    ``partial`` holds what a failed run recorded before it failed (a
    :class:`motionforce.Result`), the table of a study none of whose runs
    succeeded (a :class:`motionforce.StudyResult`), or ``None``.
    """

    _partial: Any = None

    @property
    def partial(self) -> Any:
        """What the failed run recorded before it failed (a
        :class:`motionforce.Result`), or ``None``; settable."""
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
        """The error for the key ``field`` (dotted), its message ``"field: reason"``."""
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
        """The error for the argument ``field``, its message ``"field: reason"``."""
        err = cls(f"{field}: {reason}")
        err.field = field
        err.reason = reason
        return err


class ConstraintDriftError(InputError):
    """A measured state given to a :class:`motionforce.StandaloneController` with
    ``on_drift = "raise"`` lies off the constraint by more than
    ``controller.drift_tol``: ``drift`` is how far (docs/guide/controller.md), ``tol`` the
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
        """The error for the file ``path``, its message ``"path: reason"``."""
        err = cls(f"{path}: {reason}")
        err.path = str(path)
        return err


class MissingDependencyError(MotionForceError, ImportError):
    """An optional library a feature needs is not installed: ``package`` names it,
    ``extra`` the extra of motionforce that installs it
    (``pip install "motionforce[tables]"``)."""

    package: str = ""
    extra: str = ""

    @classmethod
    def of(cls, package: str, extra: str, purpose: str) -> MissingDependencyError:
        """The error for ``purpose`` (what needs the package), saying how to install
        ``package`` (with the extra ``extra``)."""
        err = cls(
            f"{purpose} needs {package}, which is not installed: "
            f'pip install "motionforce[{extra}]" (or pip install {package})',
            name=package,
        )
        err.package = package
        err.extra = extra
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
    constraint that the plant reads off the measurement.

    :func:`motionforce.mujoco.simulate` issues one per run for all such periods, with
    the attributes ``t`` (s, the first), ``drift`` (the worst), ``t_worst`` (s),
    ``count`` and ``tol``; the periods are the result's ``drift_events``."""


class UrdfWarning(MotionForceWarning):
    """A URDF file is physically wrong in a link that moves: a principal moment
    of inertia below zero by more than rounding (clamped to 0; up to 1% of the
    link's scale, beyond which the file is refused), or principal moments that
    break the triangle inequality. The model is built as the file says, as
    Pinocchio and MuJoCo build it. Issued once per file, the first time a
    configuration naming it is handed to the core.

    Attributes: ``path``, the file; ``notes``, one line per link, naming the link
    and the values.
    """

    path: str = ""
    notes: tuple[str, ...] = ()

    @classmethod
    def of(cls, path: str, notes: tuple[str, ...]) -> UrdfWarning:
        """The warning for the file ``path``, with its message."""
        w = cls(f"{path}: " + "; ".join(notes))
        w.path, w.notes = path, notes
        return w


class StiffnessWarning(MotionForceWarning):
    """A run's step was too coarse for the robust term somewhere: its gain ``G``
    made ``G h / lambda_min(W^T D W)`` exceed the stability limit of what
    integrates the loop over the step ``h`` (docs/theory.md, "The stiffness
    ratio"). Issued once per run, for the first such instant, by
    :func:`motionforce.simulate`, :func:`motionforce.simulate_many`,
    :meth:`motionforce.Simulator.result` and :func:`motionforce.study`; also
    before the exception of a run that fails later.

    In continuous mode ``h`` is ``dt`` and the limit the integrator's (RK4 2.785,
    explicit and semi-implicit Euler 2): beyond it the recorded torque is wrong
    while the ratio stays above the limit, though the states may stay close. In
    sampled mode ``h`` is the control period and the limit the zero-order hold's,
    2: the held torque then chatters from period to period.

    Attributes: ``t`` (s), the first instant; ``ratio`` there; ``limit``;
    ``method`` (``"rk4"``, ``"euler"``, ``"semi-implicit-euler"`` or
    ``"zero-order hold"``); ``step`` (s), the step the ratio is for; and
    ``stable_step`` (s), ``step * limit / ratio``, the largest step that would
    have been stable there.
    """

    t: float = float("nan")
    ratio: float = float("nan")
    limit: float = float("nan")
    method: str = ""
    step: float = float("nan")
    stable_step: float = float("nan")

    @classmethod
    def of(
        cls, t: float, ratio: float, limit: float, method: str, step: float, stable_step: float
    ) -> StiffnessWarning:
        """The warning of a crossing, with its message."""
        if method == "zero-order hold":
            what = f"G T / lambda_min(D_W) = {ratio:.3g} with the control period T = {step:g} s"
            effect = (
                "the held torque chatters from period to period; "
                f"a control period of at most {stable_step:.3g} s holds it"
            )
        else:
            what = f"G dt / lambda_min(D_W) = {ratio:.3g} with dt = {step:g} s"
            effect = f"the torque is wrong there; dt <= {stable_step:.3g} s is stable"
        name = _METHOD_NAMES.get(method, method)
        w = cls(
            f"step too coarse for the robust term from t = {t:.6g} s: {what}, beyond "
            f"{name}'s stability limit {limit:.4g}; {effect}"
        )
        w.t, w.ratio, w.limit, w.method, w.step, w.stable_step = (
            t,
            ratio,
            limit,
            method,
            step,
            stable_step,
        )
        return w


class JointLimitWarning(MotionForceWarning):
    """A run took a joint of a URDF robot outside its ``<limit>`` interval (a
    revolute or prismatic joint; a continuous joint has none). The limits are not
    constraints of the dynamics: the run goes on, as the robot's own joints would
    not. Issued once per joint and run, by :func:`motionforce.simulate`,
    :func:`motionforce.simulate_many`, :meth:`motionforce.Simulator.result` (and
    the command line's ``run`` and ``realtime``, in their summaries); also before
    the exception of a run that fails later. The run checks ``q`` at the start of
    every step and at its last instant, whatever it records;
    :attr:`motionforce.Result.limit_warnings` keeps them.

    Attributes: ``joint``, its name; ``t`` (s), the first instant it was beyond a
    limit, and ``value`` (rad or m) there; ``lower`` and ``upper``, its limits
    (rad or m); ``worst`` (rad or m), the value farthest beyond them, at
    ``t_worst`` (s).
    """

    joint: str = ""
    t: float = float("nan")
    value: float = float("nan")
    lower: float = float("nan")
    upper: float = float("nan")
    worst: float = float("nan")
    t_worst: float = float("nan")

    @classmethod
    def of(
        cls,
        joint: str,
        t: float,
        value: float,
        lower: float,
        upper: float,
        worst: float,
        t_worst: float,
    ) -> JointLimitWarning:
        """The warning of a joint's crossing, with its message."""
        limit = "lower" if value < lower else "upper"
        w = cls(
            f"joint {joint!r} left its URDF limits [{lower:.6g}, {upper:.6g}] at t = {t:.6g} s "
            f"(value {value:.6g}, past the {limit} limit); it went as far as {worst:.6g} "
            f"at t = {t_worst:.6g} s"
        )
        w.joint, w.t, w.value, w.lower, w.upper, w.worst, w.t_worst = (
            joint,
            t,
            value,
            lower,
            upper,
            worst,
            t_worst,
        )
        return w


_METHOD_NAMES = {
    "rk4": "RK4",
    "euler": "explicit Euler",
    "semi-implicit-euler": "semi-implicit Euler",
    "zero-order hold": "the zero-order hold",
}
