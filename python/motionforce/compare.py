"""The control laws side by side: each law on the same task (one run each), then
a study over the same draws for every law (an unknown payload, a disturbance
torque, a surface a few millimetres off), summarised in one table and one
figure. ``motionforce compare SCENARIO`` on the command line.

The laws are the core's (the values of ``controller.law``), read from its
configuration schema, so that a law the core gains is compared too. A law that
reads a model of the plant (computed torque and the classical force laws) runs
with ``controller.model.kind = "nominal"``: the plant's keys the study draws keep
their base values in the controller's model, so the payload, the disturbance
and the surface's offset are unknown to it. The paper's laws read no model, only
their bounds (robust) or the estimates of them (adaptive).
"""

from __future__ import annotations

import functools
import math
import re
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import motionforce._core as _core

from . import toolpath
from .batch import simulate_many
from .config import Config, Controller, PythonPlant, rolling_base, shown
from .errors import ConfigError, DivergenceError, MotionForceError, StiffnessWarning
from .realtime import plant_step
from .result import Result
from .study import Param, RunMetrics, Study, StudyResult, save_columns, states_bound, study
from .units import plant_units, signal_units

__all__ = [
    "DISTURBANCE",
    "OFFSET",
    "PAYLOAD",
    "RUNS",
    "CompareResult",
    "compare",
    "laws",
]

RUNS = 8
"""The study's runs per law by default: the full compare of ``ur5-table`` takes a
few minutes on two cores."""

PAYLOAD = 2.0
"""The largest payload drawn (kg): uniform in [0, 2] kg on top of the base's."""

DISTURBANCE = 0.5
"""The disturbance's bound per coordinate (N m, N for a prismatic joint): a seeded
multisine, ``disturbance.kind = "random"``, with ``|d_i(t)| <= 0.5``, its seed
drawn per run."""

OFFSET = 0.003
"""The largest offset of the surface drawn (m): uniform within 3 mm either side
of the base's."""

SEEDS = 1000
"""The disturbance's seeds drawn from: 0 to 999."""

SIGNALS = ("q", "tau", "lam", "e_lam", "desired", "e", "V", "nu", "delta", "delta_bar")
"""The signals the metrics read (the bounds' checks read V, nu, delta, delta_bar)."""

COLUMNS = {
    "law": "the control law (controller.law)",
    "model": "the model the law reads: nominal, exact, or none (the paper's laws)",
    "max_e": "the task run's max |e| on the surface after its first third (mm; see surface_unit)",
    "force_rms": "the task run's force error, RMS over time (N)",
    "force_max": "the task run's force error, max (N)",
    "tau_rms": "the task run's torque effort, RMS over time of |tau| (N m)",
    "chattering": "the task run's mean |d tau / dt|: tau's total variation over the time (N m/s)",
    "study_max_e": "the study's max |e| on the surface, worst run that finished (mm)",
    "study_force_max": "the study's force error max, worst run that finished (N)",
    "study_tau_rms": "the study's torque effort RMS, mean over the runs that finished (N m)",
    "study_chattering": "the study's mean |d tau / dt|, mean over the runs that finished (N m/s)",
    "within_bounds": "the fraction of runs whose stated bound held (bound_held); NaN: none stated",
    "diverged": "the fraction of runs that diverged (DivergenceError)",
    "failed": "the fraction of runs that failed otherwise",
    "runs": "the study's runs",
}
"""The columns of :attr:`CompareResult.columns`, in order, and what each holds."""


@functools.cache
def laws() -> tuple[str, ...]:
    """The control laws the core knows (the values ``controller.law`` takes), in
    the core's order: read from the core's refusal of a name that is no law,
    which lists them."""
    data = Config()._for_core()
    data["controller"]["law"] = ""
    try:
        _core.validate(data)
    except ConfigError as err:
        names = _variants(err.reason)
        if names:
            return names
        raise MotionForceError(f"the core's laws cannot be read from {err}") from None
    raise MotionForceError("the core accepts an empty controller.law: its laws cannot be read")


