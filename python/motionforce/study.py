"""Robustness studies: one controller over many plants and disturbances drawn
within a stated uncertainty, run in batches on this machine or on any
``concurrent.futures.Executor`` (a process pool, a Dask cluster), summarised
per run.

A study is a base configuration, the parameters to draw (dotted keys, with an
index for one entry of a list: ``plant.m1``, ``plant.q0[0]``,
``disturbance.amplitude``), a seed, a number of runs, and the windows of the
max-|e| metrics. Every draw happens here, in order, from the seed: the table is
the same wherever the runs go.
"""

from __future__ import annotations

import json
import math
import re
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .config import Config, tomllib
from .errors import ConfigError
from .result import Result
from .scenarios import scenario
from .theory import lyapunov_margin, theorem_margin

DISTRIBUTIONS = ("uniform", "normal", "choice")

METRICS = ("max_e", "rms_e", "max_e_lam", "max_tau", "chattering", "bound_held")
"""The summary of each run: max |e| per window (one column per window), RMS of
|e|, max |e_lambda|, max |tau|, chattering (the total variation of tau, summed
over its components, N m), and whether the Lyapunov bound of Theorem 1 or 2
held along the run (robust laws (7) and (14) only; NaN otherwise)."""


@dataclass
class Param:
    """One drawn parameter: ``dist`` is ``uniform`` (``low``, ``high``), ``normal``
    (``mean``, ``std``) or ``choice`` (``values``). A list-valued key without an
    index gets one independent draw per entry."""

    key: str
    dist: str = "uniform"
    low: float = 0.0
    high: float = 1.0
    mean: float = 0.0
    std: float = 1.0
    values: list[float] = field(default_factory=list)

    def draw(self, rng: np.random.Generator) -> float:
        if self.dist == "uniform":
            return float(rng.uniform(self.low, self.high))
        if self.dist == "normal":
            return float(rng.normal(self.mean, self.std))
        return float(self.values[int(rng.integers(len(self.values)))])

    def check(self) -> None:
        where = f"params.{self.key}"
        if self.dist not in DISTRIBUTIONS:
            raise ConfigError.at(
                f"{where}.dist", f"{self.dist!r}: one of {', '.join(DISTRIBUTIONS)}"
            )
        if self.dist == "uniform" and not self.low <= self.high:
            raise ConfigError.at(where, f"low {self.low} > high {self.high}")
        if self.dist == "normal" and not self.std >= 0:
            raise ConfigError.at(f"{where}.std", f"{self.std}: must be >= 0")
        if self.dist == "choice" and not self.values:
            raise ConfigError.at(f"{where}.values", "needs at least one value")


