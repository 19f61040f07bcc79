"""Robustness studies: one controller over many plants and disturbances drawn
within a stated uncertainty, run in batches on this machine or on any
``concurrent.futures.Executor`` (a process pool, a Dask cluster), summarised
per run.

A study is a base configuration, the parameters to draw (dotted keys, with an
index for one entry of a list: ``plant.m1``, ``plant.q0[0]``,
``disturbance.amplitude``), a seed, a number of runs, and the windows of the
max-|e| metrics. Every draw happens here, in order, from the seed: the table is
the same wherever the runs go.

The configurations are built batch by batch as the runs go (never all at once),
at most a few batches are in flight at a time, and a study whose table, traces
and batches in flight would take more than :data:`MEMORY_LIMIT` bytes is refused
before anything runs. Every bad spec raises a :class:`ConfigError` naming its
key (or a :class:`FileError` for a file), before any run.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import motionforce._core as _core

from . import _progress
from ._files import as_path, atomic_open, check_writable
from ._optional import require
from ._tables import KINDS, made_table
from .config import (
    SIGNALS,
    Config,
    PythonPlant,
    _check_finite,
    _class_name,
    _table_class,
    loads_toml,
    read_toml,
    shown,
    with_line,
)
from .errors import ConfigError, FileError, MotionForceError, StiffnessWarning
from .plotting import bound_held_counts as _bound_held_counts
from .plotting import plot_study, study_summary
from .result import Result
from .scenarios import scenario, scenarios
from .theory import lyapunov_margin, theorem_margin

DISTRIBUTIONS = ("uniform", "normal", "choice")

DIST_KEYS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "choice": ("values",),
}
"""The parameters each distribution takes (besides ``dist``)."""

STUDY_KEYS = ("base", "overrides", "params", "runs", "seed", "windows", "batch", "trace_points")
"""The top-level keys of a study spec."""

SAVE_SUFFIXES = (".csv", ".parquet")
"""The file types :meth:`StudyResult.save` writes."""

MEMORY_LIMIT = 2 * 2**30
"""The most memory (bytes) a study may plan to hold: its table and traces (8 bytes
per number: ``runs * (2 * trace_points + columns)``) plus the batches in flight
(their configurations and traces). 2 GiB; a larger study is refused with a
:class:`ConfigError` before anything runs. The text of failed runs' errors comes on
top. Set ``motionforce.study.MEMORY_LIMIT`` to change it."""

METRICS = ("max_e", "rms_e", "max_e_lam", "max_tau", "chattering", "bound_held")
"""The summary of each run: max |e| per window (one column per window), RMS of
|e|, max |e_lambda|, max |tau|, chattering (the total variation of tau, summed
over its components, N m), and whether the Lyapunov bound of Theorem 1 or 2
held along the run (robust laws (7) and (14) only; NaN otherwise)."""

_FIXED = frozenset({"run", "status", "error", *METRICS})
"""The columns of every study's table besides the drawn values and the windows."""

_MAX_DEPTH = 16
"""How deep the tables of a spec may nest (a configuration nests three deep)."""


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(
        x, (bool, np.bool_)
    )


def _is_int(x: Any) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


@dataclass
class Param:
    """One drawn parameter: ``dist`` is ``uniform`` (``low``, ``high``; default 0,
    1), ``normal`` (``mean``, ``std``; default 0, 1) or ``choice`` (``values``). A
    list-valued key without an index gets one independent draw per entry.

    Every drawn value takes the type of the field it goes to: a float field gets
    floats, an integer field (``disturbance.seed``, ``record_every``) integers and
    a string field (``controller.law``) strings. Integer and string fields take
    ``choice`` only (a float with an integral value counts as an integer);
    ``uniform`` and ``normal`` draw real numbers, for float fields."""

    key: str
    dist: str = "uniform"
    low: float = 0.0
    high: float = 1.0
    mean: float = 0.0
    std: float = 1.0
    values: list[Any] = field(default_factory=list)

    def draw(self, rng: np.random.Generator) -> Any:
        """One draw (a float, or for a choice the value itself, as a float if it
        is a number)."""
        if self.dist == "uniform":
            return float(rng.uniform(self.low, self.high))
        if self.dist == "normal":
            return float(rng.normal(self.mean, self.std))
        value = self.values[int(rng.integers(len(self.values)))]
        return float(value) if _is_number(value) else value

    def check(self) -> None:
        """Checks the distribution on its own (the field it draws for is checked
        by :meth:`Study.check`)."""
        where = f"params.{self.key}"
        if not isinstance(self.dist, str) or self.dist not in DISTRIBUTIONS:
            raise ConfigError.at(
                f"{where}.dist", f"{self.dist!r}: one of {', '.join(DISTRIBUTIONS)}"
            )
        for name in DIST_KEYS[self.dist]:
            value = getattr(self, name)
            if name == "values":
                if not isinstance(value, (list, tuple)):
                    raise ConfigError.at(f"{where}.values", f"expected a list, got {value!r}")
                continue
            if not _is_number(value):
                raise ConfigError.at(f"{where}.{name}", f"expected a number, got {shown(value)}")
            if not math.isfinite(_float(value, f"{where}.{name}")):
                raise ConfigError.at(f"{where}.{name}", f"{value}: must be finite")
        if self.dist == "uniform":
            if not self.low <= self.high:
                raise ConfigError.at(where, f"low {self.low} > high {self.high}")
            if not math.isfinite(float(self.high) - float(self.low)):
                raise ConfigError.at(where, "low and high so far apart that draws overflow")
        if self.dist == "normal":
            if not self.std >= 0:
                raise ConfigError.at(f"{where}.std", f"{self.std}: must be >= 0")
            if not math.isfinite(abs(float(self.mean)) + 64.0 * float(self.std)):
                raise ConfigError.at(f"{where}.std", f"{self.std}: so large that draws overflow")
        if self.dist == "choice":
            if not self.values:
                raise ConfigError.at(f"{where}.values", "needs at least one value")
            for i, v in enumerate(self.values):
                if not (_is_number(v) or isinstance(v, str)):
                    raise ConfigError.at(
                        f"{where}.values[{i}]", f"{v!r}: the values are numbers or strings"
                    )
                if isinstance(v, (float, np.floating)) and not math.isfinite(v):
                    raise ConfigError.at(f"{where}.values[{i}]", f"{v}: must be finite")


@dataclass
class _Target:
    """Where one parameter's draws go in the configuration's dict, and how."""

    param: Param
    key: str
    """The key without its indices, ``plant.q0``."""
    container: Any
    """The dict or list (inside the study's working dict) that holds the slots."""
    slots: list[Any]
    """The keys or indices in ``container`` written, one draw each, in order."""
    columns: list[str]
    kind: str
    """``float``, ``int`` or ``str``: the type of the drawn values."""
    values: list[Any]
    """A choice's values, converted to ``kind``."""


@dataclass
class _Plan:
    data: dict[str, Any]
    """The base as a dict, which the draws overwrite in place run after run."""
    targets: list[_Target]
    dtypes: dict[str, Any]
    """The drawn columns and their numpy dtypes, in table order."""


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of a run beyond :data:`METRICS`, one column each in a study's
    table: ``compute(result, config)`` returns a number per name in ``names``
    (a name it leaves out is NaN). It runs where the run ran (a process pool's
    worker, a Dask worker), so it is a module-level function that pickles; an
    error it raises makes the run's row ``failed``."""

    names: tuple[str, ...]
    compute: Callable[[Result, Config], dict[str, float]]