def _variants(reason: str) -> tuple[str, ...]:
    """The names in a refusal ``unknown variant `x`, expected one of `a`, `b```
    (or ``expected `a` or `b```)."""
    _, found, listed = reason.partition("expected")
    return tuple(re.findall(r"`([^`]+)`", listed)) if found else ()


# -- what a plant's uncertainty is ------------------------------------------------


@dataclass(frozen=True)
class _Uncertainty:
    """The keys the study draws on a plant, and what they stand for."""

    payload: str | None
    """The key whose value the payload adds to (``plant.payload``), or None."""
    payload_text: str
    offset: str | None
    """The key the surface's offset moves (``plant.surface.offset``), or None."""
    offset_text: str


def _uncertainty(cfg: Config) -> _Uncertainty:
    plant = cfg.plant
    kind = plant.kind
    if kind == "urdf" and _rolls(cfg):
        return _Uncertainty(
            "plant.payload",
            "a point mass at the tip (plant.payload)",
            None,
            "none: the start of a robot on a wheeled base is its own",
        )
    if kind == "urdf":
        surface = getattr(plant, "surface", None)
        surface_kind = getattr(surface, "kind", "plane")
        offset, text = {
            "plane": ("plant.surface.offset", "the plane's offset plant.surface.offset"),
            "sphere": ("plant.surface.radius", "the sphere's radius plant.surface.radius"),
        }.get(surface_kind, (None, f"none: a {surface_kind} surface has no offset"))
        return _Uncertainty(
            "plant.payload", "a point mass at the tip (plant.payload)", offset, text
        )
    if kind == "two-link-circle":
        return _Uncertainty(
            "plant.m2",
            "link 2's mass plant.m2 (the paper's arm carries its mass at the tip)",
            "plant.r",
            "the circle's radius plant.r (the elbow q2 follows it)",
        )
    if kind == "n-link-arm":
        last = len(getattr(plant, "masses", [])) - 1
        return _Uncertainty(
            f"plant.masses[{last}]",
            f"the last link's mass plant.masses[{last}]",
            None,
            "none: the start would leave the curve",
        )
    if kind == "cart-on-rail":
        return _Uncertainty("plant.m", "the cart's mass plant.m", None, "none: the rail is fixed")
    return _Uncertainty(None, f"none: no payload key for a {kind} plant", None, "none")


def _rolls(cfg: Config) -> bool:
    """Whether a URDF plant stands on a moving base (a mixed plant: its tool's place
    depends on the base's, which the tracked joints do not give)."""
    return rolling_base(cfg.plant)


def _on_a_path(cfg: Config) -> bool:
    """Whether the surface error is the tool's distance (mm): a fixed URDF robot on a
    plane or a sphere, and the paper's arm on its circle."""
    if cfg.plant.kind == "two-link-circle":
        return True
    if cfg.plant.kind != "urdf" or _rolls(cfg):
        return False
    return getattr(getattr(cfg.plant, "surface", None), "kind", "plane") in ("plane", "sphere")


def _place_urdf(table: dict[str, Any]) -> None:
    """Moves a URDF plant's start onto its (drawn) surface along its dependent joints."""
    table["plant"]["q0"] = list(_core.urdf_place(table))


def _place_elbow(table: dict[str, Any]) -> None:
    """Sets the paper's arm's elbow to the (drawn) circle's: ``h(q) = l1^2 + l2^2 +
    2 l1 l2 cos q2 - r^2 = 0`` (the plant's constraint), on the start's side."""
    p = table["plant"]
    cos_q2 = (p["r"] ** 2 - p["l1"] ** 2 - p["l2"] ** 2) / (2.0 * p["l1"] * p["l2"])
    q2 = math.acos(min(1.0, max(-1.0, cos_q2)))
    p["q0"] = [p["q0"][0], math.copysign(q2, p["q0"][1])]


_PLACE: dict[str, Callable[[dict[str, Any]], None]] = {
    "urdf": _place_urdf,
    "two-link-circle": _place_elbow,
}
"""Per plant kind whose surface the study moves: how a run's start follows it."""


# -- the metrics ----------------------------------------------------------------


