"""Property 2's bounds estimated for a model: ``||D(q)|| <= c1``,
``||C(q, q')|| <= c2 + c3 ||q'||``, ``||G(q)|| <= c4`` over a region of the
constrained motion, and ``sup ||d(t)|| <= c5`` from the configured disturbance.

The core evaluates the plant at seeded states drawn uniformly over the position
ranges and speeds up to ``velocity`` (each state also at rest, for ``c2``) and
keeps the largest values it meets. Sampling can only meet values up to the true
suprema, so the estimate is multiplied by a stated safety factor; its check is a
study of Theorem 1's bound with plants drawn within it (``motionforce study``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from .config import Config, PlantConfig, PythonPlant, initial_state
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
    """``(||D||, ||C(q, 0)||, (||C|| - ||C(q, 0)||) / ||q'||, ||G||)``: the largest
    met, before the safety factor."""
    samples: int
    """States evaluated."""
    skipped: int
    """Sampled states where the plant cannot be evaluated (its reduction breaks down
    there, or the constraint has no completion)."""
    safety: float
    """The factor applied."""
    ranges: tuple[tuple[float, float], ...]
    """The position ranges sampled (rad or m), per position-state coordinate."""
    velocity: float
    """The largest speed sampled per coordinate (rad/s or m/s)."""


def _disturbance_bound(config: Config) -> float:
    d = config.disturbance
    if d.kind == "none":
        return 0.0
    return float(np.linalg.norm(np.asarray(d.amplitude, dtype=float)))


def bounds(
    model: Config | PlantConfig,
    ranges: list[tuple[float, float]] | None = None,
    velocity: float = 1.0,
    samples: int = 2000,
    safety: float = 1.2,
    seed: int = 0,
) -> BoundsEstimate:
    """Estimates ``c1..c5`` for ``model`` (a :class:`Config`, or a plant
    configuration run with the default one).

    ``ranges`` gives ``[low, high]`` per position-state coordinate (``q1`` of a
    holonomic plant, ``q`` of a nonholonomic one); default: ``pi`` either side of
    the initial state. ``velocity`` (default 1) bounds each reduced velocity
    sampled; ``samples`` states (default 2000) are drawn from ``seed``; the largest
    values are multiplied by ``safety`` (default 1.2, at least 1). Raises
    :class:`ConfigError` naming the argument for a bad request."""
    config = model if isinstance(model, Config) else Config(plant=model)
    plant = config.plant
    q0 = list(initial_state(plant)[0])
    if isinstance(plant, PythonPlant):
        reduced = len(q0) - plant.l if plant.holonomic else len(q0)
    else:
        reduced = len(q0) - 1 if config.holonomic else len(q0)
    if ranges is None:
        ranges = [(q - math.pi, q + math.pi) for q in q0[:reduced]]
    try:
        pairs = tuple((float(lo), float(hi)) for lo, hi in ranges)
    except (TypeError, ValueError) as e:
        raise ConfigError.at("bounds.ranges", f"needs [low, high] pairs of numbers ({e})") from None
    for name, value in (("samples", samples), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError.at(f"bounds.{name}", f"{value!r}: needs a whole number >= 0")
    if seed >= 2**64:
        raise ConfigError.at("bounds.seed", f"{seed}: must be below 2^64")
    if samples > 10_000_000:
        raise ConfigError.at("bounds.samples", f"{samples}: must be 1 to 10000000")
    c, largest, evaluated, skipped = _core.estimate_bounds(
        config.to_json(),
        list(pairs),
        float(velocity),
        samples,
        float(safety),
        seed,
        config.python_plant(),
    )
    return BoundsEstimate(
        c=(c[0], c[1], c[2], c[3], _disturbance_bound(config)),
        largest=(largest[0], largest[1], largest[2], largest[3]),
        samples=evaluated,
        skipped=skipped,
        safety=float(safety),
        ranges=pairs,
        velocity=float(velocity),
    )
