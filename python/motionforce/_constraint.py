"""A plant's constraint in numpy, for hosts outside the core: the names of its
coordinates, those that take a torque, ``h(q)`` and ``J(q)`` with the signs and units of
docs/conventions.md. The MuJoCo bridge converts the host's constraint force to
``lambda`` with ``J`` and records the residual with ``h``."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

import motionforce._core as _core

from .config import Config, TwoLinkCircle, rolling_base
from .errors import ConfigError

Array = npt.NDArray[np.float64]


def direction(v: Any, key: str = "plant.surface.normal") -> Array:
    """The unit vector along ``v``, a finite non-zero vector of any scale, by the
    core's ``direction`` (scaled by its largest entry first, so that
    ``[0, 0, 1e200]`` and ``[0, 0, 1e-200]`` neither overflow nor underflow in the
    norm); a zero or non-finite ``v`` is a ``ConfigError`` on ``key``."""
    unit = _core.direction(np.asarray(v, dtype=float).tolist())
    if unit is None:
        raise ConfigError.at(key, "must not be zero")
    return np.asarray(unit, dtype=float)


@dataclass(frozen=True)
class TwoLinkTerms:
    """The two-link arm on the circle of radius ``r`` about its first joint:
    ``h = l1^2 + l2^2 + 2 l1 l2 cos q2 - r^2`` (m^2), ``J = [0, -2 l1 l2 sin q2]``
    (m^2/rad), ``lambda`` in N/m. Both joints take a torque."""

    plant: TwoLinkCircle
    names: tuple[str, ...] = ("q1", "q2")
    inputs: tuple[int, ...] = (0, 1)

    def h(self, q: Array) -> Array:
        p = self.plant
        return np.array([p.l1**2 + p.l2**2 + 2 * p.l1 * p.l2 * np.cos(q[1]) - p.r**2])

    def jacobian(self, q: Array) -> Array:
        p = self.plant
        return np.array([[0.0, -2 * p.l1 * p.l2 * np.sin(q[1])]])


class UrdfTerms:
    """A URDF robot's tip on its surface: ``h`` is ``n . p - offset`` (m) for a
    plane, ``|p - center| - radius`` (m) for a sphere, ``p - position`` (m) for a
    point; ``J = dh/dp J_p`` with ``J_p`` the tip point's 3 x n Jacobian; ``lambda``
    in N. The coordinates are the moving joints in the order of ``q``
    (``joint_names``), each taking a torque.

    On a differential-drive base ``q`` starts with the planar root's ``x, y, theta``,
    which take none (``inputs`` are the others), and ``J`` ends with the three rolling
    rows ``J_n`` (``lambda_n`` in N, docs/guide/wheeled-base.md) under the surface's,
    if the tip holds one; ``h`` is the surface's alone (the rolling rows bound no
    position)."""

    def __init__(self, data: dict[str, Any]) -> None:
        # ``data`` is the configuration as the core reads it: ``robot:NAME`` resolved.
        plant = data["plant"]
        self.plant = plant
        self.names: tuple[str, ...] = tuple(_core.urdf_joint_names(data))
        n = len(self.names)
        self.rolling: Array | None = None
        if rolling_base(plant):
            # J_n's x, y coefficients are directions on the floor, turning with theta;
            # its other entries are constant: the core's rows at theta = 0, turned
            self.rolling = np.asarray(json.loads(_core.urdf_base(data))["rolling"], dtype=float)
        self.inputs: tuple[int, ...] = tuple(range(0 if self.rolling is None else 3, n))
        self.kind = "none"
        if not plant.get("tip"):
            return  # a base alone: no surface
        if self.rolling is None:
            self.model = _core.RigidBodyModel(
                plant["path"], plant["tip"], plant["point"], plant["gravity"], plant["locked"]
            )
        else:
            self.model = _core.urdf_robot(data)[0]  # with the planar root in front
        surface = dict(plant["surface"])
        self.kind = surface.get("kind", "plane")
        if self.kind == "plane":
            self.normal = direction(surface.get("normal", [0.0, 0.0, 1.0]))
            self.offset = float(surface.get("offset", 0.0))
        elif self.kind == "sphere":
            self.center = np.asarray(surface["center"], dtype=float)
            self.radius = float(surface["radius"])
        else:
            self.position = np.asarray(surface["position"], dtype=float)

    def h(self, q: Array) -> Array:
        if self.kind == "none":
            return np.zeros(0)
        p = self.model.tip_position(q)
        if self.kind == "plane":
            return np.array([self.normal @ p - self.offset])
        if self.kind == "sphere":
            return np.array([np.linalg.norm(p - self.center) - self.radius])
        return np.asarray(p - self.position, dtype=float)

    def jacobian(self, q: Array) -> Array:
        rows = [self._surface_jacobian(q)] if self.kind != "none" else []
        if self.rolling is not None:
            c, s = math.cos(q[2]), math.sin(q[2])
            rolling = self.rolling.copy()
            rolling[:, :2] = self.rolling[:, :2] @ np.array([[c, s], [-s, c]])
            rows.append(rolling)
        return np.vstack(rows)

    def _surface_jacobian(self, q: Array) -> Array:
        jp = self.model.tip_jacobian(q)
        if self.kind == "plane":
            return np.asarray(self.normal @ jp, dtype=float)[None, :]
        if self.kind == "sphere":
            w = self.model.tip_position(q) - self.center
            return np.asarray((w / np.linalg.norm(w)) @ jp, dtype=float)[None, :]
        return np.asarray(jp, dtype=float)


ConstraintTerms = TwoLinkTerms | UrdfTerms

SUPPORTED = ("two-link-circle", "urdf")
"""The plant kinds whose constraint is written out here."""


def terms_for(config: Config) -> ConstraintTerms:
    """The constraint of ``config``'s plant; :class:`ConfigError` for a kind not
    in :data:`SUPPORTED` (its inputs must be joint torques: on every coordinate, or
    on all but a rolling base's ``x, y, theta``)."""
    plant = config.plant
    kind = getattr(plant, "kind", "python")
    if isinstance(plant, TwoLinkCircle):
        return TwoLinkTerms(plant)
    if kind == "urdf":
        data = config._for_core()
        _core.validate(data)
        return UrdfTerms(data)
    raise ConfigError.at(
        "plant.kind",
        f"{kind!r}: a host bridge knows the constraint of {', '.join(SUPPORTED)} plants",
    )
