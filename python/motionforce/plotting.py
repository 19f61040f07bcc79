"""Figures of a run and of a study: the panels of the paper's Figs. 1-3
(holonomic) and 4-5 (nonholonomic), and a study's distributions.

Each panel is a function taking ``ax=`` (a matplotlib Axes; default a new figure
of its own) and returning the Axes; each figure is a function taking ``fig=``
(default a new figure) and returning the Figure. Every panel labels its axes
with their units (docs/conventions.md); a panel whose signals the run did not
record says so instead.

No function here changes matplotlib's backend. A new figure is a pyplot figure
(shown like any other) when no file is asked for and pyplot is in use (imported,
or an IPython shell runs); otherwise a plain :class:`matplotlib.figure.Figure`,
which no backend holds and the garbage collector frees. Figures are written
atomically (:func:`save_figure`) as .png, .pdf or .svg.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._files import atomic_open, check_writable
from .config import rolling_base
from .errors import ConfigError
from .result import Result
from .units import plant_units, signal_units, unit_of, unit_text

if TYPE_CHECKING:
    from .study import StudyResult

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
"""The figure formats :func:`save_figure` writes, by file extension."""

__all__ = [
    "FIGURE_SUFFIXES",
    "check_figure_path",
    "new_figure",
    "plot",
    "plot_force",
    "plot_force_error",
    "plot_holonomic",
    "plot_joint_errors",
    "plot_joints",
    "plot_nonholonomic",
    "plot_normal_force",
    "plot_outputs",
    "plot_path",
    "plot_study",
    "plot_tool_on_moving_base",
    "plot_tool_on_surface",
    "plot_tool_path",
    "plot_torques",
    "plot_tracking_error",
    "save_figure",
]


def check_figure_path(path: str | Path) -> Path:
    """Checks, before any work, that a figure can be written at ``path`` (its
    folder, its extension) and that matplotlib is installed."""
    path = check_writable(path, FIGURE_SUFFIXES)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ConfigError.at("matplotlib", "not installed; figures need it") from None
    return path


def save_figure(fig: Any, path: str | Path, dpi: int = 120) -> Path:
    """Writes ``fig`` to ``path`` atomically, in the format its extension names
    (one of :data:`FIGURE_SUFFIXES`); returns the path."""
    path = check_writable(path, FIGURE_SUFFIXES)
    with atomic_open(path, "wb") as f:
        fig.savefig(f, format=path.suffix.lower()[1:], dpi=dpi)
    return path


def _pyplot_in_use() -> bool:
    return "matplotlib.pyplot" in sys.modules or "IPython" in sys.modules


def new_figure(figsize: tuple[float, float], for_file: bool = False) -> Any:
    """A new figure with constrained layout, ``figsize`` in inches: from pyplot
    when pyplot is in use and the figure is not only for a file
    (``for_file=False``), else a plain :class:`matplotlib.figure.Figure`. The
    backend is never changed."""
    if not for_file and _pyplot_in_use():
        import matplotlib.pyplot as plt

        return plt.figure(figsize=figsize, layout="constrained")
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _axes(ax: Any, figsize: tuple[float, float] = (6.0, 3.8)) -> Any:
    """``ax``, or the one Axes of a new figure."""
    return ax if ax is not None else new_figure(figsize).add_subplot()


def _grid(fig: Any, rows: int, cols: int, figsize: tuple[float, float], path: Any) -> Any:
    """``fig`` (which must be empty) or a new figure, and its rows x cols Axes."""
    if fig is None:
        fig = new_figure(figsize, for_file=path is not None)
    elif fig.axes:
        raise ConfigError.at("fig", "expected an empty figure (it has Axes already)")
    return fig, np.atleast_2d(fig.subplots(rows, cols, squeeze=False))


def _finish(fig: Any, path: str | Path | None, title: str | None, dpi: int = 120) -> Any:
    if title:
        fig.suptitle(title)
    if path is not None:
        save_figure(fig, path, dpi=dpi)
    return fig


def _missing(result: Result, *names: str) -> list[str]:
    return [name for name in names if name not in result.signals]


def _not_recorded(ax: Any, title: str, missing: list[str]) -> bool:
    """Marks ``ax`` as not drawn if signals are ``missing``; whether it did."""
    if not missing:
        return False
    ax.set_title(title)
    ax.text(
        0.5,
        0.5,
        f"not recorded: {', '.join(missing)}",
        ha="center",
        va="center",
        transform=ax.transAxes,
    )
    ax.set_ylabel("(not recorded)")
    return True


def _units(result: Result, signal: str) -> tuple[str, ...]:
    """The units of a signal's entries, or ``("?",)`` for a result without a
    configuration (read from a file)."""
    if result.config is None:
        return ("?",)
    return signal_units(result.config)[signal]


def _names(result: Result) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The names of the coordinates and of the tracked coordinates."""
    if result.config is None:
        n = result.q.shape[1] if "q" in result.signals else 0
        return tuple(f"q{i + 1}" for i in range(n)), ()
    u = plant_units(result.config)
    return u.coordinates, u.tracked