def _force_scale(cfg: Config) -> tuple[float, str]:
    """The factor from lambda to the contact force (N), and the force's unit: 1
    where lambda is in N; the paper's circle's ``2 r`` (its lambda is in N/m and
    the force on the tip is ``2 lambda p``)."""
    if cfg.plant.kind == "two-link-circle":
        return 2.0 * float(getattr(cfg.plant, "r", math.nan)), "N"
    unit = signal_units(cfg)["e_lam"][0]
    return 1.0, unit


def _surface_error(result: Result, cfg: Config) -> tuple[np.ndarray, str]:
    """The tool's distance from the reference's tool point per row, and its unit:
    mm for a URDF plant on a fixed base and a plane or a sphere (the plant's
    forward kinematics at q and at the reference's joints completed onto the
    surface) and for the paper's arm (the arc length on its circle), else
    max_i |e_i| in the tracked coordinates' unit."""
    kind = cfg.plant.kind
    if kind == "urdf" and _on_a_path(cfg):
        _, reference = toolpath.complete(cfg, result.desired)
        tool = toolpath.tool_points(cfg, result.q)
        return 1e3 * np.linalg.norm(tool - reference, axis=1), "mm"
    if kind == "two-link-circle":
        # the tip's polar angle is q1 + atan2(l2 sin q2, l1 + l2 cos q2), q2 held by the
        # circle: the arc between the tip and the reference's is r |e|
        radius = float(getattr(cfg.plant, "r", math.nan))
        return 1e3 * radius * np.abs(result.e[:, 0]), "mm"
    unit = signal_units(cfg)["e"][0]
    return np.abs(result.e).max(axis=1), unit


SETTLE = 1.0 / 3.0
"""The share of a run left out of its metrics: the first third, where the start's
error decays (the paper's arm starts 1 rad off its reference)."""


def run_metrics(result: Result, cfg: Config) -> dict[str, float]:
    """The comparison's metrics of one run, over its last two thirds
    (:data:`SETTLE`): ``surface_max`` (the surface error's max,
    :func:`_surface_error`'s unit), ``force_rms`` and ``force_max`` (the force
    error, N), ``tau_rms`` (RMS over time of |tau|, N m) and ``chattering_rate``
    (the total variation of tau over that time, N m/s: the mean |d tau / dt|)."""
    t = result.t
    kept = t >= t[0] + SETTLE * (t[-1] - t[0])
    surface = _surface_error(result, cfg)[0][kept]
    scale, _ = _force_scale(cfg)
    force = scale * np.linalg.norm(np.atleast_2d(result.e_lam[kept]), axis=1)
    tau = result.tau[kept]
    duration = float(t[kept][-1] - t[kept][0]) if len(tau) > 1 else math.nan
    variation = float(np.abs(np.diff(tau, axis=0)).sum()) if len(tau) > 1 else 0.0
    tau = np.linalg.norm(tau, axis=1)
    return {
        "surface_max": float(surface.max()),
        "force_rms": float(np.sqrt(np.mean(force**2))),
        "force_max": float(force.max()),
        "tau_rms": float(np.sqrt(np.mean(tau**2))),
        "chattering_rate": variation / duration,
    }


METRICS = RunMetrics(
    names=("surface_max", "force_rms", "force_max", "tau_rms", "chattering_rate"),
    compute=run_metrics,
)
"""The comparison's per-run metrics, as a study's further columns."""


# -- the result ---------------------------------------------------------------------


