"""Records of every scenario, saved from one build and compared against another.

    python tools/compare_records.py save DIR      # with the build to compare against
    python tools/compare_records.py compare DIR  # with the new build

A change to the core that is meant to keep every result (a restructuring, a new
code path for the same plants) keeps every record identical to the last bit. Each
case is a built-in scenario in both loop modes, each law on the paper's arm, and
the paper's two plants written in Python; ``compare`` prints, per case, how many
values differ and the largest difference relative to the signal's largest
magnitude over the run, and exits 1 when a value moved by more than ``--tol``
(default 1e-12) or a case failed differently. A run that stops at an error may
stop a row earlier or later when rounding moves the instant the error trips;
its rows are compared as far as both go, and the change is printed.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

import motionforce as mf

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "examples"))

# The paper's runs are 20 to 30 s; a few seconds show every part of the loop
# (the transient, the force loop settling) and keep a comparison quick.
DURATION = 4.0


# The constraint residual is rounding itself (1e-17 along a run): its scale is
# the constraint's, 1, not its own magnitude.
SCALE_FLOOR = {"residual": 1.0}


def cases() -> Iterator[tuple[str, Callable[[], mf.Config]]]:
    for name in mf.scenarios():
        for mode in ("continuous", "sampled"):
            yield (
                f"{name}-{mode}",
                lambda name=name, mode=mode: mf.scenario(name).replace(
                    mode=mode, duration=DURATION
                ),
            )
    for law in ("robust", "computed-torque", "pd"):
        yield (
            f"paper-holonomic-{law}",
            lambda law=law: (
                mf.scenario("paper-holonomic")
                .with_value("controller.law", law)
                .replace(duration=DURATION)
            ),
        )
    from python_plants import arm_plant, trolley_plant

    for name, plant in (("paper-holonomic", arm_plant), ("paper-nonholonomic", trolley_plant)):
        for mode in ("continuous", "sampled"):
            yield (
                f"python-{name}-{mode}",
                lambda name=name, plant=plant, mode=mode: mf.scenario(name).replace(
                    plant=plant(), mode=mode, duration=1.0
                ),
            )


def record(make: Callable[[], mf.Config]) -> dict[str, np.ndarray]:
    try:
        result = mf.simulate(make())
        error = ""
    except mf.MotionForceError as e:
        result = getattr(e, "partial", None)
        error = f"{type(e).__name__}: {e}"
    arrays = {} if result is None else result.arrays()
    arrays["error"] = np.array(error)
    return arrays


def save(folder: Path) -> int:
    folder.mkdir(parents=True, exist_ok=True)
    for name, make in cases():
        np.savez(folder / f"{name}.npz", **record(make))
        print(f"saved {name}")
    return 0


def compare(folder: Path, tol: float) -> int:
    worst = 0.0
    failed = False
    for name, make in cases():
        path = folder / f"{name}.npz"
        if not path.exists():
            print(f"{name}: no saved record")
            failed = True
            continue
        with np.load(path) as saved:
            old = {k: saved[k] for k in saved.files}
        new = record(make)
        if str(old["error"]) != str(new["error"]):
            print(f"{name}: error {old['error']!s:.80} -> {new['error']!s:.80}")
            failed = True
        differing, largest = 0, 0.0
        for key in sorted(set(old) | set(new)):
            if key == "error":
                continue
            a, b = old.get(key), new.get(key)
            if a is None or b is None or a.shape[1:] != b.shape[1:]:
                shapes = getattr(a, "shape", None), getattr(b, "shape", None)
                print(f"{name}: {key} is {shapes[0]} -> {shapes[1]}")
                failed = True
                continue
            if len(a) != len(b):
                # a run that stops at an error can stop a row earlier or later
                print(f"{name}: {key} has {len(a)} -> {len(b)} rows (compared on the first)")
                rows = min(len(a), len(b))
                a, b = a[:rows], b[:rows]
            same = (a == b) | (np.isnan(a) & np.isnan(b))
            differing += int((~same).sum())
            if not same.all():
                # relative to the signal's scale over the run (per column), so that
                # a value crossing zero does not count as a large difference
                scale = np.nanmax(np.abs(a), axis=0, keepdims=True)
                scale = np.maximum(scale, SCALE_FLOOR.get(key, 0.0))
                scale = np.where(scale > 0, scale, 1.0)
                rel = np.abs(a - b) / scale
                rel = np.where(same, 0.0, np.where(np.isnan(rel), math.inf, rel))
                largest = max(largest, float(rel.max()))
        worst = max(worst, largest)
        print(f"{name}: {differing} values differ, largest relative difference {largest:.3g}")
    print(f"largest relative difference over all cases: {worst:.3g} (tolerance {tol:g})")
    return 1 if failed or worst > tol else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("action", choices=("save", "compare"))
    parser.add_argument("folder", type=Path)
    parser.add_argument("--tol", type=float, default=1e-12)
    args = parser.parse_args()
    if args.action == "save":
        return save(args.folder)
    return compare(args.folder, args.tol)


if __name__ == "__main__":
    raise SystemExit(main())
