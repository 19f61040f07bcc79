"""Configuration as typed dataclasses, loadable from and savable to TOML.

The schema is the Rust core's (``rust/config.rs``): the same keys, nested the
same way, so a TOML file, a :class:`Config` and the JSON the core receives are
three views of one thing. The defaults here are the paper's section V-A
scenario (``paper-holonomic``); validation of values happens once, in the core,
and every error names the dotted key path.

Units are SI throughout: s, rad, m, kg, N, N m.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import re
import sys
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import numpy as np
import tomli_w

from . import _core
from ._files import atomic_open, check_writable, read_text
from .errors import ConfigError

__all__ = [
    "NONHOLONOMIC",
    "Config",
    "Controller",
    "Disturbance",
    "PlantConfig",
    "Reference",
    "Schedule",
    "KnifeEdge",
    "NLinkArm",
    "PythonPlant",
    "Trolley",
    "TwoLinkCircle",
    "PLANTS",
]


SIGNALS: tuple[str, ...] = ("t", *_core.SIGNAL_NAMES)
"""The recorded signals, in the order :meth:`Result.save` writes them."""


@dataclass
class Schedule:
    """A positive gain schedule ``max(scale * shape(t), floor)`` for delta(t) or sigma(t)."""

    kind: str = "inverse-power"
    """``inverse-power``: scale/(1+t)^exponent (paper: exponent 2);
    ``exponential``: scale*exp(-rate t); ``constant``: scale."""
    scale: float = 1.0
    """Value at t = 0 (dimensionless for sigma; N m for delta). Default 1."""
    exponent: float = 2.0
    """Exponent of ``inverse-power``; > 1 keeps the integral finite. Default 2."""
    rate: float = 1.0
    """Decay rate of ``exponential`` (1/s). Default 1."""
    floor: float = 0.0
    """Lower bound; > 0 removes chattering, giving ultimate boundedness (Remark 1). Default 0."""


@dataclass
class TwoLinkCircle:
    """The paper's two-link arm (section V-A) with its end effector on a circle of
    radius ``r`` about the first joint. The circle fixes the elbow angle q2.

    Joint angles: ``q1`` from the horizontal, ``q2`` relative to link 1; ``p`` is the
    tip's position from the first joint. Constraint ``h(q) = l1^2 + l2^2 + 2 l1 l2 cos
    q2 - r^2 = |p|^2 - r^2`` (m^2), ``J = [0, -2 l1 l2 sin q2]`` (m^2/rad; ``[0, -2]``
    on the paper's circle, where ``q2 = pi/2``). ``f = J^T lambda`` is the constraint's
    force on the arm, so ``lambda`` is in N/m and the force on the tip is ``2 lambda
    p``, away from the centre for ``lambda > 0``: the paper's ``lambda_d = 10`` is a
    radial push of 28.3 N (docs/conventions.md)."""

    kind: str = "two-link-circle"
    m1: float = 1.0
    """Mass of link 1 (kg). Default 1."""
    m2: float = 2.0
    """Mass of link 2 (kg). Default 2."""
    l1: float = 1.0
    """Length of link 1 (m). Default 1."""
    l2: float = 1.0
    """Length of link 2 (m). Default 1."""
    r: float = math.sqrt(2.0)
    """Radius of the circle (m). Default sqrt(2), which holds q2 at pi/2."""
    g: float = 9.8
    """Gravitational acceleration (m/s^2). Default 9.8."""
    q0: list[float] = field(default_factory=lambda: [1.0, math.pi / 2])
    """Initial joint angles (rad), on the constraint. Default [1, pi/2] (erratum 1:
    the paper prints [1, 0], which is off the circle)."""
    qdot0: list[float] = field(default_factory=lambda: [0.0, 0.0])
    """Initial joint velocities (rad/s), on the constraint (q2' = 0). Default 0."""


@dataclass
class Trolley:
    """The paper's wheeled trolley (section V-B): q = [x, y, theta], it cannot slide
    sideways (x' cos theta + y' sin theta = 0); outputs z = [y, theta]. Torques
    tau1, tau2 of the two wheel motors. Nonholonomic: no force control.

    No ``h``: the constraint is ``J q' = 0`` with ``J = [cos theta, sin theta, 0]``, and
    ``lambda`` (N) is the ground's sideways force on the trolley, ``lambda (cos theta,
    sin theta)`` (``f = J^T lambda`` on the trolley; docs/conventions.md)."""

    kind: str = "trolley"
    m: float = 0.5
    """Mass (kg). Default 0.5."""
    inertia: float = 0.5
    """Moment of inertia about the vertical axis (kg m^2). Default 0.5."""
    wheel_radius: float = 1.0
    """Wheel radius P (m). Default 1."""
    half_width: float = 1.0
    """Half the distance between the wheels, L (m). Default 1."""
    q0: list[float] = field(default_factory=lambda: [0.0, 4.0, 0.785])
    """Initial [x, y, theta] (m, m, rad). Default [0, 4, 0.785]."""
    qdot0: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """Initial velocities, on the constraint. Default 0."""


@dataclass
class KnifeEdge:
    """A knife edge on the plane: q = [x, y, phi], it moves only along its heading
    (x' sin phi - y' cos phi = 0); outputs z = [x, phi]; inputs: a force along the
    heading (N) and a torque (N m).

    No ``h``: the constraint is ``J q' = 0`` with ``J = [sin phi, -cos phi, 0]``, and
    ``lambda`` (N) is the plane's sideways force on the edge, ``lambda (sin phi, -cos
    phi)`` (``f = J^T lambda`` on the edge; docs/conventions.md)."""

    kind: str = "knife-edge"
    m: float = 1.0
    """Mass (kg). Default 1."""
    inertia: float = 0.2
    """Moment of inertia about the contact point (kg m^2). Default 0.2."""
    q0: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.3])
    """Initial [x, y, phi] (m, m, rad). Default [0, 0, 0.3]."""
    qdot0: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """Initial velocities, on the constraint. Default 0."""


