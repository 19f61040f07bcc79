"""The cost of one step against the number of joints, beside MuJoCo and Pinocchio:
UR5, the Panda (fingers locked), Solo12 (its root fixed) and generated serial chains
of 6, 12, 18, 24 and 30 joints, each holding its tip on a plane under (15)-(16);
then the paper's trolley against its arm.

    python benches/bench_scaling.py [--steps 2000] [--repeat 5]

Per robot, per step, in microseconds:

- motionforce sampled: one RK4 step per control period (period = dt = 1e-4 s),
  the law (15)-(16) with PI force feedback, nothing recorded but the run's end;
- motionforce continuous: one RK4 step of the closed loop, the law at every stage;
- MuJoCo RK4 bare: ``mj_step`` with ``integrator = RK4`` and the same step on the
  same URDF (meshes dropped, the same joints moving), no controller and no
  constraint (MuJoCo's equality constraints are soft), zero applied force, the
  steps taken in C by one ``mj_step(..., nstep=steps)``;
- Pinocchio C++: ``benches/pinocchio_anchor.cpp``, built here against the ``pin``
  wheel's headers (``cmeel-eigen`` and ``cmeel-urdfdom-headers`` give what they
  include; all three are in the ``bench`` extra), the calls one such step
  evaluates: per RK4 stage ``crba``, the tip's Jacobian and ``J' q'`` and a dense
  LU solve of the n x n constrained system, three stages' ``nonLinearEffects``
  and one stage's Coriolis matrix and gravity apart.

A motionforce column times one ``Simulator.step(steps)`` of a fresh simulator
(its setup, parsing the URDF and the checks, untimed). Each
pass times every robot's every column once, interleaved, so that a change in the
shared machine's load falls on all; the table gives the median of ``--repeat``
passes, then the ratios and the growth ``n^k`` of each column from 6 to 30 joints
(the chains). Markdown, to paste as it is.
"""

from __future__ import annotations

import argparse
import functools
import math
import re
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_robots as br  # noqa: E402

import motionforce as mf  # noqa: E402
from motionforce import _core, robots  # noqa: E402

DT = 1e-4
CHAINS = (6, 12, 18, 24, 30)
ROBOTS = (
    ("UR5", "ur5", "tool0", {}, None),
    ("Panda (fingers locked)", "panda", br.TIP, br.LOCKED, br.PANDA_START),
    ("Solo12", "solo_description/robots/solo12.urdf", "FL_FOOT", {}, None),
)
ANCHOR = Path(__file__).resolve().parent / "pinocchio_anchor.cpp"


def build_anchor(folder: Path) -> Path | None:
    """The anchor's executable, compiled into ``folder``; None (and why, on
    stderr) where the headers or a compiler are missing."""
    prefix = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
    exe = folder / "pinocchio_anchor"
    cmd = [
        "c++",
        "-O3",
        "-DNDEBUG",
        "-std=c++17",
        # what Pinocchio's CMake targets define for their users
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
        "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
        "-DPINOCCHIO_WITH_URDFDOM",
        f"-I{prefix / 'include'}",
        f"-I{prefix / 'include' / 'eigen3'}",
        f"-I{prefix / 'include' / 'urdfdom_headers'}",
        str(ANCHOR),
        "-o",
        str(exe),
        f"-L{prefix / 'lib'}",
        "-lpinocchio_parsers",
        "-lpinocchio_default",
        f"-Wl,-rpath,{prefix / 'lib'}",
    ]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"the Pinocchio anchor does not build: {getattr(e, 'stderr', e)}", file=sys.stderr)
        return None
    return exe


def welded(urdf: str, locked: dict[str, float], folder: Path, name: str) -> str:
    """The URDF without meshes, its locked joints made fixed (as motionforce
    welds them), written into ``folder``."""
    text = br.without_meshes(urdf)
    for joint in locked:
        text = re.sub(rf'(<joint\s+name="{joint}"\s+type=")\w+(")', r"\1fixed\2", text)
    stem = re.sub(r"\W+", "_", name)
    path = folder / f"{stem}.urdf"
    path.write_text(text)
    return str(path)


