"""The command line: ``motionforce run|realtime|study|compare|bounds|scenarios|show``.

``NAME`` is a built-in scenario if it has no path separator and no ``.toml``
suffix, else a file path. Output paths (``--out``, ``--plot``) are checked
before any work, files are written atomically and before anything is printed.
Errors print one line on stderr, ``motionforce: error: Class: message``, and exit
2; ``--debug`` shows the traceback. Ctrl-C prints ``motionforce: interrupted``
and exits 130. A closed stdout (``motionforce run ... | head -1``) ends the
command quietly with exit status 141 (128 + SIGPIPE, what a Unix tool killed by
SIGPIPE reports), after the files have been written.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import sys
import time
import typing
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import motionforce._core as _core

from .batch import simulate
from .compare import DISTURBANCE, OFFSET, PAYLOAD, RUNS
from .config import Config, forget_source, parse_assignment, relative_to_folder, with_line
from .errors import ConfigError, JointLimitWarning, MotionForceError, StiffnessWarning
from .result import SUFFIXES, Result
from .scenarios import resolve, scenarios
from .units import plant_units

EXIT_ERROR = 2
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141

MAX_WORKERS = 1024
"""The most processes ``study --workers`` starts, as ``simulate_many``'s threads."""


def _windows(duration: float) -> list[tuple[float, float]]:
    """Three equal windows of the run, [0, T/3], [T/3, 2T/3], [2T/3, T]; one,
    [0, 0], for a run that recorded its start alone (failed in its first step)."""
    if not duration > 0.0:
        return [(0.0, 0.0)]
    edges = np.linspace(0.0, duration, 4)
    return [(float(edges[i]), float(edges[i + 1])) for i in range(3)]


def summary(result: Result, duration: float, holonomic: bool = True, rolling: int = 0) -> str:
    """A short report per third of the run: max |e|, max |e_lambda| (holonomic) or
    max |lambda| (nonholonomic, whose force is not controlled), max |tau|, and the
    largest constraint residual; each only if the run recorded it. ``rolling`` is
    the number of rolling rows at the end of ``lambda`` (three for a mixed plant):
    they have no desired force, so they are reported as max |lambda_n| apart from
    the surface's max |e_lambda|."""
    force, label = ("e_lam", "e_lambda") if holonomic else ("lam", "lambda")
    shown = [(name, text) for name, text in (("e", "e"), (force, label), ("tau", "tau"))]
    shown = [(name, text) for name, text in shown if name in result.signals]
    lines = []
    if shown:
        for t0, t1 in _windows(duration):
            parts = []
            for name, text in shown:
                if name == "e_lam" and rolling:
                    # e_lam's rolling rows are lambda_n itself (no desired force)
                    rows = result.e_lam[result.window(t0, t1)]
                    surface, wheels = rows[:, :-rolling], rows[:, -rolling:]
                    parts.append(f"max|{text}| = {_max_abs(surface):.3e}")
                    parts.append(f"max|lambda_n| = {_max_abs(wheels):.3e}")
                else:
                    parts.append(f"max|{text}| = {result.max_abs(name, t0, t1):.3e}")
            lines.append(f"  t in [{t0:g}, {t1:g}] s: " + ", ".join(parts))
    if "residual" in result.signals and len(result):
        lines.append(f"  max constraint residual = {float(np.max(result.residual)):.2e}")
    if not lines:
        lines.append(f"  (recorded: {', '.join(result.signals)}; nothing to summarise)")
    return "\n".join(lines)


def _max_abs(rows: np.ndarray) -> float:
    """``max |rows|``, NaN if there are none (as :meth:`Result.max_abs`)."""
    return float(np.max(np.abs(rows))) if rows.size else float("nan")


# -- configurations, overrides and where an error comes from -------------------


def _strip_index(field: str) -> str:
    return re.sub(r"\[\d+\]", "", field)