@dataclass
class NLinkArm:
    """An n-link planar arm (2 to 100 links) in a vertical plane, point masses at the
    link ends, its end effector held on a line or a circle. Tracked: the first n-1
    joints; the last follows from the constraint. Up to six links the core's sizes
    are fixed at compile time (the fastest path); beyond, they are chosen at run
    time (docs/performance.md compares the two).

    Joint angles relative, each to the previous link (``q1`` from the x axis); ``p`` is
    the end effector's position from the base, ``J_p`` its 2 x n Jacobian. A line:
    ``h = n . p - offset`` (m) with ``n = (cos normal_angle, sin normal_angle)``, ``J =
    n^T J_p``, ``lambda`` in N, the force on the tip ``lambda n`` (on the wall ``x =
    offset``, reached from ``x < offset``, ``lambda_d = -5`` presses with 5 N). A circle:
    ``h = |p - center|^2 - radius^2`` (m^2), ``J = 2 (p - center)^T J_p``, ``lambda`` in
    N/m, the force on the tip ``2 lambda (p - center)``. ``f = J^T lambda`` is the
    constraint's force on the arm (docs/conventions.md)."""

    kind: str = "n-link-arm"
    masses: list[float] = field(default_factory=lambda: [1.0, 1.0, 1.0])
    """Point mass at the end of each link (kg); n entries."""
    lengths: list[float] = field(default_factory=lambda: [0.6, 0.6, 0.6])
    """Link lengths (m); n entries."""
    g: float = 9.8
    """Gravitational acceleration (m/s^2), along -y. Default 9.8."""
    curve: str = "line"
    """``line`` (n . p = offset) or ``circle`` (|p - center| = radius). Default ``line``."""
    normal_angle: float = 0.0
    """Line: direction of its normal (rad). Default 0 (a vertical wall)."""
    offset: float = 1.2
    """Line: signed distance from the base (m). Default 1.2."""
    center: list[float] = field(default_factory=lambda: [0.0, 0.0])
    """Circle: centre (m)."""
    radius: float = 1.0
    """Circle: radius (m). Default 1."""
    q0: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """Initial joint angles (rad), on the constraint."""
    qdot0: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """Initial joint velocities (rad/s), on the constraint."""


Callback = Callable[..., Any]


