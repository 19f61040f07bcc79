"""What Python adds to some of the generated configuration classes
(motionforce._config_classes): a URDF plant's joints, read by the core, and a
tagged table's kind read like the dict it is written as."""

from __future__ import annotations

import contextlib
import dataclasses
import typing
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

import motionforce._core as _core

from ._tables import core_form, made, plain


class UrdfJoints:
    """What a URDF plant's class adds to its fields: the order of ``q`` and its
    initial state, both from the core, and a surface given as a dict read as its
    kind's class."""

    def __post_init__(self) -> None:
        surface = getattr(self, "surface", None)
        if isinstance(surface, Mapping) and not dataclasses.is_dataclass(surface):
            # a surface that is no table of a kind stays as given, for the core to name
            with contextlib.suppress(TypeError, ValueError, KeyError, AttributeError):
                self.surface = made(dict(surface), typing.get_type_hints(type(self))["surface"])
        base = getattr(self, "base", None)
        if isinstance(base, Mapping) and not dataclasses.is_dataclass(base):
            with contextlib.suppress(TypeError, ValueError, KeyError, AttributeError):
                self.base = made(dict(base), typing.get_type_hints(type(self))["base"])

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The moving joints' names in the order of ``q``: depth-first from the
        root link, a link's child joints in the order of their names (Pinocchio's
        order), the locked joints left out. Reads the URDF file."""
        return tuple(_core.urdf_joint_names(core_form({"plant": plain(self)})))

    def start(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q0, qdot0)`` as arrays in the order of ``q``, from the lists or the
        tables by joint name; :class:`ConfigError` naming ``plant.q0`` or
        ``plant.qdot0`` and the joint for a table that does not name each
        moving joint once."""
        q0, qdot0 = _core.urdf_start(core_form({"plant": plain(self)}))
        return np.asarray(q0, dtype=float), np.asarray(qdot0, dtype=float)


class TableMapping(Mapping[str, Any]):
    """A kind of a tagged table (a URDF plant's surface) read as the table it is
    written as, too: ``surface["offset"]``, ``surface.get("kind")``,
    ``dict(surface)``."""

    def __getitem__(self, key: str) -> Any:
        if key not in self._keys():
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())

    def _keys(self) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(self))  # type: ignore[arg-type]
