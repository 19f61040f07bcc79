"""Wheel references for a URDF robot on a differential-drive base.

A base path is a curve on the floor followed by the midpoint of the wheels'
axle, which moves along the base's heading (it cannot slide sideways): a
:class:`Line` or a :class:`Circle` from where the base stands at ``q0``, or
sampled floor :class:`Points` with their times. :func:`base_path_reference`
turns it into the reference of the plant's outputs ``z`` (the two wheel angles,
then its other moving joints, held at ``q0``), as a ``table`` reference (the
natural cubic spline through the values at the given times):

>>> import motionforce as mf
>>> from motionforce import basepath
>>> cfg = mf.scenario("tiago-base")  # doctest: +SKIP
>>> circle = basepath.Circle(radius=1.0, speed=0.2, ramp=2.0)
>>> ref = basepath.base_path_reference(cfg, circle, times=[0.0, 0.1, 0.2])  # doctest: +SKIP

Along a path of arc length ``s(t)`` (m, signed: negative backwards) whose
heading has turned by ``dtheta(t)`` (rad), the wheels of radius ``r`` on a track
``b`` have turned by ``(s -+ b dtheta / 2) / r`` (left, right; each with its
axis's sign). The law tracks the wheel angles only: the base's ``x, y`` follow
from them with no feedback on them (a nonholonomic system is stabilised to a
manifold, not to a point), so a wheel's tracking error moves the base off the
path for good.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

import motionforce._core as _core

from . import _args
from .config import Config, PlantConfig, Reference
from .errors import InputError

__all__ = [
    "Circle",
    "Line",
    "Points",
    "BasePath",
    "base_path_reference",
    "floor_path",
]

HEADING_TOL = 1e-3
"""How far (rad) sampled points may leave the base's start off its heading."""
START_TOL = 1e-6
"""How far (m) sampled points may start from the axle's midpoint at ``q0``."""


def _ramped(speed: float, ramp: float, t: np.ndarray) -> np.ndarray:
    """The distance (m) at times ``t`` (s) at ``speed`` (m/s) reached from rest
    as ``(1 - cos(pi t / ramp)) / 2`` over ``ramp`` (s)."""
    if ramp <= 0.0:
        return speed * t
    inside = speed * (t / 2.0 - ramp / (2.0 * math.pi) * np.sin(math.pi * t / ramp))
    return np.where(t < ramp, inside, speed * (t - ramp / 2.0))


@dataclass(frozen=True)
class Line:
    """Straight ahead along the base's heading at ``q0`` by ``length`` (m;
    negative: backwards) over ``duration`` (s) with the smooth profile ``(1 -
    cos(pi t / duration)) / 2`` (at rest at both ends), then held. Each argument
    is checked here (:class:`InputError` naming it)."""

    length: float
    duration: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", _args.number(self.length, "length", "m"))
        object.__setattr__(self, "duration", _args.positive(self.duration, "duration", "s"))

    def arc(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, dtheta)`` at times ``t`` (s): arc length (m) and turn (rad)."""
        s = (1.0 - np.cos(math.pi * np.clip(t / self.duration, 0.0, 1.0))) / 2.0
        return self.length * s, np.zeros_like(t)


@dataclass(frozen=True)
class Circle:
    """A circle of ``radius`` (m) from where the base stands at ``q0``, tangent
    to its heading, turning left (counter-clockwise seen from above; ``left =
    False``: right), at ``speed`` (m/s along the path; negative: backwards)
    reached from rest over ``ramp`` (s, default 0) as ``(1 - cos(pi t / ramp)) /
    2``. Each argument is checked here (:class:`InputError` naming it)."""

    radius: float
    speed: float
    ramp: float = 0.0
    left: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _args.positive(self.radius, "radius", "m"))
        object.__setattr__(self, "speed", _args.number(self.speed, "speed", "m/s"))
        object.__setattr__(self, "ramp", _args.number(self.ramp, "ramp", "s", least=0.0))
        if not isinstance(self.left, bool):
            raise InputError.at("left", f"{self.left!r}: expected True or False")

    def arc(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, dtheta)`` at times ``t`` (s): arc length (m) and turn (rad)."""
        s = _ramped(self.speed, self.ramp, t)
        return s, (1.0 if self.left else -1.0) * s / self.radius


@dataclass(frozen=True)
class Points:
    """Floor points ``[x, y]`` (m) of the axle's midpoint at ``times`` (s,
    finite and strictly increasing, at least 2), the first where the midpoint is
    at ``q0`` and the path leaving along the base's heading. Between samples the
    arc length is the chords' and the heading the points' second-order differences'.
    Both are checked here (:class:`InputError` naming the argument)."""

    times: Sequence[float]
    points: Sequence[Sequence[float]]

    def __post_init__(self) -> None:
        what = "at least 2 finite, strictly increasing times (s)"
        t = _args.floats(self.times, "times", what, (None,))
        if len(t) < 2 or np.any(np.diff(t) <= 0):
            raise InputError.at("times", f"needs {what}")
        rows = f"{len(t)} rows (one per time) of two finite numbers (m)"
        points = _args.floats(self.points, "points", rows, (len(t), 2))
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if not np.any(steps > 0):
            raise InputError.at("points", "the points do not move: a path needs a direction")
        object.__setattr__(self, "times", tuple(t.tolist()))
        object.__setattr__(self, "points", tuple(map(tuple, points.tolist())))

    def headings(self) -> np.ndarray:
        """The heading (rad) at each point: its second-order difference's, unwrapped."""
        p = np.asarray(self.points, dtype=float)
        # second order at the ends too (where there are three points): the start's
        # heading is checked against the base's
        order: Literal[1, 2] = 2 if len(p) > 2 else 1
        d = np.gradient(p, np.asarray(self.times, dtype=float), axis=0, edge_order=order)
        return np.unwrap(np.arctan2(d[:, 1], d[:, 0]))

    def arc(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, dtheta)`` at the path's own times ``t``."""
        mine = np.asarray(self.times, dtype=float)
        if mine.shape != t.shape or not np.array_equal(mine, t):
            raise InputError.at("times", "a Points path is solved at its own times")
        p = np.asarray(self.points, dtype=float)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        h = self.headings()
        return s, h - h[0]