@dataclass
class Study:
    """A study: ``base`` (a Config), the ``params`` to draw, ``runs``, ``seed``,
    the ``windows`` (s) of the max-|e| metrics, and ``batch``: runs per task
    sent to an executor (and per call of the core locally). ``prepare`` and
    ``metrics`` are for programs built on studies (``motionforce compare``):
    a function setting each run's values that follow from its draws, and
    further per-run metrics.

    A study is refused (:class:`ConfigError`) when its table, traces and batches
    in flight would take more than :data:`MEMORY_LIMIT` (2 GiB)."""

    base: Config
    params: list[Param] = field(default_factory=list)
    runs: int = 100
    seed: int = 0
    windows: list[tuple[float, float]] = field(default_factory=list)
    batch: int = 25
    trace_points: int = 200
    """Points of the common time grid on which e(t) and tau(t) are kept per run."""
    prepare: Callable[[dict[str, Any]], None] | None = None
    """Called on each run's configuration (its tables as the core reads them, to
    change in place) after its draws, in the calling process, before the run:
    for values that follow from the drawn ones (a start moved onto a drawn
    surface). Default none."""
    metrics: RunMetrics | None = None
    """Further per-run metrics, columns after :data:`METRICS`. Default none."""

    @classmethod
    def from_dict(cls, data: dict[str, Any], root: str | Path | None = None) -> Study:
        """A study from a dict (a parsed TOML file). A relative ``base`` path is
        looked up in ``root`` (the study file's folder) first, then in the working
        directory."""
        if not isinstance(data, dict):
            raise ConfigError.at("study", f"expected a table, got {type(data).__name__}")
        config_keys = set(Config.__dataclass_fields__)
        for key in data:
            if key in STUDY_KEYS:
                continue
            if key in config_keys:
                raise ConfigError.at(
                    str(key),
                    "not a study key: this looks like a scenario file; a study names a "
                    'scenario or scenario file as its base (base = "mine.toml") and changes '
                    f"it under [overrides]; study keys: {', '.join(STUDY_KEYS)}",
                )
            raise ConfigError.at(
                str(key), f"unknown study key; known: {', '.join(sorted(STUDY_KEYS))}"
            )
        cfg = _base(data.get("base", "paper-holonomic"), root)
        overrides = data.get("overrides", {})
        if not isinstance(overrides, dict):
            raise ConfigError.at("overrides", f"expected a table, got {overrides!r}")
        changes = list(_flatten(overrides, "overrides"))
        try:
            # all at once: a tagged table's kind and its keys, in any order
            cfg = cfg.with_values(changes)
        except ConfigError as err:
            keys = [k for k, _ in changes]
            kinds = [
                k for k in keys if k.endswith(".kind") and err.field.startswith(k[: -len("kind")])
            ]
            if err.field not in keys and kinds:
                # a key the overrides do not give, of the kind they set: the kind's override
                raise ConfigError.at(
                    f"overrides.{kinds[-1]}", f"{err.field}: {err.reason}"
                ) from None
            raise ConfigError.at(f"overrides.{err.field}", err.reason) from None
        specs = data.get("params", {})
        if not isinstance(specs, dict):
            raise ConfigError.at("params", f"expected a table of parameters, got {specs!r}")
        params = []
        for key, spec in _param_specs(specs):
            if not isinstance(spec, dict):
                raise ConfigError.at(f"params.{key}", "expected a table (dist = ..., ...)")
            dist = spec.get("dist", "uniform")
            if not isinstance(dist, str) or dist not in DISTRIBUTIONS:
                raise ConfigError.at(
                    f"params.{key}.dist", f"{dist!r}: one of {', '.join(DISTRIBUTIONS)}"
                )
            allowed = ("dist", *DIST_KEYS[dist])
            for name in spec:
                if name in allowed:
                    continue
                if any(name in keys for keys in DIST_KEYS.values()):
                    takes = ", ".join(DIST_KEYS[dist])
                    raise ConfigError.at(
                        f"params.{key}.{name}",
                        f"not a parameter of dist {dist!r}, which takes {takes}",
                    )
                known = sorted({"dist", *(k for keys in DIST_KEYS.values() for k in keys)})
                raise ConfigError.at(
                    f"params.{key}.{name}", f"unknown key; known: {', '.join(known)}"
                )
            params.append(Param(key=key, **spec))
        windows = data.get("windows", [])
        if not isinstance(windows, (list, tuple)):
            raise ConfigError.at("windows", f"expected a list of [t0, t1] pairs, got {windows!r}")
        kwargs = {k: data[k] for k in ("runs", "seed", "batch", "trace_points") if k in data}
        study = cls(base=cfg, params=params, windows=list(windows), **kwargs)
        try:
            study.check()
        except ConfigError as err:
            # the base is checked as a whole: name an override where one is at fault
            rest = err.field.removeprefix("base.")
            keys = [k for k, _ in _flatten(overrides, "")]
            related = [k for k in keys if _related(rest, k)] or [
                # a kind set by an override asks for keys of its own in its table
                k
                for k in keys
                if k.endswith(".kind") and _within(rest, k.rpartition(".")[0])
            ]
            if rest != err.field and related:
                if len(related) == 1 and not _within(rest, related[0]):
                    # the core names the table (plant); the one override in it is at fault
                    raise ConfigError.at(
                        f"overrides.{related[0]}", f"{rest}: {err.reason}"
                    ) from None
                raise ConfigError.at(f"overrides.{rest}", err.reason) from None
            raise
        return study

    @classmethod
    def load(cls, path: str | Path) -> Study:
        """Reads a study from a TOML file; errors name the file (and, where
        known, the key's line)."""
        path = as_path(path)
        text = _read_text(path)
        data = loads_toml(text, str(path), example='base = "paper-holonomic"')
        try:
            return cls.from_dict(data, root=path.parent)
        except ConfigError as err:
            if err.line is not None:
                raise
            raise with_line(err, text, str(path)) from None

    def check(self) -> None:
        """Checks the whole spec against its base, without running anything:
        types and ranges of every key, every parameter's field and values, and the
        memory the study would take. Fills in the default windows (the thirds of
        the duration)."""
        self._plan()

    def _plan(self, in_flight: int = 1) -> _Plan:
        if not isinstance(self.base, Config):
            raise ConfigError.at("base", f"expected a Config, got {type(self.base).__name__}")
        if isinstance(self.base.plant, PythonPlant):
            raise ConfigError.at(
                "base", "a Python plant cannot be sent to a study's runs; use a built-in plant"
            )
        _check_int("runs", self.runs, 1)
        _check_int("seed", self.seed, 0)
        _check_int("batch", self.batch, 1)
        _check_int("trace_points", self.trace_points, 2)
        if not isinstance(self.params, (list, tuple)) or not all(
            isinstance(p, Param) for p in self.params
        ):
            raise ConfigError.at("params", "expected a list of Param")
        for p in self.params:
            if not isinstance(p.key, str) or not p.key:
                raise ConfigError.at("params", f"{p.key!r}: a key is a dotted name")
            p.check()
        plan = self._targets()
        self._check_base(plan)
        self._check_windows(any(t.key == "duration" for t in plan.targets))
        self._check_hooks(plan)
        self._check_memory(plan, in_flight)
        return plan

    def _check_hooks(self, plan: _Plan) -> None:
        if self.prepare is not None and not callable(self.prepare):
            raise ConfigError.at("prepare", f"{shown(self.prepare)}: a function or None")
        if self.metrics is None:
            return
        if not isinstance(self.metrics, RunMetrics):
            raise ConfigError.at("metrics", f"{shown(self.metrics)}: a RunMetrics or None")
        windows = (f"max_e[{a:g},{b:g}]" for a, b in self.windows)
        taken = {*_FIXED, *plan.dtypes, *windows}
        for name in self.metrics.names:
            if not isinstance(name, str) or name in taken:
                raise ConfigError.at("metrics", f"{name!r}: a column of its own is needed")
            taken.add(name)

    def _base_data(self) -> dict[str, Any]:
        """The base configuration's tables as the core reads them: a plant's
        ``robot:NAME`` file is the installed robot's path."""
        return self.base._for_core()

    def _targets(self) -> _Plan:
        data = self._base_data()
        targets: list[_Target] = []
        dtypes: dict[str, Any] = {}
        taken: dict[str, str] = {}
        for p in self.params:
            where = f"params.{p.key}"
            path, indices = _parse_key(p.key)
            node: Any = data
            for depth, part in enumerate(path):
                if not isinstance(node, dict) or part not in node:
                    other = _kinds_of(path[:depth], part)
                    if other is not None and isinstance(node, dict):
                        raise ConfigError.at(
                            where,
                            f"belongs to kind {other}, not to the base's "
                            f"{'.'.join(path[:depth])} kind {json.dumps(node.get('kind'))}",
                        )
                    raise ConfigError.at(where, "no such key in the base configuration")
                node = node[part]
            container: Any = None
            slot: Any = None
            for depth, index in enumerate(indices):
                if not isinstance(node, list):
                    raise ConfigError.at(where, "not a list in the base configuration")
                if index >= len(node):
                    shown = f"{'.'.join(path)}{''.join(f'[{i}]' for i in indices[:depth])}"
                    raise ConfigError.at(
                        where, f"no such entry: {shown} has {len(node)} entries in the base"
                    )
                container, slot, node = node, index, node[index]
            if isinstance(node, dict):
                raise ConfigError.at(where, "a table, not a value: draw one of its keys")
            if ".".join(path) == "plant.kind":
                raise ConfigError.at(
                    where, "the plant's kind cannot be drawn (each kind has its own fields)"
                )
            if path[-1] == "kind" and KINDS.get(_class_name(path[:-1])):
                raise ConfigError.at(
                    where,
                    f"the kind of {'.'.join(path[:-1])} cannot be drawn (each kind has its own "
                    "keys); run a study per kind",
                )
            name = "".join([".".join(path), *(f"[{i}]" for i in indices)])
            if isinstance(node, list):
                if not node:
                    raise ConfigError.at(
                        where, "an empty list in the base: there is no entry to draw"
                    )
                if any(isinstance(v, (list, dict)) for v in node):
                    raise ConfigError.at(
                        where, f"a list of lists: draw one row ({name}[0]) or entry ({name}[0][0])"
                    )
                container, slots = node, list(range(len(node)))
                columns = [f"{name}[{i}]" for i in slots]
                entries = node
            else:
                if container is None:
                    parent: Any = data
                    for part in path[:-1]:
                        parent = parent[part]
                    container, slot = parent, path[-1]
                slots, columns, entries = [slot], [name], [node]
            kinds = {_kind(v) for v in entries}
            if len(kinds) != 1 or None in kinds:
                raise ConfigError.at(where, "only numbers and strings can be drawn")
            kind = kinds.pop()
            assert kind is not None
            for column in columns:
                if column in taken:
                    raise ConfigError.at(where, f"draws {column}, which {taken[column]} draws too")
                taken[column] = where
            values = self._choice_values(p, kind, where)
            targets.append(_Target(p, ".".join(path), container, slots, columns, kind, values))
            for column in columns:
                if kind == "str":
                    dtypes[column] = np.dtype(f"<U{max(1, *(len(v) for v in values))}")
                else:
                    dtypes[column] = np.dtype(np.int64 if kind == "int" else np.float64)
        signals = data.get("signals", [])
        needed = ["e", "tau"] + (["e_lam"] if self.base.holonomic else [])
        law_drawn = any(t.key == "controller.law" for t in targets)
        if data["controller"]["law"] == "robust" or law_drawn:
            needed += ["V", "nu", "delta"]
        bounds_given = any(c != 0 for c in data["controller"]["bounds"]) or any(
            t.key.startswith("controller.bounds") for t in targets
        )
        if (data["controller"]["law"] == "adaptive" or law_drawn) and bounds_given:
            needed += ["V", "nu", "delta_bar"]  # Theorems 3/4 with the true bounds
        needed = list(dict.fromkeys(needed))
        missing = [s for s in needed if s not in signals]
        if missing and not any(t.key == "signals" for t in targets):
            raise ConfigError.at(
                "overrides.signals",
                f"a study's metrics need {', '.join(missing)} recorded "
                f"(the signals are {', '.join(SIGNALS[1:])})",
            )
        return _Plan(data, targets, dtypes)

    def _choice_values(self, p: Param, kind: str, where: str) -> list[Any]:
        if p.dist != "choice":
            if kind == "int":
                raise ConfigError.at(
                    where,
                    f"an integer field: dist {p.dist!r} draws real numbers; "
                    'use dist = "choice" with integer values',
                )
            if kind == "str":
                raise ConfigError.at(
                    where, f'a string field: use dist = "choice" with string values, not {p.dist!r}'
                )
            return []
        out: list[Any] = []
        for i, v in enumerate(p.values):
            at = f"{where}.values[{i}]"
            if kind == "str":
                if not isinstance(v, str):
                    raise ConfigError.at(at, f"{v!r}: the field is a string, so are its values")
                out.append(v)
            elif isinstance(v, str):
                raise ConfigError.at(at, f"{v!r}: the field is a number, so are its values")
            elif kind == "int":
                if not (_is_int(v) or float(v).is_integer()):
                    raise ConfigError.at(at, f"{v!r}: the field is an integer")
                value = int(v)
                if not -(2**63) <= value < 2**63:
                    raise ConfigError.at(at, f"{shown(value)}: out of the 64-bit range")
                out.append(value)
            else:
                out.append(_float(v, at))
        if kind == "str":
            # a string is a variant (controller.law, mode, ...): each must be one
            for i, v in enumerate(out):
                data = self._base_data()
                _assign(data, p.key, v)
                try:
                    _core.validate(data)
                except ConfigError as err:
                    if _related(err.field, p.key):
                        raise ConfigError.at(
                            f"{where}.values[{i}]", f"{v!r}: {err.reason}"
                        ) from None
        return out

    def _check_base(self, plan: _Plan) -> None:
        """The base with its overrides, and each drawn key at a representative
        value, must pass the core's validation before any run: an error that no
        draw can cure would fail every run. A drawn value's own error (a range
        that reaches past its field's limits) is left to the runs it fails."""
        saved = [[t.container[s] for s in t.slots] for t in plan.targets]
        candidates = [_candidates(t) for t in plan.targets]
        tried = [0] * len(plan.targets)
        try:
            for t, values in zip(plan.targets, candidates, strict=True):
                for slot in t.slots:
                    t.container[slot] = values[0]
            while True:
                try:
                    self._validate(plan.data)
                    return
                except ConfigError as err:
                    blamed = [i for i, t in enumerate(plan.targets) if _related(err.field, t.key)]
                    untried = [i for i in blamed if tried[i] + 1 < len(candidates[i])]
                    if untried:
                        # another of its candidates may cure it: try that before blaming
                        i = untried[0]
                        tried[i] += 1
                        for slot in plan.targets[i].slots:
                            plan.targets[i].container[slot] = candidates[i][tried[i]]
                        continue
                    if any(_within(err.field, plan.targets[i].key) for i in blamed):
                        return
                    if not blamed:
                        # an error on a key no draw writes (plant.q0) may still be the draws'
                        self._blame_a_draw(plan, saved, candidates, err, self._validate)
                    raise ConfigError.at(
                        f"base.{err.field}",
                        f"{err.reason} (the study's base, before any draw)",
                    ) from None
        finally:
            for t, values in zip(plan.targets, saved, strict=True):
                for slot, value in zip(t.slots, values, strict=True):
                    t.container[slot] = value

    def _validate(self, data: dict[str, Any]) -> None:
        """The core's validation of a run's tables, as :attr:`prepare` leaves them."""
        if self.prepare is not None:
            data = _copy(data)
            try:
                self.prepare(data)
            except MotionForceError:
                pass  # what it could not prepare, the core names
        _core.validate(data)

    @staticmethod
    def _blame_a_draw(
        plan: _Plan,
        saved: list[list[Any]],
        candidates: list[list[Any]],
        err: ConfigError,
        validate: Callable[[dict[str, Any]], None],
    ) -> None:
        """For ``err``, which the base with the draws' first candidates raised on a
        key no draw writes: returns where the base as written fails too (the base is
        at fault); else finds the drawn key that cures it when put back to the base's
        value and returns if another of its candidates passes (the runs it fails will
        say so), or raises naming that key and the values tried."""

        def put(t: _Target, values: list[Any]) -> None:
            for slot, value in zip(t.slots, values, strict=True):
                t.container[slot] = value

        def passes() -> bool:
            try:
                validate(plan.data)
            except ConfigError:
                return False
            return True

        current = [[t.container[s] for s in t.slots] for t in plan.targets]
        try:
            for t, values in zip(plan.targets, saved, strict=True):
                put(t, values)
            if not passes():
                return
            for t, values in zip(plan.targets, current, strict=True):
                put(t, values)
            for i, t in enumerate(plan.targets):
                put(t, saved[i])
                cured = passes()
                put(t, current[i])
                if not cured:
                    continue
                for value in candidates[i]:
                    put(t, [value] * len(t.slots))
                    if passes():
                        return
                tried = ", ".join(repr(v) for v in candidates[i])
                raise ConfigError.at(
                    f"params.{t.param.key}",
                    f"every value tried ({tried}) fails, where the study's base passes: "
                    f"{err.field}: {err.reason}",
                ) from None
        finally:
            for t, values in zip(plan.targets, current, strict=True):
                put(t, values)

    def _check_windows(self, duration_drawn: bool) -> None:
        if not isinstance(self.windows, (list, tuple)):
            raise ConfigError.at(
                "windows", f"expected a list of [t0, t1] pairs, got {self.windows!r}"
            )
        d = self.base.duration
        if not self.windows:
            self.windows = [(0.0, d / 3), (d / 3, 2 * d / 3), (2 * d / 3, d)]
            return
        windows: list[tuple[float, float]] = []
        names: dict[str, int] = {}
        for i, w in enumerate(self.windows):
            at = f"windows[{i}]"
            if not isinstance(w, (list, tuple)) or len(w) != 2:
                raise ConfigError.at(at, f"{w!r}: a window is a pair [t0, t1] (s)")
            if not all(_is_number(x) for x in w):
                raise ConfigError.at(at, f"{list(w)!r}: t0 and t1 are numbers (s)")
            a, b = _float(w[0], at), _float(w[1], at)
            if not (math.isfinite(a) and math.isfinite(b)):
                raise ConfigError.at(at, f"[{a:g}, {b:g}]: t0 and t1 must be finite")
            if not a < b:
                raise ConfigError.at(at, f"[{a:g}, {b:g}]: needs t0 < t1")
            if a < 0 or (not duration_drawn and b > d * (1 + 1e-12)):
                raise ConfigError.at(
                    at, f"[{a:g}, {b:g}]: outside the run, [0, {d:g}] s (the base's duration)"
                )
            name = f"max_e[{a:g},{b:g}]"
            if name in names:
                raise ConfigError.at(
                    at, f"[{a!r}, {b!r}]: its column {name} is also windows[{names[name]}]'s"
                )
            names[name] = i
            windows.append((a, b))
        self.windows = windows

    def memory(self, in_flight: int = 1) -> int:
        """The memory (bytes) the study plans to hold: the table and the traces,
        and ``in_flight`` batches' configurations and traces."""
        return self._memory(self._targets(), in_flight)[0]

    def _memory(self, plan: _Plan, in_flight: int) -> tuple[int, int]:
        """(everything, the table and traces alone), bytes."""
        columns = 1 + len(self.windows) + len(METRICS) - 1  # run and the metrics
        columns += len(self.metrics.names) if self.metrics is not None else 0
        per_run = 8 * columns + sum(dt.itemsize for dt in plan.dtypes.values())
        per_run += np.dtype("<U6").itemsize + 8  # status, and error (an object)
        per_run += 8 * 2 * self.trace_points  # |e| and |tau| on the grid
        table = self.runs * per_run
        config_bytes = _bytes_of(plan.data)
        per_run_in_flight = config_bytes + 2 * (8 * 2 * self.trace_points) + 1024
        return table + in_flight * min(self.batch, self.runs) * per_run_in_flight, table

    def _check_memory(self, plan: _Plan, in_flight: int) -> None:
        total, table = self._memory(plan, in_flight)
        if total <= MEMORY_LIMIT:
            return
        limit = f"the {MEMORY_LIMIT / 2**30:g} GiB limit (motionforce.study.MEMORY_LIMIT)"
        if table > MEMORY_LIMIT:
            raise ConfigError.at(
                "runs",
                f"{self.runs}: the table and traces would take {table / 2**30:.1f} GiB, "
                f"more than {limit}; run fewer runs or fewer trace_points, or split the "
                "study by seed",
            )
        raise ConfigError.at(
            "batch",
            f"{self.batch}: {in_flight} batch(es) in flight and the table would take "
            f"{total / 2**30:.1f} GiB, more than {limit}; use a smaller batch",
        )

    def batches(self) -> Iterator[tuple[int, list[dict[str, Any]], dict[str, np.ndarray]]]:
        """The runs' configurations, ``batch`` at a time, as ``(first run, their
        tables as the core reads them, drawn values by column)``; the draws come
        in order from the seed, so they do not depend on the batch size. A drawn
        number that is not finite raises :class:`ConfigError` naming its key."""
        return self._batches(self._plan())

    def _batches(
        self, plan: _Plan
    ) -> Iterator[tuple[int, list[dict[str, Any]], dict[str, np.ndarray]]]:
        rng = np.random.default_rng(self.seed)
        draws = [_drawer(t, rng) for t in plan.targets]
        data = plan.data
        for start in range(0, self.runs, self.batch):
            n = min(self.batch, self.runs - start)
            columns = {name: np.empty(n, dtype=dt) for name, dt in plan.dtypes.items()}
            tables = []
            for row in range(n):
                for t, draw in zip(plan.targets, draws, strict=True):
                    for slot, column in zip(t.slots, t.columns, strict=True):
                        v = draw()
                        if isinstance(v, float) and not math.isfinite(v):
                            _check_finite(v, column)
                        t.container[slot] = v
                        columns[column][row] = v
                table = _copy(data)
                if self.prepare is not None:
                    try:
                        self.prepare(table)
                    except MotionForceError:
                        pass  # the run fails where its start is, and the core says why
                tables.append(table)
            yield start, tables, columns

    def configs(self) -> tuple[list[Config], dict[str, np.ndarray]]:
        """All the runs' configurations and the drawn values, by column (at
        once: for looking at a small study; :func:`study` streams them)."""
        configs: list[Config] = []
        parts: list[dict[str, np.ndarray]] = []
        for _, tables, columns in self.batches():
            configs.extend(made_table(Config, table) for table in tables)
            parts.append(columns)
        names = parts[0] if parts else {}
        return configs, {k: np.concatenate([p[k] for p in parts]) for k in names}


