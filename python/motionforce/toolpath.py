"""Joint references for a URDF robot's tool moving on its surface.

A tool path is a curve on the plant's surface (a :class:`Circle`, a :class:`Line`
or sampled :class:`Points`); :func:`tool_path_reference` turns it into the joint
reference ``q1_d(t)`` of the tracked joints by inverse kinematics on the
constraint, as a ``table`` reference (the natural cubic spline through the
solutions at the given times):

>>> import motionforce as mf
>>> from motionforce import toolpath
>>> cfg = mf.scenario("ur5-table")  # doctest: +SKIP
>>> circle = toolpath.Circle(center=[0.49, 0.11, 0.33], radius=0.05, frequency=0.5)
>>> ref = toolpath.tool_path_reference(cfg, circle, times=[0.0, 0.01, 0.02])  # doctest: +SKIP

At each time the tip point is placed on the path's point, which lies on the
surface, so the constraint holds there and the in-surface position is the one
asked for; the joints left free by these three equations take the posture
closest to ``rest`` (default the plant's ``q0``): the solution minimises
``|q - rest|`` subject to ``p(q) = x``, by Gauss-Newton steps from the previous
time's solution with the posture's pull projected on the task's null space.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

import motionforce._core as _core

from . import _args
from .config import PLANTS, Config, PlantConfig, Reference, shown
from .errors import ConfigError, InputError

__all__ = [
    "Circle",
    "Line",
    "Points",
    "ToolPath",
    "complete",
    "inverse_kinematics",
    "tool_path_reference",
    "tool_points",
    "tool_positions",
]

POSITION_TOL = 1e-12
"""The largest distance (m) of the tip from its target the solution leaves."""
MAX_ITERATIONS = 100
"""Gauss-Newton iterations per time before a point counts as unreachable."""


def _vector3(value: Any, name: str) -> tuple[float, float, float]:
    x, y, z = _args.floats(value, name, "three finite numbers (m)", (3,)).tolist()
    return x, y, z


def _times(value: Sequence[float], name: str, least: int) -> np.ndarray:
    """Finite, strictly increasing times (s), at least ``least`` of them."""
    what = f"at least {least} finite, strictly increasing times (s)"
    t = _args.floats(value, name, what, (None,))
    if len(t) < least or np.any(np.diff(t) <= 0):
        raise InputError.at(name, f"needs {what}")
    return t


def _unit(v: np.ndarray, key: str) -> np.ndarray:
    """The direction of ``v`` (any finite non-zero vector has one, at any scale);
    :class:`InputError` naming ``key`` for a zero vector."""
    u = _core.direction(np.asarray(v, dtype=float).tolist())
    if u is None:
        raise InputError.at(key, f"{np.asarray(v).tolist()}: a direction must not be zero")
    return np.asarray(u)


def _in_plane_axes(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane of ``normal``: the first along the
    base x axis projected on the plane (base y where x is the normal), the
    second ``normal x first``, so a path turns counter-clockwise seen from the
    side the normal points to."""
    n = _unit(normal, "path.normal")
    seed = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return (u := _unit(seed - n * (n @ seed), "path.normal")), np.cross(n, u)


