"""Configuration as typed dataclasses, loadable from and savable to TOML.

The schema is the Rust core's (``rust/config.rs``, the plants' files): the same
keys, nested the same way, so a TOML file, a :class:`Config` and the tables the core
reads are three views of one thing. The classes of the tables are generated from
the core's declaration of them (``_config_classes.py``); what is written here adds
behaviour. The defaults are the paper's section V-A scenario (``paper-holonomic``).
A configuration is validated once, in the core: a dict or a TOML text goes to the
core as it is (numpy arrays and scalars read as lists and numbers, NaN kept), the
core's error names the dotted key path (and, in a TOML text, the key's line), and
the classes are built from what the core accepted.

Units are SI throughout: s, rad, m, kg, N, N m.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import json
import math
import os
import typing
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

import motionforce._core as _core

from ._config_classes import (
    BASES,
    PLANT_CLASSES,
    SURFACES,
    BaseConfig,
    CartOnRail,
    ConfigTable,
    Controller,
    ControllerModel,
    DifferentialDriveBase,
    Disturbance,
    FixedBase,
    JointValues,
    KnifeEdge,
    NLinkArm,
    PlaneSurface,
    PlantConfig,
    PointSurface,
    PythonPlantTable,
    Reference,
    RollingDisk,
    Schedule,
    SphereSurface,
    SurfaceConfig,
    Trolley,
    TwoLinkCircle,
    UrdfRobot,
)
from ._config_mixins import UrdfJoints
from ._files import atomic_open, check_writable, read_text, too_large
from ._tables import (
    KINDS,
    ROBOT_PREFIX,
    TABLE_SCHEMAS,
    core_form,
    field_names,
    made_table,
    plain,
    union_kinds,
)
from .errors import ConfigError

__all__ = [
    "NONHOLONOMIC",
    "Config",
    "Controller",
    "ControllerModel",
    "Disturbance",
    "PlantConfig",
    "Reference",
    "Schedule",
    "CartOnRail",
    "KnifeEdge",
    "NLinkArm",
    "PythonPlant",
    "RollingDisk",
    "Trolley",
    "TwoLinkCircle",
    "UrdfRobot",
    "SurfaceConfig",
    "PlaneSurface",
    "SphereSurface",
    "PointSurface",
    "BaseConfig",
    "FixedBase",
    "DifferentialDriveBase",
    "JointValues",
    "PLANTS",
    "SURFACES",
    "BASES",
    "TABLE_SCHEMAS",
]


SIGNAL_SCHEMAS: dict[str, dict[str, str]] = {
    s["name"]: s for s in json.loads(_core.signal_schemas())
}
"""Each signal a record can hold besides ``t`` as the core declares it: its
``name``, row ``width`` (``coordinates`` n, ``inputs`` m, ``tracked`` n - l,
``constraints`` l, ``bounds`` 5, or ``scalar``: one number, no second dimension),
``unit`` and ``doc``, in the order records keep them."""

SIGNALS: tuple[str, ...] = ("t", *SIGNAL_SCHEMAS)
"""The recorded signals, in the order :meth:`Result.save` writes them."""


# Every table's class (the plants', each kind of a URDF plant's surface, the
# controller's, ...) is generated from the core's declaration of the tables into
# _config_classes.py (tools/generate_config_classes.py): fields, types, defaults
# and docs. What is written here adds behaviour: a Config's methods, a Python
# plant's callbacks.


Callback = Callable[..., Any]


@dataclass
class PythonPlant(PythonPlantTable):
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


PLANT_SCHEMAS: dict[str, dict[str, Any]] = {
    schema["kind"]: schema for schema in json.loads(_core.plant_schemas())
}
"""Each built-in plant kind's table as the core declares it: its ``class_name``,
whether it is ``holonomic`` (``None``: its ``holonomic`` field says), and its
``table`` (``doc``, and ``fields`` with ``name``, ``doc``, Rust type ``ty`` and
``default``)."""

TAGGED_SCHEMAS: dict[str, dict[str, Any]] = json.loads(_core.tagged_schemas())
"""The tagged tables whose kinds are tables of their own, by Rust type
(``SurfaceTable``: a URDF plant's ``surface``) as the core declares them: the
``default_kind`` and, per kind, its ``kind`` and ``table`` (``doc`` and ``fields``;
a field without default is ``required``)."""


def initial_state(plant: Any) -> tuple[np.ndarray, np.ndarray]:
    """A plant configuration's ``(q0, qdot0)`` as arrays in the order of ``q``
    (a URDF plant's tables by joint name resolved by the core)."""
    if isinstance(plant, UrdfJoints):
        return plant.start()
    return np.asarray(plant.q0, dtype=float), np.asarray(plant.qdot0, dtype=float)


PLANTS: dict[str, type] = {k: c for k, c in PLANT_CLASSES.items() if k != "python"}
"""Plant configuration classes by ``kind`` (the Python plant aside), one per kind
of the core's registry."""

NONHOLONOMIC = frozenset(k for k, s in PLANT_SCHEMAS.items() if s["holonomic"] is False)


ROLLING_ROWS = 3
"""A rolling base's constraints, the last rows of ``lambda``: no sideways slip at the
axle, and each of the two wheels rolls without slipping."""


def rolling_base(plant: Any) -> bool:
    """Whether ``plant`` (a plant table, or its core form as a dict) stands on a base
    that rolls: a URDF plant whose ``[plant.base]`` is of another kind than ``fixed``."""
    base = plant.get("base") if isinstance(plant, Mapping) else getattr(plant, "base", None)
    kind = base.get("kind") if isinstance(base, Mapping) else getattr(base, "kind", None)
    return (kind or "fixed") != "fixed"


"""The built-in plant kinds with a nonholonomic constraint."""


def _facts(cfg: Config) -> list[tuple[str, str]]:
    """A configuration's key facts, as (name, text) pairs."""
    step = (
        f"dt {cfg.dt:g} s"
        if cfg.mode == "continuous"
        else (f"control period {cfg.control_period:g} s, dt {cfg.dt:g} s")
    )
    signals = cfg.signals if isinstance(cfg.signals, list) else []
    return [
        ("plant", str(getattr(cfg.plant, "kind", cfg.plant))),
        ("law", str(getattr(cfg.controller, "law", "?"))),
        ("mode", f"{cfg.mode}, {cfg.integrator}, {step}"),
        ("duration", f"{cfg.duration:g} s"),
        ("record", f"every {cfg.record_every}: {len(signals)} signals"),
    ]


def _summary(cfg: Config) -> str:
    try:
        return "; ".join(f"{k} {v}" if k != "plant" else v for k, v in _facts(cfg))
    except (TypeError, ValueError):  # a field holding what no configuration holds
        return ", ".join(f"{k}={getattr(cfg, k)!r}" for k in ("duration", "dt", "mode"))


class Config(ConfigTable):
    __doc__ = ConfigTable.__doc__

    def __repr__(self) -> str:
        """A few words: plant, law, loop mode and steps, duration, signals
        (``to_toml()`` or ``to_dict()`` show every value)."""
        return f"Config({_summary(self)})"

    def _repr_html_(self) -> str:
        """The :meth:`__repr__`'s facts as a small table, for notebooks."""
        from html import escape

        rows = "".join(
            f"<tr><th style='text-align:left'>{escape(k)}</th><td>{escape(v)}</td></tr>"
            for k, v in _facts(self)
        )
        return f"<table><caption>motionforce.Config</caption>{rows}</table>"

    # -- conversions -------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The configuration as nested plain dicts and lists (a Python plant's
        callbacks stay out)."""
        data = plain(self)
        if isinstance(self.plant, PythonPlant):
            data["plant"] = self.plant.to_core()
        return data

    def _for_core(self) -> dict[str, Any]:
        """The configuration as the core reads it (:meth:`to_dict`'s tables; the
        core checks every key): a plant's file named ``robot:NAME`` (a URDF's
        ``path``) is the file :func:`motionforce.robots.path` finds for ``NAME``,
        and a URDF plant's file's :class:`~motionforce.UrdfWarning` is issued."""
        return core_form(self.to_dict())

    def to_json(self) -> str:
        """The configuration as JSON text (:meth:`to_dict`'s tables, a plant's
        file named ``robot:NAME`` resolved as the core resolves it), written by
        the core in the form of ``json.dumps``: an export, or a text for another
        process. JSON has no NaN or infinity, so the core refuses a non-finite
        number, naming its key, as it does a value that is no number, string,
        bool or list (``duration=1j``)."""
        return _core.config_json(self._for_core())

    def to_toml(self) -> str:
        """The configuration as TOML text. A value TOML cannot hold (``None``,
        ``1j``) raises :class:`ConfigError` naming its key (the core's check)."""
        data = self.to_dict()
        _core.check_toml_values(data)
        return tomli_w.dumps(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Config:
        """A configuration from nested dicts; missing keys take their defaults,
        unknown keys and wrong types raise :class:`ConfigError` naming the key."""
        if not isinstance(data, dict):
            raise ConfigError.at(
                "config", f"expected a table (a dict of keys), got {type(data).__name__}"
            )
        _core.check_config(data)
        return made_table(cls, data)

    @classmethod
    def from_toml(cls, text: str, source: str = "<toml>") -> Config:
        """A configuration from TOML text; errors name the key and its line in
        ``source``. A text of more than 1 MiB, one with a key of more than 32
        dotted parts or nested more than 32 deep, one holding a date-time, and
        one with no key at all (an empty file would run the defaults) raise
        :class:`ConfigError` (see :func:`loads_toml`); a leading byte order mark
        is ignored."""
        if not isinstance(text, str):
            got = type(text).__name__
            if isinstance(text, (bytes, bytearray)):
                got += "; decode it, or read the file with Config.load"
            raise ConfigError.at("toml", f"{source}: expected the TOML text as a str, got {got}")
        text = text.removeprefix(BOM)
        check_toml_size(text, source)
        _check_encodable(text, "toml", f"{source}: ")
        cfg = made_table(cls, _core.config_toml(text, source))
        remember_source(cfg, text, source)
        return cfg

    @classmethod
    def load(cls, path: str | Path) -> Config:
        """Reads a TOML file. A file that cannot be read (missing, a directory,
        unreadable, not UTF-8) raises :class:`FileError`; its content,
        :class:`ConfigError` naming the key and its line. A URDF plant's relative
        ``path`` is read relative to the file's folder."""
        return load_toml_file(path)[0]

    def save(self, path: str | Path) -> Path:
        """Writes the configuration as TOML, atomically (an interrupted save leaves
        the old file as it was); returns the path. A URDF plant's relative ``path``
        (held relative to the working directory, as :meth:`load` makes it) is
        written relative to the file's folder, so that loading the file finds the
        same URDF."""
        path = check_writable(path)
        text = relative_to_folder(self, path.parent).to_toml()
        with atomic_open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    @property
    def holonomic(self) -> bool:
        """Whether the plant has a holonomic constraint, whose force is controlled
        (for a robot on a moving base with its tip on a surface, a mixed plant, the
        surface's)."""
        if isinstance(self.plant, PythonPlant):
            return self.plant.holonomic
        if isinstance(self.plant, UrdfRobot):
            # a robot on a moving base rolls; with a tip it also holds a surface
            return not rolling_base(self.plant) or bool(self.plant.tip)
        return self.plant.kind not in NONHOLONOMIC

    def python_plant(self) -> PythonPlant | None:
        """The plant, if it is written in Python (its callbacks go to the core
        beside the JSON)."""
        return self.plant if isinstance(self.plant, PythonPlant) else None

    def validate(self) -> Config:
        """Checks every value in the core, without running; returns ``self``. For a
        configuration read from TOML, an error names the line of its key there
        (:func:`located`)."""
        with located(self):
            _core.validate(self._for_core())
        return self

    def replace(self, **changes: Any) -> Config:
        """A deep copy with top-level fields replaced (editing the copy's nested
        tables leaves ``self`` alone). A table may be given as its class or as a
        dict (``plant={"kind": "trolley"}``), which the core reads as it reads
        :meth:`from_dict`'s. An unknown field raises :class:`ConfigError`."""
        names = field_names(type(self)) or ()
        for key in changes:
            if key not in names:
                raise ConfigError.at(
                    key, f"unknown key{did_you_mean(key, names)}; known: {', '.join(sorted(names))}"
                )
        tables = {k: v for k, v in changes.items() if isinstance(v, Mapping)}
        if tables:
            # the dicts read in the configuration they join (a Python plant, whose
            # callbacks no dict holds, stands aside as the paper's arm)
            base = self.replace(plant=TwoLinkCircle()) if self.python_plant() else self
            read = Config.from_dict({**base.to_dict(), **{k: dict(v) for k, v in tables.items()}})
            changes = {**changes, **{k: getattr(read, k) for k in tables}}
        out = dataclasses.replace(copy.deepcopy(self), **changes)
        carry_source(self, out)
        return out

    def with_value(self, key: str, value: Any) -> Config:
        """A copy with the dotted ``key`` (``controller.K_I``) set to ``value``."""
        return self.with_values([(key, value)])

    def with_values(self, changes: Iterable[tuple[str, Any]] | Mapping[str, Any]) -> Config:
        """A copy with each dotted key of ``changes`` (pairs, or a dict of key to
        value) set to its value, all at once and then validated as a whole: a tagged
        table's ``kind`` and that kind's keys may come in any order
        (``reference.times``, ``reference.values``, ``reference.kind = "table"``)."""
        if isinstance(changes, Mapping):
            changes = list(changes.items())
        elif isinstance(changes, (str, bytes)) or not isinstance(changes, Iterable):
            raise ConfigError.at("changes", f"{changes!r}: needs (key, value) pairs or a dict")
        changes = list(changes)
        for i, change in enumerate(changes):
            if not (isinstance(change, (tuple, list)) and len(change) == 2):
                raise ConfigError.at(f"changes[{i}]", f"{change!r}: needs a (key, value) pair")
        for key, _ in changes:
            check_key(key)
        python_plant = self.python_plant()
        if python_plant is not None:
            if any(key.startswith("plant.") for key, _ in changes):
                key = next(key for key, _ in changes if key.startswith("plant."))
                raise ConfigError.at(key, "set a Python plant's fields on the PythonPlant")
            out = self.replace(plant=TwoLinkCircle()).with_values(changes)
            out.plant = python_plant
            return out
        data = self.to_dict()
        # kinds first, outer before inner: a new kind of a tagged table (the plant,
        # its surface) starts from that kind's defaults, then takes its keys
        for key, value in sorted(
            changes, key=lambda kv: (kv[0].rpartition(".")[2] != "kind", kv[0].count("."))
        ):
            parts = key.split(".")
            node = data
            for i, part in enumerate(parts[:-1]):
                child = node.get(part)
                if isinstance(child, list) and _table_type(data, parts[: i + 1]) == JointValues:
                    # a joint of a list in the order of q: the list as a table by joint name
                    child = node[part] = self._by_joint(parts[: i + 1], child)
                if not isinstance(child, dict):
                    hint = did_you_mean(part, (k for k, v in node.items() if isinstance(v, dict)))
                    raise ConfigError.at(".".join(parts[: i + 1]), f"no such table{hint}")
                node = child
            if parts[-1] == "kind" and _is_tagged(_table_type(data, parts[:-1])):
                node.clear()
                node["kind"] = value
                continue
            if parts[-1] not in node and not _may_hold(data, parts[:-1], parts[-1]):
                raise ConfigError.at(key, _not_held(data, parts, node))
            node[parts[-1]] = value
        out = Config.from_dict(data)
        carry_source(self, out)
        return out

    def _by_joint(self, parts: list[str], values: list[Any]) -> dict[str, Any]:
        """A URDF plant's ``q0`` or ``qdot0`` (the key ``parts``) given as a list in
        the order of ``q``, as a table by joint name (read from the robot)."""
        if not values:
            return {}
        plant = self.plant
        names = plant.joint_names if isinstance(plant, UrdfJoints) else ()
        if len(names) != len(values):
            raise ConfigError.at(
                ".".join(parts),
                f"has {len(values)} entries for the robot's {len(names)} moving joints; "
                "give it as a table of every moving joint to set one by name",
            )
        return dict(zip(names, values, strict=True))


def _table_type(data: dict[str, Any], parts: list[str]) -> Any:
    """The type of the table or key at the dotted path ``parts`` of the
    configuration ``data`` (a tagged table's fields those of the kind ``data``
    gives it); None for no such key."""
    tp: Any = Config
    node: Any = data
    for part in parts:
        if _is_tagged(tp):
            classes, default = union_kinds(tp)
            kind = node.get("kind", default) if isinstance(node, dict) else default
            tp = classes.get(kind) if isinstance(kind, str) else None
        if tp is None or not dataclasses.is_dataclass(tp):
            return None
        tp = typing.get_type_hints(tp).get(part)
        node = node.get(part) if isinstance(node, dict) else None
    return tp


def _not_held(data: dict[str, Any], parts: list[str], node: dict[str, Any]) -> str:
    """Why the table at ``parts[:-1]`` (its data ``node``) may not hold the key
    ``parts[-1]``: a key of other kinds of a tagged table (the plant, its surface)
    names them, as the core does; another, the closest names."""
    tp = _table_type(data, parts[:-1])
    if _is_tagged(tp):
        classes, default = union_kinds(tp)
        owners = [k for k, c in classes.items() if parts[-1] in (field_names(c) or ())]
        if owners:
            kind = node.get("kind", default)
            table = ".".join(parts[:-1])
            return (
                f"belongs to kind {' or '.join(map(_quoted, owners))}, not to this table's "
                f"kind {_quoted(str(kind))}; set {table}.kind with it"
            )
    return f"no such key{did_you_mean(parts[-1], {*node, *_keys_of(data, parts[:-1])})}"


def _is_tagged(tp: Any) -> bool:
    """Whether ``tp`` is the union of a tagged table's kinds (plant, surface)."""
    return tp is not None and (tp == PlantConfig or tp == SurfaceConfig or tp == BaseConfig)


def _may_hold(data: dict[str, Any], table: list[str], key: str) -> bool:
    """Whether the table at the dotted path ``table`` may hold ``key``: a key of
    its kind's or of another kind's (the core names the kind it belongs to), or
    any name in a table of joints (the core checks the names)."""
    tp = _table_type(data, table)
    if tp == JointValues or typing.get_origin(tp) is dict:
        return True
    return key in _keys_of(data, table)


def _keys_of(data: dict[str, Any], table: list[str]) -> set[str]:
    """The keys the table at the dotted path ``table`` of ``data`` may hold: its
    kind's (a tagged table's, the plant's or its surface's) and, in a table with
    keys of some kinds only, those of the other kinds."""
    tp = _table_type(data, table)
    if _is_tagged(tp):
        node: Any = data
        for part in table:
            node = node.get(part, {}) if isinstance(node, dict) else {}
        classes, default = union_kinds(tp)
        kind = node.get("kind", default) if isinstance(node, dict) else default
        tp = classes.get(kind) if isinstance(kind, str) else None
    names = field_names(tp) if isinstance(tp, type) else None
    return set(names or ()) | set(KINDS.get(_class_name(table), {}))


def _class_name(table: list[str]) -> str:
    """The class name of the table at the dotted path ``table``, "" for none."""
    try:
        return getattr(_table_class(table), "__name__", "")
    except (KeyError, TypeError):
        return ""


def locate(text: str, field: str) -> int | None:
    """The line of ``field`` (``controller.K[0][1]``) in a TOML text, or of the
    nearest enclosing key, table or list element that is written there (a
    dotted key, an inline table, a ``[[table]]`` header, a quoted key); None where
    neither is written there or ``field`` is no key."""
    if not isinstance(field, str) or not isinstance(text, str):
        return None
    try:
        return _core.toml_line(text, field)
    except UnicodeEncodeError:
        return None


def _check_encodable(text: str, field: str, where: str = "") -> None:
    """Refuses a text with a lone surrogate (what a command line argument holds
    for a byte that is not UTF-8), which no UTF-8 text can hold."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise ConfigError.at(
            field, f"{where}not UTF-8 text: {text[exc.start : exc.end]!r} at character {exc.start}"
        ) from None


_SOURCE = "_toml_source"
"""The attribute of a configuration read from TOML that holds the text, its
source's name and the configuration's tables as read (:func:`located`)."""


def remember_source(cfg: Config, text: str, source: str) -> None:
    """Notes on ``cfg`` that it was read from ``text`` (of ``source``), as it is now."""
    object.__setattr__(cfg, _SOURCE, (text, source, cfg.to_dict()))


def carry_source(old: Config, new: Config) -> None:
    """Gives ``new``, a changed copy of ``old``, the TOML text ``old`` was read
    from: an error of a key whose value the change left as the text gave it
    still names its line there."""
    source = getattr(old, _SOURCE, None)
    if source is not None:
        object.__setattr__(new, _SOURCE, source)


@contextlib.contextmanager
def located(cfg: Any) -> Iterator[None]:
    """Gives a :class:`ConfigError` raised inside the block the file and line of
    its key, where ``cfg`` was read from a TOML text (:meth:`Config.load`,
    :meth:`Config.from_toml`) and still holds the value the text gave that key,
    in tables of the kinds the text gave them."""
    try:
        yield
    except ConfigError as err:
        source = getattr(cfg, _SOURCE, None)
        if err.line is not None or source is None or not isinstance(cfg, Config):
            raise
        text, name, read = source
        try:
            as_read, now = _trail(read, err.field), _trail(cfg.to_dict(), err.field)
        except (IndexError, TypeError, ValueError):
            raise err from None
        if as_read is None or as_read != now:
            raise
        raise with_line(err, text, name) from None


def forget_source(cfg: Config) -> None:
    """Drops the TOML text ``cfg`` remembers, for a caller that names the lines
    of its errors by rules of its own (the command line's ``--set``)."""
    if hasattr(cfg, _SOURCE):
        object.__delattr__(cfg, _SOURCE)


def _trail(data: Any, field: str) -> tuple[Any, ...] | None:
    """The ``kind`` of each table on the way to the dotted key ``field``
    (``controller.K[0][1]``) of nested tables, then its value; None where no
    table holds it (a default the text left out)."""
    node, kinds = data, []
    for part in field.split("."):
        name, _, rest = part.partition("[")
        if name:
            if not isinstance(node, Mapping) or name not in node:
                return None
            kinds.append(node.get("kind"))
            node = node[name]
        for index in filter(None, rest.replace("]", "").split("[")) if rest else ():
            if not isinstance(node, list):
                return None
            node = node[int(index)]
    return (*kinds, node)


def with_line(err: ConfigError, text: str, source: str) -> ConfigError:
    """``err`` with the file and line of its key appended, where they are known."""
    line = locate(text, err.field)
    if line is None:
        return err
    out = ConfigError.at(err.field, f"{err.reason} ({source}, line {line})")
    out.line = line
    return out


def _folded(name: str) -> str:
    """``name`` without case, underscores or hyphens: ``KI``, ``k_i`` and ``K-I``
    all fold to ``ki``."""
    return name.replace("_", "").replace("-", "").casefold()


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean K_I?"`` for the known names ``name`` may have meant: those
    equal to it but for case, underscores and hyphens, else the closest spellings;
    ``""`` where none is close."""
    import difflib

    known = sorted(set(known))
    same = [k for k in known if _folded(k) == _folded(name)]
    if not same:
        folded = {_folded(k): k for k in known}
        same = [folded[k] for k in difflib.get_close_matches(_folded(name), folded, n=3)]
    return f"; did you mean {' or '.join(same)}?" if same else ""


def check_key(key: object) -> str:
    """``key`` if it is a string (a dotted key); :class:`ConfigError` otherwise."""
    if not isinstance(key, str):
        raise ConfigError.at(
            "key", f"expected a dotted key such as controller.K_I, got {type(key).__name__}"
        )
    if not key or not all(key.split(".")):
        raise ConfigError.at(
            repr(key), "not a dotted key (a name such as controller.K_I, no empty part)"
        )
    return key


def read_toml(path: str | Path, what: str = "") -> str:
    """The text of the TOML file ``path``, without a leading byte order mark;
    :class:`FileError` if it cannot be read, :class:`ConfigError` if it is over
    :data:`MAX_TOML_BYTES`."""
    return read_text(path, what, limit=MAX_TOML_BYTES).removeprefix(BOM)


def load_toml_file(path: str | Path) -> tuple[Config, str]:
    """The configuration in the TOML file ``path`` and the file's text (for
    locating errors found later)."""
    text = read_toml(path)
    source = os.fsdecode(path) if isinstance(path, bytes) else str(path)
    cfg = Config.from_toml(text, source)
    _beside(cfg, Path(source).parent)
    remember_source(cfg, text, source)
    return cfg, text


def _beside(cfg: Config, folder: Path) -> None:
    """A URDF plant's relative ``path``, written in a file in ``folder``, made
    the path of the file beside it (``robot:NAME`` and absolute paths kept)."""
    plant = cfg.plant
    file = getattr(plant, "path", None)
    if (
        isinstance(plant, UrdfRobot)
        and folder != Path(".")
        and isinstance(file, str)
        and file
        and not file.startswith(ROBOT_PREFIX)
        and not os.path.isabs(file)
    ):
        plant.path = os.path.join(folder, file)


def relative_to_folder(cfg: Config, folder: Path | None) -> Config:
    """``cfg``, or a copy of it whose URDF plant's relative ``path`` (relative to
    the working directory) is written relative to ``folder`` instead: what a
    TOML file in ``folder`` says to name the same file (the inverse of what
    :meth:`Config.load` does); ``folder`` None, for a text that no file holds
    yet, writes it absolute. ``robot:NAME`` and absolute paths are kept."""
    plant = cfg.plant
    file = getattr(plant, "path", None)
    if not (
        isinstance(plant, UrdfRobot)
        and isinstance(file, str)
        and file
        and not file.startswith(ROBOT_PREFIX)
        and not os.path.isabs(file)
    ):
        return cfg
    written = os.path.abspath(file)
    if folder is not None:
        try:
            # through the folders' links, as the OS resolves the path when it is read
            relative = os.path.relpath(os.path.realpath(file), os.path.realpath(folder))
            written = Path(relative).as_posix()
        except ValueError:  # on another drive than the folder (Windows)
            pass
    out = copy.deepcopy(cfg)
    assert isinstance(out.plant, UrdfRobot)
    out.plant.path = written
    return out


MAX_TOML_BYTES: int = _core.TOML_MAX_BYTES
"""The largest TOML text (bytes) read, by the core's limit: 1 MiB (the paper's scenario is 1.5 kB; a
reference table of ten thousand rows fits)."""

MAX_KEY_PARTS: int = _core.TOML_MAX_KEY_PARTS
"""The most dotted parts of a TOML key (``controller.delta.scale`` has three): 32."""

MAX_DEPTH: int = _core.TOML_MAX_DEPTH
"""The deepest nesting of arrays and tables in a TOML text: 32."""

BOM = "\ufeff"
"""A byte order mark (U+FEFF), which some editors write at the start of a UTF-8
file; it is no part of the TOML and is dropped."""


def check_toml_size(text: str, source: str, field: str = "toml") -> None:
    """Refuses a TOML text over :data:`MAX_TOML_BYTES` before it is read."""
    if len(text) > MAX_TOML_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_TOML_BYTES:
        where = f"{source}: " if field == "toml" else ""
        raise ConfigError.at(field, f"{where}{too_large(MAX_TOML_BYTES)}")


def _in_file(err: ConfigError, source: str) -> ConfigError:
    """A ConfigError of the core's TOML reader, naming the file ``source``."""
    if err.field == "toml":
        out = ConfigError.at("toml", f"{source}: {err.reason}")
    else:
        out = ConfigError.at(err.field, f"{err.reason} ({source}, line {err.line})")
    out.line = err.line
    return out


