"""A configuration's tables in their three forms: the generated classes, plain
dicts and lists, and the tables the core reads.

Below :mod:`motionforce.config` and the generated classes' behaviour
(:mod:`motionforce._config_mixins`): it knows the classes only through the type
hints it is handed, so that both can use it.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import types
import typing
import warnings
from collections.abc import Mapping
from typing import Any, Union

import numpy as np

import motionforce._core as _core

from .errors import MotionForceError, UrdfWarning
from .robots import path as robot_path

ROBOT_PREFIX = "robot:"
"""A plant's file named ``robot:ur5`` is a robot of the ``robots`` extra
(:mod:`motionforce.robots` says where its folder is found)."""


TABLE_SCHEMAS: dict[str, dict[str, Any]] = json.loads(_core.table_schemas())
"""The configuration's tables besides the plants' (:data:`PLANT_SCHEMAS`) as the
core declares them, by class name (``Config``, ``Controller``, ``Schedule``,
``Reference``, ``Disturbance``): each table's ``doc`` and ``fields`` (``name``,
``doc``, Rust type ``ty``, ``default``, and ``kinds``: in a tagged table, the
kinds a key belongs to, empty for every kind). The classes below are held to it
by tests/test_plant_schema.py; their docstrings are the core's."""

KINDS: dict[str, dict[str, list[str]]] = {
    name: {f["name"]: f["kinds"] for f in table["fields"] if f["kinds"]}
    for name, table in TABLE_SCHEMAS.items()
}
"""Per class name, the keys of a tagged table that belong to some kinds only."""


_FIELD_NAMES: dict[type, tuple[str, ...] | None] = {}


def field_names(cls: type) -> tuple[str, ...] | None:
    """The field names of a dataclass ``cls``, ``None`` for any other type."""
    if cls not in _FIELD_NAMES:
        is_dc = dataclasses.is_dataclass(cls)
        _FIELD_NAMES[cls] = tuple(f.name for f in dataclasses.fields(cls)) if is_dc else None
    return _FIELD_NAMES[cls]


def plain(value: Any) -> Any:
    """``value`` as nested plain dicts and lists, sharing nothing with it: what
    ``dataclasses.asdict`` returns for a configuration, without its deep copy of
    every number (a configuration holds only dataclasses, lists, numbers, strings
    and, in a Python plant, callables, which the caller replaces). numpy arrays
    and scalars, which users assign all the time, become lists and numbers."""
    if isinstance(value, list):
        return [plain(item) for item in value]
    if isinstance(value, dict):
        # a surface or a joint table: copied, so that a change to the copy stays there
        return {key: plain(item) for key, item in value.items()}
    names = field_names(type(value))
    if names is None:
        return from_numpy(value)
    kinds = KINDS.get(type(value).__name__, {})
    if kinds:
        # a tagged table leaves out the keys of other kinds that hold their defaults
        kind = getattr(value, "kind", None)
        defaults = field_defaults(typing.cast(type, type(value)))
        names = tuple(
            name
            for name in names
            if name not in kinds
            or kind in kinds[name]
            or plain(getattr(value, name)) != defaults[name]
        )
    if isinstance(value, Mapping):
        # a kind's key left at None (a wheel's radius from the file) is not written
        names = tuple(name for name in names if getattr(value, name) is not None)
    return {name: plain(getattr(value, name)) for name in names}


@functools.cache
def field_defaults(cls: type) -> dict[str, Any]:
    """The default of each field of the dataclass ``cls``."""
    return {name: plain(getattr(cls(), name)) for name in (f.name for f in dataclasses.fields(cls))}