def _copy(value: Any) -> Any:
    """A configuration's tables (dicts, lists and plain values), sharing nothing."""
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


def _bytes_of(value: Any) -> int:
    """The memory (bytes) a configuration's tables hold, their values included."""
    size = sys.getsizeof(value)
    if isinstance(value, dict):
        return size + sum(sys.getsizeof(k) + _bytes_of(v) for k, v in value.items())
    if isinstance(value, list):
        return size + sum(_bytes_of(v) for v in value)
    return size


def _check_int(name: str, value: Any, least: int) -> None:
    if not _is_int(value):
        raise ConfigError.at(name, f"expected an integer, got {shown(value)}")
    if value < least:
        raise ConfigError.at(name, f"{shown(value)}: must be at least {least}")
    if value >= 2**63:
        raise ConfigError.at(name, f"{shown(value)}: must be less than 2**63")


def _float(value: Any, name: str) -> float:
    """A number as a float; an integer too large for one is a ConfigError."""
    try:
        return float(value)
    except OverflowError:
        raise ConfigError.at(name, f"{shown(value)}: too large for a float") from None


def _kind(value: Any) -> str | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, float):
        return "float"
    if isinstance(value, int):
        return "int"
    if isinstance(value, str):
        return "str"
    return None


def _drawer(t: _Target, rng: np.random.Generator) -> Callable[[], Any]:
    """One draw for ``t``: the same calls on ``rng`` as :meth:`Param.draw`."""
    p = t.param
    if p.dist == "uniform":
        low, high = p.low, p.high
        return lambda: float(rng.uniform(low, high))
    if p.dist == "normal":
        mean, std = p.mean, p.std
        return lambda: float(rng.normal(mean, std))
    values, n = t.values, len(t.values)
    return lambda: values[int(rng.integers(n))]


