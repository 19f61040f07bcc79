"""Checks of the arguments of the public functions written in Python: each
returns the value as the function uses it or raises :class:`InputError` naming
the argument (a string, ``None``, a complex number, a bool or a non-finite
number where a real number belongs; a ragged or wrongly shaped array)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .config import shown
from .errors import InputError


def number(value: Any, name: str, unit: str, least: float | None = None) -> float:
    """``value`` as a finite float (an int, a float or a numpy real scalar, not a
    bool), at least ``least`` where given; ``unit`` (``"m"``) goes in the message."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise InputError.at(name, f"{shown(value)}: expected a number ({unit})")
    try:
        x = float(value)
    except OverflowError:
        raise InputError.at(name, f"{shown(value)}: too large for a float ({unit})") from None
    if not math.isfinite(x):
        raise InputError.at(name, f"{x}: must be finite ({unit})")
    if least is not None and not x >= least:
        raise InputError.at(name, f"{x:g}: must be >= {least:g} ({unit})")
    return x


def positive(value: Any, name: str, unit: str) -> float:
    """``value`` as a finite float > 0, or :class:`InputError` naming ``name``."""
    x = number(value, name, unit)
    if not x > 0:
        raise InputError.at(name, f"{x:g}: must be > 0 ({unit})")
    return x


def floats(
    value: Any, name: str, what: str, shape: tuple[int | None, ...] | None = None
) -> np.ndarray:
    """``value`` as a float64 array of ``shape`` (``None`` for any length on that
    axis; any shape without it) with finite real entries; ``what`` says what is needed (``"rows of
    three numbers (m)"``). Strings, ``None``, bools, complex numbers and ragged
    lists are refused, not converted."""
    if isinstance(value, (str, bytes)) or value is None:
        raise InputError.at(name, f"{shown(value)}: needs {what}")
    try:
        a = np.asarray(value)
    except (ValueError, TypeError, OverflowError):  # ragged, or a failing __array__
        raise InputError.at(name, f"needs {what}: a ragged or unreadable array") from None
    if a.dtype.kind not in "iuf":
        kind = {"c": "complex numbers", "b": "bools", "U": "strings", "S": "bytes"}.get(
            a.dtype.kind, "values that are no numbers"
        )
        raise InputError.at(name, f"needs {what}, got {kind}")
    if shape is not None and (
        a.ndim != len(shape)
        or any(n is not None and n != k for n, k in zip(shape, a.shape, strict=True))
    ):
        raise InputError.at(name, f"needs {what}, got an array of shape {a.shape}")
    a = a.astype(float)
    if not np.all(np.isfinite(a)):
        raise InputError.at(name, f"needs {what}: every entry finite")
    return a