@dataclass(repr=False)
class CompareResult:
    """The comparison: one row per law in :attr:`columns`, the task runs and the
    studies. ``table`` is the same as a pandas DataFrame where pandas is
    installed."""

    columns: dict[str, np.ndarray]
    """The table, one entry per law, the columns of :data:`COLUMNS`."""
    runs: dict[str, Result | Exception]
    """Each law's task run (its error where it failed; ``partial`` holds what it recorded)."""
    studies: dict[str, StudyResult | Exception]
    """Each law's study over the same draws (its error where no run succeeded)."""
    scenario: str
    """What was compared (a scenario's name or a file)."""
    surface_unit: str = "mm"
    """The unit of ``max_e`` and ``study_max_e``: mm on a surface, else the tracked
    coordinates' (rad or m)."""
    force_unit: str = "N"
    """The unit of the force columns."""
    notes: list[str] = field(default_factory=list)
    """What the study drew and what it could not, what the core lacks, warnings."""
    periods: tuple[float, ...] = ()
    """The control periods (s) of the sampled runs, if asked for."""
    sampled: dict[str, np.ndarray] = field(default_factory=dict)
    """Per period ``p``, the column ``max_e@p``: each law's max |e| on the surface
    (``surface_unit``) in the sampled mode at that period, over a study run's
    duration, without the study's uncertainty; NaN where the run failed, and
    ``status@p`` says how (``ok``, ``diverged``, ``failed``)."""

    def __repr__(self) -> str:
        laws_ = ", ".join(str(x) for x in self.columns["law"])
        return f"CompareResult({self.scenario}: {laws_})"

    def __str__(self) -> str:
        return self.text()

    @property
    def table(self) -> Any:
        """The table as a pandas DataFrame where pandas is installed, else
        :attr:`columns` (a dict of arrays)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError:
            return self.columns
        return pd.DataFrame(self.columns)

    def save(self, path: str | Path) -> Path:
        """Writes the table, atomically: ``.csv`` or ``.parquet``
        (:meth:`motionforce.StudyResult.save`'s formats and checks)."""
        return save_columns(self.columns, path)

    def text(self) -> str:
        """The table as printed by ``motionforce compare``: one line per law, the
        task run's metrics, then the study's; a bound no law states reads
        ``none stated``."""
        cols = self.columns
        runs = int(cols["runs"][0]) if len(cols["runs"]) else 0
        e, f = self.surface_unit, self.force_unit
        head = [
            ("law", "", 16, "s"),
            ("model", "", 8, "s"),
            ("max_e", f"max|e| {e}", 10, "g"),
            ("force_rms", f"F rms {f}", 9, "g"),
            ("force_max", f"F max {f}", 9, "g"),
            ("tau_rms", "tau rms", 9, "g"),
            ("chattering", "chatter", 9, "g"),
            ("study_max_e", f"max|e| {e}", 10, "g"),
            ("study_force_max", f"F max {f}", 9, "g"),
            ("within_bounds", "in bounds", 12, "f"),
            ("diverged", "diverged", 8, "f"),
        ]
        lines = [
            f"{'':26s}{'task run':^48s}  {f'study, {runs} runs (worst)':^20s}",
            "  ".join(f"{(label or name):>{w}s}" if i > 1 else f"{name:{w}s}"
                      for i, (name, label, w, _) in enumerate(head)),
        ]  # fmt: skip
        for i in range(len(cols["law"])):
            cells = []
            for j, (name, _, w, fmt) in enumerate(head):
                v = cols[name][i]
                if fmt == "s":
                    cells.append(f"{v!s:{w}s}")
                elif name == "within_bounds" and not math.isfinite(v):
                    cells.append(f"{'none stated':>{w}s}")
                elif not math.isfinite(v):
                    cells.append(f"{'-':>{w}s}")
                elif fmt == "f":
                    cells.append(f"{v:>{w}.0%}")
                else:
                    cells.append(f"{v:>{w}.3g}")
                del j
            lines.append("  ".join(cells))
        lines.append(
            "  units: tau rms N m, chatter N m/s (mean |d tau/dt|); in bounds: the fraction "
            "of runs whose theorem's bound held"
        )
        lines += self._sampled_lines()
        lines += [f"  {note}" for note in self.notes]
        return "\n".join(lines)

    def _sampled_lines(self) -> list[str]:
        if not self.periods:
            return []
        lines = [
            f"sampled mode, max|e| {self.surface_unit} at each control period (s):",
            f"{'law':16s}" + "".join(f"  {p:>10g}" for p in self.periods),
        ]
        for i, law in enumerate(self.sampled["law"]):
            cells = []
            for p in self.periods:
                status = str(self.sampled[f"status@{p:g}"][i])
                v = float(self.sampled[f"max_e@{p:g}"][i])
                cells.append(f"  {v:>10.3g}" if status == "ok" else f"  {status:>10s}")
            lines.append(f"{law!s:16s}" + "".join(cells))
        return lines

    def plot(self, path: str | Path | None = None, title: str | None = None) -> Any:
        """The figure: the force error (N) and the surface error (mm) over time of
        each law's task run, one line per law. Written to ``path`` if given
        (.png, .pdf or .svg, atomically); returns the Figure."""
        from .plotting import check_figure_path, new_figure, save_figure

        if path is not None:
            path = check_figure_path(path)
        fig = new_figure((10.0, 6.5), for_file=path is not None)
        force_ax, path_ax = fig.subplots(2, 1, sharex=True)
        styles = ("-", "--", ":", "-.")
        for i, (law, run) in enumerate(self.runs.items()):
            # a line style per law: laws that track alike stay apart
            style = {"ls": styles[i % len(styles)], "lw": 1.2}
            result = run if isinstance(run, Result) else getattr(run, "partial", None)
            if not isinstance(result, Result) or len(result) == 0:
                continue
            cfg = result.config
            assert cfg is not None
            scale, _ = _force_scale(cfg)
            surface, _ = _surface_error(result, cfg)
            label = law if isinstance(run, Result) else f"{law} (failed)"
            force_ax.plot(result.t, scale * result.e_lam[:, 0], label=label, **style)
            path_ax.plot(result.t, surface, label=label, **style)
        force_ax.set_ylabel(f"force error ({self.force_unit})")
        force_ax.set_title("force error lambda - lambda_d of each law's task run")
        path_ax.set_ylabel(f"|e| on the surface ({self.surface_unit})")
        path_ax.set_xlabel("t (s)")
        path_ax.set_yscale("log")
        path_ax.set_title("distance of the tool from the reference's")
        force_ax.legend(fontsize=8, ncol=4)
        fig.suptitle(title or f"motionforce compare {self.scenario}")
        if path is not None:
            save_figure(fig, path)
        return fig


# -- the comparison -------------------------------------------------------------------


def _model_keys(cfg: Config, unc: _Uncertainty) -> dict[str, Any]:
    """The controller's nominal model: the plant's drawn keys at their base values."""
    data = cfg._for_core()["plant"]
    out: dict[str, Any] = {}
    for key in (unc.payload, unc.offset):
        if key is None:
            continue
        path, _, index = key.removeprefix("plant.").partition("[")
        parts = path.split(".")
        value: Any = data
        for part in parts:
            value = value[part]
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        if index:
            # a list's entry: the whole list at its base values
            node[parts[-1]] = list(value)
        else:
            node[parts[-1]] = value
    return out


def _models() -> bool:
    """Whether the core's controller has a model of its own (``controller.model``)."""
    return "model" in getattr(Controller, "__dataclass_fields__", {})


def _model_of(cfg: Config, law: str, nominal: dict[str, Any]) -> str:
    """What model ``law`` runs with here: ``nominal`` for a law that reads one,
    ``none`` for a law the core refuses a nominal model (the paper's laws, PD),
    ``exact`` where the core has no controller model (the law as it is)."""
    if not _models():
        return "exact"
    data = cfg._for_core()
    data["controller"]["law"] = law
    data["controller"]["model"] = {"kind": "nominal"}
    try:
        _core.validate(data)
    except ConfigError as err:
        if err.field.startswith("controller.model"):
            return "none"
        raise
    # the drawn keys' base values: an error here is the model's, not the law's
    data["controller"]["model"]["plant"] = nominal
    _core.validate(data)
    return "nominal"


def _law_config(cfg: Config, law: str, model: str, nominal: dict[str, Any]) -> Config:
    changes: list[tuple[str, Any]] = [("controller.law", law)]
    if model == "nominal":
        changes += [("controller.model.kind", "nominal"), ("controller.model.plant", nominal)]
    return cfg.with_values(changes)


def _check_laws(names: Sequence[str] | str | None) -> list[str]:
    known = laws()
    if names is None:
        return list(known)
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",")]
    if not isinstance(names, (list, tuple)) or not names:
        raise ConfigError.at("laws", f"{shown(names)}: one or more of {', '.join(known)}")
    out: list[str] = []
    for name in names:
        if not isinstance(name, str) or name not in known:
            raise ConfigError.at(
                "laws", f"{shown(name)}: not a law; the laws are {', '.join(known)}"
            )
        if name in out:
            raise ConfigError.at("laws", f"{name!r} is named twice")
        out.append(name)
    return out