def _overridden(field: str, keys: set[str]) -> bool:
    """Whether an error about ``field`` concerns one of the keys set on the command
    line (the key itself, inside it, or a table around it)."""
    field = _strip_index(field)
    if "plant.kind" in keys and field.startswith("plant"):
        return True  # a new plant kind starts from that plant's defaults
    table = field.rpartition(".")[0]
    if table and f"{table}.kind" in keys:
        return True  # a tagged table of a kind set here: its keys are that kind's now
    return any(
        field == key or field.startswith(key + ".") or key.startswith(field + ".") for key in keys
    )


class _Source:
    """A configuration named on the command line, its TOML text, and the keys the
    command line changed (whose errors get no file line)."""

    def __init__(self, name: str, assignments: Sequence[str] | None) -> None:
        self.name = name
        self.config, self.text = resolve(name)
        changes = [parse_assignment(item) for item in assignments or []]
        self.config = self.config.with_values(changes)
        # the lines of its errors are named here (locating), keys set by --set apart
        forget_source(self.config)
        self.keys: set[str] = {key for key, _ in changes}

    def replace(self, **changes: Any) -> Config:
        """The configuration with top-level fields set by flags (not the file)."""
        self.keys.update(changes)
        self.config = self.config.replace(**changes)
        return self.config

    @contextlib.contextmanager
    def locating(self) -> Iterator[None]:
        """Gives a ConfigError raised inside the block the file line of its key, if
        the key comes from the file rather than from ``--set`` or a flag."""
        try:
            yield
        except ConfigError as err:
            if err.line is not None or _overridden(err.field, self.keys):
                raise
            raise with_line(err, self.text, self.name) from None


# -- output files --------------------------------------------------------------


def _check_plot(path: str | None) -> Path | None:
    if path is None:
        return None
    from .plotting import check_figure_path

    return check_figure_path(path)


def _partial_path(path: Path) -> Path:
    """``run.npz`` -> ``run.partial.npz``: where a failed run's record goes."""
    return path.with_name(f"{path.stem}.partial{path.suffix}")


def _write_plot(result: Result, path: Path, title: str) -> Path:
    from .plotting import plot

    plot(result, path, title=title)
    return path


# -- subcommands ---------------------------------------------------------------


def _run(args: argparse.Namespace) -> int:
    from ._files import check_name_length, check_writable

    out = check_writable(args.out, SUFFIXES) if args.out is not None else None
    plot_path = _check_plot(args.plot)
    for path in (out, plot_path):
        if path is not None:  # where a failed run's record would go must be a name too
            check_name_length(path, ".partial", "where the record of a failed run goes")
    source = _Source(args.scenario, args.set)
    cfg = source.config
    with source.locating():
        cfg.validate()
    start = time.perf_counter()
    failure: MotionForceError | None = None
    with source.locating(), warnings.catch_warnings():
        # The summary says it, on stdout with the rest.
        warnings.simplefilter("ignore", StiffnessWarning)
        warnings.simplefilter("ignore", JointLimitWarning)
        try:
            result = simulate(cfg)
        except MotionForceError as err:
            # a key's error (a number out of scale, found when the run failed at
            # its start) is the configuration's: raised here, with its file line
            if isinstance(err, ConfigError) or not isinstance(err.partial, Result):
                raise
            result, failure = err.partial, err
    wall = time.perf_counter() - start
    written: list[str] = []
    if failure is not None and len(result) == 0:
        out = plot_path = None  # nothing was recorded: keep the files as they are
    elif failure is not None:
        out = _partial_path(out) if out else None
        plot_path = _partial_path(plot_path) if plot_path else None
    note = " (the record up to the failure)" if failure is not None else ""
    unsaved: list[str] = []  # a failed run's record that could not be written, and why
    for path, write in (
        (out, lambda p: result.save(p)),
        (plot_path, lambda p: _write_plot(result, p, args.scenario)),
    ):
        if path is None:
            continue
        if failure is None:
            written.append(f"wrote {write(path)}")
            continue
        try:
            written.append(f"wrote {write(path)}{note}")
        except MotionForceError as err:  # the run's own error is still the one reported
            unsaved.append(f"{type(err).__name__}: {err}")
    lines = []
    if failure is None:
        lines.append(
            f"{args.scenario}: {len(result)} rows, {cfg.duration:g} s simulated in {wall:.3f} s"
        )
        end = cfg.duration
    else:
        end = float(result.t[-1]) if len(result) else 0.0
        t_fail = getattr(failure, "t", math.nan)
        at = f"t = {t_fail:g} s" if math.isfinite(t_fail) else f"{end:g} s"
        lines.append(
            f"{args.scenario}: failed at {at} of {cfg.duration:g} s; "
            f"{len(result)} rows recorded in {wall:.3f} s"
        )
    if len(result):
        lines.append(summary(result, end, cfg.holonomic, plant_units(cfg).rolling))
    if result.stiffness_warning is not None:
        lines.append(f"  warning: {result.stiffness_warning}")
    lines += [f"  warning: {w}" for w in result.limit_warnings]
    lines += written
    if failure is None:
        print("\n".join(lines))
        return 0
    try:
        print("\n".join(lines))
    except BrokenPipeError:  # the failure still gets its line on stderr
        _quiet_closed_pipe([sys.stdout])
    if unsaved:
        # one line still: the run's error, then why its record was not written
        failure.args = (
            f"{failure}; the record up to the failure was not saved: " + "; ".join(unsaved),
        )
    raise failure


