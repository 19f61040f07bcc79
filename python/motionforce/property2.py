"""Property 2's bounds estimated for a model: ``||D(q)|| <= c1``,
``||C(q, q')|| <= c2 + c3 ||q'||``, ``||G(q)|| <= c4`` over a region of the
constrained motion, and ``sup ||d(t)|| <= c5`` from the configured disturbance.

The core samples seeded positions uniformly over the position ranges. At each it
computes ``||D||``, ``||C(q, 0)||`` and ``||G||`` exactly, and maximises ``c3``'s
ratio ``||C(q, q') - C(q, 0)|| / ||q'||`` over the directions of the velocities the
constraint allows (``C`` is linear in ``q'``: the ratio is the norm of a 3-tensor,
found by a power iteration from several starts, beside a certified upper bound);
one velocity drawn at random up to ``velocity`` is tried too. Sampling positions
can only meet values up to the true suprema, so the estimate is multiplied by a
stated safety factor; its check is a study of Theorem 1's bound with plants drawn
within it (``motionforce study``).
"""

from __future__ import annotations

import math
import numbers
import os
import typing
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

import motionforce._core as _core

from .config import PLANTS, Config, PlantConfig, PythonPlant, located
from .errors import ConfigError

__all__ = ["BoundsEstimate", "bounds"]


@dataclass(frozen=True)
class BoundsEstimate:
    """Property 2's bounds of a model, estimated by sampling."""

    c: tuple[float, float, float, float, float]
    """``(c1, ..., c5)``: the largest values met times ``safety`` (c1 in kg m^2,
    c2 in kg m^2/s, c3 in kg m^2 per unit velocity, c4 and c5 in N m), ready for
    ``controller.bounds``; ``c5`` is the disturbance's bound, exact."""
    largest: tuple[float, float, float, float]
    """``(||D||, ||C(q, 0)||, ||C(q, q') - C(q, 0)|| / ||q'||, ||G||)``: the largest
    met, before the safety factor (the third maximised over the directions of
    ``q'`` at each sampled position)."""
    c3_upper: float
    """A certified upper bound of the third ratio at the sampled positions (the
    largest over them): how close the maximisation over directions came is
    ``largest[2] / c3_upper`` (1 where it found the supremum at the worst position;
    at most about ``sqrt(r)`` below it, ``r`` the reduced velocities)."""
    samples: int
    """States evaluated."""
    skipped: int
    """Sampled states left out: ``unevaluable + overflow``."""
    unevaluable: int
    """Sampled states where the plant cannot be evaluated (its reduction breaks down
    there, or the constraint has no completion: a surface the tip cannot reach)."""
    overflow: int
    """Sampled states where a term (``D``, ``C``, ``G``, ``W`` or ``q'``) is not
    finite: the numbers overflow at that speed or position."""
    first_error: str | None
    """Why the first unevaluable state could not be evaluated."""
    safety: float
    """The factor applied."""
    ranges: tuple[tuple[float, float], ...]
    """The position ranges sampled (rad or m), per position-state coordinate."""
    velocity: tuple[float, ...]
    """The largest speed sampled per reduced velocity (rad/s or m/s)."""

    def skipped_reasons(self) -> str:
        """The skipped states by reason, in words (``""`` when none was)."""
        parts = []
        if self.unevaluable:
            parts.append(f"{self.unevaluable} where the plant cannot be evaluated")
        if self.overflow:
            parts.append(f"{self.overflow} where its terms overflow")
        return ", ".join(parts)


def _disturbance_bound(config: Config) -> float:
    d = config.disturbance
    if d.kind == "none":
        return 0.0
    return float(np.linalg.norm(np.asarray(d.amplitude, dtype=float)))


