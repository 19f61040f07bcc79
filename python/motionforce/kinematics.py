"""A URDF robot's rigid-body terms and tip kinematics, on the core's model: the
same ``D``, ``C``, ``G`` and tip point as a plant of ``kind = "urdf"``, and the
call that puts the tip on a surface for a plant's ``q0``.

>>> import motionforce as mf
>>> robot = mf.RigidBodyModel("robot:ur5", tip="tool0")  # doctest: +SKIP
>>> table = {"kind": "plane", "normal": [0, 0, 1], "offset": 0.3}
>>> q0 = robot.place([0.0, -1.3, 1.6, -1.87, -1.57, 0.0], table)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

import motionforce._core as _core

from . import _args
from .config import PLANTS, Config, shown
from .errors import ConfigError, InputError

__all__ = ["JointLimit", "RigidBodyModel"]


@dataclass(frozen=True)
class JointLimit:
    """A joint's ``<limit>`` in its URDF file: ``position`` the range
    ``(lower, upper)`` (rad or m; ``None`` for a continuous joint or a
    ``<limit>`` without ``lower < upper``), ``velocity`` the largest speed
    ``|q'|`` (rad/s or m/s; ``None`` where the file gives none)."""

    position: tuple[float, float] | None
    velocity: float | None


def _renamed(e: ConfigError) -> ConfigError:
    """The core's error of the plant key ``plant.X`` as the error of this class's
    argument ``X`` (``plant.q0`` is ``q_guess``)."""
    field = e.field
    if not field.startswith("plant."):
        return e
    arg = field.removeprefix("plant.")
    arg = "q_guess" + arg.removeprefix("q0") if arg.startswith("q0") else arg
    reason = str(e).removeprefix(f"{field}: ")
    return ConfigError.at(arg, reason)