def _realtime(args: argparse.Namespace) -> int:
    from .realtime import plant_step, realtime, steps_for
    from .stepping import Simulator

    steps = steps_for(args.rate, args.duration, ("--rate", "--duration"))
    rate = float(args.rate)
    source = _Source(args.scenario, args.set)
    period = 1.0 / rate
    # the plant substep: the configured dt if it divides the period, else the
    # largest step below it that does (the period itself if dt is longer)
    changes: dict[str, Any] = {"mode": "sampled", "control_period": period}
    changes["duration"] = steps * period
    dt = source.config.dt
    if isinstance(dt, float) and math.isfinite(dt) and dt > 0:  # else validation names it
        step = plant_step(dt, period)
        if step != dt:
            changes["dt"] = step
    cfg = source.replace(**changes)
    with source.locating():
        cfg.validate()
        sim = Simulator(cfg)
    print(f"{args.scenario}: {rate:g} Hz for {steps * period:g} s (plant dt {cfg.dt:g} s)")
    sys.stdout.flush()
    with source.locating(), warnings.catch_warnings(record=True) as caught:
        # The summary says it, on stdout with the rest.
        warnings.simplefilter("always", StiffnessWarning)
        try:
            report = realtime(sim, rate, steps * period)
        finally:
            for seen in caught:
                if issubclass(seen.category, StiffnessWarning):
                    print(f"  warning: {seen.message}")
                else:
                    warnings.showwarning(seen.message, seen.category, seen.filename, seen.lineno)
    print(report.summary())
    with warnings.catch_warnings():
        # The summary says it, on stdout with the rest.
        warnings.simplefilter("ignore", JointLimitWarning)
        limit_warnings = sim.result().limit_warnings
    for w in limit_warnings:
        print(f"  warning: {w}")
    return 0