@dataclass
class PythonPlant:
    """A plant written in Python: callbacks returning numpy arrays, run by the
    library's controllers, integrators, loop modes, Simulator and results.

    Every plant gives ``D(q)`` (n x n), ``C(q, qd)`` (n x n), ``G(q)`` (n), ``B(q)``
    (n x m) and ``J(q)`` (l x n). A holonomic plant (``holonomic=True``: m = n, the
    contact force controlled) orders ``q = (q1, q2)`` with ``q1`` the first n - l
    coordinates and gives ``L(q1)`` (n x (n-l), ``q' = L q1'``, ``J L = 0``) and
    either ``v(q1)`` (``q2``, l entries) or ``h(q)`` (l entries, solved for ``q2`` by
    Newton from the last solution). A nonholonomic plant (m = n - l) gives ``H(q)``
    (n x (n-l), ``q' = H z'``, ``J H = 0``) and its outputs ``z(q)`` (n - l).
    ``Ldot(q1, q1d)`` or ``Hdot(q, qd)`` may be given; where not, they are central
    differences of ``L`` or ``H`` along the motion with relative step ``fd_step``
    (error about ``fd_step**2`` relative to the second derivative; default 1e-6).
    At construction the plant is checked at its initial state and a few states near
    it: shapes, ``D`` symmetric positive definite, ``J L = 0`` or ``J H = 0``.
    Sizes: 2 <= n <= 1000 and 1 <= l < n.

    Python plants are built in Python, so they cannot come from a TOML file; their
    other fields (``n``, ``l``, ``q0``, ...) do go to the core.
    """

    kind: str = "python"
    n: int = 2
    """Generalized coordinates."""
    l: int = 1  # noqa: E741 - the paper's name for the number of constraints
    """Constraints."""
    holonomic: bool = True
    q0: list[float] = field(default_factory=list)
    """Initial q, on the constraint."""
    qdot0: list[float] = field(default_factory=list)
    """Initial q', on the constraint."""
    fd_step: float = 1e-6
    """Relative step of the central differences of L or H. Default 1e-6."""
    D: Callback | None = field(default=None, metadata={"callback": True})
    C: Callback | None = field(default=None, metadata={"callback": True})
    G: Callback | None = field(default=None, metadata={"callback": True})
    B: Callback | None = field(default=None, metadata={"callback": True})
    J: Callback | None = field(default=None, metadata={"callback": True})
    L: Callback | None = field(default=None, metadata={"callback": True})
    Ldot: Callback | None = field(default=None, metadata={"callback": True})
    v: Callback | None = field(default=None, metadata={"callback": True})
    h: Callback | None = field(default=None, metadata={"callback": True})
    H: Callback | None = field(default=None, metadata={"callback": True})
    Hdot: Callback | None = field(default=None, metadata={"callback": True})
    z: Callback | None = field(default=None, metadata={"callback": True})

    def to_core(self) -> dict[str, Any]:
        """The fields the core reads (the callbacks stay here)."""
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if not f.metadata.get("callback")
        }


PlantConfig = TwoLinkCircle | Trolley | KnifeEdge | NLinkArm | PythonPlant
"""Any plant configuration; the ``kind`` key selects the class."""

PLANTS: dict[str, type] = {
    "two-link-circle": TwoLinkCircle,
    "trolley": Trolley,
    "knife-edge": KnifeEdge,
    "n-link-arm": NLinkArm,
}
"""Plant configuration classes by ``kind``."""

NONHOLONOMIC = frozenset({"trolley", "knife-edge"})
"""The built-in plant kinds with a nonholonomic constraint."""