def _read_text(path: str | Path, what: str = "a study file") -> str:
    """A TOML file's text, or a FileError naming it (a ConfigError if it is
    over 1 MiB)."""
    return read_toml(path, what)


def _base(base: Any, root: str | Path | None) -> Config:
    """The base configuration: a Config, a dict, a scenario name or a TOML file (a
    relative path is looked up in ``root`` first, then in the working directory)."""
    if isinstance(base, Config):
        return base
    if isinstance(base, dict):
        try:
            return Config.from_dict(base)
        except ConfigError as err:
            raise ConfigError.at(f"base.{err.field}", err.reason) from None
        except RecursionError:
            raise ConfigError.at("base", "nested too deeply") from None
    if not isinstance(base, (str, Path)) or not str(base):
        raise ConfigError.at("base", f"expected a scenario name or a TOML file, got {base!r}")
    text = str(base)
    looks_like_file = isinstance(base, Path) or text.lower().endswith(".toml") or "/" in text
    if not looks_like_file and text in scenarios():
        return scenario(text)
    candidates = [Path(text)]
    if root is not None and not Path(text).is_absolute():
        candidates.insert(0, Path(root) / text)
    found = next((c for c in candidates if c.exists()), None)
    if found is None:
        if looks_like_file:
            raise ConfigError.at("base", f"{text}: no such file")
        known = ", ".join(scenarios())
        raise ConfigError.at("base", f"{text!r}: no such scenario ({known}) or file")
    source = _read_text(found, "a scenario file (the study's base)")
    return Config.from_toml(source, str(found))