def _study(args: argparse.Namespace) -> int:
    from concurrent.futures import ProcessPoolExecutor

    from ._files import check_writable
    from .study import Study, StudyResult, plot_study, study

    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise ConfigError.at(
            "--workers",
            f"{args.workers}: must be 1 to {MAX_WORKERS} (without it, the runs use all cores here)",
        )
    out = check_writable(args.out, (".csv", ".parquet")) if args.out is not None else None
    if out is not None and out.suffix.lower() == ".parquet":
        try:
            import pandas  # type: ignore[import-untyped]  # noqa: F401
            import pyarrow  # type: ignore[import-untyped]  # noqa: F401
        except ImportError:
            raise ConfigError.at("--out", ".parquet needs pandas and pyarrow installed") from None
    plot_path = _check_plot(args.plot)
    spec = Study.load(args.spec)
    start = time.perf_counter()
    try:
        if args.workers:
            with ProcessPoolExecutor(args.workers) as pool:
                result = study(spec, executor=pool)
        else:
            result = study(spec)
    except MotionForceError as err:
        # no run succeeded: the table of their errors is still written, then one line
        if out is not None and isinstance(err.partial, StudyResult):
            err.partial.save(out)
        raise
    wall = time.perf_counter() - start
    written = []
    if out is not None:
        written.append(f"wrote {result.save(out)}")
    if plot_path is not None:
        plot_study(result, plot_path, title=str(args.spec))
        written.append(f"wrote {plot_path}")
    cols = result.columns
    ok = cols["status"] == "ok"
    print(
        f"{args.spec}: {spec.runs} runs in {wall:.2f} s, "
        f"{int(ok.sum())} ok, {int((~ok).sum())} failed"
    )
    for name, values in cols.items():
        if values.dtype.kind == "f" and name.startswith(("max_", "rms_", "chatter", "bound")):
            v = values[np.isfinite(values)]
            if v.size:
                print(
                    f"  {name:24s} median {np.median(v):.3e}  5-95 % "
                    f"[{np.percentile(v, 5):.3e}, {np.percentile(v, 95):.3e}]"
                )
    for line in written:
        print(line)
    return 0


def _compare(args: argparse.Namespace) -> int:
    from ._files import check_writable
    from .compare import compare

    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise ConfigError.at("--workers", f"{args.workers}: must be 1 to {MAX_WORKERS}")
    for flag, value, least in (("--runs", args.runs, 1), ("--seed", args.seed, 0)):
        if value < least:
            raise ConfigError.at(flag, f"{value}: must be at least {least}")
    out = check_writable(args.out, (".csv", ".parquet")) if args.out is not None else None
    if out is not None and out.suffix.lower() == ".parquet":
        try:
            import pandas  # type: ignore[import-untyped]  # noqa: F401
            import pyarrow  # type: ignore[import-untyped]  # noqa: F401
        except ImportError:
            raise ConfigError.at("--out", ".parquet needs pandas and pyarrow installed") from None
    plot_path = _check_plot(args.plot)
    periods = _periods(args.periods)
    source = _Source(args.scenario, args.set)
    with source.locating():
        source.config.validate()
    start = time.perf_counter()
    try:
        with source.locating():
            result = compare(
                source.config,
                laws=args.laws,
                runs=args.runs,
                seed=args.seed,
                workers=args.workers,
                study_duration=args.duration,
                name=args.scenario,
                periods=periods,
                payload=args.payload,
                disturbance=args.disturbance,
                offset=args.offset,
            )
    except ConfigError as err:
        options = ("laws", "periods", "payload", "disturbance", "offset")
        option = {"study_duration": "--duration", **{k: f"--{k}" for k in options}}.get(err.field)
        if option is None:
            raise
        raise ConfigError.at(option, err.reason) from None
    wall = time.perf_counter() - start
    written = []
    if out is not None:
        written.append(f"wrote {result.save(out)}")
    if plot_path is not None:
        result.plot(plot_path)
        written.append(f"wrote {plot_path}")
    print(f"{args.scenario}: {len(result.columns['law'])} laws compared in {wall:.1f} s")
    print(result.text())
    for line in written:
        print(line)
    return 0


def _periods(text: str | None) -> list[float]:
    """``--periods``' control periods (s), comma-separated."""
    if text is None:
        return []
    out = []
    for item in text.split(","):
        try:
            out.append(float(item))
        except ValueError:
            raise ConfigError.at(
                "--periods", f"{item.strip()!r} is not a number: periods (s), e.g. 1e-3,5e-4"
            ) from None
    return out