class RigidBodyModel:
    """A fixed-base robot read from a URDF file, with the point ``point`` (m, in
    the frame of ``tip``, a link or joint; default its origin) as its tip.

    ``path`` is a file or ``robot:NAME``, a robot of example-robot-data
    (:mod:`motionforce.robots`). ``locked`` maps joints held fixed to their
    values (rad or m); ``gravity`` is in the base frame (m/s², default
    ``(0, 0, -9.81)``); ``payload`` is a point mass (kg, default 0) at the tip
    point. These are the keys of a ``urdf`` plant of the same names, and the
    terms are that plant's: ``q`` is the moving joints in the order of
    :attr:`joint_names`. Raises :class:`ConfigError` naming the argument, or
    :class:`FileError` for a file that cannot be read."""

    def __init__(
        self,
        path: str,
        tip: str,
        point: Sequence[float] | None = None,
        gravity: Sequence[float] | None = None,
        locked: Mapping[str, float] | None = None,
        payload: float = 0.0,
    ) -> None:
        if not isinstance(path, str) or not path:
            raise ConfigError.at("path", f"{shown(path)}: names no URDF file or robot:NAME")
        if not isinstance(tip, str) or not tip:
            raise ConfigError.at("tip", f"{shown(tip)}: names no link")
        if locked is not None and not (
            isinstance(locked, Mapping) and all(isinstance(k, str) for k in locked)
        ):
            raise ConfigError.at("locked", f"{shown(locked)}: expected a table of joint = value")
        payload = _args.number(payload, "payload", "kg", least=0.0)
        self._keys: dict[str, Any] = {"path": path, "tip": tip, "payload": payload}
        if point is not None:
            self._keys["point"] = _args.floats(point, "point", "3 numbers (m)", (3,)).tolist()
        if gravity is not None:
            self._keys["gravity"] = _args.floats(gravity, "gravity", "3 numbers (m/s^2)", (3,))
            self._keys["gravity"] = self._keys["gravity"].tolist()
        if locked:
            self._keys["locked"] = dict(locked)
        if path.startswith("robot:"):
            from . import robots

            file = str(robots.path(path.removeprefix("robot:")))
        else:
            file = path
        try:
            self._model = _core.RigidBodyModel(
                file,
                tip,
                point=self._keys.get("point"),
                gravity=self._keys.get("gravity"),
                locked=self._keys.get("locked"),
                payload=payload,
            )
        except ConfigError as e:
            if e.field != "urdf_path":
                raise
            raise ConfigError.at("path", str(e).removeprefix("urdf_path: ")) from None
        self._nq = self._model.nq

    def __repr__(self) -> str:
        return f"RigidBodyModel({self._keys['path']!r}, tip={self._keys['tip']!r})"

    @property
    def joint_names(self) -> list[str]:
        """The moving joints' names, in the order of ``q``."""
        return self._model.joint_names

    @property
    def nq(self) -> int:
        """The number of moving joints."""
        return self._nq

    @property
    def limits(self) -> dict[str, JointLimit]:
        """Each moving joint's :class:`JointLimit` from the file, by name, in the
        order of ``q``."""
        return {
            name: JointLimit(position, velocity)
            for name, (position, velocity) in zip(
                self._model.joint_names, self._model.limits, strict=True
            )
        }

    def _q(self, q: Any, name: str = "q") -> np.ndarray:
        unit = "rad or m" if name != "qdot" else "rad/s or m/s"
        return _args.floats(q, name, f"{self._nq} finite joint values ({unit})", (self._nq,))

    def tip_position(self, q: Any) -> np.ndarray:
        """The tip point's position (m) in the base frame at ``q``, 3 entries."""
        return self._model.tip_position(self._q(q))

    def tip_jacobian(self, q: Any) -> np.ndarray:
        """The tip point's linear Jacobian ``dp/dq`` in the base frame at ``q``, 3 x n."""
        return self._model.tip_jacobian(self._q(q))

    def D(self, q: Any) -> np.ndarray:  # noqa: N802 (the paper's name)
        """The inertia matrix ``D(q)``, n x n (kg m² for revolute joints)."""
        return self._model.inertia(self._q(q))

    def C(self, q: Any, qdot: Any) -> np.ndarray:  # noqa: N802 (the paper's name)
        """The Coriolis matrix ``C(q, q')``, n x n, with ``D' - 2C`` skew-symmetric
        (Pinocchio's ``computeCoriolisMatrix``)."""
        return self._model.coriolis(self._q(q), self._q(qdot, "qdot"))

    def G(self, q: Any) -> np.ndarray:  # noqa: N802 (the paper's name)
        """The gravity torque ``G(q)`` (N m or N), n entries."""
        return self._model.gravity_torque(self._q(q))

    def place(
        self, q_guess: Any, surface: Mapping[str, Any], dependent: Sequence[str] | None = None
    ) -> np.ndarray:
        """A ``q0`` with the tip on ``surface`` (a ``plant.surface`` table: a
        plane ``normal``/``offset``, a sphere ``center``/``radius`` or a point
        ``position``, in m): ``q_guess``'s tracked joints kept and the
        ``dependent`` joints (by name; default the ``urdf`` plant's rule at
        ``q_guess``, the joints that move the tip most across the surface)
        solved for by the plant's own Newton from ``q_guess``. All joints, in
        the order of ``q``, ready as that plant's ``q0`` (with the same
        ``dependent``). Raises :class:`ConfigError` naming ``surface`` with how
        far (m) the tip is off it at ``q_guess`` when the dependent joints do not
        bring it there, or naming the argument that is wrong."""
        q = self._q(q_guess, "q_guess")
        if not isinstance(surface, Mapping):
            raise ConfigError.at(
                "surface", f"{shown(surface)}: expected a table such as plant.surface"
            )
        keys = dict(self._keys, surface=dict(surface), q0=q.tolist(), qdot0=[0.0] * self._nq)
        if dependent is not None:
            if isinstance(dependent, str) or not isinstance(dependent, Sequence):
                raise ConfigError.at("dependent", f"{shown(dependent)}: expected joint names")
            keys["dependent"] = list(dependent)
        try:
            plant = PLANTS["urdf"](**keys)
            return np.asarray(_core.urdf_place(Config(plant=plant)._for_core()), dtype=float)
        except ConfigError as e:
            raise _renamed(e) from None

    def plane_at(self, q: Any, normal: Sequence[float] = (0.0, 0.0, 1.0)) -> dict[str, Any]:
        """The plane through the tip point at ``q`` with ``normal`` (any finite
        non-zero length; default the base frame's z axis), as a ``plant.surface``
        table ``{"kind": "plane", "normal": unit normal, "offset": m}``."""
        n = _args.floats(normal, "normal", "3 finite numbers", (3,))
        unit = _core.direction(n.tolist())
        if unit is None:
            raise InputError.at("normal", "must not be zero")
        p = self.tip_position(q)
        return {"kind": "plane", "normal": list(unit), "offset": float(np.dot(unit, p))}