BasePath = Line | Circle | Points
"""A path of the base on the floor."""


@dataclass(frozen=True)
class _Base:
    """A differential-drive plant's geometry and start."""

    wheels: tuple[int, int]
    sign: tuple[float, float]
    radius: float
    track: float
    mid: np.ndarray
    outputs: tuple[int, ...]
    q0: np.ndarray


def _base(model: Config | PlantConfig) -> _Base:
    cfg = model if isinstance(model, Config) else Config(plant=model)
    data = cfg._for_core()
    info = json.loads(_core.urdf_base(data))
    q0, _ = _core.urdf_start(data)
    return _Base(
        wheels=tuple(info["wheels"]),
        sign=tuple(info["sign"]),
        radius=float(info["radius"]),
        track=float(info["track"]),
        mid=np.asarray(info["mid"], dtype=float),
        outputs=tuple(info["outputs"]),
        q0=np.asarray(q0, dtype=float),
    )


def _rotation(theta: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def _check_path(path: object) -> None:
    if not isinstance(path, (Line, Circle, Points)):
        raise InputError.at("path", f"{type(path).__name__}: expected a Line, a Circle or Points")


def _start_of(base: _Base) -> tuple[np.ndarray, float]:
    """The axle midpoint's floor position (m) and the heading (rad) at ``q0``."""
    theta = float(base.q0[2])
    return base.q0[:2] + _rotation(np.array(theta)) @ base.mid, theta


def _check_points(base: _Base, path: Points) -> None:
    start, theta = _start_of(base)
    gap = float(np.linalg.norm(np.asarray(path.points[0]) - start))
    if not gap <= START_TOL:
        raise InputError.at(
            "points",
            f"starts {gap:.3g} m from the axle's midpoint at q0 ({start.tolist()}): "
            "the base starts where it stands",
        )
    off = abs(math.remainder(float(path.headings()[0]) - theta, 2.0 * math.pi))
    if not off <= HEADING_TOL:
        raise InputError.at(
            "points",
            f"leaves at {off:.3g} rad off the base's heading at q0: the base cannot move sideways",
        )


def floor_path(model: Config | PlantConfig, path: BasePath, times: Sequence[float]) -> np.ndarray:
    """The base's ``[x, y, theta]`` (m, m, rad; the root link on the floor) at
    ``times`` (s) along ``path`` from ``q0``: what the plant's first three
    coordinates are where the wheels follow :func:`base_path_reference`."""
    _check_path(path)
    t = _args.floats(times, "times", "finite times (s)", (None,))
    base = _base(model)
    start, theta0 = _start_of(base)
    s, turn = path.arc(t)
    theta = theta0 + turn
    if isinstance(path, Points):
        _check_points(base, path)
        mid = np.asarray(path.points, dtype=float)
    elif isinstance(path, Circle) and path.radius > 0:
        side = 1.0 if path.left else -1.0
        normal = np.array([-math.sin(theta0), math.cos(theta0)]) * side
        center = start + path.radius * normal
        phi = np.stack([np.sin(theta), -np.cos(theta)], -1) * side
        mid = center + path.radius * phi
    else:
        mid = start + s[:, None] * np.array([math.cos(theta0), math.sin(theta0)])
    xy = mid - np.einsum("kij,j->ki", _rotation(theta), base.mid)
    return np.column_stack([xy, theta])


def base_path_reference(
    model: Config | PlantConfig, path: BasePath, times: Sequence[float]
) -> Reference:
    """The reference of the plant's outputs ``z`` (the wheel angles, then its
    other moving joints held at ``q0``) that rolls the base along ``path`` from
    ``q0``: a ``table`` reference at ``times`` (s, strictly increasing, at least
    2). Raises :class:`~motionforce.ConfigError` for a plant without a differential-drive
    base, :class:`InputError` naming the argument for a bad path."""
    _check_path(path)
    what = "at least 2 finite, strictly increasing times (s)"
    t = _args.floats(times, "times", what, (None,))
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        raise InputError.at("times", f"needs {what}")
    base = _base(model)
    if isinstance(path, Points):
        _check_points(base, path)
    s, turn = path.arc(t)
    half = 0.5 * base.track
    z = np.tile(base.q0[list(base.outputs)], (len(t), 1))
    for w, along in enumerate((s - half * turn, s + half * turn)):
        z[:, w] += base.sign[w] * along / base.radius
    return Reference(kind="table", times=t.tolist(), values=z.tolist())
