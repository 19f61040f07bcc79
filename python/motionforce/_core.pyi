"""The Rust core (built by maturin from rust/py/). Hand-written; checked against
the built module with ``python -m mypy.stubtest motionforce._core``."""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeAlias, final

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base

__all__ = [
    "ROBOTS",
    "ROBOTS_ENV",
    "TOML_MAX_BYTES",
    "TOML_MAX_DEPTH",
    "TOML_MAX_KEY_PARTS",
    "URDF_MAX_BYTES",
    "Controller",
    "RigidBodyModel",
    "Simulator",
    "__version__",
    "check_config",
    "check_toml_values",
    "config_json",
    "config_toml",
    "direction",
    "estimate_bounds",
    "plant_schemas",
    "robot_path",
    "robots_folder",
    "signal_schemas",
    "table_schemas",
    "tagged_schemas",
    "simulate",
    "simulate_many",
    "toml_line",
    "toml_loads",
    "toml_value",
    "urdf_joint_names",
    "urdf_base",
    "urdf_joints",
    "urdf_notes",
    "urdf_place",
    "urdf_robot",
    "urdf_start",
    "validate",
]
__version__: str

_Array: TypeAlias = npt.NDArray[np.float64]
_ArrayLike: TypeAlias = npt.ArrayLike