def _check_number(name: str, value: Any, least: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError.at(name, f"expected a number, got {shown(value)}")
    x = float(value)
    if not (math.isfinite(x) and x >= least):
        raise ConfigError.at(name, f"{value!r}: must be finite and >= {least:g}")
    return x


def compare(
    scenario: Config | str,
    laws: Sequence[str] | str | None = None,
    runs: int = RUNS,
    seed: int = 0,
    workers: int | None = None,
    study_duration: float | None = None,
    payload: float = PAYLOAD,
    disturbance: float = DISTURBANCE,
    offset: float = OFFSET,
    executor: Executor | None = None,
    name: str | None = None,
    periods: Sequence[float] = (),
) -> CompareResult:
    """Compares the control laws on ``scenario`` (a :class:`Config`, a built-in
    scenario's name or a TOML file's path; its plant holonomic, so that its force
    is controlled).

    Each law of ``laws`` (default every law the core has: :func:`laws`; a list or
    comma-separated names) runs the task once as configured; then a study of
    ``runs`` runs per law, ``study_duration`` s each (default a third of the
    task's), over the same draws from ``seed`` for every law: a payload uniform in
    [0, ``payload``] kg, a disturbance torque bounded by ``disturbance`` (N m) per
    coordinate, a surface moved uniformly within ``offset`` (m) either side. A
    law that reads a model keeps the base values in it. ``periods`` (s): each
    law runs the task in the sampled mode at each control period too, over a
    study run's duration (:attr:`CompareResult.sampled`), the plant's step the
    configured ``dt`` or the largest below it that divides the period. ``workers`` runs the
    studies on a process pool of that many workers (and the task runs on as many
    threads); ``executor`` (any ``concurrent.futures.Executor``) instead. The
    table is the same for any of them. Raises :class:`ConfigError` naming the
    argument or key at fault before any run."""
    from .scenarios import resolve

    if isinstance(scenario, Config):
        cfg, label = scenario, name or "the configuration"
    elif isinstance(scenario, (str, Path)):
        cfg, _ = resolve(str(scenario))
        label = name or str(scenario)
    else:
        raise ConfigError.at("scenario", f"expected a Config or a scenario, got {shown(scenario)}")
    if isinstance(cfg.plant, PythonPlant):
        raise ConfigError.at("plant", "a Python plant cannot be compared (its runs go to a study)")
    if not cfg.holonomic:
        raise ConfigError.at(
            "plant",
            f"{label}: a {cfg.plant.kind} plant's constraint is nonholonomic, and its force is "
            "not controlled; compare needs a holonomic plant (paper-holonomic, ur5-table, ...)",
        )
    names = _check_laws(laws)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ConfigError.at("runs", f"{shown(runs)}: a whole number >= 1")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= 1024):  # fmt: skip
        raise ConfigError.at("workers", f"{shown(workers)}: 1 to 1024, or None")
    payload = _check_number("payload", payload)
    disturbance = _check_number("disturbance", disturbance)
    offset = _check_number("offset", offset)
    cfg.validate()
    duration = cfg.duration / 3.0 if study_duration is None else study_duration
    if _check_number("study_duration", duration) <= 0.0:
        raise ConfigError.at("study_duration", f"{duration!r}: must be > 0 (s)")
    duration = float(duration)
    signals = list(dict.fromkeys([*cfg.signals, *SIGNALS]))
    cfg = cfg.replace(signals=signals)
    unc = _uncertainty(cfg)
    nominal = _model_keys(cfg, unc)
    models: dict[str, str] = {}
    configs: dict[str, Config] = {}
    refused: list[str] = []
    for law in names:
        try:
            models[law] = _model_of(cfg, law, nominal)
            configs[law] = _law_config(cfg, law, models[law], nominal)
            configs[law].validate()
        except ConfigError as err:
            if laws is None and err.field == "controller.law":
                # a law of the core this plant cannot run: every law was asked for
                refused.append(f"{law} ({err.reason})")
                continue
            reason = f"{err.reason} (under controller.law = {law!r})"
            raise ConfigError.at(err.field, reason) from None
    names = list(configs)
    if not names:
        raise ConfigError.at("laws", "no law of the core runs on this plant: " + "; ".join(refused))
    periods = _check_periods(periods)
    params, drawn = _params(cfg, unc, payload, offset)
    notes = [
        f"study: {runs} runs a law, {duration:g} s each, seed {seed}; drawn: " + "; ".join(drawn)
    ]
    notes.append(
        f"disturbance: a seeded multisine |d_i(t)| <= {disturbance:g} per coordinate "
        f'(disturbance.kind = "random", its seed drawn in 0..{SEEDS - 1})'
    )
    if not _models():
        notes.append("this core has no controller.model: each law runs with the plant's own model")
    if refused:
        notes.append("not compared, refused for this plant: " + "; ".join(refused))
    n = len(plant_units(cfg).coordinates)
    overrides: list[tuple[str, Any]] = [
        ("duration", duration),
        ("disturbance.kind", "random"),
        ("disturbance.amplitude", [disturbance] * n),
    ]
    place = _PLACE.get(cfg.plant.kind) if unc.offset is not None and offset > 0 else None
    sampled_configs = [
        c.replace(mode="sampled", control_period=p, dt=plant_step(c.dt, p), duration=duration)
        for c in configs.values()
        for p in periods
    ]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StiffnessWarning)
        sampled_runs = simulate_many(
            sampled_configs, threads=workers, errors="return", progress=False
        )
        task = simulate_many(
            list(configs.values()), threads=workers, errors="return", progress=False
        )
        studies: dict[str, StudyResult | Exception] = {}
        pool = None
        if executor is None and workers is not None:
            from concurrent.futures import ProcessPoolExecutor

            pool = executor = ProcessPoolExecutor(workers)
        try:
            for law, c in configs.items():
                spec = Study(
                    base=c.with_values(overrides),
                    params=params,
                    runs=runs,
                    seed=seed,
                    windows=[(0.0, duration)],
                    batch=max(1, min(runs, 4)),
                    trace_points=2,
                    prepare=place,
                    metrics=METRICS,
                )
                try:
                    studies[law] = study(spec, executor=executor, progress=False)
                except MotionForceError as err:
                    if isinstance(err, ConfigError):
                        raise
                    studies[law] = err
        finally:
            if pool is not None:
                pool.shutdown()
    runs_by_law = dict(zip(names, task, strict=True))
    result = _table(cfg, configs, models, runs_by_law, studies, runs)
    result.scenario = label
    result.notes = notes + _warned(caught)
    result.periods = tuple(periods)
    result.sampled = _sampled(names, periods, sampled_runs)
    return result