class Case:
    """One robot's columns, each a callable that returns its seconds per step."""

    def __init__(self, name: str, urdf: str, tip: str, locked, q0, steps: int, folder: Path):
        model = _core.RigidBodyModel(urdf, tip, locked=locked or None)
        q0 = list(q0) if q0 is not None else br.posture(urdf, model.joint_names)
        self.name, self.joints = name, model.nq
        gain = br.stable_gain(model, q0)
        cfg, _, _, _ = br.on_a_plane(urdf, tip, q0, locked, steps, gain)
        cfg = cfg.replace(record_every=10**9, signals=["q"])
        with warnings.catch_warnings():
            warnings.simplefilter("error", mf.StiffnessWarning)
            mf.simulate(cfg)
            mf.simulate(cfg.replace(mode="continuous"))
        self.steps = steps
        self.cfg = cfg
        bare = welded(urdf, locked, folder, name)
        self.bare, self.tip, self.q0 = bare, tip, q0
        import mujoco

        mj = mujoco.MjModel.from_xml_path(bare)
        mj.opt.timestep = DT
        mj.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        if mj.nv != self.joints:
            raise RuntimeError(f"{name}: MuJoCo moves {mj.nv} joints, motionforce {self.joints}")
        self.mj, self.mjd, self.mujoco = mj, mujoco.MjData(mj), mujoco

    def motionforce(self, mode: str) -> float:
        return per_step(self.cfg.replace(mode=mode), self.steps)

    def mujoco_rk4(self) -> float:
        d = self.mjd
        d.qpos[:] = self.q0
        d.qvel[:] = 0.0
        start = time.perf_counter()
        self.mujoco.mj_step(self.mj, d, nstep=self.steps)
        return (time.perf_counter() - start) / self.steps

    def pinocchio(self, exe: Path | None, repeat: int) -> float:
        if exe is None:
            return math.nan
        args = [str(exe), self.bare, self.tip, str(self.steps), str(repeat)]
        out = subprocess.run(
            args + [repr(v) for v in self.q0], check=True, capture_output=True, text=True
        )
        return 1e-6 * float(out.stdout.split()[0])


def per_step(cfg: mf.Config, steps: int) -> float:
    """Seconds per step of ``steps`` steps of a fresh ``Simulator`` of ``cfg``,
    taken in Rust by one ``step(steps)`` (its setup untimed)."""
    sim = mf.Simulator(cfg.replace(duration=(steps + 1) * DT))
    start = time.perf_counter()
    sim.step(steps)
    seconds = time.perf_counter() - start
    if sim.steps_taken != steps:
        raise RuntimeError(f"{sim.steps_taken} steps taken of {steps}")
    return seconds / steps


def paper_pair(steps: int) -> dict[str, Callable[[], float]]:
    """The paper's arm and trolley, one RK4 step of 1e-4 s, sampled at that
    period and continuous: seconds per step, setup taken out. ``steps`` stays
    below 0.12 s of the run, where the arm's feedback crosses the zero-order
    hold's stability limit at this period (the StiffnessWarning's monitor then
    works at every step)."""
    out = {}
    for plant in ("holonomic", "nonholonomic"):
        base = mf.scenario(f"paper-{plant}").replace(
            dt=DT, control_period=DT, record_every=10**9, integrator="rk4"
        )
        for mode in ("sampled", "continuous"):
            out[f"{plant} {mode}"] = functools.partial(per_step, base.replace(mode=mode), steps)
    return out


def slope(xs: list[float], ys: list[float]) -> float:
    """The least-squares exponent k of y ~ x^k."""
    lx, ly = np.log(xs), np.log(ys)
    return float(np.polyfit(lx, ly, 1)[0])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        exe = build_anchor(folder)
        cases = []
        for name, file, tip, locked, q0 in ROBOTS:
            cases.append(Case(name, str(robots.path(file)), tip, locked, q0, args.steps, folder))
        for joints in CHAINS:
            path = folder / f"chain{joints}.urdf"
            path.write_text(br.chain_urdf(joints))
            q0 = [0.3 if k % 2 else 0.2 for k in range(joints)]
            cases.append(Case(f"chain {joints}", str(path), "tip", {}, q0, args.steps, folder))
        columns: dict[str, Callable[[Case], float]] = {
            "sampled": lambda c: c.motionforce("sampled"),
            "continuous": lambda c: c.motionforce("continuous"),
            "mujoco": Case.mujoco_rk4,
            "pinocchio": lambda c: c.pinocchio(exe, 1),
        }
        pair = paper_pair(1100)
        times: dict[tuple[str, str], list[float]] = {}
        for _ in range(args.repeat + 1):  # the first pass warms up, untimed
            for case in cases:
                for col, fn in columns.items():
                    times.setdefault((case.name, col), []).append(fn(case))
            for name, fn in pair.items():
                times.setdefault(("paper", name), []).append(fn())
    med = {key: 1e6 * statistics.median(v[1:]) for key, v in times.items()}
    print(f"\n{args.steps} steps a run, median of {args.repeat} interleaved passes, us per step\n")
    print(
        "| robot | joints | sampled | continuous | MuJoCo RK4 bare | Pinocchio C++ "
        "| sampled / MuJoCo | continuous / MuJoCo |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for c in cases:
        s, k, m, p = (med[(c.name, col)] for col in columns)
        print(
            f"| {c.name} | {c.joints} | {s:.2f} | {k:.2f} | {m:.2f} | {p:.2f} "
            f"| {s / m:.2f} | {k / m:.2f} |"
        )
    chains = [c for c in cases if c.name.startswith("chain")]
    n = [float(c.joints) for c in chains]
    print("\nGrowth from 6 to 30 joints (the chains), k of n^k:")
    for col in columns:
        print(f"  {col}: {slope(n, [med[(c.name, col)] for c in chains]):.2f}")
    print("\nThe paper's plants, one RK4 step of 1e-4 s (us):")
    for mode in ("sampled", "continuous"):
        arm, trolley = med[("paper", f"holonomic {mode}")], med[("paper", f"nonholonomic {mode}")]
        print(f"  {mode}: arm {arm:.3f}, trolley {trolley:.3f}, trolley / arm {trolley / arm:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