@dataclass(frozen=True)
class Circle:
    """A circle on a plane: centre ``center`` (m, on the surface), ``radius``
    (m), ``frequency`` (turns per second, Hz), starting at ``phase`` (rad,
    default 0: the centre plus ``radius`` along the plane's first axis, the base
    x axis projected on the plane). ``ramp`` (s, default 0) brings the angular
    speed from 0 up to ``2 pi frequency`` as ``(1 - cos(pi t / ramp)) / 2``, so
    a tool at rest starts on the path at rest. ``normal`` (a nonzero vector,
    default the surface's normal where the tip starts) sets the circle's plane.

    Each argument is checked here: a value of the wrong type, shape or range
    raises :class:`InputError` naming it."""

    center: Sequence[float]
    radius: float
    frequency: float
    phase: float = 0.0
    ramp: float = 0.0
    normal: Sequence[float] | None = None

    def __post_init__(self) -> None:
        # frozen: the checked values are set through object's own __setattr__
        set_ = object.__setattr__
        set_(self, "center", _vector3(self.center, "center"))
        set_(self, "radius", _args.positive(self.radius, "radius", "m"))
        set_(self, "frequency", _args.number(self.frequency, "frequency", "Hz"))
        set_(self, "phase", _args.number(self.phase, "phase", "rad"))
        set_(self, "ramp", _args.number(self.ramp, "ramp", "s", least=0.0))
        if self.normal is not None:
            normal = _vector3(self.normal, "normal")
            if not np.any(np.asarray(normal) != 0.0):
                raise InputError.at("normal", f"{list(normal)}: needs a nonzero vector")
            set_(self, "normal", normal)

    def angle(self, t: np.ndarray) -> np.ndarray:
        """The angle (rad) along the circle at times ``t`` (s)."""
        w = 2.0 * math.pi * self.frequency
        t = _args.floats(t, "t", "times (s)")
        if self.ramp <= 0.0:
            return self.phase + w * t
        tau = self.ramp
        inside = w * (t / 2.0 - tau / (2.0 * math.pi) * np.sin(math.pi * t / tau))
        return self.phase + np.where(t < tau, inside, w * (t - tau / 2.0))

    def positions(self, t: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """The points (m), one row per time ``t`` (s, 1-d)."""
        t = _args.floats(t, "t", "times (s)", (None,))
        given = normal if self.normal is None else self.normal
        axis = np.array(_vector3(given, "normal"), dtype=float)
        u, v = _in_plane_axes(axis)
        c = np.asarray(self.center)
        a = self.angle(t)[:, None]
        return c + self.radius * (np.cos(a) * u + np.sin(a) * v)


@dataclass(frozen=True)
class Line:
    """The segment from ``start`` to ``end`` (m, both on the surface), travelled
    over ``duration`` (s) from ``t = 0`` with the smooth profile ``(1 - cos(pi t
    / duration)) / 2`` (at rest at both ends), then held at ``end``. Each
    argument is checked here (:class:`InputError` naming it)."""

    start: Sequence[float]
    end: Sequence[float]
    duration: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _vector3(self.start, "start"))
        object.__setattr__(self, "end", _vector3(self.end, "end"))
        object.__setattr__(self, "duration", _args.positive(self.duration, "duration", "s"))

    def positions(self, t: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """The points (m), one row per time."""
        a, b = np.asarray(self.start), np.asarray(self.end)
        t = _args.floats(t, "t", "times (s)", (None,))
        s = (1.0 - np.cos(math.pi * np.clip(t / self.duration, 0, 1))) / 2
        return a + s[:, None] * (b - a)


@dataclass(frozen=True)
class Points:
    """Sampled points (m, one row per time, each on the surface) at ``times``
    (s, finite and strictly increasing): the reference passes through each.
    Both are checked here (:class:`InputError` naming the argument)."""

    times: Sequence[float]
    points: Sequence[Sequence[float]]

    def __post_init__(self) -> None:
        times = _times(self.times, "times", 1)
        what = f"{len(times)} rows (one per time) of three finite numbers (m)"
        points = _args.floats(self.points, "points", what, (len(times), 3))
        object.__setattr__(self, "times", tuple(times.tolist()))
        object.__setattr__(self, "points", tuple(map(tuple, points.tolist())))

    def positions(self, t: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """The points at ``t``, which must be the path's own times."""
        mine = np.asarray(self.times, dtype=float)
        t = _args.floats(t, "t", "times (s)", (None,))
        if mine.shape != t.shape or not np.array_equal(mine, t):
            raise InputError.at("times", "a Points path is solved at its own times")
        return np.asarray(self.points, dtype=float)


ToolPath = Circle | Line | Points
"""A path of the tool on the surface."""


@dataclass(frozen=True)
class _Robot:
    """The kinematics of a URDF plant configuration."""

    model: _core.RigidBodyModel
    surface: dict
    q0: np.ndarray
    tracked: list[int]
    dependent: list[int]

    def on_surface(self, p: np.ndarray) -> np.ndarray:
        """``h(p)`` (m) per point, one row per point."""
        kind = self.surface.get("kind", "plane")
        if kind == "plane":
            n = _unit(self.surface.get("normal", [0.0, 0.0, 1.0]), "plant.surface.normal")
            return p @ n - float(self.surface.get("offset", 0.0))
        center = np.asarray(self.surface["center"], dtype=float)
        return np.linalg.norm(p - center, axis=1) - float(self.surface["radius"])

    def normal(self, p: np.ndarray) -> np.ndarray:
        """The surface's unit normal at the point ``p`` (m)."""
        if self.surface.get("kind", "plane") == "plane":
            return _unit(self.surface.get("normal", [0.0, 0.0, 1.0]), "plant.surface.normal")
        return _unit(p - np.asarray(self.surface["center"], dtype=float), "plant.surface.center")


def complete(
    model: Config | PlantConfig, q1: np.ndarray, tol: float = 1e-13
) -> tuple[np.ndarray, np.ndarray]:
    """The joints the surface solves for, given the tracked joints ``q1`` (rad or
    m, one row per instant, the plant's tracked joints in the order of ``q``): Newton on
    ``h(q) = 0`` for the dependent joints from the previous row's solution (the
    first from ``q0``). Returns ``(q, p)``: all joints (the order of ``q``) and the tip
    point (m) per row. Raises :class:`InputError` naming the row where Newton
    does not bring ``|h|`` below ``tol`` (m)."""
    robot = _robot(model)
    what = f"rows of {len(robot.tracked)} finite numbers, the tracked joints"
    rows = np.atleast_2d(_args.floats(q1, "q1", what))
    if rows.ndim != 2 or rows.shape[1] != len(robot.tracked):
        raise InputError.at("q1", f"needs {what}, got an array of shape {rows.shape}")
    tol = _args.positive(tol, "tol", "m")
    q = robot.q0.copy()
    out_q = np.empty((len(rows), len(q)))
    out_p = np.empty((len(rows), 3))
    for i, row in enumerate(rows):
        q[robot.tracked] = row
        for _ in range(MAX_ITERATIONS):
            p = robot.model.tip_position(q)
            h = robot.on_surface(p[None, :])
            if abs(float(h[0])) < tol:
                break
            jac = robot.normal(p) @ robot.model.tip_jacobian(q)
            q[robot.dependent] -= float(h[0]) / jac[robot.dependent]
        else:
            raise InputError.at("q1", f"row {i}: the surface has no solution near the last one")
        out_q[i], out_p[i] = q, robot.model.tip_position(q)
    return out_q, out_p


def tool_points(model: Config | PlantConfig, q: np.ndarray) -> np.ndarray:
    """The tip point (m, one row per row of ``q``) of a URDF plant at the joints
    ``q`` (rad or m, rows in the order of ``q``): the plant's forward kinematics."""
    robot = _robot(model)
    what = f"rows of {len(robot.q0)} finite numbers, the joints"
    rows = np.atleast_2d(_args.floats(q, "q", what))
    if rows.ndim != 2 or rows.shape[1] != len(robot.q0):
        raise InputError.at("q", f"needs {what}, got an array of shape {rows.shape}")
    return np.array([robot.model.tip_position(row) for row in rows]).reshape(len(rows), 3)


def _robot(model: Config | PlantConfig) -> _Robot:
    if not isinstance(model, (Config, *PLANTS.values())):
        raise ConfigError.at(
            "model",
            f"expected a Config or a plant's configuration, got {type(model).__name__}; "
            'mf.scenario("ur5-table") gives one',
        )
    config = model if isinstance(model, Config) else Config(plant=model)
    data = config._for_core()
    plant = data["plant"]
    if plant.get("kind") != "urdf":
        raise ConfigError.at("plant.kind", "a tool path needs a plant of kind 'urdf'")
    surface = plant.get("surface", {"kind": "plane"})
    if surface.get("kind", "plane") == "point":
        raise ConfigError.at("plant.surface.kind", "a tool held at a point follows no path")
    # one crossing: the core reads the table once for the model, the joints and q0
    robot_model, tracked, dependent, q0, _ = _core.urdf_robot(data)
    return _Robot(robot_model, surface, np.asarray(q0, dtype=float), tracked, dependent)


def inverse_kinematics(
    model: Config | PlantConfig,
    targets: np.ndarray,
    times: Sequence[float] | None = None,
    rest: Sequence[float] | None = None,
) -> np.ndarray:
    """All joints (rad or m, one row per target, in the order of ``q``) that put the tip
    point on each of ``targets`` (m, rows of 3, each on the surface), the
    solution nearest ``rest`` (default the plant's ``q0``), each found from the
    previous one (the first from ``rest``). ``times`` (s, one per target)
    only label the targets in errors. Raises :class:`InputError` naming the
    time and the residual where a target is off the surface or out of reach,
    or the argument that is not what it says."""
    return _inverse_kinematics(_robot(model), targets, times, rest)


def _inverse_kinematics(
    robot: _Robot,
    targets: np.ndarray,
    times: Sequence[float] | np.ndarray | None,
    rest: Sequence[float] | None,
) -> np.ndarray:
    x = _args.floats(targets, "targets", "rows of three finite numbers (m)", (None, 3))
    if times is None:
        labels = np.arange(len(x), dtype=float)
    else:
        labels = _args.floats(
            times, "times", f"{len(x)} finite times (s), one per target", (len(x),)
        )
    off = np.abs(robot.on_surface(x))
    if len(x) and float(off.max()) > 1e-9:
        k = int(np.argmax(off))
        raise InputError.at(
            "path", f"the point at t = {labels[k]:g} s lies {off[k]:.3g} m off the surface"
        )
    q_rest = robot.q0
    if rest is not None:
        q_rest = _args.floats(rest, "rest", f"{len(robot.q0)} finite joint values", robot.q0.shape)
    q = q_rest.copy()
    out = np.empty((len(x), len(q)))
    for i, target in enumerate(x):
        q = _solve_one(robot.model, target, q, q_rest, float(labels[i]))
        out[i] = q
    return out


def _solve_one(
    model: _core.RigidBodyModel,
    target: np.ndarray,
    q: np.ndarray,
    rest: np.ndarray,
    t: float,
    free: Sequence[int] | None = None,
) -> np.ndarray:
    """Gauss-Newton on ``p(q) = target`` from ``q``, with the pull toward
    ``rest`` in the null space of the tip's Jacobian; a step that does not
    reduce the distance is halved (up to 30 times). Only the joints ``free``
    (indices into ``q``; default all) move: a robot's arm on a base held where
    its path puts it."""
    q = q.copy()
    cols = np.arange(len(q)) if free is None else np.asarray(free, dtype=int)
    err = target - model.tip_position(q)
    for _ in range(MAX_ITERATIONS):
        jac = model.tip_jacobian(q)[:, cols]
        pinv = np.linalg.pinv(jac, rcond=1e-10)
        null = np.zeros(len(q))
        null[cols] = (np.eye(len(cols)) - pinv @ jac) @ (rest - q)[cols]
        step = null.copy()
        step[cols] += pinv @ err
        dist = float(np.linalg.norm(err))
        for _halving in range(30):
            trial = q + step
            trial_err = target - model.tip_position(trial)
            if float(np.linalg.norm(trial_err)) <= max(dist, POSITION_TOL):
                break
            step = step / 2.0
        else:
            break
        q, err = trial, trial_err
        if float(np.linalg.norm(err)) < POSITION_TOL and float(np.linalg.norm(null)) < 1e-10:
            return q
    residual = float(np.linalg.norm(err))
    if residual < 1e-10:
        # the tip is on the target; the posture's pull has not fully settled
        return q
    raise InputError.at(
        "path",
        f"the point {target.tolist()} at t = {t:g} s is out of reach: the tip stays "
        f"{residual:.3g} m from it",
    )


def tool_positions(
    model: Config | PlantConfig, path: ToolPath, times: Sequence[float]
) -> np.ndarray:
    """The path's points (m, one row per time) at ``times`` (s)."""
    _check_path(path)
    robot = _robot(model)
    return _tool_positions(robot, path, _args.floats(times, "times", "finite times (s)", (None,)))


def _check_path(path: object) -> None:
    if not isinstance(path, (Circle, Line, Points)):
        raise InputError.at(
            "path", f"expected a Circle, a Line or Points (motionforce.toolpath), got {shown(path)}"
        )


def _tool_positions(robot: _Robot, path: ToolPath, t: np.ndarray) -> np.ndarray:
    _check_path(path)
    # the surface's normal where the tip starts: a circle's plane by default
    return path.positions(t, robot.normal(robot.model.tip_position(robot.q0)))


def tool_path_reference(
    model: Config | PlantConfig,
    path: ToolPath,
    times: Sequence[float],
    lambda_d: Sequence[float] | None = None,
    rest: Sequence[float] | None = None,
) -> Reference:
    """The joint reference ``q1_d(t)`` (the plant's tracked joints, in the order of ``q``)
    that moves the tool along ``path`` on the surface: the inverse kinematics of
    :func:`inverse_kinematics` at ``times`` (s, strictly increasing, at least 2)
    as a ``table`` reference, with ``lambda_d`` (N; default
    :class:`~motionforce.Reference`'s). Raises :class:`InputError` naming the
    time and the residual of a point off the surface or out of reach."""
    _check_path(path)
    t = _times(times, "times", 2)
    if lambda_d is not None:
        lambda_d = _args.floats(lambda_d, "lambda_d", "finite numbers (N)", (None,)).tolist()
    robot = _robot(model)
    q = _inverse_kinematics(robot, _tool_positions(robot, path, t), t, rest)
    values = q[:, robot.tracked]
    ref = Reference(kind="table", times=t.tolist(), values=values.tolist())
    if lambda_d is not None:
        ref.lambda_d = [float(v) for v in lambda_d]
    return ref