_GREEK = {"theta", "phi", "lambda", "tau"}


def _tex(name: str) -> str:
    """A coordinate's name as mathtext: ``q1`` -> ``q_{1}``, ``theta`` -> ``\\theta``."""
    base = name.rstrip("0123456789")
    index = name[len(base) :]
    base = f"\\{base}" if base in _GREEK else base
    return f"{base}_{{{index}}}" if index else base


def _legend(ax: Any, ncol: int) -> None:
    """A legend in a band above the traces (the y range grows by a third to make
    room), so that it covers none of them."""
    lo, hi = ax.get_ylim()
    if ax.get_yscale() == "log":
        ax.set_ylim(lo, hi * (hi / lo) ** 0.2)
    else:
        ax.set_ylim(lo, hi + 0.35 * (hi - lo))
    ax.legend(loc="upper center", ncol=ncol, fontsize=8, frameon=False)


def plot_joints(result: Result, ax: Any = None) -> Any:
    """Fig. 1: the coordinates ``q`` against time, and the tracked ones'
    references ``q_d`` (dashed). Returns the Axes."""
    ax = _axes(ax)
    title = "joint responses (Fig. 1)"
    if _not_recorded(ax, title, _missing(result, "q")):
        return ax
    coords, tracked = _names(result)
    t = result.t
    for i in range(result.q.shape[1]):
        name = coords[i] if i < len(coords) else f"q{i + 1}"
        ax.plot(t, result.q[:, i], label=f"${_tex(name)}$")
    if "desired" in result.signals:
        for i in range(result.desired.shape[1]):
            name = tracked[i] if i < len(tracked) else f"q{i + 1}"
            ax.plot(t, result.desired[:, i], "--", color="k", lw=1, label=f"${_tex(name)}^d$")
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"q ({unit_text(_units(result, 'q'))})")
    _legend(ax, ncol=result.q.shape[1] + 1)
    return ax


def plot_tracking_error(result: Result, ax: Any = None) -> Any:
    """The tracking error ``|e_i|`` of each tracked coordinate, on a log scale.
    Returns the Axes."""
    ax = _axes(ax)
    title = "tracking error"
    if _not_recorded(ax, title, _missing(result, "e")):
        return ax
    _, tracked = _names(result)
    for i in range(result.e.shape[1]):
        name = tracked[i] if i < len(tracked) else f"e{i + 1}"
        ax.semilogy(result.t, np.abs(result.e[:, i]) + 1e-300, label=f"$|e|$ of ${_tex(name)}$")
    if result.e.size:
        ax.set_ylim(bottom=max(1e-12, float(np.min(np.abs(result.e)) + 1e-300)))
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"|e| ({unit_text(_units(result, 'e'))})")
    _legend(ax, ncol=max(1, result.e.shape[1]))
    return ax


