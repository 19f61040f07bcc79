"""The exception hierarchy: every error motionforce raises is a MotionForceError.

The Rust core maps each of its errors to one of these classes in one place
(``rust/py/errors.rs``); the Python layer raises the same classes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any


class MotionForceError(Exception):
    """Base class of every motionforce error.

    ``partial`` holds what a failed run recorded before it failed (a
    :class:`motionforce.Result`), the table of a study none of whose runs
    succeeded (a :class:`motionforce.StudyResult`), or ``None``.
    """

    _partial: Any = None

    _record: Callable[[dict[str, Any]], Any] | None = None
    """What turns a dict of recorded arrays into a :class:`motionforce.Result`:
    set by :mod:`motionforce.result`, which stands above this module."""

    @property
    def partial(self) -> Any:
        """What the failed run recorded before it failed (a
        :class:`motionforce.Result`), or ``None``; settable."""
        # The core attaches the signals as a dict of arrays; they become a Result
        # on first access, so that every path (simulate, Simulator.step) hands
        # back the same type.
        if isinstance(self._partial, dict) and MotionForceError._record is not None:
            self._partial = MotionForceError._record(self._partial)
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

    A controller issues one, at the first such state since it was built or
    reset; its ``drift_count`` and ``drift_worst`` follow the later ones.

    Attributes: ``t`` (s), ``drift`` (the distance off the constraint, in the unit
    of ``h``) and ``tol`` (``controller.drift_tol``).
    :func:`motionforce.mujoco.simulate` issues one per run for all such periods, with
    ``t`` the first, ``drift`` the worst, and also ``t_worst`` (s) and ``count``; the
    periods are the result's ``drift_events``
    (:attr:`motionforce.StandaloneController.drift_warning` is the same summary of a
    controller's calls)."""

    t: float = math.nan
    drift: float = math.nan
    tol: float = math.nan
    t_worst: float = math.nan
    count: int = 1

    @classmethod
    def of(cls, message: str, t: float, drift: float, tol: float) -> ConstraintDriftWarning:
        """The warning with ``message`` for one measured state at ``t`` off the
        constraint by ``drift``, more than ``tol``."""
        w = cls(message)
        w.t, w.drift, w.tol, w.t_worst = t, drift, tol, t
        return w

    @classmethod
    def summary(
        cls,
        record: tuple[int, float, float, float, float, float, float],
        tol: float,
        of: str,
        listed: str,
    ) -> ConstraintDriftWarning:
        """The one warning for a controller's ``drift_record`` (``count``, then
        ``(t, drift)`` of the first, the worst and the last state off the constraint
        by more than ``tol``): ``t`` the first time, ``drift`` the worst, ``t_worst``
        and ``count``; ``of`` says out of what (\" of 501 control periods\"),
        ``listed`` where the states are listed."""
        count, first, _, t_worst, worst = record[:5]
        w = cls.of(
            f"the measured state was off the constraint by more than controller.drift_tol = "
            f"{tol:g} in {count}{of}, first at t = {first:g} s; the worst by {worst:.3g} at "
            f"t = {t_worst:g} s ({listed})",
            first,
            worst,
            tol,
        )
        w.t_worst, w.count = t_worst, int(count)
        return w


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
    """A run's step was too coarse for the loop's feedback somewhere: the ratio
    ``h lambda_max(K_W + G I, D_W)`` (the largest generalized eigenvalue of the
    feedback ``K_W = W^T K W``, or ``K_z``, plus the robust term's gain ``G``,
    against the reduced inertia ``D_W = W^T D W``) exceeded the stability limit
    of what integrates the loop over the step ``h`` (docs/theory.md, "The
    stiffness ratio"). Every law has the ratio: PD and computed torque with
    ``G = 0``. Issued once per run, at its end, for the first such instant and
    what the run's later states needed, by :func:`motionforce.simulate`,
    :func:`motionforce.simulate_many`, :meth:`motionforce.Simulator.result`,
    :func:`motionforce.realtime` and :func:`motionforce.study`; also before the
    exception of a run that fails later (whose
    :class:`~motionforce.DivergenceError` names the crossing).

    In continuous mode ``h`` is ``dt`` and the limit the integrator's (RK4 2.785,
    explicit and semi-implicit Euler 2): beyond it the recorded torque is wrong
    while the ratio stays above the limit, and the state may diverge. In sampled
    mode ``h`` is the control period and the limit the zero-order hold's, 2: the
    held torque then chatters from period to period.

    The advice (``stable_step``, ``delta_floor``) holds at every state the run
    reached, up to its last step: it is a bound over those states, not over the
    states of another run. A run at another step or with another floor reaches
    other states, so no step and no floor can be promised from one run; the
    tests check that following the advice removes the crossing on the cases they
    try (docs/theory.md, "The stiffness ratio").

    Attributes: ``t`` (s), the first instant; ``ratio`` there; ``limit``;
    ``method`` (``"rk4"``, ``"euler"``, ``"semi-implicit-euler"`` or
    ``"zero-order hold"``); ``step`` (s), the step the ratio is for;
    ``worst_ratio``, the largest ratio over the run, and ``worst_t`` (s), its
    instant; ``stable_step`` (s), the largest step that would have been stable at
    every state the run reached since the crossing with the robust term's gain at
    its bound ``P / delta(t)`` (what a finer step's smaller ``||s||`` approaches):
    at most ``step * limit / worst_ratio``, and equal to it for PD and computed
    torque;
    ``feedback_ratio``, the largest ratio of the linear feedback alone,
    ``h lambda_max(K_W, D_W)``, at the states whose ratio crossed (no floor on
    ``delta`` helps where it is beyond the limit); ``delta_floor``, the least
    ``controller.delta.floor`` that holds the ratio within the limit at this
    step at every state the run reached (NaN for a law with no robust term, or
    where the linear feedback alone crosses); ``unbounded``, whether
    ``delta(t) -> 0`` (no floor), so that the robust term's gain, about
    ``1 / delta``, grows without bound and no step holds it for ever.
    """

    t: float = float("nan")
    ratio: float = float("nan")
    limit: float = float("nan")
    method: str = ""
    step: float = float("nan")
    stable_step: float = float("nan")
    feedback_ratio: float = float("nan")
    delta_floor: float = float("nan")
    unbounded: bool = False
    worst_ratio: float = float("nan")
    worst_t: float = float("nan")

    @classmethod
    def of(
        cls,
        t: float,
        ratio: float,
        limit: float,
        method: str,
        step: float,
        stable_step: float,
        feedback_ratio: float = float("nan"),
        delta_floor: float = float("nan"),
        unbounded: bool = False,
        worst_ratio: float = float("nan"),
        worst_t: float = float("nan"),
    ) -> StiffnessWarning:
        """The warning of a crossing, with its message. ``worst_ratio`` and
        ``worst_t`` default to the first crossing's ``ratio`` and ``t``."""
        if not worst_ratio >= ratio:
            worst_ratio, worst_t = ratio, t
        shown_ratio, shown_limit = distinct(ratio, limit)
        shown_stable, shown_step = distinct(stable_step, step)
        if method == "zero-order hold":
            what = f"with the control period T = {shown_step} s"
            effect = "the held torque chatters from period to period"
            a_step = "a control period"
        else:
            what = f"with dt = {shown_step} s"
            effect = "the torque is wrong there and the state may diverge"
            a_step = "a step dt"
        name = _METHOD_NAMES.get(method, method)
        largest = ""
        if worst_ratio > ratio:
            largest = f", {distinct(worst_ratio, ratio)[0]} at its largest (t = {worst_t:.6g} s)"
        reached = "at the states this run reached"
        if feedback_ratio >= limit:
            advice = (
                f"the linear feedback alone gives h lambda_max(K_W, D_W) = "
                f"{distinct(feedback_ratio, limit)[0]} (controller.K against the reduced "
                f"inertia): lower controller.K, or take {a_step} of at most {shown_stable} s "
                f"({reached})"
            )
        elif unbounded:
            floor = f"{_up(delta_floor)}" if math.isfinite(delta_floor) else "a positive value"
            advice = (
                "the robust term's gain grows as 1/delta(t) while delta(t) -> 0, so no step "
                "holds it for ever (a shorter one only moves the crossing later); a floor "
                f"controller.delta.floor >= {floor} holds it at this step {reached}"
            )
        else:
            advice = f"{a_step} of at most {shown_stable} s holds it {reached}"
            if math.isfinite(delta_floor):
                advice += f", or a floor controller.delta.floor >= {_up(delta_floor)}"
        w = cls(
            f"step too coarse for the loop's feedback from t = {t:.6g} s: "
            f"h lambda_max(K_W + G I, D_W) = {shown_ratio} {what}{largest}, beyond {name}'s "
            f"stability limit {shown_limit}; {effect}; {advice} (another run reaches other "
            "states)"
        )
        w.t, w.ratio, w.limit, w.method, w.step, w.stable_step = (
            t,
            ratio,
            limit,
            method,
            step,
            stable_step,
        )
        w.feedback_ratio, w.delta_floor, w.unbounded = feedback_ratio, delta_floor, bool(unbounded)
        w.worst_ratio, w.worst_t = worst_ratio, worst_t
        return w


def _significant(x: float, digits: int) -> str:
    """``x`` with ``digits`` significant digits, trailing zeros dropped."""
    return f"{x:.{digits}g}"


def distinct(x: float, y: float) -> tuple[str, str]:
    """``x`` and ``y`` with 4 significant digits, or more where 4 would print them
    alike (so that a ratio just past its limit is not shown equal to it)."""
    for digits in range(4, 18):
        a, b = _significant(x, digits), _significant(y, digits)
        if float(a) != float(b) or x == y:
            return a, b
    return repr(x), repr(y)


def _up(x: float) -> str:
    """``x`` rounded up to 4 significant digits: a floor at least ``x``."""
    if not (math.isfinite(x) and x > 0):
        return f"{x:g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - 3)
    return f"{math.ceil(x / scale * (1 - 1e-12)) * scale:.4g}"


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