def _flatten(tree: dict[str, Any], prefix: str, depth: int = 0) -> Iterable[tuple[str, Any]]:
    """The leaves of nested tables as ``(dotted key, value)``, the key relative to
    ``prefix`` (which names the table in errors)."""
    if depth > _MAX_DEPTH:
        raise ConfigError.at(prefix, "nested too deeply")
    for k, v in tree.items():
        if isinstance(v, dict):
            for key, value in _flatten(v, f"{prefix}.{k}", depth + 1):
                yield f"{k}.{key}", value
        else:
            yield str(k), v


def _param_specs(
    tree: dict[str, Any], prefix: str = "", depth: int = 0
) -> Iterable[tuple[str, Any]]:
    """``params``' entries by dotted key: ``[params."plant.m1"]`` and
    ``[params.plant.m1]`` (tables nested by the key's dots) alike."""
    if depth > _MAX_DEPTH:
        raise ConfigError.at(f"params.{prefix}", "nested too deeply")
    spec_keys = {"dist", *(k for keys in DIST_KEYS.values() for k in keys)}
    for k, v in tree.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        nested = (
            isinstance(v, dict)
            and v
            and all(isinstance(x, dict) for x in v.values())
            and not set(v) & spec_keys
        )
        if nested:
            yield from _param_specs(v, key, depth + 1)
        else:
            yield key, v


_KEY = re.compile(r"^([^\[\]]+)((?:\[\d+\])*)$")


def _kinds_of(table: list[str], key: str) -> str | None:
    """The kinds the key ``key`` of the tagged table at ``table`` belongs to, as
    a message names them; None for a key of every kind or of no tagged table."""
    try:
        cls = _table_class(table)
    except (KeyError, TypeError):
        return None
    kinds = KINDS.get(getattr(cls, "__name__", ""), {}).get(key)
    return " or ".join(map(json.dumps, kinds)) if kinds else None


def _parse_key(key: str) -> tuple[list[str], list[int]]:
    m = _KEY.match(key)
    if m is None or any(not part for part in m[1].split(".")):
        raise ConfigError.at(f"params.{key}", "not a key: dotted names, then [i] indices")
    return m[1].split("."), [int(i) for i in re.findall(r"\[(\d+)\]", m[2])]