def _show(args: argparse.Namespace) -> int:
    from .config_text import commented_toml

    source = _Source(args.scenario, args.set)
    cfg, text = source.config, source.text
    # a file's opening comments say what it is (a scenario's: its source and errata)
    lines = text.splitlines()
    opening = lines[: next((i for i, line in enumerate(lines) if not line.startswith("#")), 0)]
    # a relative URDF path absolute: the text printed is read from wherever it is saved
    body = commented_toml(relative_to_folder(cfg, None))
    print("\n".join(opening) + "\n\n" + body if opening else body, end="")
    return 0


def _bounds(args: argparse.Namespace) -> int:
    from .property2 import bounds

    source = _Source(args.scenario, args.set)
    with source.locating():
        source.config.validate()
    est = bounds(
        source.config,
        ranges=_toml_option("ranges", args.ranges),
        velocity=_toml_option("velocity", args.velocity),
        samples=args.samples,
        safety=args.safety,
        seed=args.seed,
    )
    values = ", ".join(f"{c:.6g}" for c in est.c)
    skipped = f" ({est.skipped_reasons()})" if est.skipped else ""
    # one line, a TOML comment after the key: it can be pasted into a file as it is
    print(
        f"controller.bounds = [{values}]  # c1..c4 from {est.samples} states, "
        f"{est.skipped} skipped{skipped}, times {est.safety:g}; c3's maximisation over "
        f"directions found {est.largest[2]:.6g} of at most {est.c3_upper:.6g} at the "
        "sampled positions; c5 from the disturbance"
    )
    return 0


def _toml_option(name: str, text: str | None) -> Any:
    """The TOML value of the option ``--name`` (``None`` when not given)."""
    if text is None:
        return None
    value = _core.toml_value(text)
    if value is None:
        raise ConfigError.at(f"bounds.{name}", f"{text!r} is not a TOML value")
    return value


def _scenarios(args: argparse.Namespace) -> int:
    for name, text in scenarios().items():
        print(f"{name:28s} {text}")
    return 0


# -- the entry point -------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr, exit 2."""

    def error(self, message: str) -> typing.NoReturn:
        self.exit(EXIT_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help that shows each option's default, where it has one (an option without a
    default, or a flag, says nothing of it), and keeps the epilog's lines."""

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=30)
        # wide enough for the longest command name, so each command's line stays one line
        self._action_max_length = max(len(name) for name in _COMMANDS_HELP) + 6

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or default is None
            or default is False
            or default == argparse.SUPPRESS
        ):
            return text
        if action.option_strings or action.nargs in (argparse.OPTIONAL, argparse.ZERO_OR_MORE):
            return f"{text} (default: %(default)s)"
        return text


_NAME_HELP = "a built-in scenario (see: motionforce scenarios) or a TOML file's path"
_SET_HELP = "set a configuration key to a TOML value, e.g. controller.K_I=[2.0] (repeatable)"

_EPILOG = """\
NAME is a built-in scenario if it has no "/" and no .toml suffix (paper-holonomic),
else a TOML file's path (./mine.toml).

exit status: 0; 2 on an error (one line on stderr); 130 when interrupted;
141 when stdout is closed (| head)."""

