"""Stepping the closed loop from Python, and the controller as a component."""

from __future__ import annotations

import dataclasses
import typing
import warnings
from typing import Any

import motionforce._core as _core

from ._tables import plain
from .batch import _check_config, warn_limits
from .config import Config, Reference, check_key, located
from .errors import ConfigError, ConstraintDriftWarning, StiffnessWarning
from .result import Result

# The parts of a configuration that may change between steps.
_LIVE = ("controller", "reference", "disturbance")


def _is_live(key: str, sections: tuple[str, ...]) -> bool:
    """Whether ``key`` is one of ``sections`` or a key inside one."""
    return key in sections or key.startswith(tuple(f"{s}." for s in sections))


class _Live:
    """A live ``set`` validated and applied in the core, one key at a time; the
    ``config`` attribute catches up with the changes when it is read (rebuilding a
    whole configuration per change would cost far more than a step)."""

    _config: Config
    _pending: list[tuple[str, Any]]

    if typing.TYPE_CHECKING:

        def set_value(self, key: str, value: Any) -> None:  # the core's
            """Sets one key to a value (a number, list or table, as a
            configuration's tables hold it), validating its section only: what
            :meth:`set` calls; the keys it takes are :meth:`set`'s."""

    def _set(self, key: str, value: Any) -> None:
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            value = plain(value)
        # the core reads the value itself and names a key inside it that is wrong
        self.set_value(key, value)
        # kept for ``config``, as a copy: the caller may change its list later
        kept = value if isinstance(value, (float, int, str)) else plain(value)
        self._pending.append((key, kept))

    def _replace_config(self, cfg: Config) -> None:
        self._config = cfg
        self._pending = []

    @property
    def config(self) -> Config:
        """The configuration, with every change made by ``set`` so far."""
        if self._pending:
            cfg = self._config
            for key, value in self._pending:
                cfg = cfg.with_value(key, value)
            self._replace_config(cfg)
        return self._config


class Simulator(_Live, _core.Simulator):
    """The closed loop of ``config`` in sampled mode, one control period per step.

    ``step()`` advances one period (the controller reads ``q``, ``q'`` and the force
    ``lambda(t-)``, holds its torque, the plant advances by its substeps), ``step(n)``
    n periods (a whole number >= 0, an int or a numpy integer; a bool, a float or a
    string is an :class:`InputError`). Between steps read ``t``, ``q``, ``qdot``,
    ``lam`` (what the sensor reads now: ``lambda(t-)``, under the torque held over the
    last period; before the first step ``lambda(0)`` under zero torque, 8.12 N/m for
    the paper's arm, not zero), ``tau`` (the torque held over the last period),
    ``e_int`` and ``c_hat``; change gains, the reference or the disturbance with
    :meth:`set` or :meth:`set_reference`; they take effect at the next step.
    ``result()`` is what :func:`motionforce.simulate` returns for the same
    configuration in sampled mode, bit for bit, once the configured duration has been
    stepped.

    ``step`` is the Rust method itself: no Python frame is added to the call.
    """

    _stiffness_warned: bool = False
    _limits_warned: frozenset[str] = frozenset()

    def __new__(cls, config: Config) -> Simulator:
        _check_config(config, "config")
        sampled = config.replace(mode="sampled")
        with located(sampled):
            self = typing.cast(
                Simulator, super().__new__(cls, sampled._for_core(), sampled.python_plant())
            )
        self._replace_config(sampled)
        return self

    def __init__(self, config: Config) -> None:
        # everything happens in __new__; this only takes the argument
        pass

    def set(self, key: str, value: Any) -> None:
        """Sets a controller, reference or disturbance key (``controller.K_I``),
        or a whole section (``disturbance``, ``controller.delta``: a table or its
        dataclass, the keys not given at their defaults), which is how a tagged
        table changes its ``kind`` together with that kind's keys; it takes effect
        at the next step. The controller keeps its states. Only the key's section
        is validated again (a few microseconds)."""
        if not _is_live(check_key(key), _LIVE):
            raise ConfigError.at(
                key, "only controller.*, reference.* and disturbance.* change live"
            )
        self._set(key, value)

    def set_reference(self, reference: Reference) -> None:
        """Replaces the reference from the next step on."""
        cfg = self.config.replace(reference=reference)
        self.reconfigure(cfg._for_core())
        self._replace_config(cfg)

    def result(self) -> Result:  # type: ignore[override]
        """The signals recorded so far plus the current instant. The first call
        after the run's step was too coarse for the loop's feedback issues its
        :class:`~motionforce.StiffnessWarning` (once per run: again after
        :meth:`reset`), and the :class:`~motionforce.JointLimitWarning` of each joint
        that has left its limits since the last call that warned of it."""
        result = Result.from_arrays(super().result(), self.config)
        if result.stiffness_warning is not None and not self._stiffness_warned:
            self._stiffness_warned = True
            warnings.warn(result.stiffness_warning, stacklevel=2)
        self._limits_warned = self._limits_warned | set(
            warn_limits(result, stacklevel=2, skip=self._limits_warned)
        )
        return result

    @property
    def stiffness_warning(self) -> StiffnessWarning | None:
        """The :class:`~motionforce.StiffnessWarning` of the run's first instant
        whose step was too coarse for the loop's feedback, among the steps taken
        (read, not issued), or None."""
        crossing = self.stiffness_crossing
        return None if crossing is None else StiffnessWarning.of(*crossing)

    def warn_stiffness_once(self) -> None:
        """Issues :attr:`stiffness_warning`, if there is one and this run has not
        issued it yet (once per run: again after :meth:`reset`)."""
        warning = self.stiffness_warning
        if warning is not None and not self._stiffness_warned:
            self._stiffness_warned = True
            warnings.warn(warning, stacklevel=2)

    def reset(self) -> None:
        """Back to time 0 and the initial state; the record is emptied."""
        super().reset()
        self._stiffness_warned = False
        self._limits_warned = frozenset()

    def run(self) -> Result:
        """Steps to the end of the configured duration; returns :meth:`result`."""
        self.step(self.total_steps - self.steps_taken)
        return self.result()


