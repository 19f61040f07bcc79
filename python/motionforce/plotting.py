"""Figures of a run: the panels of the paper's Figs. 1-3 (holonomic)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .result import Result


def _pyplot() -> Any:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot(result: Result, path: str | Path | None = None, title: str | None = None) -> Any:
    """The paper's figures for the result's plant: :func:`plot_holonomic` or
    :func:`plot_nonholonomic`. Writes ``path`` if given; returns the figure."""
    cfg = result.config
    if cfg is not None and not cfg.holonomic:
        return plot_nonholonomic(result, path, title)
    return plot_holonomic(result, path, title)


def plot_nonholonomic(
    result: Result, path: str | Path | None = None, title: str | None = None
) -> Any:
    """Outputs z against the desired ones (Fig. 4), the torques (Fig. 5), the x-y
    path and the constraint force lambda."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
    t = result.t
    names = ["y", r"\theta"]
    if result.config is not None and result.config.plant.kind == "knife-edge":
        names = ["x", r"\phi"]
    ax = axes[0, 0]
    for i in range(result.desired.shape[1]):
        (line,) = ax.plot(t, result.e[:, i] + result.desired[:, i], label=f"${names[i]}$")
        ax.plot(
            t, result.desired[:, i], "--", color=line.get_color(), lw=1, label=f"${names[i]}_d$"
        )
    ax.set_title("outputs z (Fig. 4)")
    ax.set_xlabel("t (s)")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[0, 1]
    for i in range(result.tau.shape[1]):
        ax.plot(t, result.tau[:, i], lw=0.8, label=f"$\\tau_{i + 1}$")
    ax.set_title("control torques (Fig. 5)")
    ax.set_xlabel("t (s)")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1, 0]
    ax.plot(result.q[:, 0], result.q[:, 1])
    ax.plot(result.q[0, 0], result.q[0, 1], "o", label="start")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("path")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1, 1]
    ax.plot(t, result.lam[:, 0])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("N")
    ax.set_title(r"constraint force $\lambda$")
    if title:
        fig.suptitle(title)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_holonomic(result: Result, path: str | Path | None = None, title: str | None = None) -> Any:
    """Joint responses against the desired ones (Fig. 1), the tracking error, the
    force error e_lambda (Fig. 2) and the torques (Fig. 3)."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, constrained_layout=True)
    t = result.t
    ax = axes[0, 0]
    n_red = result.desired.shape[1]
    for i in range(result.q.shape[1]):
        ax.plot(t, result.q[:, i], label=f"$q_{i + 1}$")
    for i in range(n_red):
        ax.plot(t, result.desired[:, i], "--", color="k", lw=1, label=f"$q^1_{{d,{i + 1}}}$")
    ax.set_ylabel("rad")
    ax.set_title("joint responses (Fig. 1)")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[0, 1]
    for i in range(n_red):
        ax.semilogy(t, np.abs(result.e[:, i]) + 1e-300, label=f"$|e_{i + 1}|$")
    ax.set_ylim(bottom=max(1e-12, float(np.min(np.abs(result.e)) + 1e-300)))
    ax.set_title("tracking error")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[1, 0]
    for i in range(result.e_lam.shape[1]):
        ax.plot(t, result.e_lam[:, i], label=f"$e_{{\\lambda,{i + 1}}}$")
    ax.set_ylabel("N")
    ax.set_xlabel("t (s)")
    ax.set_title(r"force error $e_\lambda$ (Fig. 2)")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[1, 1]
    for i in range(result.tau.shape[1]):
        ax.plot(t, result.tau[:, i], lw=0.8, label=f"$\\tau_{i + 1}$")
    ax.set_ylabel("N m")
    ax.set_xlabel("t (s)")
    ax.set_title("control torques (Fig. 3)")
    ax.legend(loc="upper right", fontsize=8)
    if title:
        fig.suptitle(title)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