def plot_force_error(result: Result, ax: Any = None) -> Any:
    """Fig. 2: the force error ``e_lambda = lambda - lambda_d``, in the plant's unit
    of lambda. Returns the Axes."""
    ax = _axes(ax)
    title = r"force error $e_\lambda$ (Fig. 2)"
    if _not_recorded(ax, title, _missing(result, "e_lam")):
        return ax
    for i in range(result.e_lam.shape[1]):
        ax.plot(result.t, result.e_lam[:, i], label=f"$e_{{\\lambda,{i + 1}}}$")
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(rf"$e_\lambda$ ({unit_text(_units(result, 'e_lam'))})")
    if result.e_lam.shape[1] > 1:
        _legend(ax, ncol=result.e_lam.shape[1])
    return ax


def plot_torques(result: Result, ax: Any = None) -> Any:
    """Figs. 3 (holonomic) and 5 (nonholonomic): the inputs ``tau``. Returns the Axes."""
    ax = _axes(ax)
    nonholonomic = result.config is not None and not result.config.holonomic
    title = f"control torques (Fig. {5 if nonholonomic else 3})"
    if _not_recorded(ax, title, _missing(result, "tau")):
        return ax
    for i in range(result.tau.shape[1]):
        ax.plot(result.t, result.tau[:, i], lw=0.8, label=f"$\\tau_{{{i + 1}}}$")
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(rf"$\tau$ ({unit_text(_units(result, 'tau'))})")
    _legend(ax, ncol=result.tau.shape[1])
    return ax


# The references of the paper's trolley coincide (y_d = theta_d): each output
# and its reference get a style of their own so that none hides another.
_OUTPUT_STYLES = [
    ({"lw": 2.6, "alpha": 0.55}, {"ls": "--", "lw": 1.6, "color": "k"}),
    (
        {"lw": 1.1},
        {"ls": ":", "lw": 1.4, "color": "tab:red", "marker": "o", "ms": 3.5, "mfc": "none"},
    ),
]


