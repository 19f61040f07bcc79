"""The signals of a run, as numpy arrays."""

from __future__ import annotations

import csv
import math
import re
import zipfile
import zlib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ._files import as_path, atomic_open, check_writable, open_for_reading
from ._optional import require
from .config import SIGNAL_SCHEMAS, SIGNALS, Config
from .errors import (
    FileError,
    InputError,
    JointLimitWarning,
    MotionForceError,
    NotRecordedError,
    StiffnessWarning,
)

Array = npt.NDArray[np.float64]

__all__ = ["SIGNALS", "Result"]


class Result:
    """What a run recorded, one row per recorded instant: ``t`` and the signals
    named in its configuration's ``signals`` (all of :data:`SIGNALS` by default).
    Asking for a signal the run did not record raises :class:`NotRecordedError`
    (an ``AttributeError``) naming it. The arrays a simulation returns are views of
    one block of memory that the core filled, with no copy; the block lives as long
    as any of them does (``arr.copy()`` keeps one signal alone).

    Shapes, with k rows, n coordinates, m inputs, l constraints:

    - ``t`` (k,): time (s), ``k * dt`` (or ``k * control_period``) exactly;
    - ``q``, ``qdot``, ``qddot`` (k, n): coordinates, velocities, accelerations
      from (1) under the recorded torque;
    - ``tau`` (k, m): torque applied from that instant on;
    - ``lam``, ``e_lam``, ``e_lam_int`` (k, l): the exact constraint multiplier lambda
      from (1) under the recorded torque (``f = J^T lambda`` is the constraint's force
      on the plant; its unit and sign per plant in docs/conventions.md),
      ``e_lambda = lambda - lambda_d`` and the controller's integral of ``lam_sensed -
      lambda_d``;
    - ``lam_sensed`` (k, l): the force the controller read. In sampled mode
      ``lambda(t_k-)``, produced by the torque held over the previous period, while
      ``lam`` is ``lambda(t_k+)``, under the torque decided at ``t_k``: they differ
      wherever the torque changes (by 11 N/m at the start of the paper's arm at 1 kHz).
      The first reading is ``lambda(0)`` under zero torque, not zero (8.12 N/m for the
      paper's arm at rest). In continuous mode the same as ``lam``;
    - ``desired``, ``e``, ``s`` (k, n-l): the reference of the tracked
      coordinates, the error ``e = y - y_d`` and ``s = e' + rho e``;
    - ``c_hat`` (k, 5): the bound estimates (adaptive laws; zero for the others);
    - ``V`` (k,): the Lyapunov function: (10), ``s^T D_W s / 2``, for the robust laws
      and the baselines; for the adaptive laws ``s^T D_W s / 2 + sum c_tilde_i^2 /
      (2 gamma_i)`` with ``c_tilde = c_hat - c`` when the configuration gives the true
      bounds ``c`` (``controller.bounds`` not all zero; the adaptive law never reads
      them), else the printed (18), with ``c_hat`` (erratum 11: no theorem bounds it).
      :attr:`lyapunov_function` names the one a result holds;
    - ``residual`` (k,): ``|h(q)| + |J q'|`` (holonomic) or ``|J q'|``;
    - ``delta`` (k,): the law's delta(t);
    - ``nu`` (k,): the rate at that instant: for the robust laws and the baselines
      ``lambda_min(W^T K W) / lambda_max(W^T D W)`` with ``W = L`` or ``H`` (Theorems 1
      and 2; its minimum along the run is the constant their proofs use); for the
      adaptive laws ``min{lambda_min(W^T K W), sigma(t) / (2 gamma_i)} /
      max{lambda_max(W^T D W), 1 / gamma_i}`` (Theorems 3 and 4); ``K_z`` in place of
      ``W^T K W`` where configured;
    - ``delta_bar`` (k,): the additive term of ``V' <= -nu V + delta_bar``: delta(t)
      for the robust laws, ``delta(t) sum c_i + sigma(t) sum c_i^2 / (2 gamma_i)`` for
      the adaptive laws with known true bounds, NaN otherwise;
    - ``stiffness`` (k,): the stiffness ratio ``h lambda_max(K_W + G I, D_W)``, the
      largest generalized eigenvalue of the loop's feedback on ``s`` (``K_W = W^T K W``,
      or ``K_z``, plus the robust term's gain ``G``: ``Phi^2 / (|s| Phi + delta)`` for
      the robust laws, ``sum c_hat_i Phi_i^2 / (|s| Phi_i + delta)`` for the adaptive
      ones, 0 for PD and computed torque) against ``D_W = W^T D W``, over the step
      ``h``: ``dt`` in continuous mode, ``control_period`` in sampled mode. Above the
      stability limit (RK4 2.785, Euler and semi-implicit Euler 2, the sampled mode's
      zero-order hold 2) the step is too coarse for the feedback (docs/theory.md).

    Rows are recorded every ``record_every`` steps: steps of ``dt`` in continuous
    mode, control periods in sampled mode.

    :attr:`stiffness_warning` is the :class:`~motionforce.StiffnessWarning` of the
    first instant the step was too coarse, or None; the run checks at every step,
    whether or not it records ``stiffness``. :attr:`limit_warnings` holds a
    :class:`~motionforce.JointLimitWarning` for each joint of a URDF robot the run
    took outside its limits, in the order they first did. :attr:`drift_events` lists
    the instants a host's measured state lay off the constraint
    (:func:`motionforce.mujoco.simulate`; None for the core's runs, which integrate on
    it). :meth:`save` keeps none of them.
    """

    if TYPE_CHECKING:
        t: Array
        q: Array
        qdot: Array
        qddot: Array
        tau: Array
        lam: Array
        e_lam: Array
        e_lam_int: Array
        lam_sensed: Array
        desired: Array
        e: Array
        s: Array
        c_hat: Array
        V: Array
        residual: Array
        delta: Array
        nu: Array
        delta_bar: Array
        stiffness: Array

    config: Config | None
    stiffness_warning: StiffnessWarning | None
    """The first instant the step was too coarse for the loop's feedback, or None."""
    limit_warnings: tuple[JointLimitWarning, ...]
    """Each joint the run took outside its URDF limits: where it first did and how
    far it went (empty for none)."""
    drift_events: Array | None = None
    """``(k, 2)``: ``(t, drift)`` for each control period whose measured state was off
    the constraint by more than ``controller.drift_tol`` (the controller's measure of
    drift, docs/guide/controller.md), in time order; empty when none was. Set by
    :func:`motionforce.mujoco.simulate`, whose soft constraints give; None for a run
    of the core, which integrates on the constraint."""
    _unrecorded: Mapping[str, str] = {}
    # Why a signal is missing where its run could not record it at all (a host
    # that does not see the controller's internals); asking for it says so.

    def __init__(self, arrays: Mapping[str, Any], config: Config | None = None) -> None:
        if not isinstance(arrays, Mapping):
            raise InputError.at(
                "arrays", f"expected a dict of signal names to arrays, got {type(arrays).__name__}"
            )
        if not (config is None or isinstance(config, Config)):
            raise InputError.at("config", f"expected a Config or None, got {type(config).__name__}")
        # The core adds the first stiffness crossing, when there is one, to the signals.
        crossing = arrays.get(_CROSSING)
        if crossing is not None and not (
            isinstance(crossing, (tuple, list)) and len(crossing) in (6, 9, 11)
        ):
            raise InputError.at(
                _CROSSING,
                "expected (t, ratio, limit, method, step, stable_step[, feedback_ratio, "
                "delta_floor, unbounded[, worst_ratio, worst_t]])",
            )
        signals = _signals(
            {k: v for k, v in arrays.items() if k not in (_CROSSING, _LIMITS)},
            lambda reason: InputError.at("arrays", reason),
        )
        # The recorded signals are plain attributes; __getattr__ only sees the others.
        for name, arr in signals.items():
            setattr(self, name, arr)
        self.config = config
        self.stiffness_warning = None if crossing is None else StiffnessWarning.of(*crossing)
        self.limit_warnings = tuple(JointLimitWarning.of(*c) for c in arrays.get(_LIMITS, ()))

    def __getattr__(self, name: str) -> Any:
        if name in SIGNALS:
            recorded = ", ".join(self.signals)
            if name in self._unrecorded:
                why = f": {self._unrecorded[name]} (recorded: {recorded})"
            elif name in getattr(self.__dict__.get("config"), "signals", ()):
                why = f", though the configuration's signals name it (recorded: {recorded})"
            else:
                why = f"; add it to the configuration's signals (recorded: {recorded})"
            err = NotRecordedError(f"the run did not record {name!r}{why}")
            err.signal = name
            raise err
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def signals(self) -> tuple[str, ...]:
        """The names of the recorded signals, ``t`` first, in the order of :data:`SIGNALS`."""
        return tuple(name for name in SIGNALS if name in self.__dict__)

    @property
    def lyapunov_function(self) -> str | None:
        """Which Lyapunov function ``V`` holds, from the configuration: ``"(10)"``
        (robust laws and baselines), ``"(18) with c_tilde"`` (adaptive laws with the
        true bounds given), ``"(18) as printed"`` (adaptive laws without them, ``c_hat``
        in place of ``c_tilde``); None for a result without a configuration."""
        if self.config is None:
            return None
        ctrl = self.config.controller
        if ctrl.law != "adaptive":
            return "(10)"
        return "(18) with c_tilde" if any(c != 0.0 for c in ctrl.bounds) else "(18) as printed"

    def __repr__(self) -> str:
        rows = f"{len(self)} rows"
        if len(self):
            rows += f", t = {self.t[0]:g}..{self.t[-1]:g} s"
        about = f"{_about(self.config)}; " if self.config is not None else ""
        return f"Result({about}{rows}: {', '.join(self.signals)})"

    @property
    def columns(self) -> dict[str, Array]:
        """The recorded signals one column per entry, named as in the CSV file and
        :meth:`to_pandas`: ``t``, a 1-d signal by its name (``V``), a 2-d one per
        entry (``q[0]``, ``q[1]``, ``tau[0]``, ``lam[0]``)."""
        out: dict[str, Array] = {}
        for name, arr in self.arrays().items():
            if arr.ndim == 1:
                out[name] = arr
            else:
                for j in range(arr.shape[1]):
                    out[f"{name}[{j}]"] = arr[:, j]
        return out

    def units(self) -> dict[str, str]:
        """The unit of each of :attr:`columns` (``"rad"``, ``"N m"``, ``"N/m"``;
        docs/conventions.md), from the configuration's plant; empty for a result
        without a configuration (one read from a file)."""
        if self.config is None:
            return {}
        from .units import signal_units, unit_of

        units = signal_units(self.config)
        out: dict[str, str] = {}
        for name, arr in self.arrays().items():
            if arr.ndim == 1:
                out[name] = units[name][0]
            else:
                for j in range(arr.shape[1]):
                    out[f"{name}[{j}]"] = unit_of(units[name], j)
        return out

    def to_pandas(self) -> Any:
        """The recorded signals as a pandas DataFrame: one row per recorded instant,
        indexed by the time ``t`` (s; the index is named ``t``), one column per entry
        named as in :attr:`columns` (``q[0]``, ``tau[1]``, ``lam[0]``, ``V``). The
        columns' units are in ``frame.attrs["units"]`` (where the result has a
        configuration). The values are copies. Needs pandas (the ``tables`` extra):
        :class:`~motionforce.MissingDependencyError` otherwise."""
        pd = require("pandas", "Result.to_pandas")
        columns = self.columns
        index = pd.Index(columns.pop("t").copy(), name="t")
        frame = pd.DataFrame({k: v.copy() for k, v in columns.items()}, index=index)
        frame.attrs["units"] = {k: v for k, v in self.units().items() if k != "t"}
        return frame

    def to_xarray(self) -> Any:
        """The recorded signals as an xarray Dataset: one variable per signal over
        the dimension ``time`` (the coordinate ``time`` is ``t``, s) and, for a
        2-d signal, its entries' dimension, with the entries' names as coordinate:
        ``coordinate`` for ``q``, ``qdot``, ``qddot`` (``q1``, ``q2`` or ``x``,
        ``y``, ``theta``), ``input`` for ``tau``, ``constraint`` for the force
        signals, ``tracked`` for ``desired``, ``e``, ``s`` and ``bound`` for
        ``c_hat``. Each variable's ``attrs["units"]`` is its unit (the entries'
        units in order where they differ: ``"m, m, rad"``); the Dataset's attrs
        name the plant, law and loop mode. Needs xarray (the ``tables`` extra):
        :class:`~motionforce.MissingDependencyError` otherwise."""
        xr = require("xarray", "Result.to_xarray")
        from .units import plant_units, signal_units, unit_text

        units = signal_units(self.config) if self.config is not None else {}
        plant = plant_units(self.config) if self.config is not None else None
        names = {
            "coordinate": plant.coordinates if plant else (),
            "tracked": plant.tracked if plant else (),
        }
        variables: dict[str, Any] = {}
        coords: dict[str, Any] = {"time": ("time", self.t.copy(), {"units": "s"})}
        for name, arr in self.arrays().items():
            if name == "t":
                continue
            attrs = {"units": unit_text(units[name])} if units else {}
            if arr.ndim == 1:
                variables[name] = (("time",), arr.copy(), attrs)
                continue
            dim = _DIMS[name]
            labels = names.get(dim, ())
            if len(labels) != arr.shape[1]:
                prefix = _ENTRY_PREFIX.get(dim, dim)
                labels = tuple(f"{prefix}{j + 1}" for j in range(arr.shape[1]))
            coords.setdefault(dim, (dim, list(labels)))
            variables[name] = (("time", dim), arr.copy(), attrs)
        return xr.Dataset(variables, coords=coords, attrs=_attrs(self.config))

    def plot(
        self, path: str | Path | None = None, title: str | None = None, fig: Any = None
    ) -> Any:
        """The paper's figure for the result's plant (:func:`motionforce.plotting.plot`):
        drawn on ``fig`` if given, written to ``path`` if given; returns the
        matplotlib Figure."""
        from .plotting import plot

        return plot(self, path, title, fig=fig)

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, Any], config: Config | None = None) -> Result:
        """The result of the named arrays (``t`` and any of :data:`SIGNALS`; the
        core's ``stiffness_crossing``, if there, becomes :attr:`stiffness_warning`,
        and its ``limit_crossings``, :attr:`limit_warnings`)."""
        return cls(arrays, config)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def arrays(self) -> dict[str, Array]:
        """The recorded signals by name."""
        return {name: getattr(self, name) for name in self.signals}

    def window(self, t0: float, t1: float) -> npt.NDArray[np.bool_]:
        """Mask of the rows with ``t0 <= t <= t1`` (s; real numbers, else
        :class:`InputError`)."""
        return (self.t >= _time(t0, "t0")) & (self.t <= _time(t1, "t1"))

    def max_abs(self, signal: str, t0: float = -np.inf, t1: float = np.inf) -> float:
        """``max |signal|`` over the rows with ``t0 <= t <= t1`` (NaN if none). A
        name that is no signal raises :class:`InputError`; a signal the run did not
        record, :class:`NotRecordedError`."""
        if not isinstance(signal, str) or signal not in SIGNALS:
            raise InputError.at(
                "signal", f"{signal!r} is not a signal; the signals are {', '.join(SIGNALS)}"
            )
        rows = getattr(self, signal)[self.window(t0, t1)]
        return float(np.max(np.abs(rows))) if rows.size else float("nan")

    def save(self, path: str | Path) -> Path:
        """Writes the signals, atomically (an interrupted save leaves the old file
        as it was): ``.npz`` (one array per signal, no pickle) or ``.csv`` (a header
        row, then one row per instant and one column per component: a 1-d signal
        is one column ``V``, a 2-d one a column per entry ``q[0]``, ``q[1]``, ...,
        so ``lam`` (k, 1) stays 2-d). :meth:`load` reads both back exactly. Any
        other extension raises :class:`FileError`; returns the path written. Each
        number is written as its shortest text that reads back exactly (``0.1``,
        ``0.0``, ``nan``), so ``pandas.read_csv(path, index_col="t")`` is
        :meth:`to_pandas`."""
        path = check_writable(path, SUFFIXES)
        if path.suffix.lower() == ".csv":
            for name, arr in self.arrays().items():
                if arr.ndim == 2 and arr.shape[1] == 0:
                    raise FileError.at(
                        path, f"{name} has no columns, which CSV cannot keep; use .npz"
                    )
            columns = self.columns
            table = np.column_stack(list(columns.values()))
            with atomic_open(path, "w", encoding="utf-8", newline="") as f:
                # the csv module quotes a header cell that needs it; no name does today
                csv.writer(f, lineterminator="\n").writerow(columns)
                # a float's repr is its shortest exact text, with a point ("0.0"), so
                # that pandas.read_csv reads every column as floats
                for row in table.tolist():
                    f.write(",".join(map(float.__repr__, row)) + "\n")
        else:
            arrays: dict[str, Any] = dict(self.arrays())
            with atomic_open(path, "wb") as f:
                np.savez(f, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """Reads a ``.npz`` or ``.csv`` file written by :meth:`save`. What it reads is
        checked: known signal names, ``t`` present, real numbers, one row per
        instant, the documented number of dimensions, and equal widths within
        ``q``/``qdot``/``qddot``, the force signals and ``desired``/``e``/``s``;
        anything else (and a missing, truncated or corrupt file) raises
        :class:`FileError` naming the file and what is wrong. Pickled data is never
        loaded."""
        path = as_path(path)
        suffix = path.suffix.lower()
        if suffix not in SUFFIXES:
            shown = path.suffix or "no extension"
            raise FileError.at(path, f"{shown}: can read {', '.join(SUFFIXES)} files")
        data = _read_csv(path) if suffix == ".csv" else _read_npz(path)
        return cls.from_arrays(_checked(path, data))


_DIM_OF_WIDTH = {
    "coordinates": "coordinate",
    "inputs": "input",
    "constraints": "constraint",
    "tracked": "tracked",
    "bounds": "bound",
}
_DIMS = {
    name: _DIM_OF_WIDTH[s["width"]] for name, s in SIGNAL_SCHEMAS.items() if s["width"] != "scalar"
}
"""The dimension of each 2-d signal's entries in :meth:`Result.to_xarray`."""
_ENTRY_PREFIX = {"coordinate": "q", "input": "tau", "constraint": "lambda", "bound": "c"}
"""The entries' names by dimension where the plant names none: ``tau1``, ``c5``."""


def _about(config: Config) -> str:
    """A configuration in a few words: plant, law, loop mode, duration."""
    return f"{config.plant.kind}, {config.controller.law}, {config.mode}, {config.duration:g} s"


def _attrs(config: Config | None) -> dict[str, Any]:
    """The configuration's key facts as the attrs of a Dataset (plain values)."""
    if config is None:
        return {}
    return {
        "plant": config.plant.kind,
        "law": config.controller.law,
        "mode": config.mode,
        "integrator": config.integrator,
        "dt": config.dt,
        "duration": config.duration,
        "record_every": config.record_every,
    }


_CROSSING = "stiffness_crossing"
"""The key under which the core hands over a run's first stiffness crossing:
``(t, ratio, limit, method, step, stable_step, feedback_ratio, delta_floor,
unbounded, worst_ratio, worst_t)``, the arguments of :meth:`StiffnessWarning.of`."""

_LIMITS = "limit_crossings"
"""The key under which the core hands over the joints a run took outside their
limits: ``(joint, t, value, lower, upper, worst, t_worst)`` each."""

SUFFIXES = (".npz", ".csv")
"""The formats :meth:`Result.save` writes and :meth:`Result.load` reads."""

ONE_D = frozenset({"t", *(name for name, s in SIGNAL_SCHEMAS.items() if s["width"] == "scalar")})
"""The signals with one value per instant; the others have a row per instant."""

_SAME_WIDTH = tuple(
    tuple(name for name, s in SIGNAL_SCHEMAS.items() if s["width"] == width)
    for width in ("coordinates", "inputs", "tracked", "constraints")
)
"""Groups of signals whose rows have one width, whatever the plant."""

_WIDTH = {name: 5 for name, s in SIGNAL_SCHEMAS.items() if s["width"] == "bounds"}
"""The signals whose rows have a fixed width."""


def _time(value: Any, name: str) -> float:
    """A window's bound: a real number (an int, a float or a numpy scalar, not a
    bool), as a float; ``InputError`` naming it otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise InputError.at(name, f"expected a time in s (a number), got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an integer beyond a float: past every row
        return math.inf if value > 0 else -math.inf


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _open(path: Path) -> Any:
    return open_for_reading(path)


_ZIP_METHODS = {
    zipfile.ZIP_STORED: "stored",
    zipfile.ZIP_DEFLATED: "deflate",
    zipfile.ZIP_BZIP2: "bzip2",
    zipfile.ZIP_LZMA: "lzma",
}
"""The compression methods of the zip members read (numpy writes the first two)."""


def _check_members(path: Path, f: Any) -> None:
    """Checks, before numpy reads them, that the members of the zip archive ``f``
    can be read and hold what their headers claim: no encryption, a compression
    method zipfile knows, and for each ``.npy`` member a shape whose bytes
    (shape x itemsize) the member holds, so that a crafted header claiming a
    huge shape is refused before numpy allocates it."""
    with zipfile.ZipFile(f) as archive:
        for info in archive.infolist():
            name = info.filename
            if info.flag_bits & 0x1:
                raise FileError.at(path, f"member {name}: encrypted, which is not read")
            if info.compress_type not in _ZIP_METHODS:
                known = ", ".join(_ZIP_METHODS.values())
                raise FileError.at(
                    path,
                    f"member {name}: compression method {info.compress_type}, "
                    f"not one that is read ({known})",
                )
            if not name.endswith(".npy"):
                continue
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                if version == (1, 0):
                    shape, _, dtype = np.lib.format.read_array_header_1_0(member)
                else:  # 2.0 and 3.0 differ only in the header's encoding
                    shape, _, dtype = np.lib.format.read_array_header_2_0(member)
                held = info.file_size - member.tell()
            if any(d < 0 for d in shape):
                raise FileError.at(path, f"member {name}: a negative shape {list(shape)}")
            if dtype.hasobject:
                continue  # refused by np.load (allow_pickle=False)
            claimed = math.prod(shape) * dtype.itemsize
            if claimed > held:
                raise FileError.at(
                    path,
                    f"member {name}: its header claims shape {list(shape)} of {dtype} "
                    f"({claimed} bytes), but the member holds {max(held, 0)}",
                )


def _read_npz(path: Path) -> dict[str, Any]:
    with _open(path) as f:
        if f.read(4) != b"PK\x03\x04":
            raise FileError.at(path, "not an .npz archive (not a zip file)")
        try:
            f.seek(0)
            _check_members(path, f)
            f.seek(0)
            with np.load(f, allow_pickle=False) as archive:
                return {name: archive[name] for name in archive.files}
        except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
            if isinstance(exc, FileError):
                raise
            if "pickle" in str(exc) or "Object arrays" in str(exc):
                raise FileError.at(
                    path, "holds object (pickled) arrays, which are not loaded"
                ) from None
            raise FileError.at(
                path, f"a truncated or corrupt .npz archive ({_one_line(exc)})"
            ) from None
        except (NotImplementedError, RuntimeError) as exc:  # what zipfile cannot read
            raise FileError.at(
                path, f"an .npz archive that cannot be read ({_one_line(exc)})"
            ) from None
        except MemoryError:
            raise FileError.at(path, "too large to load into memory") from None


# A failed run's exception hands back its record as a Result (errors.py stands below).
MotionForceError._record = Result.from_arrays

_COLUMN = re.compile(r"([A-Za-z_]\w*)(?:\[(\d+)\])?")
_LINE_END = re.compile(r"\r\n|\n|\r")


def _read_csv(path: Path) -> dict[str, Any]:
    with _open(path) as f:
        raw = f.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError.at(path, f"not UTF-8 text (offset {exc.start})") from None
    # CSV's line ends only: str.splitlines would also split at U+2028, U+0085, a
    # form feed..., which are no line end of a CSV file but text in a cell
    lines = _LINE_END.split(text.removeprefix("\ufeff"))  # a byte order mark is no header
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or not lines[0].strip():
        raise FileError.at(path, "empty: expected a header row t,q[0],...")
    # the csv module reads a quoted header cell (pandas may quote them) as its text
    header = [name.strip() for name in next(csv.reader([lines[0]]))]
    # where each signal's columns are: a 1-d signal one column, a 2-d one its entries in order
    layout: dict[str, list[int]] = {}
    indexed: dict[str, bool] = {}
    for col, name in enumerate(header):
        m = _COLUMN.fullmatch(name)
        if m is None:
            raise FileError.at(path, f"header column {col + 1}: {name!r} is not a signal name")
        signal, index = m[1], m[2]
        if signal in layout and indexed[signal] != (index is not None):
            raise FileError.at(path, f"header: {signal} appears both with and without an index")
        indexed[signal] = index is not None
        cols = layout.setdefault(signal, [])
        expected = len(cols)
        if (index is None and cols) or (index is not None and int(index) != expected):
            want = f"{signal}[{expected}]" if index is not None else "once"
            raise FileError.at(path, f"header column {col + 1}: {name!r}, expected {want}")
        cols.append(col)
    numbered = [(number, line) for number, line in enumerate(lines[1:], 2) if line.strip()]
    for number, line in numbered:
        if line.count(",") != len(header) - 1:
            raise FileError.at(
                path, f"line {number}: {line.count(',') + 1} columns, the header has {len(header)}"
            )
    if numbered:
        rows = [line for _, line in numbered]
        try:
            # no comment character: a "#" is a cell that is not a number, as in the writer
            table = np.loadtxt(rows, delimiter=",", dtype=np.float64, ndmin=2, comments=None)
        except ValueError:
            raise FileError.at(path, _bad_cell(numbered)) from None
    else:
        table = np.empty((0, len(header)))
    return {
        name: table[:, cols[0]].copy() if not indexed[name] else table[:, cols].copy()
        for name, cols in layout.items()
    }


def _bad_cell(numbered: list[tuple[int, str]]) -> str:
    """Where the first cell that is not a number is."""
    for number, line in numbered:
        for col, cell in enumerate(line.split(","), 1):
            try:
                float(cell)
            except ValueError:
                return f"line {number}, column {col}: {cell.strip()[:40]!r} is not a number"
    return "data that is not numbers"


def _checked(path: Path, data: dict[str, Any]) -> dict[str, Array]:
    """``data`` as float arrays, if they are the signals of one run (a
    :class:`FileError` naming ``path`` otherwise)."""
    return _signals(data, lambda reason: FileError.at(path, reason))


def _signals(data: Mapping[Any, Any], fail: Callable[[str], Exception]) -> dict[str, Array]:
    """``data`` as float arrays, if they are the signals of one run; else the
    error ``fail`` makes of what is wrong."""
    unknown = sorted(str(k) for k in set(data) - set(SIGNALS))
    if unknown:
        raise fail(f"not signals: {', '.join(unknown)}; the signals are {', '.join(SIGNALS)}")
    if "t" not in data:
        raise fail("has no time signal t")
    out: dict[str, Array] = {}
    for name in SIGNALS:
        if name not in data:
            continue
        try:
            arr = np.asarray(data[name])
        except (ValueError, TypeError, OverflowError):
            raise fail(f"{name}: a ragged or unreadable array, expected real numbers") from None
        if arr.dtype.kind not in "fiu":
            raise fail(f"{name}: dtype {arr.dtype}, expected real numbers")
        ndim = 1 if name in ONE_D else 2
        if arr.ndim != ndim:
            raise fail(f"{name}: shape {list(arr.shape)}, expected {ndim} dimension(s)")
        out[name] = arr.astype(np.float64, copy=False)
    rows = out["t"].shape[0]
    for name, arr in out.items():
        if arr.shape[0] != rows:
            raise fail(f"{name}: {arr.shape[0]} rows, t has {rows}")
        if name in _WIDTH and arr.shape[1] != _WIDTH[name]:
            raise fail(f"{name}: {arr.shape[1]} columns, expected {_WIDTH[name]}")
    for group in _SAME_WIDTH:
        widths = {name: out[name].shape[1] for name in group if name in out}
        if len(set(widths.values())) > 1:
            shown = ", ".join(f"{k} {v}" for k, v in widths.items())
            raise fail(f"widths differ ({shown} columns)")
    return out