@dataclass
class Study:
    """A study: ``base`` (a Config), the ``params`` to draw, ``runs``, ``seed``,
    the ``windows`` (s) of the max-|e| metrics, and ``batch``: runs per task
    sent to an executor."""

    base: Config
    params: list[Param] = field(default_factory=list)
    runs: int = 100
    seed: int = 0
    windows: list[tuple[float, float]] = field(default_factory=list)
    batch: int = 25
    trace_points: int = 200
    """Points of the common time grid on which e(t) and tau(t) are kept per run."""

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Study:
        data = dict(data)
        base = data.pop("base", "paper-holonomic")
        cfg = (
            scenario(base)
            if isinstance(base, str) and not base.endswith(".toml")
            else (Config.load(base) if isinstance(base, str) else Config.from_dict(base))
        )
        overrides = data.pop("overrides", {})
        for key, value in _flatten(overrides):
            cfg = cfg.with_value(key, value)
        params = []
        for key, spec in data.pop("params", {}).items():
            if not isinstance(spec, dict):
                raise ConfigError.at(f"params.{key}", "expected a table (dist = ..., ...)")
            unknown = set(spec) - {"dist", "low", "high", "mean", "std", "values"}
            if unknown:
                raise ConfigError.at(f"params.{key}", f"unknown keys {sorted(unknown)}")
            params.append(Param(key=key, **spec))
        windows = [tuple(map(float, w)) for w in data.pop("windows", [])]
        study = cls(base=cfg, params=params, windows=windows, **data)  # type: ignore[arg-type]
        study.check()
        return study

    @classmethod
    def load(cls, path: str | Path) -> Study:
        try:
            data = tomllib.loads(Path(path).read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError.at("toml", f"{path}: {exc}") from None
        return cls.from_dict(data)

    def check(self) -> None:
        if self.runs < 1:
            raise ConfigError.at("runs", f"{self.runs}: must be at least 1")
        if self.batch < 1:
            raise ConfigError.at("batch", f"{self.batch}: must be at least 1")
        for p in self.params:
            p.check()
            _get(self.base, p.key)  # the key exists
        if not self.windows:
            d = self.base.duration
            self.windows = [(0.0, d / 3), (d / 3, 2 * d / 3), (2 * d / 3, d)]

    def configs(self) -> tuple[list[Config], dict[str, np.ndarray]]:
        """The runs' configurations and the drawn values, by column."""
        rng = np.random.default_rng(self.seed)
        columns: dict[str, list[float]] = {}
        configs = []
        for _ in range(self.runs):
            data = self.base.to_dict()
            for p in self.params:
                current = _get(self.base, p.key)
                if isinstance(current, list):
                    drawn = [p.draw(rng) for _ in current]
                    for i, v in enumerate(drawn):
                        columns.setdefault(f"{p.key}[{i}]", []).append(v)
                    _set(data, p.key, drawn)
                else:
                    v = p.draw(rng)
                    columns.setdefault(p.key, []).append(v)
                    _set(data, p.key, v)
            configs.append(Config.from_dict(data))
        return configs, {k: np.asarray(v) for k, v in columns.items()}


@dataclass
class StudyResult:
    """A study's table (one row per run) and the runs' traces on a common grid.

    ``columns`` is the table as a dict of numpy arrays; ``table`` is the same as a
    pandas DataFrame where pandas is installed, else that dict."""

    columns: dict[str, np.ndarray]
    t: np.ndarray
    e: np.ndarray
    """|e| per run on ``t`` (runs, points); NaN past a failed run's end."""
    tau: np.ndarray
    """|tau| per run on ``t`` (runs, points)."""

    @property
    def table(self) -> Any:
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError:
            return self.columns
        return pd.DataFrame(self.columns)

    def frame(self) -> Any:
        """The table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd  # type: ignore[import-untyped]

        return pd.DataFrame(self.columns)

    def save(self, path: str | Path) -> Path:
        """Writes the table: ``.parquet`` (needs pandas and pyarrow) or ``.csv``."""
        path = Path(path)
        if path.suffix == ".parquet":
            self.frame().to_parquet(path)
            return path
        names = list(self.columns)
        n = len(next(iter(self.columns.values())))
        with path.open("w") as f:
            f.write(",".join(names) + "\n")
            for i in range(n):
                f.write(",".join(_cell(self.columns[k][i]) for k in names) + "\n")
        return path


def _cell(x: Any) -> str:
    if isinstance(x, (float, np.floating)):
        return repr(float(x))
    text = str(x)
    return '"' + text.replace('"', '""') + '"' if ("," in text or '"' in text) else text


def _flatten(tree: dict[str, Any], prefix: str = "") -> Iterable[tuple[str, Any]]:
    for k, v in tree.items():
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from _flatten(v, key)
        else:
            yield key, v


_INDEX = re.compile(r"^(.*)\[(\d+)\]$")


def _get(cfg: Config, key: str) -> Any:
    node: Any = cfg.to_dict()
    m = _INDEX.match(key)
    path, index = (m[1], int(m[2])) if m else (key, None)
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ConfigError.at(f"params.{key}", "no such key in the base configuration")
        node = node[part]
    if index is not None:
        if not isinstance(node, list) or index >= len(node):
            raise ConfigError.at(f"params.{key}", "no such entry in the base configuration")
        return node[index]
    return node


def _set(data: dict[str, Any], key: str, value: Any) -> None:
    m = _INDEX.match(key)
    path, index = (m[1], int(m[2])) if m else (key, None)
    parts = path.split(".")
    node = data
    for part in parts[:-1]:
        node = node[part]
    if index is None:
        node[parts[-1]] = value
    else:
        node[parts[-1]][index] = value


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
    elif cfg.controller.law == "adaptive" and any(c != 0.0 for c in cfg.controller.bounds):
        # Theorems 3 and 4 with the true bounds given (V recorded with c_tilde).
        margin = theorem_margin(r, "adaptive")
        out["bound_held"] = float(margin >= -1e-9 * (1.0 + float(r.V[0])))
    else:
        out["bound_held"] = math.nan
    return out


def run_batch(
    config_jsons: list[str], windows: list[tuple[float, float]], grid: list[float]
) -> list[tuple[str, str, dict[str, float], list[float], list[float]]]:
    """Runs one batch (in whatever process it lands) and returns per run
    (status, error, metrics, |e| on the grid, |tau| on the grid). Importable at
    top level so that process pools and Dask can ship it."""
    outs = _core.simulate_many(config_jsons, None)
    rows = []
    t = np.asarray(grid)
    for text, out in zip(config_jsons, outs, strict=True):
        cfg = Config.from_dict(json.loads(text))
        if isinstance(out, Exception):
            partial = getattr(out, "partial", None)
            status, error = "failed", f"{type(out).__name__}: {out}"
        else:
            partial, status, error = Result.from_arrays(out, cfg), "ok", ""
        if isinstance(partial, Result) and len(partial) > 0:
            metrics = _metrics(partial, cfg, windows) if status == "ok" else {}
            e = np.abs(partial.e).max(axis=1)
            tau = np.abs(partial.tau).max(axis=1)
            end = partial.t[-1]
            e_grid = np.where(t <= end, np.interp(t, partial.t, e), np.nan)
            tau_grid = np.where(t <= end, np.interp(t, partial.t, tau), np.nan)
        else:
            metrics, e_grid, tau_grid = {}, np.full(len(t), np.nan), np.full(len(t), np.nan)
        rows.append((status, error, metrics, e_grid.tolist(), tau_grid.tolist()))
    return rows


def study(
    spec: Study | dict[str, Any] | str | Path,
    executor: Executor | None = None,
    progress: bool | Callable[[int, int], None] = False,
) -> StudyResult:
    """Runs a study. Locally (``executor=None``) in batches through
    :func:`motionforce.simulate_many` on all cores; with any
    ``concurrent.futures.Executor`` (a ``ProcessPoolExecutor``, a Dask
    ``Client.get_executor()``) one task per batch. A run that fails is a row with
    status ``failed`` and its error; the study goes on. ``progress=True`` draws a
    progress line on stderr."""
    if isinstance(spec, (str, Path)):
        spec = Study.load(spec)
    elif isinstance(spec, dict):
        spec = Study.from_dict(spec)
    configs, drawn = spec.configs()
    jsons = [c.to_json() for c in configs]
    grid = np.linspace(0.0, spec.base.duration, spec.trace_points).tolist()
    batches = [jsons[i : i + spec.batch] for i in range(0, len(jsons), spec.batch)]
    report = _progress_line if progress is True else (progress or None)
    results: list[list[Any]] = [[] for _ in batches]
    done = 0
    if executor is None:
        for i, b in enumerate(batches):
            results[i] = run_batch(b, spec.windows, grid)
            done += len(b)
            if report:
                report(done, len(jsons))
    else:
        futures: dict[Future[Any], int] = {
            executor.submit(run_batch, b, spec.windows, grid): i for i, b in enumerate(batches)
        }
        from concurrent.futures import as_completed

        for fut in as_completed(futures):
            i = futures[fut]
            results[i] = fut.result()
            done += len(batches[i])
            if report:
                report(done, len(jsons))
    rows = [row for batch in results for row in batch]
    table: dict[str, np.ndarray] = {"run": np.arange(len(rows))}
    table.update(drawn)
    table["status"] = np.asarray([r[0] for r in rows])
    table["error"] = np.asarray([r[1] for r in rows])
    names = [f"max_e[{a:g},{b:g}]" for a, b in spec.windows] + list(METRICS[1:])
    for name in names:
        table[name] = np.asarray([r[2].get(name, math.nan) for r in rows], dtype=float)
    return StudyResult(
        columns=table,
        t=np.asarray(grid),
        e=np.asarray([r[3] for r in rows], dtype=float),
        tau=np.asarray([r[4] for r in rows], dtype=float),
    )


def _progress_line(done: int, total: int) -> None:
    width = 30
    filled = int(width * done / total)
    sys.stderr.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def plot_study(result: StudyResult, path: str | Path | None = None) -> Any:
    """The distribution of each metric, and the envelope (median, 5-95 % band)
    of |e|(t) and |tau|(t) across the runs."""
    from .plotting import _pyplot

    plt = _pyplot()
    cols_ = result.columns
    metrics = [k for k in cols_ if k.startswith(("max_", "rms_", "chattering"))]
    metrics = [k for k in metrics if np.isfinite(cols_[k]).any()]
    cols = 3
    rows = 1 + math.ceil(len(metrics) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(12, 3 * rows), constrained_layout=True)
    axes = np.atleast_2d(axes)
    for ax, (name, data) in zip(
        axes[0, :2], [("|e|", result.e), ("|tau|", result.tau)], strict=True
    ):
        med = np.nanmedian(data, axis=0)
        lo, hi = np.nanpercentile(data, [5, 95], axis=0)
        ax.fill_between(result.t, lo, hi, alpha=0.3, label="5-95 %")
        ax.plot(result.t, med, label="median")
        ax.set_title(f"{name} across {data.shape[0]} runs")
        ax.set_xlabel("t (s)")
        if name == "|e|":
            ax.set_yscale("log")
        ax.legend(fontsize=8)
    ok = cols_["status"] == "ok"
    axes[0, 2].bar(["ok", "failed"], [int(ok.sum()), int((~ok).sum())])
    axes[0, 2].set_title("runs")
    for ax, name in zip(axes[1:].ravel(), metrics, strict=False):
        values = cols_[name][np.isfinite(cols_[name])]
        ax.hist(values, bins=30)
        ax.set_title(name)
    for ax in axes[1:].ravel()[len(metrics) :]:
        ax.axis("off")
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
