"""Checks of the theory along a recorded run."""

from __future__ import annotations

import numpy as np

from .result import Result


def lyapunov_bound(r: Result) -> np.ndarray:
    """The bound of Theorems 1 and 2 (i) along ``r``:
    ``V(0) e^{-nu t} + int_0^t e^{-nu (t - s)} delta(s) ds``, with ``nu`` the
    smallest ``lambda_min(W^T K W) / lambda_max(D_W)`` recorded along the run
    (``r.nu``; ``W = L`` or ``H``) and ``delta`` as recorded (``r.delta``). The
    integral is exact for the exponential and trapezoidal for delta between
    recorded instants."""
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
    """``min_t (bound - V)``: >= 0 (to rounding) where Theorem 1 or 2 (i) holds.
    Meaningful for the robust laws (7) and (14) with bounds that hold."""
    return float(np.min(lyapunov_bound(r) - r.V))