def _number(name: str, value: Any) -> float:
    """``value`` as a float, or ConfigError naming ``bounds.<name>``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError.at(f"bounds.{name}", f"{value!r}: needs a number")
    try:
        return float(value)
    except OverflowError:
        raise ConfigError.at(f"bounds.{name}", "is too large for a float") from None


def _whole(name: str, value: Any, low: int, high: int) -> int:
    """``value`` as an int from ``low`` to ``high``, or ConfigError naming
    ``bounds.<name>`` and the range."""
    shown = f"from {low} to {'2^64 - 1' if high == 2**64 - 1 else high}"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ConfigError.at(f"bounds.{name}", f"{value!r}: needs a whole number {shown}")
    whole = int(value)
    if not low <= whole <= high:
        raise ConfigError.at(f"bounds.{name}", f"{whole}: needs a whole number {shown}")
    return whole


def _config(model: Any) -> Config:
    """The configuration ``model`` names: a Config, a plant configuration (run with
    the default configuration), or a built-in scenario's name or a TOML file's path
    (as the command line resolves them)."""
    if isinstance(model, Config):
        return model
    if isinstance(model, (PythonPlant, *PLANTS.values())):
        return Config(plant=typing.cast(PlantConfig, model))
    if isinstance(model, (str, os.PathLike)):
        from .scenarios import resolve

        return resolve(os.fspath(model))[0]
    raise ConfigError.at(
        "bounds.model",
        f"{type(model).__name__}: needs a Config, a plant configuration, or a scenario's "
        "name or a TOML file's path",
    )


def _ranges(ranges: Any) -> list[tuple[float, float]] | None:
    if ranges is None:
        return None
    if isinstance(ranges, (str, bytes)) or not isinstance(ranges, (Sequence, np.ndarray)):
        raise ConfigError.at("bounds.ranges", f"{ranges!r}: needs a list of [low, high] pairs")
    pairs = []
    for i, pair in enumerate(ranges):
        if isinstance(pair, (str, bytes)) or not isinstance(pair, (Sequence, np.ndarray)):
            raise ConfigError.at(f"bounds.ranges[{i}]", f"{pair!r}: needs a [low, high] pair")
        if len(pair) != 2:
            raise ConfigError.at(
                f"bounds.ranges[{i}]", f"has {len(pair)} entries: needs a [low, high] pair"
            )
        lo, hi = (_number(f"ranges[{i}]", x) for x in pair)
        pairs.append((lo, hi))
    return pairs


def _velocity(velocity: Any) -> list[float] | None:
    if velocity is None:
        return None
    if isinstance(velocity, (Sequence, np.ndarray)) and not isinstance(velocity, (str, bytes)):
        items = velocity.ravel().tolist() if isinstance(velocity, np.ndarray) else velocity
        values = [_number(f"velocity[{i}]", v) for i, v in enumerate(items)]
        if not values:
            raise ConfigError.at("bounds.velocity", "is empty: give one speed, or one per velocity")
        return values
    return [_number("velocity", velocity)]


def bounds(
    model: Config | Any,
    ranges: Sequence[tuple[float, float]] | None = None,
    velocity: float | Sequence[float] | None = None,
    samples: int = 2000,
    safety: float = 1.2,
    seed: int = 0,
) -> BoundsEstimate:
    """Estimates ``c1..c5`` for ``model``: a :class:`Config`, a plant
    configuration (run with the default one), or a built-in scenario's name or a
    TOML file's path.

    ``ranges`` gives ``[low, high]`` per position-state coordinate (``q1``, the
    tracked joints, of a holonomic plant; ``q`` of a nonholonomic one); default: a
    URDF robot's joint limits where its file gives them, else ``pi`` either side of
    the initial state. ``velocity`` bounds each reduced velocity sampled (rad/s or
    m/s; one number for all, or one per reduced velocity); default: a URDF's
    velocity limits where its file gives them, else 1. ``samples`` states (default
    2000) are drawn from ``seed``; the largest values are multiplied by ``safety``
    (default 1.2, at least 1). States where the plant cannot be evaluated or its
    terms overflow are skipped and counted (``skipped``). Raises
    :class:`ConfigError` naming the argument for a bad request."""
    config = _config(model)
    pairs = _ranges(ranges)
    speeds = _velocity(velocity)
    samples = _whole("samples", samples, 1, 10_000_000)
    seed = _whole("seed", seed, 0, 2**64 - 1)
    safety = _number("safety", safety)
    if not (math.isfinite(safety) and safety >= 1.0):
        raise ConfigError.at("bounds.safety", f"{safety!r}: must be finite and >= 1")
    with located(config):
        out = _core.estimate_bounds(
            config._for_core(), pairs, speeds, samples, safety, seed, config.python_plant()
        )
    c, largest = out["bounds"], out["largest"]
    if not all(math.isfinite(x) for x in c):
        raise ConfigError.at(
            "bounds.safety", f"{safety!r}: the largest values times it overflow ({list(c)})"
        )
    return BoundsEstimate(
        c=(c[0], c[1], c[2], c[3], _disturbance_bound(config)),
        largest=(largest[0], largest[1], largest[2], largest[3]),
        c3_upper=float(out["c3_upper"]),
        samples=int(out["samples"]),
        skipped=int(out["unevaluable"]) + int(out["overflow"]),
        unevaluable=int(out["unevaluable"]),
        overflow=int(out["overflow"]),
        first_error=out["first_error"],
        safety=float(out["safety"]),
        ranges=tuple((float(lo), float(hi)) for lo, hi in out["ranges"]),
        velocity=tuple(float(v) for v in out["velocity"]),
    )