@dataclass
class Controller:
    """The motion/force controller. Defaults: the paper's (15)-(16) for the arm."""

    law: str = "adaptive"
    """``robust`` (7)/(14), ``adaptive`` (15)-(16)/(20)-(21), ``computed-torque``
    (exact model), ``pd`` (7 without its robust term). Default ``adaptive``."""
    K: list[list[float]] = field(default_factory=lambda: [[1.0, 0.0], [0.0, 1.0]])
    """Gain K, n x n, positive definite (N m s/rad). Default identity."""
    K_z: list[list[float]] = field(default_factory=list)
    """Optional reduced gain K_z, (n-l) x (n-l), positive definite, used in place of
    W^T K W (W = L or H): the command becomes -W^+ (K_z s + robust term). Default
    empty: K as the paper writes it."""
    rho: list[float] = field(default_factory=lambda: [5.0])
    """rho (1/s), one per tracked coordinate, > 0. Default [5]."""
    bounds: list[float] = field(default_factory=lambda: [0.0] * 5)
    """Bounds c1..c5 of Property 2 for the robust law (kg m^2, kg m^2/s, kg m^2,
    N m, N m). For the adaptive law, the true bounds, used only to record V (with
    c_tilde = c_hat - c) and delta_bar for the Theorem 3/4 check; the law never reads
    them. Default zeros (for the adaptive law: unknown, V is the printed (18))."""
    gamma: list[float] = field(default_factory=lambda: [0.1] * 5)
    """Adaptation gains gamma_1..gamma_5 > 0 for the adaptive law. Default 0.1."""
    c_hat0: list[float] = field(default_factory=lambda: [0.0] * 5)
    """Initial estimates c_hat_1..c_hat_5. Default 0."""
    K_lambda: list[float] = field(default_factory=lambda: [0.1])
    """Proportional force gains, one per constraint, > -1. Default [0.1]."""
    K_I: list[float] = field(default_factory=lambda: [1.0])
    """Integral force gains (1/s), one per constraint, >= 0. Default [1]."""
    delta: Schedule = field(default_factory=Schedule)
    """delta(t) (N m). Default 1/(1+t)^2."""
    sigma: Schedule = field(default_factory=Schedule)
    """sigma(t) (1/s) of the adaptation law. Default 1/(1+t)^2."""


@dataclass
class Reference:
    """The desired trajectory of the tracked coordinates and the desired force."""

    kind: str = "sinusoid"
    """``sinusoid``: offset + amplitude sin(omega t + phase); ``constant``: offset;
    ``table``: natural cubic spline through (times, values). Default ``sinusoid``."""
    amplitude: list[float] = field(default_factory=lambda: [1.0])
    """Sinusoid amplitude (rad or m), per tracked coordinate. Default [1]."""
    omega: list[float] = field(default_factory=lambda: [1.0])
    """Sinusoid angular frequency (rad/s). Default [1]."""
    phase: list[float] = field(default_factory=lambda: [0.0])
    """Sinusoid phase (rad). Default [0]."""
    offset: list[float] = field(default_factory=lambda: [0.0])
    """Offset, or the set point of ``constant``. Default [0]."""
    times: list[float] = field(default_factory=list)
    """Table sample times (s), strictly increasing."""
    values: list[list[float]] = field(default_factory=list)
    """Table rows, one per time, one column per tracked coordinate."""
    lambda_d: list[float] = field(default_factory=lambda: [10.0])
    """Desired multiplier lambda_d (N), one per constraint. Default [10]."""


@dataclass
class Disturbance:
    """The external disturbance d(t) of (1). The paper's scenarios use none."""

    kind: str = "none"
    """``none``, ``constant`` (= amplitude), ``sinusoid``, or ``random`` (a seeded
    multisine bounded by amplitude). Default ``none``."""
    amplitude: list[float] = field(default_factory=list)
    """Amplitude per generalized coordinate (N or N m)."""
    omega: list[float] = field(default_factory=list)
    """Sinusoid angular frequency (rad/s) per coordinate."""
    phase: list[float] = field(default_factory=list)
    """Sinusoid phase (rad) per coordinate."""
    max_omega: float = 10.0
    """Random: highest angular frequency (rad/s). Default 10."""
    components: int = 8
    """Random: sinusoids per coordinate. Default 8."""
    seed: int = 0
    """Random: seed. Default 0."""