def _assign(data: dict[str, Any], key: str, value: Any) -> None:
    """Sets ``key`` (a key :func:`_parse_key` accepts, present in ``data``)."""
    path, indices = _parse_key(key)
    node: Any = data
    for part in path[:-1]:
        node = node[part]
    if not indices:
        node[path[-1]] = value
        return
    node = node[path[-1]]
    for index in indices[:-1]:
        node = node[index]
    node[indices[-1]] = value


def _within(a: str, b: str) -> bool:
    """Whether the key ``a`` is ``b`` or a key inside it (indices ignored)."""
    a, b = re.sub(r"\[\d+\]", "", a), re.sub(r"\[\d+\]", "", b)
    return a == b or a.startswith(b + ".")


_CANDIDATES = 16
"""The most values of one drawn key tried when the base is checked."""


def _candidates(t: _Target) -> list[Any]:
    """Values of ``t``'s draws to check the base with, the representative first:
    the middle and the ends of a uniform range, the mean and one deviation
    either side of a normal, a choice's values (the first few)."""
    p = t.param
    if p.dist == "uniform":
        low, high = float(p.low), float(p.high)
        return [low + (high - low) / 2, low, high]
    if p.dist == "normal":
        mean, std = float(p.mean), float(p.std)
        return [mean, mean - std, mean + std]
    return list(t.values[:_CANDIDATES])


def _related(a: str, b: str) -> bool:
    """Whether one of two keys (``plant.q0``, ``plant.q0[1]``) lies within the other."""
    a, b = re.sub(r"\[\d+\]", "", a), re.sub(r"\[\d+\]", "", b)
    return a == b or a.startswith(b + ".") or b.startswith(a + ".")


@dataclass(repr=False)
class StudyResult:
    """A study's table (one row per run) and the runs' traces on a common grid.

    ``columns`` is the table as a dict of numpy arrays (``run``, the drawn values,
    ``status``, ``error``, the metrics); ``table`` is the same as a pandas DataFrame
    where pandas is installed, else that dict. :meth:`to_pandas` and
    :meth:`to_xarray` give the table and the traces as a DataFrame or a Dataset."""

    columns: dict[str, np.ndarray]
    t: np.ndarray
    """The common time grid of the traces (s)."""
    e: np.ndarray
    """max_i |e_i| per run on ``t`` (runs, points); NaN past a failed run's end."""
    tau: np.ndarray
    """max_i |tau_i| per run on ``t`` (runs, points)."""
    config: Config | None = None
    """The study's base configuration (its units label the metrics), or None."""

    def __repr__(self) -> str:
        about = ""
        if self.config is not None:
            about = f"{self.config.plant.kind}, {self.config.controller.law}; "
        drawn = [k for k in self.columns if k not in _FIXED and not k.startswith("max_e[")]
        return (
            f"StudyResult({about}{study_summary(self)}; drawn: {', '.join(drawn) or 'none'}; "
            f"traces on {len(self.t)} points)"
        )

    @property
    def table(self) -> Any:
        """The table as a pandas DataFrame where pandas is installed, else
        :attr:`columns` (a dict of arrays)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError:
            return self.columns
        return pd.DataFrame(self.columns)

    def frame(self) -> Any:
        """The table as a pandas DataFrame (pandas must be installed), as
        ``pandas.DataFrame(columns)``: indexed 0.. with ``run`` a column."""
        pd = require("pandas", "StudyResult.frame")
        return pd.DataFrame(self.columns)

    def units(self) -> dict[str, str]:
        """The unit of each metric column, from the base configuration's plant
        (``max_e``: the tracked coordinates', ``max_tau`` and ``chattering``: the
        inputs', ``max_e_lam``: lambda's; ``bound_held`` is 1, 0 or NaN), and of
        the traces ``abs_e`` and ``abs_tau``; empty without a configuration."""
        if self.config is None:
            return {}
        from .units import signal_units, unit_text

        u = signal_units(self.config)
        e, tau, lam = unit_text(u["e"]), unit_text(u["tau"]), unit_text(u["lam"])
        out = {k: e for k in self.columns if k.startswith("max_e[")}
        out.update(
            max_e=e, rms_e=e, abs_e=e, max_tau=tau, abs_tau=tau, chattering=tau,
            max_e_lam=lam, bound_held="1", t="s",
        )  # fmt: skip
        return out

    def to_pandas(self, traces: bool = False) -> Any:
        """The table as a pandas DataFrame indexed by ``run``, one column per drawn
        value, ``status``, ``error`` and metric; or, with ``traces=True``, the
        traces as a long DataFrame indexed by ``(run, t)`` (t in s) with the
        columns ``abs_e`` (max_i |e_i|) and ``abs_tau`` (max_i |tau_i|). The units
        are in ``frame.attrs["units"]``. Needs pandas (the ``tables`` extra):
        :class:`~motionforce.MissingDependencyError` otherwise."""
        pd = require("pandas", "StudyResult.to_pandas")
        units = self.units()
        if traces:
            runs, points = self.e.shape
            index = pd.MultiIndex.from_product([self.columns["run"], self.t], names=["run", "t"])
            frame = pd.DataFrame(
                {"abs_e": self.e.reshape(-1), "abs_tau": self.tau.reshape(-1)}, index=index
            )
            frame.attrs["units"] = {k: units[k] for k in ("abs_e", "abs_tau") if k in units}
            return frame
        data = {k: v.copy() for k, v in self.columns.items() if k != "run"}
        frame = pd.DataFrame(data, index=pd.Index(self.columns["run"].copy(), name="run"))
        frame.attrs["units"] = {k: v for k, v in units.items() if k in data}
        return frame

    def to_xarray(self) -> Any:
        """The table and the traces as an xarray Dataset over the dimensions
        ``run`` and ``time`` (the coordinate ``time`` is the grid ``t``, s): a
        variable per column of the table over ``run``, and ``abs_e`` (max_i
        |e_i|) and ``abs_tau`` (max_i |tau_i|) over ``(run, time)``; each
        variable's ``attrs["units"]`` where known. Needs xarray (the ``tables``
        extra): :class:`~motionforce.MissingDependencyError` otherwise."""
        xr = require("xarray", "StudyResult.to_xarray")
        units = self.units()

        def attrs(name: str) -> dict[str, str]:
            return {"units": units[name]} if name in units else {}

        variables: dict[str, Any] = {
            k: (("run",), v.copy(), attrs(k)) for k, v in self.columns.items() if k != "run"
        }
        variables["abs_e"] = (("run", "time"), self.e.copy(), attrs("abs_e"))
        variables["abs_tau"] = (("run", "time"), self.tau.copy(), attrs("abs_tau"))
        coords = {
            "run": ("run", self.columns["run"].copy()),
            "time": ("time", self.t.copy(), {"units": "s"}),
        }
        held, checked, runs = _bound_held_counts(self)
        meta: dict[str, Any] = {"runs": runs, "bound_held": held, "bound_checked": checked}
        if self.config is not None:
            meta.update(plant=self.config.plant.kind, law=self.config.controller.law)
        return xr.Dataset(variables, coords=coords, attrs=meta)

    def plot(
        self, path: str | Path | None = None, title: str | None = None, fig: Any = None
    ) -> Any:
        """The study's figure (:func:`motionforce.plotting.plot_study`): drawn on
        ``fig`` (an empty Figure) if given, written to ``path`` if given; returns
        the Figure."""
        return plot_study(self, path, title, fig=fig)

    def save(self, path: str | Path) -> Path:
        """Writes the table, atomically (the file is its old self or its whole new
        self): ``.csv`` (RFC 4180: every text cell and the header in quotes, so
        that any string, one with a comma, a quote, a line break or a leading
        ``#``, reads back as itself; numbers bare, floats as their shortest
        round-trip text) or ``.parquet`` (needs pandas and pyarrow). Any other extension, a
        missing folder or a missing library raises :class:`FileError` before
        anything is written."""
        return save_columns(self.columns, path)


def save_columns(columns: dict[str, np.ndarray], path: str | Path) -> Path:
    """Writes a table (a dict of equally long arrays) as :meth:`StudyResult.save`
    does: ``.csv`` or ``.parquet``, atomically, checked before anything is
    written. Returns the path."""
    path = check_writable(path, SAVE_SUFFIXES)
    if path.suffix.lower() == ".parquet":
        try:
            import pandas as pd  # type: ignore[import-untyped]
            import pyarrow  # type: ignore[import-untyped]  # noqa: F401
        except ImportError as exc:
            raise FileError.at(path, f"writing .parquet needs pandas and pyarrow ({exc})") from None
        frame = pd.DataFrame(columns)
        with atomic_open(path, "wb") as f:
            frame.to_parquet(f)
        return path
    names = list(columns)
    n = len(next(iter(columns.values()))) if names else 0
    with atomic_open(path, "w", newline="", encoding="utf-8") as f:
        # minimal quoting would leave a carriage return (not in the line
        # terminator) or a leading # bare: text is always quoted
        writer = csv.writer(f, lineterminator="\n", quoting=csv.QUOTE_NONNUMERIC)
        writer.writerow(names)
        for i in range(n):
            writer.writerow([_cell(columns[k][i]) for k in names])
    return path


def _cell(x: Any) -> float | int | str:
    """A cell as the csv module writes it: a number bare (a float as its shortest
    round-trip text), anything else as its text, quoted."""
    if isinstance(x, (float, np.floating)):
        return float(x)
    if isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_)):
        return int(x)
    return str(x)


def _one_line(text: str) -> str:
    """``text`` on one line: every run of whitespace (line breaks, U+2028
    included) one space, so that a row of the table is one line of its CSV."""
    return " ".join(text.split())


def _metrics(r: Result, cfg: Config, windows: list[tuple[float, float]]) -> dict[str, float]:
    out: dict[str, float] = {}
    for a, b in windows:
        out[f"max_e[{a:g},{b:g}]"] = r.max_abs("e", a, b)
    e = np.abs(r.e).max(axis=1) if r.e.size else np.zeros(len(r))
    out["rms_e"] = float(np.sqrt(np.mean(e**2))) if e.size else math.nan
    out["max_e_lam"] = r.max_abs("e_lam") if cfg.holonomic else math.nan
    out["max_tau"] = r.max_abs("tau")
    out["chattering"] = float(np.abs(np.diff(r.tau, axis=0)).sum()) if len(r) > 1 else 0.0
    if cfg.controller.law == "robust":
        out["bound_held"] = float(lyapunov_margin(r) >= -1e-9 * (1.0 + float(r.V[0])))
    elif states_bound(cfg):
        # Theorems 3 and 4 with the true bounds given (V recorded with c_tilde).
        margin = theorem_margin(r, "adaptive")
        out["bound_held"] = float(margin >= -1e-9 * (1.0 + float(r.V[0])))
    else:
        out["bound_held"] = math.nan
    return out


def states_bound(cfg: Config) -> bool:
    """Whether a run of ``cfg`` has a stated bound that ``bound_held`` checks: the
    robust laws' Theorem 1 or 2, the adaptive laws' Theorem 3 or 4 where the true
    bounds are given (``controller.bounds``); the other laws state none."""
    law = cfg.controller.law
    return law == "robust" or (law == "adaptive" and any(c != 0.0 for c in cfg.controller.bounds))


_INDEXED = re.compile(r"^configs\[(\d+)\]\.(.*)$")


def _simulate(configs: list[dict[str, Any]]) -> list[Any]:
    """``simulate_many`` over the configurations' tables, a dict or an exception
    per run; a configuration the core refuses is that run's ConfigError, not the
    batch's."""
    outs: list[Any] = [None] * len(configs)
    pending = list(range(len(configs)))
    while pending:
        try:
            done = _core.simulate_many([configs[i] for i in pending], None)
        except MotionForceError as err:
            m = _INDEXED.match(getattr(err, "field", "") or "")
            if isinstance(err, ConfigError) and m and int(m[1]) < len(pending):
                outs[pending.pop(int(m[1]))] = ConfigError.at(m[2], err.reason)
                continue
            if len(pending) == 1:
                outs[pending[0]] = err
                return outs
            for i in pending:  # which one is not known: each on its own
                outs[i] = _simulate([configs[i]])[0]
            return outs
        for i, out in zip(pending, done, strict=True):
            outs[i] = out
        return outs
    return outs


