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
    nu = float(np.min(r.nu))
    bound = np.empty_like(r.V)
    integral = 0.0
    bound[0] = r.V[0]
    for k in range(1, len(r.t)):
        h = r.t[k] - r.t[k - 1]
        decay = np.exp(-nu * h)
        integral = decay * integral + 0.5 * h * (decay * r.delta[k - 1] + r.delta[k])
        bound[k] = r.V[0] * np.exp(-nu * r.t[k]) + integral
    return bound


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
    nu, db = np.asarray(r.nu), np.asarray(r.delta_bar)
    if not np.all(np.isfinite(db)):
        raise InputError.at(
            "r.delta_bar",
            "delta_bar is not known along this run: the adaptive laws' bound needs the "
            "true bounds c1..c5 in controller.bounds",
        )
    bound = np.empty_like(r.V)
    bound[0] = r.V[0]
    integral = 0.0
    # exp(-int_0^t nu), step by step.
    free = 1.0
    for k in range(1, len(r.t)):
        h = r.t[k] - r.t[k - 1]
        decay = np.exp(-0.5 * h * (nu[k - 1] + nu[k]))
        free *= decay
        integral = decay * integral + 0.5 * h * (decay * db[k - 1] + db[k])
        bound[k] = r.V[0] * free + integral
    return bound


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
    name = _law(r, law)
    if name == "robust":
        return lyapunov_bound(r)
    if name == "adaptive":
        return adaptive_lyapunov_bound(r)
    raise InputError.at("law", f"no theorem bounds V for the law {name!r}")


def theorem_margin(r: Result, law: str | None = None) -> float:
    """``min (theorem_bound - V)`` over the recorded instants after ``t = 0`` (J,
    the unit of ``V``): >= 0 (to rounding) where the theorem's (i) holds along
    the run. At ``t = 0`` the bound is ``V(0)`` itself, so that instant is left
    out; :func:`theorem_ratio` says how close ``V`` comes to the bound."""
    return _margin(theorem_bound(r, law), r)


def theorem_ratio(r: Result, law: str | None = None) -> float:
    """``max V / theorem_bound`` over the recorded instants after ``t = 0``: how
    much of the theorem's bound ``V`` uses at its closest. <= 1 (to rounding)
    where the theorem's (i) holds along the run; near 1 the check is tight, near
    0 the bound is loose (on the UR5 scenarios it is about 1e-3: docs/theory.md,
    "How loose the bound is"). The bound starts at ``V(0)``, so the ratio tends to 1
    as ``t -> 0+``: with every step recorded its largest value sits at the first
    instant after 0, whatever the run. Over a later part of the run, compare
    ``r.V`` with :func:`theorem_bound` at the instants ``r.window(t0, t1)``
    selects."""
    bound = theorem_bound(r, law)
    _after_start(r)
    v, b = np.asarray(r.V)[1:], bound[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(b > 0, v / b, np.where(v > 0, np.inf, 0.0))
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
