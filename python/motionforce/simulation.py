"""Running a configuration."""

from __future__ import annotations

from . import _core
from .config import Config
from .errors import MotionForceError
from .result import Result


def simulate(config: Config) -> Result:
    """Runs ``config`` in the Rust core (the GIL is released while it runs).

    Raises :class:`~motionforce.ConfigError` (a ``ValueError``) for an invalid
    configuration, :class:`~motionforce.SingularMatrixError` or
    :class:`~motionforce.DivergenceError` for a run that fails; a failed run's
    exception carries the rows recorded before the failure as ``err.partial``,
    a :class:`Result`.
    """
    try:
        arrays = _core.simulate(config.to_json())
    except MotionForceError as err:
        if isinstance(err.partial, Result):
            err.partial.config = config
        raise
    return Result.from_arrays(arrays, config)