def from_numpy(value: Any) -> Any:
    """A numpy array as nested lists, a numpy scalar as the Python number (or
    bool, string) it holds; anything else as it is."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return [plain(item) for item in value]
    return value


@functools.cache
def field_types(cls: type) -> dict[str, Any]:
    """The field types of the dataclass ``cls``."""
    return typing.get_type_hints(cls)


def made(value: Any, tp: Any) -> Any:
    """``value``, which the core has accepted for a key of type ``tp``, as the
    configuration holds it: tables as their classes (a tagged table's by its
    ``kind``), numbers as floats where the key takes one, a number given for a
    list of numbers a list of one, numpy arrays and tuples as lists."""
    value = from_numpy(value)
    if tp is float:
        return float(value)
    if tp is int or tp is str or tp is bool or tp is Any:
        return value
    origin = typing.get_origin(tp)
    if origin is list:
        (inner,) = typing.get_args(tp)
        if not isinstance(value, list):
            return [made(value, inner)]
        return [made(item, inner) for item in value]
    if origin is dict:
        _, inner = typing.get_args(tp)
        return {key: made(item, inner) for key, item in value.items()}
    if origin in (Union, types.UnionType):
        members = typing.get_args(tp)
        if all(typing.get_origin(m) in (list, dict) for m in members):
            # a list or a table of values (a URDF plant's q0: in the order of q, or
            # by joint name, resolved in the core)
            wanted = dict if isinstance(value, dict) else list
            return made(value, next(m for m in members if typing.get_origin(m) is wanted))
        if isinstance(value, members):
            return value
        classes, default = union_kinds(tp)
        return made_table(classes[value.get("kind", default)], value)
    if isinstance(value, typing.cast(type, tp)):
        return value
    return made_table(tp, value)


def made_table(cls: Any, data: dict[str, Any]) -> Any:
    """The table ``cls`` of ``data``, which the core has accepted."""
    hints = field_types(cls)
    return cls(**{key: made(value, hints[key]) for key, value in data.items()})


def type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def union_kinds(tp: Any) -> tuple[dict[str, type], str]:
    """The classes by kind of the tagged table whose union is ``tp``, and the
    kind a table that names none is: the first member's, since the generated
    unions list the default kind first."""
    members = [m for m in typing.get_args(tp) if isinstance(getattr(m, "kind", None), str)]
    if not members:
        raise TypeError(f"unsupported type {type_name(tp)}")
    return {m.kind: m for m in members}, members[0].kind


_URDF_NOTES: dict[tuple[str, int, int, str], tuple[str, ...]] = {}
"""What :func:`motionforce._core.urdf_notes` said of each URDF file, by its path,
modification time, size and locked joints: a file is read once for them."""
_URDF_WARNED: set[str] = set()
"""The URDF files whose :class:`~motionforce.UrdfWarning` has been issued."""


def _warn_urdf(config: dict[str, Any], plant: dict[str, Any]) -> None:
    """Issues the :class:`~motionforce.UrdfWarning` of a URDF plant's file (what
    is physically wrong in its moving links), once per file."""
    path = plant.get("path")
    if not isinstance(path, str) or not path:
        return
    try:
        shown = os.path.abspath(path)
        st = os.stat(path)
    except (OSError, ValueError):  # the run says what is wrong with the path
        return
    if shown in _URDF_WARNED:
        return
    key = (shown, st.st_mtime_ns, st.st_size, json.dumps(plant.get("locked"), sort_keys=True))
    notes = _URDF_NOTES.get(key)
    if notes is None:
        try:
            notes = tuple(_core.urdf_notes(config))
        except MotionForceError:  # the run says what is wrong with the configuration
            notes = ()
        _URDF_NOTES[key] = notes
    if notes:
        _URDF_WARNED.add(shown)
        warnings.warn(UrdfWarning.of(path, notes), stacklevel=4)


def core_form(data: dict[str, Any]) -> dict[str, Any]:
    """A configuration's plain tables ``data`` as the core reads them (the core
    checks every key), changed in place: a plant's file named ``robot:NAME`` (a
    URDF's ``path``) is the file :func:`motionforce.robots.path` finds for
    ``NAME``, and a URDF plant's file's :class:`~motionforce.UrdfWarning` is
    issued."""
    plant = data.get("plant")
    file = plant.get("path") if isinstance(plant, dict) else None
    if isinstance(plant, dict) and isinstance(file, str) and file.startswith(ROBOT_PREFIX):
        # the core's rule, with the folder of the installed distribution
        plant["path"] = str(robot_path(file[len(ROBOT_PREFIX) :]))
    if isinstance(plant, dict) and plant.get("kind") == "urdf":
        _warn_urdf(data, plant)
    return data