_CHUNK = 4 * (os.cpu_count() or 1)
"""Runs per call of the core within a batch: their records exist at once."""


Row = tuple[str, str, dict[str, float], np.ndarray, np.ndarray, tuple[Any, ...] | None]
"""What :func:`run_batch` returns per run."""


def run_batch(
    configs: list[dict[str, Any]],
    windows: list[tuple[float, float]],
    grid: list[float],
    metrics: RunMetrics | None = None,
) -> list[Row]:
    """Runs one batch of configurations' tables (:meth:`Study.batches`; they
    pickle, for whatever process the batch lands in) and returns per run
    (status, error, metrics, |e| on the grid, |tau| on the grid, stiffness
    crossing): the last is the run's first instant with a step too coarse for
    the loop's feedback, the arguments of :meth:`StiffnessWarning.of`, or None.
    Importable at top level so that process pools and Dask can ship it. A run
    that fails is ``("failed", "Class: message", ...)``; a ``BaseException``
    that is not an ``Exception`` (``KeyboardInterrupt``) propagates."""
    rows = []
    t = np.asarray(grid, dtype=float)
    for start in range(0, len(configs), _CHUNK):
        chunk = configs[start : start + _CHUNK]
        outs = _simulate(chunk)
        for table, out in zip(chunk, outs, strict=True):
            rows.append(_row(table, out, windows, t, metrics))
    return rows


