"""Stepping the closed loop from Python, and the controller as a component."""

from __future__ import annotations

import typing
from typing import Any

from . import _core
from .config import Config, Reference
from .errors import ConfigError
from .result import Result
from .simulation import _check_config, warn_stiffness

# The parts of a configuration that may change between steps.
_LIVE = ("controller.", "reference.", "disturbance.")


class Simulator(_core.Simulator):
    """The closed loop of ``config`` in sampled mode, one control period per step.

    ``step()`` advances one period (the controller reads ``q``, ``q'`` and the force
    ``lambda(t-)``, holds its torque, the plant advances by its substeps), ``step(n)``
    n periods. Between steps read ``t``, ``q``, ``qdot``, ``lam`` (what the sensor
    reads now: ``lambda(t-)``, under the torque held over the last period; before the
    first step ``lambda(0)`` under zero torque, 8.12 N/m for the paper's arm, not zero),
    ``tau`` (the torque held over the last period), ``e_int`` and
    ``c_hat``; change gains, the reference or the disturbance with :meth:`set` or
    :meth:`set_reference`; they take effect at the next step. ``result()`` is what
    :func:`motionforce.simulate` returns for the same configuration in sampled mode,
    bit for bit, once the configured duration has been stepped.

    ``step`` is the Rust method itself: no Python frame is added to the call.
    """

    config: Config
    _stiffness_warned: bool = False

    def __new__(cls, config: Config) -> Simulator:
        _check_config(config, "config")
        sampled = config.replace(mode="sampled")
        self = typing.cast(
            Simulator, super().__new__(cls, sampled.to_json(), sampled.python_plant())
        )
        self.config = sampled
        return self

    def __init__(self, config: Config) -> None:
        # everything happens in __new__; this only takes the argument
        pass

    def set(self, key: str, value: Any) -> None:
        """Sets a controller, reference or disturbance key (``controller.K_I``);
        it takes effect at the next step. The controller keeps its states."""
        if not key.startswith(_LIVE):
            raise ConfigError.at(
                key, "only controller.*, reference.* and disturbance.* change live"
            )
        cfg = self.config.with_value(key, value)
        self.reconfigure(cfg.to_json())
        self.config = cfg

    def set_reference(self, reference: Reference) -> None:
        """Replaces the reference from the next step on."""
        cfg = self.config.replace(reference=reference)
        self.reconfigure(cfg.to_json())
        self.config = cfg

    def result(self) -> Result:  # type: ignore[override]
        """The signals recorded so far plus the current instant. The first call
        after the run's step was too coarse for the robust term issues its
        :class:`~motionforce.StiffnessWarning` (once per run: again after
        :meth:`reset`)."""
        result = Result.from_arrays(super().result(), self.config)
        if result.stiffness_warning is not None and not self._stiffness_warned:
            self._stiffness_warned = True
            warn_stiffness(result)
        return result

    def reset(self) -> None:
        """Back to time 0 and the initial state; the record is emptied."""
        super().reset()
        self._stiffness_warned = False

    def run(self) -> Result:
        """Steps to the end of the configured duration; returns :meth:`result`."""
        self.step(self.total_steps - self.steps_taken)
        return self.result()


class StandaloneController(_core.Controller):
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
    """

    config: Config

    def __new__(cls, config: Config) -> StandaloneController:
        _check_config(config, "config")
        self = typing.cast(
            StandaloneController, super().__new__(cls, config.to_json(), config.python_plant())
        )
        self.config = config
        return self

    def __init__(self, config: Config) -> None:
        pass

    def set(self, key: str, value: Any) -> None:
        """Sets a controller or reference key; the states are kept."""
        if not key.startswith(_LIVE[:2]):
            raise ConfigError.at(key, "only controller.* and reference.* change live")
        cfg = self.config.with_value(key, value)
        self.reconfigure(cfg.to_json())
        self.config = cfg