_COMMANDS_HELP = {
    "run": "run a scenario or a TOML file and summarise it",
    "realtime": "pace a scenario against the wall clock and report its timing",
    "study": "run a robustness study described in a TOML file",
    "compare": "compare the control laws on a scenario's task and over the same draws",
    "bounds": "estimate Property 2's bounds c1..c5 of a model",
    "scenarios": "list the built-in scenarios",
    "show": "print a configuration as commented TOML, every key with its meaning and unit",
}
"""The one-line description of each command, in ``motionforce --help``."""


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="motionforce",
        description="Robust and adaptive robust motion/force control of constrained "
        "mechanical systems: run the paper's scenarios and your own, studies, bounds.",
        epilog=_EPILOG,
        formatter_class=_HelpFormatter,
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    parser.add_argument(
        "--version",
        action="version",
        version=f"motionforce {_core.__version__}",
        help="print the version and exit",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str) -> argparse.ArgumentParser:
        text = _COMMANDS_HELP[name]
        return sub.add_parser(
            name,
            help=text,
            description=text[0].upper() + text[1:] + ".",
            formatter_class=_HelpFormatter,
        )

    run = command("run")
    run.add_argument("scenario", metavar="NAME", help=_NAME_HELP)
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help=_SET_HELP)
    run.add_argument("--out", metavar="FILE", help="write the signals (.npz or .csv)")
    run.add_argument("--plot", metavar="FILE", help="write a figure (.png, .pdf or .svg)")
    rt = command("realtime")
    rt.add_argument("scenario", metavar="NAME", help=_NAME_HELP)
    rt.add_argument("--rate", type=float, default=1000.0, help="control rate (Hz), at most 1e6")
    rt.add_argument("--duration", type=float, default=5.0, help="wall-clock time to run (s)")
    rt.add_argument("--set", action="append", metavar="KEY=VALUE", help=_SET_HELP)
    st = command("study")
    st.add_argument("spec", metavar="FILE", help="the study's TOML file")
    st.add_argument("--out", metavar="FILE", help="write the table (.csv or .parquet)")
    st.add_argument("--plot", metavar="FILE", help="write the distributions and envelopes")
    st.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="run the batches on a process pool of N >= 1 workers (without it: threads, "
        "one per core)",
    )
    cp = command("compare")
    cp.add_argument("scenario", metavar="NAME", help=_NAME_HELP)
    cp.add_argument(
        "--laws",
        metavar="LAWS",
        help="the laws compared, comma-separated (without it: every law of controller.law)",
    )
    cp.add_argument("--runs", type=int, default=RUNS, help="the study's runs per law")
    cp.add_argument("--seed", type=int, default=0, help="the study's seed (the same draws per law)")
    cp.add_argument(
        "--duration",
        type=float,
        metavar="S",
        help="each study run's duration (s) (without it: a third of the scenario's)",
    )
    cp.add_argument("--payload", type=float, default=PAYLOAD, help="the largest payload drawn (kg)")
    cp.add_argument(
        "--disturbance",
        type=float,
        default=DISTURBANCE,
        metavar="NM",
        help="the disturbance's bound per joint (N m, N for a prismatic one)",
    )
    cp.add_argument(
        "--offset",
        type=float,
        default=OFFSET,
        metavar="M",
        help="the largest offset of the surface drawn, either side (m)",
    )
    cp.add_argument(
        "--periods",
        metavar="P1,P2",
        help="also run each law's task in the sampled mode at these control periods (s), "
        "over a study run's duration",
    )
    cp.add_argument("--out", metavar="FILE", help="write the table (.csv or .parquet)")
    cp.add_argument("--plot", metavar="FILE", help="write the figure (.png, .pdf or .svg)")
    cp.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="run the studies on a process pool of N >= 1 workers, the task runs on N "
        "threads (without it: threads, one per core)",
    )
    cp.add_argument("--set", action="append", metavar="KEY=VALUE", help=_SET_HELP)
    bd = command("bounds")
    bd.add_argument("scenario", metavar="NAME", help=_NAME_HELP)
    bd.add_argument(
        "--ranges",
        metavar="TOML",
        help="position ranges sampled, one [low, high] per position-state coordinate "
        "(rad or m), e.g. '[[-1, 1], [0, 2]]' (default: a URDF's joint limits, else pi "
        "either side of the initial state)",
    )
    bd.add_argument(
        "--velocity",
        metavar="TOML",
        help="largest speed sampled (rad/s or m/s): one number, or a list of one per "
        "reduced velocity (default: a URDF's velocity limits, else 1)",
    )
    bd.add_argument("--samples", type=int, default=2000, help="states sampled")
    bd.add_argument("--safety", type=float, default=1.2, help="factor >= 1 on the estimates")
    bd.add_argument("--seed", type=int, default=0, help="seed of the sampler")
    bd.add_argument("--set", action="append", metavar="KEY=VALUE", help=_SET_HELP)
    command("scenarios")
    show = command("show")
    show.add_argument("scenario", metavar="NAME", help=_NAME_HELP)
    show.add_argument("--set", action="append", metavar="KEY=VALUE", help=_SET_HELP)
    return parser