def simulate(
    config: dict[str, Any] | str,
    plant: object | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> dict[str, _Array]:
    """Runs the configuration (its tables, or a JSON text of them); returns the
    recorded signals by name; ``progress(done, total)`` after each chunk of steps."""

def simulate_many(
    configs: list[dict[str, Any] | str],
    threads: int | None = None,
    plants: Sequence[object | None] | None = None,
) -> list[dict[str, _Array] | Exception]:
    """Runs many configurations (tables, or JSON texts) in parallel; a dict or an
    exception per run."""

def plant_schemas() -> str:
    """The built-in plant kinds' tables as the core declares them (JSON)."""

def table_schemas() -> str:
    """The configuration's other tables (Config, Controller, Schedule, Reference,
    Disturbance) as the core declares them (JSON)."""

def tagged_schemas() -> str:
    """The tagged tables whose kinds are tables of their own (a URDF plant's
    ``SurfaceTable``) as the core declares them (JSON): the default kind and each
    kind's table."""

def signal_schemas() -> str:
    """The signals a record can hold besides ``t``, as the core declares them
    (JSON): name, row width, unit and doc of each, in the order records keep them."""

TOML_MAX_BYTES: int
"""The longest TOML text of a configuration or study (bytes)."""
TOML_MAX_KEY_PARTS: int
"""The most dotted parts of a TOML key."""
TOML_MAX_DEPTH: int
"""The deepest nesting of arrays and tables in a TOML text."""
URDF_MAX_BYTES: int
"""The largest URDF file read (bytes)."""

ROBOTS: list[tuple[str, str]]
"""Short names of robots of example-robot-data and their files under its robots/ folder."""
ROBOTS_ENV: str
"""The environment variable naming the robots' folder."""

def robot_path(name: str, folders: list[str]) -> str:
    """The file of robot ``name`` (a short name or a path under the robots'
    folder), ``folders`` searched after ``ROBOTS_ENV``'s and before the
    installation prefixes; FileError naming ``name`` where there is none."""

def robots_folder(folders: list[str]) -> str | None:
    """The robots' folder ``robot_path`` reads, or None."""

def toml_loads(text: str) -> dict[str, Any]:
    """The TOML document ``text`` as a dict; ConfigError (with ``line``) where it
    is not TOML, breaks a limit or holds a date-time."""

def toml_value(text: str) -> Any:
    """The one TOML value ``text``, or ``None`` where it is no TOML value."""

def toml_line(text: str, path: str) -> int | None:
    """The line of the key at the dotted ``path`` in ``text``, or of the nearest
    enclosing key or element written there."""

def estimate_bounds(
    config: dict[str, Any] | str,
    ranges: list[tuple[float, float]] | None,
    velocity: list[float] | None,
    samples: int,
    safety: float,
    seed: int,
    plant: object | None = None,
) -> dict[str, Any]:
    """Property 2's c1..c4 of the plant over seeded states: a dict of bounds,
    largest, c3_upper, samples, unevaluable, overflow, first_error, safety,
    ranges and velocity."""

def urdf_joint_names(config: dict[str, Any] | str) -> list[str]:
    """A URDF plant's moving joints' names, in the order of q."""

def urdf_base(config: dict[str, Any] | str) -> str:
    """A URDF plant's differential-drive base as JSON (wheels, sign, radius, track, mid, axle,
    outputs, rolling: the rolling rows J_n at theta = 0)."""

def urdf_joints(config: dict[str, Any] | str) -> tuple[list[int], list[int]]:
    """A URDF plant's (tracked, dependent) joints, as indices into q."""

def urdf_start(config: dict[str, Any] | str) -> tuple[list[float], list[float]]:
    """A URDF plant's (q0, qdot0) in the order of q, its tables by joint name resolved."""

def urdf_robot(
    config: dict[str, Any] | str,
) -> tuple[RigidBodyModel, list[int], list[int], list[float], list[float]]:
    """A URDF plant read once: its model, (tracked, dependent) joints and (q0, qdot0)."""

def urdf_notes(config: dict[str, Any] | str) -> list[str]:
    """What is physically wrong in a URDF plant's moving links, one line each."""

def urdf_place(config: dict[str, Any] | str) -> list[float]:
    """A URDF plant's ``q0`` moved onto its surface along its dependent joints."""

def direction(v: Sequence[float]) -> list[float] | None:
    """``v / |v|`` computed with scaling; ``None`` for a zero or non-finite ``v``."""

def config_json(config: dict[str, Any]) -> str:
    """The configuration's tables as JSON text, as ``json.dumps`` writes them."""

def check_toml_values(config: dict[str, Any]) -> None:
    """Refuses, naming its key, a value of the tables that TOML cannot hold."""

def check_config(config: dict[str, Any] | str) -> None:
    """The configuration's tables as the core reads them, without building a run."""

def config_toml(text: str, source: object) -> dict[str, Any]:
    """The TOML text of a configuration, checked, as a dict."""

def validate(config: dict[str, Any] | str) -> None:
    """Validates the configuration (its tables, or its JSON text) without running it."""

@disjoint_base
class Simulator:
    """A closed loop stepped one control period at a time."""

    def __new__(cls, config: dict[str, Any] | str, plant: object | None = None) -> Simulator: ...
    def step(self, n: int = 1) -> None: ...
    def reset(self) -> None: ...
    def reconfigure(self, config: dict[str, Any] | str) -> None: ...
    def set_value(self, key: str, value: Any) -> None: ...
    def result(self) -> dict[str, _Array]: ...
    @property
    def stiffness_crossing(
        self,
    ) -> tuple[float, float, float, str, float, float, float, float, bool, float, float] | None: ...
    @property
    def t(self) -> float: ...
    @property
    def steps_taken(self) -> int: ...
    @property
    def total_steps(self) -> int: ...
    @property
    def q(self) -> _Array: ...
    @property
    def qdot(self) -> _Array: ...
    @property
    def tau(self) -> _Array: ...
    @property
    def lam(self) -> _Array: ...
    @property
    def e_int(self) -> _Array: ...
    @property
    def c_hat(self) -> _Array: ...

@disjoint_base
class Controller:
    """A controller called from the user's own loop."""

    def __new__(cls, config: dict[str, Any] | str, plant: object | None = None) -> Controller: ...
    def update(
        self,
        t: float,
        q: _ArrayLike,
        qdot: _ArrayLike,
        lam: _ArrayLike,
        period: float | None = None,
    ) -> _Array: ...
    def torque(self, t: float, q: _ArrayLike, qdot: _ArrayLike, lam: _ArrayLike) -> _Array: ...
    def advance(self, period: float | None = None) -> None: ...
    def rates(
        self, t: float, q: _ArrayLike, qdot: _ArrayLike, lam: _ArrayLike
    ) -> tuple[_Array, _Array, _Array]: ...
    def reset(self) -> None: ...
    def reconfigure(self, config: dict[str, Any] | str) -> None: ...
    def set_value(self, key: str, value: Any) -> None: ...
    @property
    def period(self) -> float: ...
    @property
    def saturations(self) -> int: ...
    @property
    def drift_record(self) -> tuple[int, float, float, float, float, float, float]: ...
    @property
    def c_hat(self) -> _Array: ...
    @c_hat.setter
    def c_hat(self, value: _ArrayLike) -> None: ...
    @property
    def e_int(self) -> _Array: ...
    @e_int.setter
    def e_int(self, value: _ArrayLike) -> None: ...
    @property
    def x_a(self) -> _Array: ...
    @x_a.setter
    def x_a(self, value: _ArrayLike) -> None: ...
    @property
    def x_a_dot(self) -> _Array: ...
    @x_a_dot.setter
    def x_a_dot(self, value: _ArrayLike) -> None: ...

@final
class RigidBodyModel:
    """The rigid-body terms of a fixed-base URDF robot and the kinematics of a
    point fixed in the frame ``tip`` (a link or joint name): ``point`` in m in
    that frame, ``gravity`` in m/s^2 in the base frame, ``locked`` joints held
    at the given values (rad or m)."""

    def __new__(
        cls,
        urdf_path: str | os.PathLike[str],
        tip: str,
        point: _ArrayLike | None = None,
        gravity: _ArrayLike | None = None,
        locked: Mapping[str, float] | None = None,
        payload: float = 0.0,
    ) -> RigidBodyModel: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def limits(self) -> list[tuple[tuple[float, float] | None, float | None]]: ...
    @property
    def nq(self) -> int: ...
    def inertia(self, q: _ArrayLike) -> _Array: ...
    def bias(self, q: _ArrayLike, qdot: _ArrayLike) -> _Array: ...
    def gravity_torque(self, q: _ArrayLike) -> _Array: ...
    def coriolis(self, q: _ArrayLike, qdot: _ArrayLike) -> _Array: ...
    def tip_position(self, q: _ArrayLike) -> _Array: ...
    def tip_jacobian(self, q: _ArrayLike) -> _Array: ...
    def tip_jdot_qdot(self, q: _ArrayLike, qdot: _ArrayLike) -> _Array: ...