def _check_periods(periods: Any) -> list[float]:
    if not isinstance(periods, (list, tuple)):
        raise ConfigError.at("periods", f"{shown(periods)}: a list of control periods (s)")
    out = [_check_number("periods", p) for p in periods]
    if any(p <= 0 for p in out) or len(set(out)) != len(out):
        raise ConfigError.at("periods", f"{list(periods)!r}: distinct periods > 0 (s)")
    return out


def _sampled(
    names: list[str], periods: list[float], runs: list[Result | Exception]
) -> dict[str, np.ndarray]:
    """The sampled runs' columns, laws by rows (the runs come law by law, period by period)."""
    if not periods:
        return {}
    cols: dict[str, np.ndarray] = {"law": np.array(names, dtype=object)}
    for j, p in enumerate(periods):
        values, status = np.full(len(names), math.nan), np.full(len(names), "", dtype=object)
        for i in range(len(names)):
            run = runs[i * len(periods) + j]
            if isinstance(run, Result) and run.config is not None:
                values[i], status[i] = run_metrics(run, run.config)["surface_max"], "ok"
            else:
                status[i] = "diverged" if isinstance(run, DivergenceError) else "failed"
        cols[f"max_e@{p:g}"], cols[f"status@{p:g}"] = values, status
    return cols