@dataclass
class Config:
    """A whole simulation. Defaults: the paper's section V-A scenario."""

    duration: float = 30.0
    """Simulated time (s), a whole number of steps. Default 30."""
    dt: float = 1e-4
    """Integration step (continuous) or plant substep (sampled), s. Default 1e-4. In
    continuous mode the robust term's gain needs ``G dt / lambda_min(D_W)`` within the
    integrator's stability limit (a :class:`~motionforce.StiffnessWarning` says when
    it is not, and which ``dt`` would do; docs/theory.md)."""
    mode: str = "continuous"
    """``continuous`` (controller inside the ODE, exact algebraic force loop: the
    controller reads the force its own torque produces) or ``sampled`` (zero-order
    hold at ``control_period``: at ``t_k`` the controller reads ``lambda(t_k-)``, the
    force under the torque held over the previous period, zero torque before the
    start, and the result's ``lam`` is ``lambda(t_k+)`` under the new torque; see
    docs/conventions.md). Default ``continuous``."""
    control_period: float = 1e-3
    """Control period (s) in sampled mode, a multiple of dt. Default 1e-3."""
    integrator: str = "rk4"
    """``euler``, ``semi-implicit-euler`` or ``rk4``. Default ``rk4``."""
    record_every: int = 10
    """Record every k-th step, and always the last instant: steps of ``dt`` in
    continuous mode, control periods in sampled mode (10 is every 1 ms at ``dt =
    1e-4``, every 10 ms at a 1 kHz control period). Default 10."""
    signals: list[str] = field(default_factory=lambda: list(SIGNALS[1:]))
    """The signals to record besides ``t``, by their :class:`Result` names. Those left
    out are neither stored nor computed: ``["q", "tau", "lam"]`` records a long run in a
    fraction of the memory and time. Default: all of them."""
    max_state: float = 1e6
    """A run whose state exceeds this in any component stops as diverged. Default 1e6."""
    plant: PlantConfig = field(default_factory=TwoLinkCircle)
    controller: Controller = field(default_factory=Controller)
    reference: Reference = field(default_factory=Reference)
    disturbance: Disturbance = field(default_factory=Disturbance)

    # -- conversions -------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The configuration as nested plain dicts and lists (a Python plant's
        callbacks stay out)."""
        data = _plain(self)
        if isinstance(self.plant, PythonPlant):
            data["plant"] = self.plant.to_core()
        return data

    def to_json(self) -> str:
        """The JSON the Rust core reads. JSON has no NaN or infinity, so a
        non-finite number is refused here, naming its key."""
        data = self.to_dict()
        try:
            return json.dumps(data, allow_nan=False)
        except ValueError:
            _check_finite(data, "")  # raises, naming the key
            raise

    def to_toml(self) -> str:
        """The configuration as TOML text."""
        return tomli_w.dumps(self.to_dict())

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Config:
        """A configuration from nested dicts; missing keys take their defaults,
        unknown keys and wrong types raise :class:`ConfigError` naming the key."""
        return _build(cls, data, "")

    @classmethod
    def from_toml(cls, text: str, source: str = "<toml>") -> Config:
        """A configuration from TOML text; errors name the key and its line in
        ``source``."""
        try:
            data = tomllib.loads(text)
        except ValueError as exc:  # TOMLDecodeError, or an integer of over 4300 digits
            raise ConfigError.at("toml", f"{source}: {exc}") from None
        except RecursionError:
            # tomllib recurses once per level of nested arrays and tables
            raise ConfigError.at("toml", f"{source}: nested too deeply to read") from None
        try:
            return cls.from_dict(data)
        except ConfigError as err:
            raise with_line(err, text, source) from None
        except RecursionError:
            raise ConfigError.at("toml", f"{source}: nested too deeply to read") from None

    @classmethod
    def load(cls, path: str | Path) -> Config:
        """Reads a TOML file. A file that cannot be read (missing, a directory,
        unreadable, not UTF-8) raises :class:`FileError`; its content,
        :class:`ConfigError` naming the key and its line."""
        return load_toml_file(path)[0]

    def save(self, path: str | Path) -> Path:
        """Writes the configuration as TOML, atomically (an interrupted save leaves
        the old file as it was); returns the path."""
        text = self.to_toml()
        path = check_writable(path)
        with atomic_open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    @property
    def holonomic(self) -> bool:
        """Whether the plant's constraint is holonomic (its force is controlled)."""
        if isinstance(self.plant, PythonPlant):
            return self.plant.holonomic
        return self.plant.kind not in NONHOLONOMIC

    def python_plant(self) -> PythonPlant | None:
        """The plant, if it is written in Python (its callbacks go to the core
        beside the JSON)."""
        return self.plant if isinstance(self.plant, PythonPlant) else None

    def validate(self) -> Config:
        """Checks every value in the core, without running; returns ``self``."""
        _core.validate(self.to_json())
        return self

    def replace(self, **changes: Any) -> Config:
        """A deep copy with top-level fields replaced (editing the copy's nested
        tables leaves ``self`` alone)."""
        return dataclasses.replace(copy.deepcopy(self), **changes)

    def with_value(self, key: str, value: Any) -> Config:
        """A copy with the dotted ``key`` (``controller.K_I``) set to ``value``."""
        python_plant = self.python_plant()
        if python_plant is not None:
            if key.startswith("plant."):
                raise ConfigError.at(key, "set a Python plant's fields on the PythonPlant")
            out = self.replace(plant=TwoLinkCircle()).with_value(key, value)
            out.plant = python_plant
            return out
        data = self.to_dict()
        parts = key.split(".")
        node = data
        for i, part in enumerate(parts[:-1]):
            child = node.get(part)
            if not isinstance(child, dict):
                raise ConfigError.at(".".join(parts[: i + 1]), "no such table")
            node = child
        if parts[-1] not in node:
            raise ConfigError.at(key, "no such key")
        node[parts[-1]] = value
        if parts == ["plant", "kind"]:
            data["plant"] = {"kind": value}
        return Config.from_dict(data)