def _row(
    table: dict[str, Any],
    out: Any,
    windows: list[tuple[float, float]],
    t: np.ndarray,
    extra: RunMetrics | None = None,
) -> Row:
    if isinstance(out, BaseException) and not isinstance(out, Exception):
        raise out
    # the core has read these tables in the run: they become the classes unchecked
    cfg = made_table(Config, table)
    metrics: dict[str, float] = {}
    if isinstance(out, Exception):
        partial = getattr(out, "partial", None)
        status, error = "failed", _one_line(f"{type(out).__name__}: {out}")
    else:
        partial, status, error = Result.from_arrays(out, cfg), "ok", ""
    if isinstance(partial, Result) and len(partial) > 0:
        if status == "ok":
            try:
                metrics = _metrics(partial, cfg, windows)
                if extra is not None:
                    found = extra.compute(partial, cfg)
                    metrics.update((k, float(found[k])) for k in extra.names if k in found)
            except MotionForceError as err:
                status, error = "failed", _one_line(f"{type(err).__name__}: {err}")
        e = np.abs(partial.e).max(axis=1)
        tau = np.abs(partial.tau).max(axis=1)
        end = partial.t[-1]
        e_grid = np.where(t <= end, np.interp(t, partial.t, e), np.nan)
        tau_grid = np.where(t <= end, np.interp(t, partial.t, tau), np.nan)
    else:
        e_grid, tau_grid = np.full(len(t), np.nan), np.full(len(t), np.nan)
    # The warning itself is issued where the study runs, not in a worker.
    warning = getattr(partial, "stiffness_warning", None)
    crossing = None
    if warning is not None:
        w = warning
        crossing = (
            w.t,
            w.ratio,
            w.limit,
            w.method,
            w.step,
            w.stable_step,
            w.feedback_ratio,
            w.delta_floor,
            w.unbounded,
        )
    return status, error, metrics, e_grid, tau_grid, crossing


def study(
    spec: Study | dict[str, Any] | str | Path,
    executor: Executor | None = None,
    progress: bool | None | Callable[[int, int], None] = None,
    in_flight: int | None = None,
) -> StudyResult:
    """Runs a study. Locally (``executor=None``) in batches through
    :func:`motionforce.simulate_many` on all cores; with any
    ``concurrent.futures.Executor`` (a ``ProcessPoolExecutor``, a Dask
    ``Client.get_executor()``) one task per batch, with at most ``in_flight``
    batches submitted and not yet done (default: twice the executor's workers
    where it says, else 16). The configurations are drawn batch by batch as the
    runs go. A run that fails is a row with status ``failed`` and its error; the
    study goes on. When no run succeeds, the study raises the first run's error
    class (a :class:`MotionForceError`; ``DivergenceError`` when every run
    diverged) saying so, with the whole table as the error's ``partial``.

    ``progress``: a progress bar (tqdm: a widget in a notebook) counting the runs
    done, drawn where someone sees it by default (``None``: stderr is a terminal
    or a Jupyter kernel runs), always with ``True``, never with ``False``; a
    callable instead gets ``(runs done, runs)``, from ``(0, runs)`` on."""
    if isinstance(spec, (str, Path)):
        spec = Study.load(spec)
    elif isinstance(spec, dict):
        spec = Study.from_dict(spec)
    elif not isinstance(spec, Study):
        raise ConfigError.at("study", f"expected a Study, a dict or a file, got {shown(spec)}")
    if not (progress is None or isinstance(progress, bool) or callable(progress)):
        raise ConfigError.at(
            "progress",
            f"{shown(progress)}: True, False, None (where seen) or a callable taking (done, runs)",
        )
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ConfigError.at(
            "executor",
            f"expected a concurrent.futures.Executor (or None), got {type(executor).__name__}",
        )
    if executor is None:
        window = 1
    elif in_flight is not None:
        _check_int("in_flight", in_flight, 1)
        window = in_flight
    else:
        workers = getattr(executor, "_max_workers", None)
        window = 2 * workers if isinstance(workers, int) and workers > 0 else 16
    plan = spec._plan(window)
    runs, windows = spec.runs, list(spec.windows)
    grid = np.linspace(0.0, spec.base.duration, spec.trace_points)
    names = [f"max_e[{a:g},{b:g}]" for a, b in windows] + list(METRICS[1:])
    names += list(spec.metrics.names) if spec.metrics is not None else []
    table: dict[str, np.ndarray] = {"run": np.arange(runs)}
    table.update({k: np.empty(runs, dtype=dt) for k, dt in plan.dtypes.items()})
    table["status"] = np.full(runs, "", dtype="<U6")
    table["error"] = np.full(runs, "", dtype=object)
    table.update({name: np.full(runs, math.nan) for name in names})
    e = np.full((runs, len(grid)), math.nan)
    tau = np.full((runs, len(grid)), math.nan)
    bar = None if callable(progress) else _progress.bar(runs, "study", "run", progress)
    report: Callable[[int, int], None] | None = (
        (lambda done, total: bar.update_to(done)) if bar is not None
        else (progress if callable(progress) else None)
    )  # fmt: skip
    done = 0

    def store(start: int, rows: list[Any]) -> None:
        nonlocal done
        for i, (status, error, metrics, e_row, tau_row, crossing) in enumerate(rows, start):
            table["status"][i], table["error"][i] = status, error
            for name, value in metrics.items():
                table[name][i] = value
            e[i], tau[i] = e_row, tau_row
            if crossing is not None:
                warning = StiffnessWarning.of(*crossing)
                warning.args = (f"run {i}: {warning}",)
                warnings.warn(warning, stacklevel=3)
        done += len(rows)
        if report is not None:
            report(done, runs)

    try:
        if report is not None:
            report(0, runs)
        _run_batches(spec, plan, executor, window, windows, grid.tolist(), table, store)
    finally:
        if bar is not None:
            bar.close()  # what is printed next (an error, "interrupted") gets its own line
    result = StudyResult(columns=table, t=grid, e=e, tau=tau, config=spec.base)
    if not np.any(table["status"] == "ok"):
        raise _no_run_succeeded(result)
    return result


def _no_run_succeeded(result: StudyResult) -> MotionForceError:
    """The error of a study none of whose runs succeeded: of the first run's
    error class (a :class:`MotionForceError` where that is no class of
    motionforce), naming it, with the table as ``partial``."""
    from . import errors

    first = str(result.columns["error"][0])
    name, _, _ = first.partition(":")
    cls = getattr(errors, name, None)
    if not (isinstance(cls, type) and issubclass(cls, MotionForceError)):
        cls = MotionForceError
    runs = len(result.columns["run"])
    err = cls(f"no run of the study succeeded ({runs} of {runs} failed); run 0: {first}")
    err.partial = result
    return err


def _run_batches(
    spec: Study,
    plan: _Plan,
    executor: Executor | None,
    window: int,
    windows: list[tuple[float, float]],
    grid_list: list[float],
    table: dict[str, np.ndarray],
    store: Callable[[int, list[Any]], None],
) -> None:
    """Runs the study's batches here or on ``executor`` (at most ``window`` in
    flight), filling the drawn columns of ``table`` and handing each batch's rows
    to ``store``."""
    batches = spec._batches(plan)
    # the further metrics only where asked for: run_batch's three arguments otherwise
    extra: tuple[Any, ...] = () if spec.metrics is None else (spec.metrics,)
    if executor is None:
        for start, tables, drawn in batches:
            for k, v in drawn.items():
                table[k][start : start + len(tables)] = v
            store(start, run_batch(tables, windows, grid_list, *extra))
        return
    pending: dict[Future[Any], int] = {}

    def collect() -> None:
        finished, _ = wait(pending, return_when=FIRST_COMPLETED)
        for fut in finished:
            store(pending.pop(fut), fut.result())

    try:
        for start, tables, drawn in batches:
            for k, v in drawn.items():
                table[k][start : start + len(tables)] = v
            while len(pending) >= window:
                collect()
            pending[executor.submit(run_batch, tables, windows, grid_list, *extra)] = start
        while pending:
            collect()
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