def plot_outputs(result: Result, ax: Any = None) -> Any:
    """Fig. 4: the outputs ``z`` against their references ``z_d``, each pair in a
    style of its own (the paper's trolley has ``y_d = theta_d``, which would
    otherwise hide one another). Returns the Axes."""
    ax = _axes(ax)
    title = "outputs z (Fig. 4)"
    if _not_recorded(ax, title, _missing(result, "e", "desired")):
        return ax
    _, tracked = _names(result)
    t = result.t
    every = max(1, len(t) // 40)
    for i in range(result.desired.shape[1]):
        name = _tex(tracked[i] if i < len(tracked) else f"z{i + 1}")
        out, ref = _OUTPUT_STYLES[i % len(_OUTPUT_STYLES)]
        (line,) = ax.plot(t, result.e[:, i] + result.desired[:, i], label=f"${name}$", **out)
        ref = {"color": line.get_color(), **ref}
        ax.plot(
            t, result.desired[:, i], markevery=(i * every // 2, every), label=f"${name}^d$", **ref
        )
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    units = _units(result, "desired")
    if result.config is not None and len(units) == len(tracked) and len(set(units)) > 1:
        ylabel = ", ".join(f"${_tex(n)}$ ({u})" for n, u in zip(tracked, units, strict=True))
    else:
        ylabel = f"z ({unit_text(units)})"
    ax.set_ylabel(ylabel)
    _legend(ax, ncol=2 * result.desired.shape[1])
    return ax


def plot_path(result: Result, ax: Any = None) -> Any:
    """The path in the plane: ``q[1]`` against ``q[0]`` (``y`` against ``x`` for the
    vehicles), its start marked. Returns the Axes."""
    ax = _axes(ax)
    title = "path"
    if _not_recorded(ax, title, _missing(result, "q")):
        return ax
    coords, _ = _names(result)
    units = _units(result, "q")
    ax.plot(result.q[:, 0], result.q[:, 1])
    if len(result):
        ax.plot(result.q[0, 0], result.q[0, 1], "o", label="start")
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel(f"${_tex(coords[0])}$ ({unit_of(units, 0)})")
    ax.set_ylabel(f"${_tex(coords[1])}$ ({unit_of(units, 1)})")
    ax.set_title(title)
    return ax


def plot_force(result: Result, ax: Any = None) -> Any:
    """The constraint's multiplier ``lambda`` (the force ``f = J^T lambda`` on the
    plant), in the plant's unit. Returns the Axes."""
    ax = _axes(ax)
    title = r"constraint force $\lambda$"
    if _not_recorded(ax, title, _missing(result, "lam")):
        return ax
    for i in range(result.lam.shape[1]):
        ax.plot(result.t, result.lam[:, i], label=f"$\\lambda_{{{i + 1}}}$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(rf"$\lambda$ ({unit_text(_units(result, 'lam'))})")
    ax.set_title(title)
    if result.lam.shape[1] > 1:
        _legend(ax, ncol=result.lam.shape[1])
    return ax


def plot(
    result: Result, path: str | Path | None = None, title: str | None = None, fig: Any = None
) -> Any:
    """The figure for the result's plant: the paper's, :func:`plot_holonomic` or
    :func:`plot_nonholonomic`, and for a URDF robot with its tool on a surface
    :func:`plot_tool_on_surface` (a fixed base) or :func:`plot_tool_on_moving_base`
    (a rolling base). Draws on ``fig`` (an empty Figure) if given, writes ``path``
    if given; returns the Figure."""
    cfg = result.config
    if cfg is not None and not cfg.holonomic:
        return plot_nonholonomic(result, path, title, fig=fig)
    if cfg is not None and cfg.plant.kind == "urdf":
        if rolling_base(cfg.plant):
            return plot_tool_on_moving_base(result, path, title, fig=fig)
        return plot_tool_on_surface(result, path, title, fig=fig)
    return plot_holonomic(result, path, title, fig=fig)


def plot_nonholonomic(
    result: Result, path: str | Path | None = None, title: str | None = None, fig: Any = None
) -> Any:
    """Outputs z against the desired ones (Fig. 4), the torques (Fig. 5), the x-y
    path and the constraint force lambda, on ``fig`` (default a new one); writes
    ``path`` if given; returns the Figure."""
    fig, axes = _grid(fig, 2, 2, (11.0, 7.0), path)
    plot_outputs(result, axes[0, 0])
    plot_torques(result, axes[0, 1])
    plot_path(result, axes[1, 0])
    plot_force(result, axes[1, 1])
    return _finish(fig, path, title)


def plot_holonomic(
    result: Result, path: str | Path | None = None, title: str | None = None, fig: Any = None
) -> Any:
    """Joint responses against the desired ones (Fig. 1), the tracking error, the
    force error e_lambda (Fig. 2) and the torques (Fig. 3), on ``fig`` (default a
    new one); writes ``path`` if given; returns the Figure."""
    fig, axes = _grid(fig, 2, 2, (11.0, 7.0), path)
    plot_joints(result, axes[0, 0])
    plot_tracking_error(result, axes[0, 1])
    plot_force_error(result, axes[1, 0])
    plot_torques(result, axes[1, 1])
    return _finish(fig, path, title)


# -- a URDF robot's tool on its surface ------------------------------------------


def _tracked(cfg: Any) -> list[int]:
    """The tracked joints of a URDF plant's configuration (indices into q)."""
    import motionforce._core as _core

    return list(_core.urdf_joints(cfg._for_core())[0])


def plot_joint_errors(result: Result, ax: Any = None) -> Any:
    """A URDF robot's tracked joints' errors ``q1 - q1_d``, each labelled by its
    joint. Returns the Axes."""
    ax = _axes(ax)
    title = "tracked joints' errors $q^1 - q^1_d$"
    if _not_recorded(ax, title, _missing(result, "e")):
        return ax
    cfg = result.config
    joints = _tracked(cfg) if cfg is not None else []
    if len(joints) != result.e.shape[1]:
        # a record without its configuration, or a base whose rolling is tracked
        joints = list(range(result.e.shape[1]))
    for i, k in enumerate(joints):
        ax.plot(result.t, 1e3 * result.e[:, i], lw=0.8, label=f"$q_{{{k + 1}}}$")
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("e (mrad; mm for a prismatic joint)")
    _legend(ax, ncol=len(joints))
    return ax


def plot_tool_path(result: Result, ax: Any = None) -> Any:
    """A URDF robot's tool path in the base's x, y against the path its reference
    asks for (the tip of the reference joints, the surface solved for the dependent
    ones). Returns the Axes."""
    from .toolpath import complete

    ax = _axes(ax)
    title = "tool path on the surface (base x, y)"
    cfg = result.config
    if _not_recorded(ax, title, _missing(result, "q", "desired")) or cfg is None:
        return ax
    _, tool = complete(cfg, result.q[:, _tracked(cfg)])
    _, asked = complete(cfg, result.desired)
    ax.plot(1e3 * asked[:, 0], 1e3 * asked[:, 1], "--", color="k", lw=1, label="reference")
    ax.plot(1e3 * tool[:, 0], 1e3 * tool[:, 1], lw=0.8, label="tool")
    ax.plot(1e3 * tool[0, 0], 1e3 * tool[0, 1], "o", label="start")
    ax.set_title(title)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    # room for the legend by a margin, not by fixed limits (_legend's), which the
    # equal aspect, adjusting the data limits, would have to override
    ax.margins(x=0.05, y=0.3)
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper center", ncol=3, fontsize=8, frameon=False)
    return ax


def plot_normal_force(result: Result, ax: Any = None) -> Any:
    """:func:`plot_force` for a tool on a surface (``lambda`` in N along the
    normal), with ``lambda_d``. Returns the Axes."""
    ax = plot_force(result, ax)
    if "lam" not in result.signals:
        return ax
    if result.config is not None:
        for value in result.config.reference.lambda_d:
            ax.axhline(value, color="k", ls="--", lw=1, label=r"$\lambda_d$")
    ax.set_title(r"normal force $\lambda$")
    _legend(ax, ncol=2)
    return ax


def plot_tool_on_surface(
    result: Result, path: str | Path | None = None, title: str | None = None, fig: Any = None
) -> Any:
    """A URDF robot's run with its tool on a surface: the tracked joints' errors,
    the tool's path against the path its reference asks for, the normal force
    against lambda_d, and the torques, on ``fig`` (default a new one); writes
    ``path`` if given; returns the Figure."""
    fig, axes = _grid(fig, 2, 2, (11.0, 7.0), path)
    plot_joint_errors(result, axes[0, 0])
    plot_tool_path(result, axes[0, 1])
    plot_normal_force(result, axes[1, 0])
    if "tau" in result.signals:
        plot_torques(result, axes[1, 1]).set_title("joint torques")  # no figure of the paper's
    else:
        plot_torques(result, axes[1, 1])
    return _finish(fig, path, title)


def plot_tool_on_moving_base(
    result: Result, path: str | Path | None = None, title: str | None = None, fig: Any = None
) -> Any:
    """A URDF robot on a rolling base with its tool on a surface (a mixed plant):
    the base's path on the floor, the tracking error of each tracked coordinate
    (the wheels' angles and the arm's joints), the constraint forces (the
    surface's normal force against lambda_d, then the ground's on the wheels),
    and the torques, on ``fig`` (default a new one); writes ``path`` if given;
    returns the Figure."""
    fig, axes = _grid(fig, 2, 2, (11.0, 7.0), path)
    plot_path(result, axes[0, 0]).set_title("the base's path on the floor")
    plot_tracking_error(result, axes[0, 1])
    ax = plot_normal_force(result, axes[1, 0])
    if "lam" in result.signals:
        ax.set_title(r"constraint forces $\lambda$ (the surface's first)")
    ax = plot_torques(result, axes[1, 1])
    if "tau" in result.signals:
        ax.set_title("wheel and joint torques")  # no figure of the paper's
    return _finish(fig, path, title)


# -- studies -----------------------------------------------------------------


def bound_held_counts(result: StudyResult) -> tuple[int, int, int]:
    """(runs whose Lyapunov bound held, runs where it was checked, runs)."""
    held = result.columns["bound_held"]
    checked = np.isfinite(held)
    return int(np.sum(held[checked] == 1.0)), int(np.sum(checked)), len(held)


def study_summary(result: StudyResult) -> str:
    """One line: runs, ok and failed, and ``bound held in k/n runs`` (where the
    study's law has the bound checked)."""
    status = result.columns["status"]
    runs = len(status)
    ok = int(np.sum(status == "ok"))
    text = f"{runs} runs: {ok} ok, {runs - ok} failed"
    held, checked, _ = bound_held_counts(result)
    if checked:
        text += f"; bound held in {held}/{checked} runs"
    else:
        text += "; bound not checked (robust laws, or adaptive ones with known bounds)"
    return text


def plot_study(
    result: StudyResult, path: str | Path | None = None, title: str | None = None, fig: Any = None
) -> Any:
    """A study's figure, on ``fig`` (default a new one): the envelope (median,
    5-95 % band) of max |e_i|(t) and max |tau_i|(t) across the runs, the counts of
    runs ok and failed, whether the Lyapunov bound held (held / not held / not
    checked), and a histogram of each metric (x: the metric in its unit, y: runs).
    The title says e.g. ``200 runs: 200 ok, 0 failed; bound held in 200/200 runs``
    (after ``title``, if given). Writes ``path`` if given; returns the Figure."""
    cols_ = result.columns
    units = result.units()
    metrics = [k for k in cols_ if k.startswith(("max_", "rms_", "chattering"))]
    metrics = [k for k in metrics if np.isfinite(cols_[k]).any()]
    cols = 4
    rows = 1 + math.ceil(len(metrics) / cols)
    fig, axes = _grid(fig, rows, cols, (14.0, 3.0 * rows), path)
    runs = len(cols_["status"])
    for ax, (name, data, key) in zip(
        axes[0, :2], [("|e|", result.e, "max_e"), ("|tau|", result.tau, "max_tau")], strict=True
    ):
        finite = np.isfinite(data)
        ax.set_title(f"max {name} across {runs} runs")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"{name} ({units.get(key, '?')})")
        if not finite.any():
            ax.text(0.5, 0.5, "no run recorded", ha="center", va="center", transform=ax.transAxes)
            continue
        with np.errstate(all="ignore"):
            med = np.nanmedian(data, axis=0)
            lo, hi = np.nanpercentile(data, [5, 95], axis=0)
        ax.fill_between(result.t, lo, hi, alpha=0.3, label="5-95 %")
        ax.plot(result.t, med, label="median")
        if name == "|e|" and np.nanmin(data) > 0:
            ax.set_yscale("log")
        ax.legend(fontsize=8)
    status = cols_["status"]
    ok = int(np.sum(status == "ok"))
    _bars(axes[0, 2], ["ok", "failed"], [ok, runs - ok], "status", f"status of {runs} runs")
    held, checked, _ = bound_held_counts(result)
    _bars(
        axes[0, 3],
        ["held", "not held", "not checked"],
        [held, checked - held, runs - checked],
        "bound_held",
        "Lyapunov bound held (bound_held)",
    )
    for ax, name in zip(axes[1:].ravel(), metrics, strict=False):
        values = cols_[name][np.isfinite(cols_[name])]
        ax.hist(values, bins=30)
        ax.set_title(f"{name} ({len(values)} runs)")
        ax.set_xlabel(f"{name} ({units.get(name, '?')})")
        ax.set_ylabel("runs")
    for ax in axes[1:].ravel()[len(metrics) :]:
        ax.axis("off")
    summary = study_summary(result)
    return _finish(fig, path, f"{title}: {summary}" if title else summary, dpi=110)


def _bars(ax: Any, labels: list[str], counts: list[int], xlabel: str, title: str) -> None:
    """A bar per label, its count of runs written on it."""
    bars = ax.bar(labels, counts, color=["tab:green", "tab:red", "tab:gray"][: len(labels)])
    ax.bar_label(bars, labels=[str(c) for c in counts])
    ax.set_ylim(0, max(1, *counts) * 1.15)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("runs")
    ax.set_title(title)