def loads_toml(text: str, source: str, example: str = "duration = 30.0") -> dict[str, Any]:
    """The TOML ``text`` parsed by the core's reader (TOML 1.1; tables in the
    text's order; integers of any length, ``inf`` and ``nan`` kept). Every
    error is a :class:`ConfigError` naming ``source`` and the line: a text over
    :data:`MAX_TOML_BYTES`, a key of more than :data:`MAX_KEY_PARTS` parts,
    nesting deeper than :data:`MAX_DEPTH`, an integer of more than 4300 digits, a
    date-time (naming its key), and a text without a single key (an empty
    file: ``example`` is a key that would give the defaults)."""
    check_toml_size(text, source)
    _check_encodable(text, "toml", f"{source}: ")
    try:
        data = _core.toml_loads(text)
    except ConfigError as err:
        raise _in_file(err, source) from None
    if not data:
        raise ConfigError.at(
            "toml", f"{source}: empty, no key is set (for the defaults, set one: {example})"
        )
    return data


def parse_assignment(text: str) -> tuple[str, Any]:
    """``key=value`` with one TOML value on one line (``dt=1e-4``,
    ``controller.rho=[5.0]``, ``mode="sampled"``); a value that is not TOML counts
    as a plain string (``mode=sampled``). A line break in the value, a key that is
    not a dotted name, lists nested more than :data:`MAX_DEPTH` deep or a
    date-time raise :class:`ConfigError`."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError.at(text if text.isprintable() else repr(text), "expected key=value")
    if not key.isprintable() or any(c.isspace() for c in key):
        raise ConfigError.at(repr(key), "not a key (a dotted name such as controller.K_I)")
    raw = raw.strip()
    if len(f"<{raw}>".splitlines()) > 1:
        raise ConfigError.at(key, "the value has a line break; give one TOML value on one line")
    check_toml_size(raw, "", field=key)
    _check_encodable(raw, key)
    try:
        value = _core.toml_value(raw)
    except ConfigError as err:
        at = f"{key}{err.field}" if err.field != "toml" else key
        raise ConfigError.at(at, err.reason) from None
    return (key, raw) if value is None else (key, value)


def _table_class(parts: list[str]) -> type:
    """The class of the table at the dotted path ``parts`` below :class:`Config`."""
    cls: type = Config
    for part in parts:
        cls = typing.get_type_hints(cls)[part]
    return cls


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


def shown(value: Any) -> str:
    """``value`` as an error message shows it: its repr, cut to 40 characters (an
    integer of 10**400 would fill the line, one of over 4300 digits has no repr)."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"about {'-' if value < 0 else ''}1e{math.floor(math.log10(abs(value)))}"
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:20]}... ({len(text)} characters)"


def _quoted(kind: str) -> str:
    """A kind as the core's messages write it (JSON's double quotes)."""
    return json.dumps(kind)