def _warned(caught: list[warnings.WarningMessage]) -> list[str]:
    count = sum(1 for w in caught if issubclass(w.category, StiffnessWarning))
    if not count:
        return []
    return [f"{count} runs crossed the step's stability limit (StiffnessWarning)"]


def _params(
    cfg: Config, unc: _Uncertainty, payload: float, offset: float
) -> tuple[list[Param], list[str]]:
    data = cfg._for_core()
    params: list[Param] = []
    drawn: list[str] = []

    def base(key: str) -> float:
        path, _, index = key.partition("[")
        node: Any = data
        for part in path.split("."):
            node = node[part]
        return float(node[int(index.rstrip("]"))] if index else node)

    if unc.payload is not None and payload > 0:
        low = base(unc.payload)
        params.append(Param(key=unc.payload, dist="uniform", low=low, high=low + payload))
        drawn.append(f"payload 0 to {payload:g} kg: {unc.payload_text}")
    else:
        drawn.append("no payload" if unc.payload is not None else f"payload {unc.payload_text}")
    params.append(Param(key="disturbance.seed", dist="choice", values=list(range(SEEDS))))
    if unc.offset is not None and offset > 0:
        mid = base(unc.offset)
        params.append(Param(key=unc.offset, dist="uniform", low=mid - offset, high=mid + offset))
        drawn.append(f"surface offset within {1e3 * offset:g} mm: {unc.offset_text}")
    else:
        drawn.append(
            "no surface offset" if unc.offset is not None else f"surface offset {unc.offset_text}"
        )
    return params, drawn