_TABLE = re.compile(r"^\s*\[\s*([A-Za-z0-9_.-]+)\s*\]")
_KEY = re.compile(r"^\s*([A-Za-z0-9_-]+)\s*=")


def key_lines(text: str) -> dict[str, int]:
    """The line (1-based) of each table and key of a TOML text, by dotted path."""
    lines: dict[str, int] = {}
    table = ""
    for number, line in enumerate(text.splitlines(), 1):
        if m := _TABLE.match(line):
            table = m[1]
            lines.setdefault(table, number)
        elif m := _KEY.match(line):
            lines.setdefault(f"{table}.{m[1]}" if table else m[1], number)
    return lines


def locate(text: str, field: str) -> int | None:
    """The line of ``field`` (``controller.K[0][1]``) in a TOML text, or of the
    nearest enclosing key or table that is written there."""
    lines = key_lines(text)
    key = re.sub(r"\[\d+\]", "", field)
    while key:
        if key in lines:
            return lines[key]
        key = key.rpartition(".")[0]
    return None


def with_line(err: ConfigError, text: str, source: str) -> ConfigError:
    """``err`` with the file and line of its key appended, where they are known."""
    line = locate(text, err.field)
    if line is None:
        return err
    out = ConfigError.at(err.field, f"{err.reason} ({source}, line {line})")
    out.line = line
    return out


def load_toml_file(path: str | Path) -> tuple[Config, str]:
    """The configuration in the TOML file ``path`` and the file's text (for
    locating errors found later)."""
    text = read_text(path)
    return Config.from_toml(text, str(path)), text


_MAX_DEPTH = 32


def _depth(value: Any) -> int:
    """How deeply lists and tables nest in ``value`` (0 for a scalar), counted
    without recursion and only up to one past :data:`_MAX_DEPTH`."""
    depth, level = 0, [value]
    while depth <= _MAX_DEPTH:
        level = [
            child
            for v in level
            if isinstance(v, (list, dict))
            for child in (v.values() if isinstance(v, dict) else v)
        ]
        if not level:
            break
        depth += 1
    return depth


