"""The command line: ``motionforce run|scenarios|show``."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .config import Config, parse_assignment, with_line
from .errors import ConfigError, MotionForceError
from .result import Result
from .scenarios import scenario, scenario_text, scenarios
from .simulation import simulate


def _load(name: str) -> Config:
    if name.endswith(".toml") or Path(name).is_file():
        return Config.load(name)
    return scenario(name)


def _source(name: str) -> str | None:
    """The TOML text behind a scenario name or a file, for locating errors."""
    path = Path(name)
    if path.is_file():
        return path.read_text()
    try:
        return scenario_text(name)
    except MotionForceError:
        return None


def _windows(duration: float) -> list[tuple[float, float]]:
    """Three equal windows of the run, [0, T/3], [T/3, 2T/3], [2T/3, T]."""
    edges = np.linspace(0.0, duration, 4)
    return [(float(edges[i]), float(edges[i + 1])) for i in range(3)]


def summary(result: Result, duration: float, holonomic: bool = True) -> str:
    """A short report per third of the run: max |e|, max |e_lambda| (holonomic) or
    max |lambda| (nonholonomic, whose force is not controlled), max |tau|."""
    lines = []
    force, label = ("e_lam", "e_lambda") if holonomic else ("lam", "lambda")
    for t0, t1 in _windows(duration):
        lines.append(
            f"  t in [{t0:g}, {t1:g}] s: max|e| = {result.max_abs('e', t0, t1):.3e}, "
            f"max|{label}| = {result.max_abs(force, t0, t1):.3e}, "
            f"max|tau| = {result.max_abs('tau', t0, t1):.3e}"
        )
    lines.append(f"  max constraint residual = {float(np.max(result.residual)):.2e}")
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    cfg = _load(args.scenario)
    for item in args.set or []:
        key, value = parse_assignment(item)
        cfg = cfg.with_value(key, value)
    start = time.perf_counter()
    try:
        result = simulate(cfg)
        failure: MotionForceError | None = None
    except MotionForceError as err:
        if not isinstance(err.partial, Result):
            raise
        result, failure = err.partial, err
    wall = time.perf_counter() - start
    print(f"{args.scenario}: {len(result)} rows, {cfg.duration:g} s simulated in {wall:.3f} s")
    if len(result):
        end = float(result.t[-1]) if failure else cfg.duration
        print(summary(result, end, cfg.holonomic))
    if args.out:
        print(f"wrote {result.save(args.out)}")
    if args.plot:
        from .plotting import plot

        plot(result, args.plot, title=args.scenario)
        print(f"wrote {args.plot}")
    if failure is not None:
        raise failure
    return 0


def _realtime(args: argparse.Namespace) -> int:
    from .realtime import realtime
    from .simulator import Simulator

    cfg = _load(args.scenario)
    for item in args.set or []:
        key, value = parse_assignment(item)
        cfg = cfg.with_value(key, value)
    period = 1.0 / args.rate
    # the plant substep: the configured dt, or the period if that is shorter
    cfg = cfg.replace(mode="sampled", control_period=period, duration=args.duration)
    if cfg.dt > period:
        cfg = cfg.replace(dt=period)
    sim = Simulator(cfg)
    print(f"{args.scenario}: {args.rate:g} Hz for {args.duration:g} s (plant dt {cfg.dt:g} s)")
    report = realtime(sim, args.rate, args.duration, progress=True)
    print(report.summary())
    return 0


def _study(args: argparse.Namespace) -> int:
    from concurrent.futures import ProcessPoolExecutor

    from .study import Study, plot_study, study

    spec = Study.load(args.spec)
    start = time.perf_counter()
    if args.workers:
        with ProcessPoolExecutor(args.workers) as pool:
            result = study(spec, executor=pool, progress=True)
    else:
        result = study(spec, progress=True)
    cols = result.columns
    ok = cols["status"] == "ok"
    print(
        f"{args.spec}: {spec.runs} runs in {time.perf_counter() - start:.2f} s, "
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
    if args.out:
        print(f"wrote {result.save(args.out)}")
    if args.plot:
        plot_study(result, args.plot)
        print(f"wrote {args.plot}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="motionforce", description=__doc__)
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario or a TOML file")
    run.add_argument("scenario", help="scenario name or FILE.toml")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key")
    run.add_argument("--out", metavar="FILE", help="write the signals (.npz or .csv)")
    run.add_argument("--plot", metavar="FILE", help="write a figure (.png, .pdf, .svg)")
    rt = sub.add_parser("realtime", help="pace a scenario against the wall clock")
    rt.add_argument("scenario", help="scenario name or FILE.toml")
    rt.add_argument("--rate", type=float, default=1000.0, help="control rate (Hz)")
    rt.add_argument("--duration", type=float, default=5.0, help="wall seconds to run")
    rt.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key")
    st = sub.add_parser("study", help="run a robustness study described in TOML")
    st.add_argument("spec", help="FILE.toml")
    st.add_argument("--out", metavar="FILE", help="write the table (.csv or .parquet)")
    st.add_argument("--plot", metavar="FILE", help="write the distributions and envelopes")
    st.add_argument("--workers", type=int, help="run batches on a process pool of N workers")
    sub.add_parser("scenarios", help="list the built-in scenarios")
    show = sub.add_parser("show", help="print a scenario's TOML")
    show.add_argument("scenario")
    args = parser.parse_args(argv)
    try:
        if args.command == "run":
            return _run(args)
        if args.command == "realtime":
            return _realtime(args)
        if args.command == "study":
            return _study(args)
        if args.command == "scenarios":
            for name, text in scenarios().items():
                print(f"{name:28s} {text}")
            return 0
        if args.command == "show":
            print(scenario_text(args.scenario), end="")
            return 0
    except MotionForceError as err:
        if args.debug:
            raise
        overridden = [item.partition("=")[0].strip() for item in getattr(args, "set", None) or []]
        from_file = not any(getattr(err, "field", "").startswith(k) for k in overridden)
        if (
            isinstance(err, ConfigError)
            and err.line is None
            and from_file
            and hasattr(args, "scenario")
        ):
            source = _source(args.scenario)
            if source is not None:
                err = with_line(err, source, args.scenario)
        print(f"motionforce: error: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    return 1


if __name__ == "__main__":
    sys.exit(main())
