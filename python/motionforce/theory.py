"""Checks of the theory along a recorded run (docs/theory.md says what each
check means)."""

from __future__ import annotations

import numpy as np

from .errors import InputError
from .result import Result

__all__ = [
    "adaptive_lyapunov_bound",
    "lyapunov_bound",
    "lyapunov_margin",
    "theorem_bound",
    "theorem_margin",
    "theorem_ratio",
]


def lyapunov_bound(r: Result) -> np.ndarray:
    """The bound of Theorems 1 and 2 (i) along ``r``:
    ``V(0) e^{-nu t} + int_0^t e^{-nu (t - s)} delta(s) ds``, with ``nu`` the
    smallest ``lambda_min(W^T K W) / lambda_max(D_W)`` recorded along the run
    (``r.nu``; ``W = L`` or ``H``) and ``delta`` as recorded (``r.delta``). The
    integral is exact for the exponential and trapezoidal for delta between
    recorded instants. For the robust laws (7) and (14)."""
    transient, forced = _robust_parts(r)
    return transient + forced


def _robust_parts(r: Result) -> tuple[np.ndarray, np.ndarray]:
    """:func:`lyapunov_bound`'s two parts: the transient ``V(0) e^{-nu t}`` and the
    forced part, the integral of ``delta``."""
    nu = float(np.min(r.nu))
    t = np.asarray(r.t, dtype=float)
    forced = np.zeros_like(t)
    integral = 0.0
    for k in range(1, len(t)):
        h = t[k] - t[k - 1]
        decay = np.exp(-nu * h)
        integral = decay * integral + 0.5 * h * (decay * r.delta[k - 1] + r.delta[k])
        forced[k] = integral
    transient = r.V[0] * np.exp(-nu * t)
    transient[0] = r.V[0]
    return transient, forced


def lyapunov_margin(r: Result) -> float:
    """``min (bound - V)`` over the recorded instants after ``t = 0`` (at ``t = 0``
    the bound is ``V(0)`` itself): >= 0 (to rounding) where Theorem 1 or 2 (i)
    holds. Meaningful for the robust laws (7) and (14) with bounds that hold."""
    return _margin(lyapunov_bound(r), r)


def adaptive_lyapunov_bound(r: Result) -> np.ndarray:
    """The bound of Theorems 3 and 4 (i) along ``r``, with the time-varying rate:
    ``V(0) exp(-int_0^t nu) + int_0^t exp(-int_r^t nu) delta_bar(r) dr``, with
    ``nu(t)`` and ``delta_bar(t)`` as recorded (``r.nu``, ``r.delta_bar``). Both
    integrals are trapezoidal between recorded instants. For the adaptive laws
    (15)-(16) and (20)-(21) with the true bounds given (``controller.bounds``),
    and ``V`` recorded with ``c_tilde = c_hat - c``; raises
    :class:`~motionforce.InputError` (a ``ValueError``) when ``delta_bar`` is not
    finite (the true bounds are unknown)."""
    transient, forced = _adaptive_parts(r)
    return transient + forced


def _adaptive_parts(r: Result) -> tuple[np.ndarray, np.ndarray]:
    """:func:`adaptive_lyapunov_bound`'s two parts: the transient
    ``V(0) exp(-int_0^t nu)`` and the forced part, the integral of ``delta_bar``."""
    nu, db = np.asarray(r.nu), np.asarray(r.delta_bar)
    if not np.all(np.isfinite(db)):
        raise InputError.at(
            "r.delta_bar",
            "delta_bar is not known along this run: the adaptive laws' bound needs the "
            "true bounds c1..c5 in controller.bounds",
        )
    transient = np.empty_like(r.V)
    forced = np.zeros_like(r.V)
    transient[0] = r.V[0]
    integral = 0.0
    # exp(-int_0^t nu), step by step.
    free = 1.0
    for k in range(1, len(r.t)):
        h = r.t[k] - r.t[k - 1]
        decay = np.exp(-0.5 * h * (nu[k - 1] + nu[k]))
        free *= decay
        integral = decay * integral + 0.5 * h * (decay * db[k - 1] + db[k])
        transient[k] = r.V[0] * free
        forced[k] = integral
    return transient, forced