def _table(
    cfg: Config,
    configs: dict[str, Config],
    models: dict[str, str],
    task: dict[str, Result | Exception],
    studies: dict[str, StudyResult | Exception],
    runs: int,
) -> CompareResult:
    names = list(configs)
    n = len(names)
    cols: dict[str, np.ndarray] = {
        "law": np.array(names, dtype=object),
        "model": np.array([models[x] for x in names], dtype=object),
    }
    for key in list(COLUMNS)[2:]:
        cols[key] = np.full(n, math.nan)
    cols["runs"] = np.full(n, runs, dtype=np.int64)
    for i, law in enumerate(names):
        run = task[law]
        if isinstance(run, Result) and run.config is not None:
            m = run_metrics(run, run.config)
            cols["max_e"][i] = m["surface_max"]
            cols["force_rms"][i] = m["force_rms"]
            cols["force_max"][i] = m["force_max"]
            cols["tau_rms"][i] = m["tau_rms"]
            cols["chattering"][i] = m["chattering_rate"]
        res = studies[law]
        table = (
            res.columns
            if isinstance(res, StudyResult)
            else getattr(getattr(res, "partial", None), "columns", None)
        )
        if table is None:
            continue
        status, errors = table["status"], table["error"]
        ok = status == "ok"
        diverged = np.array([str(x).startswith(DivergenceError.__name__) for x in errors])
        cols["diverged"][i] = float(diverged.mean())
        cols["failed"][i] = float((~ok & ~diverged).mean())
        if ok.any():
            cols["study_max_e"][i] = float(np.max(table["surface_max"][ok]))
            cols["study_force_max"][i] = float(np.max(table["force_max"][ok]))
            cols["study_tau_rms"][i] = float(np.mean(table["tau_rms"][ok]))
            cols["study_chattering"][i] = float(np.mean(table["chattering_rate"][ok]))
        if states_bound(configs[law]):
            # a run that diverged or failed did not stay within its bound
            cols["within_bounds"][i] = float(np.sum(table["bound_held"] == 1.0)) / len(status)
    unit = "mm" if _on_a_path(cfg) else signal_units(cfg)["e"][0]
    return CompareResult(
        columns=cols,
        runs=task,
        studies=studies,
        scenario="",
        surface_unit=unit,
        force_unit=_force_scale(cfg)[1],
    )
