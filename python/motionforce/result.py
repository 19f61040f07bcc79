"""The signals of a run, as numpy arrays."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .config import SIGNALS, Config
from .errors import NotRecordedError

Array = npt.NDArray[np.float64]

__all__ = ["SIGNALS", "Result"]


class Result:
    """What a run recorded, one row per recorded instant: ``t`` and the signals
    named in its configuration's ``signals`` (all of :data:`SIGNALS` by default).
    Asking for a signal the run did not record raises :class:`NotRecordedError`
    (an ``AttributeError``) naming it. The arrays a simulation returns are views of
    one block of memory that the core filled, with no copy; the block lives as long
    as any of them does (``arr.copy()`` keeps one signal alone).

    Shapes, with k rows, n coordinates, m inputs, l constraints:

    - ``t`` (k,): time (s), ``k * dt`` (or ``k * control_period``) exactly;
    - ``q``, ``qdot``, ``qddot`` (k, n): coordinates, velocities, accelerations
      from (1) under the recorded torque;
    - ``tau`` (k, m): torque applied from that instant on;
    - ``lam``, ``e_lam``, ``e_lam_int`` (k, l): the exact constraint multiplier lambda
      from (1) under the recorded torque, ``e_lambda = lambda - lambda_d`` and the
      controller's integral of ``lam_sensed - lambda_d``;
    - ``lam_sensed`` (k, l): the force the controller read: in sampled mode
      ``lambda(t_k-)``, produced by the torque held over the previous period (zero
      torque before the start), so ``lam`` is ``lambda(t_k+)``; in continuous mode
      the same as ``lam``;
    - ``desired``, ``e``, ``s`` (k, n-l): the reference of the tracked
      coordinates, the error ``e = y - y_d`` and ``s = e' + rho e``;
    - ``c_hat`` (k, 5): the bound estimates (adaptive laws);
    - ``V`` (k,): the Lyapunov function: (10), ``s^T D_W s / 2``, for the robust laws
      and the baselines; for the adaptive laws ``s^T D_W s / 2 + sum c_tilde_i^2 /
      (2 gamma_i)`` with ``c_tilde = c_hat - c`` when the configuration gives the true
      bounds ``c`` (``controller.bounds`` not all zero; the adaptive law never reads
      them), else the printed (18), with ``c_hat`` (erratum 11: no theorem bounds it).
      :attr:`lyapunov_function` names the one a result holds;
    - ``residual`` (k,): ``|h(q)| + |J q'|`` (holonomic) or ``|J q'|``;
    - ``delta`` (k,): the law's delta(t);
    - ``nu`` (k,): the rate at that instant: for the robust laws and the baselines
      ``lambda_min(W^T K W) / lambda_max(W^T D W)`` with ``W = L`` or ``H`` (Theorems 1
      and 2; its minimum along the run is the constant their proofs use); for the
      adaptive laws ``min{lambda_min(W^T K W), sigma(t) / (2 gamma_i)} /
      max{lambda_max(W^T D W), 1 / gamma_i}`` (Theorems 3 and 4); ``K_z`` in place of
      ``W^T K W`` where configured;
    - ``delta_bar`` (k,): the additive term of ``V' <= -nu V + delta_bar``: delta(t)
      for the robust laws, ``delta(t) sum c_i + sigma(t) sum c_i^2 / (2 gamma_i)`` for
      the adaptive laws with known true bounds, NaN otherwise.
    """

    if TYPE_CHECKING:
        t: Array
        q: Array
        qdot: Array
        qddot: Array
        tau: Array
        lam: Array
        e_lam: Array
        e_lam_int: Array
        lam_sensed: Array
        desired: Array
        e: Array
        s: Array
        c_hat: Array
        V: Array
        residual: Array
        delta: Array
        nu: Array
        delta_bar: Array

    config: Config | None

    def __init__(self, arrays: Mapping[str, Any], config: Config | None = None) -> None:
        if "t" not in arrays:
            raise ValueError("a Result needs the time signal t")
        unknown = sorted(set(arrays) - set(SIGNALS))
        if unknown:
            raise ValueError(f"not signals: {', '.join(unknown)}; the signals are {SIGNALS}")
        # The recorded signals are plain attributes; __getattr__ only sees the others.
        for name in SIGNALS:
            if name in arrays:
                setattr(self, name, np.asarray(arrays[name]))
        self.config = config

    def __getattr__(self, name: str) -> Any:
        if name in SIGNALS:
            err = NotRecordedError(
                f"the run did not record {name!r}; add it to the configuration's signals "
                f"(recorded: {', '.join(self.signals)})"
            )
            err.signal = name
            raise err
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def signals(self) -> tuple[str, ...]:
        """The names of the recorded signals, ``t`` first, in the order of :data:`SIGNALS`."""
        return tuple(name for name in SIGNALS if name in self.__dict__)

    @property
    def lyapunov_function(self) -> str | None:
        """Which Lyapunov function ``V`` holds, from the configuration: ``"(10)"``
        (robust laws and baselines), ``"(18) with c_tilde"`` (adaptive laws with the
        true bounds given), ``"(18) as printed"`` (adaptive laws without them, ``c_hat``
        in place of ``c_tilde``); None for a result without a configuration."""
        if self.config is None:
            return None
        ctrl = self.config.controller
        if ctrl.law != "adaptive":
            return "(10)"
        return "(18) with c_tilde" if any(c != 0.0 for c in ctrl.bounds) else "(18) as printed"

    def __repr__(self) -> str:
        return f"Result({len(self)} rows: {', '.join(self.signals)})"

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, Any], config: Config | None = None) -> Result:
        """The result of the named arrays (``t`` and any of :data:`SIGNALS`)."""
        return cls(arrays, config)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def arrays(self) -> dict[str, Array]:
        """The recorded signals by name."""
        return {name: getattr(self, name) for name in self.signals}

    def window(self, t0: float, t1: float) -> npt.NDArray[np.bool_]:
        """Mask of the rows with ``t0 <= t <= t1``."""
        return (self.t >= t0) & (self.t <= t1)

    def max_abs(self, signal: str, t0: float = -np.inf, t1: float = np.inf) -> float:
        """``max |signal|`` over the rows with ``t0 <= t <= t1`` (NaN if none)."""
        rows = getattr(self, signal)[self.window(t0, t1)]
        return float(np.max(np.abs(rows))) if rows.size else float("nan")

    def save(self, path: str | Path) -> Path:
        """Writes the signals as named arrays: ``.npz`` (one array per signal), or
        ``.csv`` (one column per component, ``q[0]``, ``q[1]``, ...)."""
        path = Path(path)
        if path.suffix == ".csv":
            columns: list[Array] = []
            names: list[str] = []
            for name, arr in self.arrays().items():
                arr2 = arr.reshape(len(self), -1)
                for j in range(arr2.shape[1]):
                    columns.append(arr2[:, j])
                    names.append(name if arr.ndim == 1 else f"{name}[{j}]")
            table = np.column_stack(columns) if columns else np.empty((0, 0))
            np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
        else:
            if path.suffix != ".npz":
                path = path.with_suffix(path.suffix + ".npz")
            arrays: dict[str, Any] = dict(self.arrays())
            np.savez(path, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """Reads a ``.npz`` written by :meth:`save`."""
        with np.load(path) as data:
            return cls.from_arrays({name: data[name] for name in SIGNALS if name in data})
