"""The Rust core (built by maturin from rust/py/). Hand-written; checked against
the built module with ``python -m mypy.stubtest motionforce._core``."""

import numpy as np
import numpy.typing as npt

__all__ = ["__version__", "simulate", "validate"]
__version__: str

def simulate(config_json: str) -> dict[str, npt.NDArray[np.float64]]:
    """Runs the JSON configuration; returns the recorded signals by name."""

def validate(config_json: str) -> None:
    """Validates the JSON configuration without running it."""