COMMANDS = {
    "run": _run,
    "realtime": _realtime,
    "study": _study,
    "compare": _compare,
    "bounds": _bounds,
    "scenarios": _scenarios,
    "show": _show,
}


def _quiet_closed_pipe(streams: Sequence[typing.TextIO] | None = None) -> None:
    """After a write to a closed pipe: points ``streams`` (stdout and stderr) at
    /dev/null, so that nothing more is written, reported or failed at exit (the
    recipe of the Python documentation, "Note on SIGPIPE"). Streams that are not
    real files (captured output) are left alone."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for stream in streams or (sys.stdout, sys.stderr):
            try:
                fd = stream.fileno()
            except (OSError, ValueError, AttributeError):
                continue
            os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def _flush_stdout() -> bool:
    """Flushes stdout; whether it was open (if not, it now points at /dev/null)."""
    try:
        sys.stdout.flush()
    except (BrokenPipeError, ValueError):
        _quiet_closed_pipe([sys.stdout])
        return False
    return True


def _error(message: str) -> None:
    _flush_stdout()  # what was printed comes before the error
    try:
        print(f"motionforce: {message}", file=sys.stderr)
        sys.stderr.flush()
    except (BrokenPipeError, ValueError):
        _quiet_closed_pipe([sys.stderr])


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line ``argv`` (default ``sys.argv[1:]``); returns the exit
    status: 0, 2 for an error (one line on stderr; ``--debug`` raises it instead),
    130 when interrupted, 141 when stdout was closed."""
    debug = False
    for name in ("stdout", "stderr"):
        if getattr(sys, name) is None:  # started with the stream closed (>&-)
            setattr(sys, name, open(os.devnull, "w"))  # noqa: SIM115 - for the process's life
    try:
        try:
            args = _parser().parse_args(argv)
        except SystemExit as exit:  # --help, or a usage error (printed)
            code = exit.code if isinstance(exit.code, int) else EXIT_ERROR
            return code if _flush_stdout() or code else EXIT_BROKEN_PIPE
        debug = args.debug
        code = COMMANDS[args.command](args)
        sys.stdout.flush()
        return code
    except MotionForceError as err:
        if debug:
            raise
        _error(f"error: {type(err).__name__}: {err}")
        return EXIT_ERROR
    except KeyboardInterrupt:
        if debug:
            raise
        _error("interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        if debug:
            raise
        _quiet_closed_pipe()
        return EXIT_BROKEN_PIPE
    except OSError as err:  # stdout on a full disk (/dev/full), or closed (>&-)
        if debug:
            raise
        _error(f"error: cannot write the output: {err.strerror or err}")
        return EXIT_ERROR
    except Warning as warning:  # one made an error (python -W error)
        if debug:
            raise
        _error(f"error: {type(warning).__name__}: {_one_line(warning)}")
        return EXIT_ERROR
    except Exception as err:  # a bug of ours: one line still, the traceback on --debug
        if debug:
            raise
        _error(
            f"error: internal error {type(err).__name__}: {_one_line(err)} "
            "(a bug in motionforce: run again with --debug for the traceback, and report it)"
        )
        return EXIT_ERROR


def _one_line(err: BaseException) -> str:
    """``str(err)`` with its lines joined, for the one line an error gets."""
    return " ".join(str(err).split("\n"))


if __name__ == "__main__":
    sys.exit(main())