def parse_assignment(text: str) -> tuple[str, Any]:
    """``key=value`` with one TOML value on one line (``dt=1e-4``,
    ``controller.rho=[5.0]``, ``mode="sampled"``); a value that is not TOML counts
    as a plain string (``mode=sampled``). A line break in the value, a key that is
    not a dotted name, or lists nested more than 32 deep raise :class:`ConfigError`."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError.at(text if text.isprintable() else repr(text), "expected key=value")
    if not key.isprintable() or any(c.isspace() for c in key):
        raise ConfigError.at(repr(key), "not a key (a dotted name such as controller.K_I)")
    raw = raw.strip()
    if len(f"<{raw}>".splitlines()) > 1:
        raise ConfigError.at(key, "the value has a line break; give one TOML value on one line")
    try:
        parsed = tomllib.loads(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        return key, raw
    except ValueError as exc:  # an integer of over 4300 digits
        raise ConfigError.at(key, str(exc)) from None
    except RecursionError:
        raise ConfigError.at(key, f"nested more than {_MAX_DEPTH} deep") from None
    if set(parsed) != {"v"}:  # pragma: no cover - needs a line break, refused above
        raise ConfigError.at(key, f"{raw!r} is more than one TOML value")
    value = parsed["v"]
    if _depth(value) > _MAX_DEPTH:
        raise ConfigError.at(key, f"nested more than {_MAX_DEPTH} deep")
    return key, value


_FIELD_NAMES: dict[type, tuple[str, ...] | None] = {}


def _field_names(cls: type) -> tuple[str, ...] | None:
    """The field names of a dataclass ``cls``, ``None`` for any other type."""
    if cls not in _FIELD_NAMES:
        is_dc = dataclasses.is_dataclass(cls)
        _FIELD_NAMES[cls] = tuple(f.name for f in dataclasses.fields(cls)) if is_dc else None
    return _FIELD_NAMES[cls]


def _plain(value: Any) -> Any:
    """``value`` as nested plain dicts and lists, sharing nothing with it: what
    ``dataclasses.asdict`` returns for a configuration, without its deep copy of
    every number (a configuration holds only dataclasses, lists, numbers, strings
    and, in a Python plant, callables, which the caller replaces). numpy arrays
    and scalars, which users assign all the time, become lists and numbers."""
    if isinstance(value, list):
        return [_plain(item) for item in value]
    names = _field_names(type(value))
    if names is None:
        return _from_numpy(value)
    return {name: _plain(getattr(value, name)) for name in names}


def _from_numpy(value: Any) -> Any:
    """A numpy array as nested lists, a numpy scalar as the Python number (or
    bool, string) it holds; anything else as it is."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return [_plain(item) for item in value]
    return value


def _check_finite(value: Any, path: str) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        shown = "NaN" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        raise ConfigError.at(path, f"{shown}: must be finite")
    if isinstance(value, dict):
        for key, item in value.items():
            _check_finite(item, f"{path}.{key}" if path else key)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _check_finite(item, f"{path}[{i}]")


# -- building dataclasses from plain data -----------------------------------


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _coerce(value: Any, tp: Any, path: str) -> Any:
    value = _from_numpy(value)
    origin = typing.get_origin(tp)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError.at(path, f"expected a number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError.at(path, f"expected an integer, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError.at(path, f"expected a string, got {value!r}")
        return value
    if origin is list:
        (inner,) = typing.get_args(tp)
        if inner is float and isinstance(value, (int, float)) and not isinstance(value, bool):
            return [float(value)]
        if not isinstance(value, (list, tuple)):
            raise ConfigError.at(path, f"expected a list, got {value!r}")
        return [_coerce(v, inner, f"{path}[{i}]") for i, v in enumerate(value)]
    if origin in (Union, types.UnionType):
        # the plant: a tagged union, selected by its ``kind`` key
        members = typing.get_args(tp)
        if isinstance(value, members):
            return value
        if not isinstance(value, dict):
            raise ConfigError.at(path, f"expected a table, got {value!r}")
        kind = value.get("kind", "two-link-circle")
        if not isinstance(kind, str):
            raise ConfigError.at(f"{path}.kind", f"expected a string, got {kind!r}")
        if kind == "python":
            raise ConfigError.at(
                f"{path}.kind", "a Python plant is built in Python (motionforce.PythonPlant)"
            )
        if kind not in PLANTS:
            known = ", ".join(sorted(PLANTS))
            raise ConfigError.at(f"{path}.kind", f"unknown plant {kind!r}; known: {known}")
        return _build(PLANTS[kind], value, path)
    if dataclasses.is_dataclass(tp):
        if isinstance(value, typing.cast(type, tp)):
            return value
        if not isinstance(value, dict):
            raise ConfigError.at(path, f"expected a table, got {value!r}")
        return _build(tp, value, path)
    raise TypeError(f"unsupported type {_type_name(tp)} at {path}")


def _build(cls: Any, data: dict[str, Any], prefix: str) -> Any:
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    for key in data:
        if key not in names:
            where = f"{prefix}.{key}" if prefix else key
            raise ConfigError.at(where, f"unknown key; known: {', '.join(sorted(names))}")
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name in data:
            where = f"{prefix}.{f.name}" if prefix else f.name
            kwargs[f.name] = _coerce(data[f.name], hints[f.name], where)
    return cls(**kwargs)