class StandaloneController(_Live, _core.Controller):
    """The controller of ``config`` alone, for the user's own loop and plant:
    ``tau = ctrl.update(t, q, qdot, lam)`` with 1-d float64 numpy arrays in and out,
    the way ros2_control calls ``update(time, period)``.

    It reads the full measured state, uses the configured plant as its model
    (for ``L`` or ``H``, ``J``, ``B``), and after computing the torque advances its
    own states (``e_int``, ``c_hat``; both readable and settable) by forward Euler
    over ``period`` (default: the configured ``control_period``). Fed a simulator's
    own measurements it returns the simulator's torque exactly.

    ``lam`` is the force sensed just before the new torque is applied: under the
    torque the previous call returned (zero torque at the first call), what a
    :class:`Simulator` reads as ``lam`` between steps and records as ``lam_sensed``;
    in the plant's unit of ``lambda`` (N/m for the two-link arm on its circle;
    docs/conventions.md).

    ``update`` is ``torque`` (the output alone; it changes no state) then
    ``advance(period)`` (the states by the rates of that torque; refused with
    :class:`InputError` when no torque was computed since the last advance).
    ``rates(t, q, qdot, lam)`` returns ``(tau, e_int_rate, c_hat_rate)`` for a host
    that integrates the states itself.

    A measured state off the constraint by more than ``controller.drift_tol`` warns
    (:class:`ConstraintDriftWarning`, once per controller until :meth:`reset`; then
    :attr:`drift_count`, :attr:`drift_worst` and :attr:`drift_warning` follow them),
    raises (:class:`ConstraintDriftError`) or passes, as ``controller.on_drift`` says.
    :meth:`reset` also forgets the plant model's warm start (a URDF arm's completion
    starts again from ``q0``), so that the torques after it are a fresh controller's.
    With ``controller.tau_max`` the torque is clamped to it, the states hold while it
    is (conditional integration), and ``saturations`` counts the periods advanced so.
    """

    def __new__(cls, config: Config) -> StandaloneController:
        _check_config(config, "config")
        with located(config):
            self = typing.cast(
                StandaloneController,
                super().__new__(cls, config._for_core(), config.python_plant()),
            )
        self._replace_config(config)
        return self

    def __init__(self, config: Config) -> None:
        pass

    @property
    def drift_count(self) -> int:
        """The calls (``update``, ``torque``, ``rates``) since the start or
        :meth:`reset` whose measured state was off the constraint by more than
        ``controller.drift_tol`` (with ``on_drift = "warn"``); the first of them
        issued the controller's one :class:`ConstraintDriftWarning`."""
        return int(self.drift_record[0])

    @property
    def drift_worst(self) -> float:
        """The largest drift off the constraint (in the unit of ``h``) among
        :attr:`drift_count`'s calls; NaN while there are none."""
        return float(self.drift_record[4])

    @property
    def drift_warning(self) -> ConstraintDriftWarning | None:
        """The :class:`ConstraintDriftWarning` summing up :attr:`drift_count`'s
        calls (read, not issued): ``t`` the first, ``drift`` the worst, ``t_worst``
        (s), ``count``, ``tol``; None while there are none."""
        record = self.drift_record
        if record[0] == 0:
            return None
        return ConstraintDriftWarning.summary(
            record,
            self.config.controller.drift_tol,
            " calls since the start or reset()",
            "drift_count and drift_worst follow them",
        )

    def set(self, key: str, value: Any) -> None:
        """Sets a controller or reference key, or a whole section (as
        :meth:`Simulator.set`); the states are kept. Only the key's section is
        validated again (a few microseconds)."""
        if not _is_live(check_key(key), _LIVE[:2]):
            raise ConfigError.at(key, "only controller.* and reference.* change live")
        self._set(key, value)