def _law(r: Result, law: str | None) -> str:
    if not isinstance(r, Result):
        raise InputError.at("r", f"{type(r).__name__}: needs a Result")
    if not (law is None or isinstance(law, str)):
        raise InputError.at("law", f"{law!r}: needs a law's name or None")
    if law is not None:
        return law
    if r.config is None:
        raise InputError.at("law", "the result has no configuration: name the law")
    return r.config.controller.law


def theorem_bound(r: Result, law: str | None = None) -> np.ndarray:
    """The bound on ``V`` that the paper's theorem for the run's law gives:
    :func:`lyapunov_bound` (Theorems 1 and 2, constant ``nu``) for ``"robust"``,
    :func:`adaptive_lyapunov_bound` (Theorems 3 and 4, time-varying ``nu``) for
    ``"adaptive"``. ``law`` defaults to the result's configuration's."""
    transient, forced = _theorem_parts(r, law)
    return transient + forced


def _theorem_parts(r: Result, law: str | None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`theorem_bound`'s transient and forced parts."""
    name = _law(r, law)
    if name == "robust":
        return _robust_parts(r)
    if name == "adaptive":
        return _adaptive_parts(r)
    raise InputError.at("law", f"no theorem bounds V for the law {name!r}")


def theorem_margin(r: Result, law: str | None = None) -> float:
    """``min (theorem_bound - V)`` over the recorded instants after ``t = 0`` (J,
    the unit of ``V``): >= 0 (to rounding) where the theorem's (i) holds along
    the run. At ``t = 0`` the bound is ``V(0)`` itself, so that instant is left
    out; :func:`theorem_ratio` says how close ``V`` comes to the bound."""
    return _margin(theorem_bound(r, law), r)


def theorem_ratio(r: Result, law: str | None = None) -> float:
    """How much of the theorem's bound ``V`` uses, beyond what the bound's
    transient allows: the largest, over the recorded instants after ``t = 0``, of

        (V(t) - transient(t)) / forced(t),

    where the theorem's bound is ``transient + forced``, the transient
    ``V(0) exp(-int_0^t nu)`` (``V(0) e^{-nu t}`` for the robust laws) and the
    forced part ``int_0^t exp(-int_r^t nu) delta_bar(r) dr`` (``delta_bar = delta``
    for the robust laws). It is <= 1 exactly where ``V <= theorem_bound`` (the
    check of :func:`theorem_margin`), near 1 the check is tight, and near 0 (or
    below: ``V`` under the transient alone) the bound is loose. As ``t -> 0+``
    the ratio tends to ``(V'(0) + nu V(0)) / delta_bar(0)``, not to 1, so it
    measures the theorem's slack rather than the recording grid: the same run
    recorded every step or every 1000 steps gives it to within the trapezoid
    rule's error on the recorded ``nu`` and ``delta_bar`` (docs/theory.md, "How
    loose the bound is"). An instant where the forced part is 0 (``delta_bar``
    0 since the start) counts as ``inf`` if ``V`` exceeds the transient there
    and as 0 otherwise. Over a later part of the run, compare ``r.V`` with
    :func:`theorem_bound` at the instants ``r.window(t0, t1)`` selects."""
    transient, forced = _theorem_parts(r, law)
    _after_start(r)
    v = np.asarray(r.V, dtype=float)[1:]
    above, part = v - transient[1:], forced[1:]
    # the transient's own rounding is no excess over it
    above = np.where(
        np.abs(above) <= 1e-12 * np.maximum(np.abs(v), np.abs(transient[1:])), 0.0, above
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(part > 0, above / part, np.where(above > 0, np.inf, 0.0))
    return float(np.max(ratio))


def _after_start(r: Result) -> None:
    """A check over ``t > 0`` needs a recorded instant after the first."""
    if len(r.t) < 2:
        raise InputError.at(
            "r", "the check needs a recorded instant after t = 0 (at t = 0 the bound is V(0))"
        )


def _margin(bound: np.ndarray, r: Result) -> float:
    """``min (bound - V)`` after ``t = 0``."""
    _after_start(r)
    return float(np.min(bound[1:] - np.asarray(r.V)[1:]))
