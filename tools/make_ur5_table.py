"""Writes the scenarios ur5-table (the robust law (7)) and ur5-table-adaptive
((15)-(16)): the UR5 of example-robot-data holding tool0 on the horizontal plane
through its start with 10 N while the tool traces a circle 10 cm across at 0.5 Hz.

The joint reference is the inverse kinematics of the circle on the plane
(motionforce.toolpath), the bounds c1..c4 of the robust law are estimated by
motionforce.bounds over the joints' ranges along the reference. Run from the
repository's root with the robots extra installed:

    python tools/make_ur5_table.py
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from scenario_file import payload_bounds, save_study, write

import motionforce as mf
from motionforce import toolpath

Q0 = [0.0, -1.3, 1.6, -1.87, -1.57, 0.0]
"""A posture with tool0 pointing down over the table, 0.58 m out in front."""
ROBOT = mf.RigidBodyModel("robot:ur5", "tool0")
"""The UR5's kinematics: the table is the horizontal plane through tool0 at Q0."""
RADIUS = 0.05
"""The circle's radius (m): 10 cm across."""
FREQUENCY = 0.5
"""Turns per second (Hz)."""
RAMP = 1.0
"""The circle's angular speed rises from 0 over the first second."""
DURATION = 10.0
SAMPLE = 0.01
"""The reference's table spacing (s)."""
SAFETY = 1.5
"""The bounds' safety factor."""
SAMPLES = 20000
"""States sampled for the bounds."""
MARGIN = 0.1
"""The bounds' position ranges: the reference's range of each tracked joint
widened by this much (rad) either side."""
VELOCITY = 1.0
"""The bounds' largest joint speed sampled (rad/s): about 3 times the
reference's fastest joint."""

K_I = 20.0
"""The integral force gain (1/s): the force error follows the normal share of the
motion's forces through p / ((1 + K_lambda) p + K_I), which at the circle's
0.5 Hz passes 86 % of it with K_I = 1 and 15 % with K_I = 20."""
DELTA = 5.0
"""delta (W), constant: Remark 1's floor from the start."""
GAMMA = 1.0
"""The adaptive law's gains gamma_i."""
FLOOR = 0.05
"""The adaptive law's delta (W) and sigma (1/s): the paper's 1/(1+t)^2 down to
this floor (Remark 1)."""
DT = 2e-5
"""The robust run's step (s): its stiffness ratio peaks at 1.64, under RK4's 2.785."""
DURATION_ROBUST = 6.0
"""Three turns: the robust run's 300000 steps."""
DT_ADAPTIVE = 1e-4
"""The adaptive run's step (s): its stiffness ratio peaks at 1.06 over 10 s."""


def plant() -> object:
    return mf.UrdfRobot(  # type: ignore[attr-defined]
        path="robot:ur5",
        tip="tool0",
        surface=ROBOT.plane_at(Q0),
        q0=Q0,
        qdot0=[0.0] * 6,
    )


def circle() -> toolpath.Circle:
    """The tool's circle: it starts at the tool's start, its centre RADIUS back along x."""
    start = ROBOT.tip_position(Q0)
    return toolpath.Circle(
        center=(start - [RADIUS, 0.0, 0.0]).tolist(),
        radius=RADIUS,
        frequency=FREQUENCY,
        ramp=RAMP,
    )


def base() -> tuple[mf.Config, toolpath.Circle]:
    p = plant()
    path = circle()
    # the table runs a second past the runs: a spline held beyond its last time
    # would stop the reference there
    times = np.round(np.arange(0.0, DURATION + 1.0 + SAMPLE / 2, SAMPLE), 12)
    cfg = mf.Config(plant=p)  # type: ignore[arg-type]
    ref = toolpath.tool_path_reference(cfg, path, times, lambda_d=[10.0])
    return cfg.replace(reference=ref, duration=DURATION), path


PAYLOADS = (0.0, 0.5, 1.0, 1.5, 2.0)
"""The payloads (kg) at tool0 the study's bounds cover: the bounds are the
largest of the estimates at each."""
STUDY = Path(__file__).resolve().parents[1] / "examples" / "study-ur5-payload.toml"


def write_study(cfg: mf.Config, ranges: list[tuple[float, float]]) -> None:
    """The study of Theorem 1 on the UR5 with a payload drawn in [0, 2] kg."""
    c = payload_bounds(cfg, PAYLOADS, ranges, VELOCITY, SAMPLES, SAFETY)
    text = f"""# Theorem 1 on the UR5 of ur5-table with a payload at tool0 drawn within the bounds:
# the robust law (7) with c1..c5 = {c}, the largest of motionforce.bounds'
# estimates ({SAMPLES} states each, safety factor {SAFETY}, the ranges of ur5-table) at the
# payloads {list(PAYLOADS)} kg; each run's payload is drawn uniformly in [0, 2] kg.
# Written by tools/make_ur5_table.py.
#   motionforce study examples/study-ur5-payload.toml --out study-ur5.csv
base = "ur5-table"
runs = 100
seed = 18
batch = 10
windows = [[0.0, 0.25], [0.25, 0.5]]

# the larger bounds stiffen the robust term: dt = 1e-5 keeps its ratio under RK4's limit
[overrides]
duration = 0.5
dt = 1e-5
record_every = 100
controller.bounds = {c}

[params."plant.payload"]
dist = "uniform"
low = 0.0
high = {PAYLOADS[-1]}
"""
    save_study(STUDY, text)


def main() -> None:
    cfg, path = base()
    values = np.asarray(cfg.reference.values)
    ranges = [
        (float(lo) - MARGIN, float(hi) + MARGIN)
        for lo, hi in zip(values.min(0), values.max(0), strict=True)
    ]
    est = mf.bounds(cfg, ranges=ranges, velocity=VELOCITY, samples=SAMPLES, safety=SAFETY)
    c = [float(f"{x:.4g}") for x in est.c]
    print("bounds", est)
    k = np.diag([20.0] * 6).tolist()
    delta = mf.Schedule(kind="constant", scale=DELTA)
    robust = cfg.replace(
        dt=DT,
        duration=DURATION_ROBUST,
        record_every=round(1e-3 / DT),
        controller=mf.Controller(
            law="robust", K=k, rho=[5.0] * 5, bounds=c, K_lambda=[0.1], K_I=[K_I], delta=delta
        ),
    )
    write_study(robust, ranges)
    common = [
        f"Gains ours, not the paper's: K = 20 I, rho = 5, K_lambda = 0.1, K_I = {K_I} 1/s.",
        f"The reference: the inverse kinematics of the circle (centre {path.center[:2]}, radius "
        f"{RADIUS} m, z = the plane) at every {SAMPLE} s (motionforce.toolpath), the angular speed",
        f"rising from 0 over the first {RAMP} s; the tool starts on the circle at rest.",
        "Written by tools/make_ur5_table.py (needs the robots extra); see docs/robots.md.",
    ]
    write(
        "ur5-table",
        robust,
        [
            "The UR5 holding tool0 on a table with 10 N while its tool traces a 10 cm circle "
            "at 0.5 Hz, robust law (7)",
            f"c1..c5 = {c}: motionforce.bounds over {est.samples} sampled states (ranges: the "
            f"reference's range of each tracked joint +- {MARGIN} rad,",
            f"speeds up to {VELOCITY} rad/s), times a safety factor {SAFETY}. delta = {DELTA} W "
            f"constant (Remark 1's floor): with delta -> 0 the",
            "robust term's gain grows without bound and no step integrates it; dt = 2e-5 keeps",
            "dt lambda_max(K_W + G I, D_W) below RK4's 2.785 (it peaks at 1.64; docs/theory.md).",
            "Under `motionforce realtime` (sampled at 1 kHz by default) it crosses the zero-order "
            "hold's limit 2 at the",
            "first period (44.8) and diverges at 15.5 ms (exit 2): its gain needs a period near "
            "dt; a floor on delta holds it.",
            *common,
        ],
    )
    adaptive = robust.replace(
        controller=dataclasses.replace(
            robust.controller,
            law="adaptive",
            bounds=c,
            gamma=[GAMMA] * 5,
            c_hat0=[0.0] * 5,
            delta=mf.Schedule(floor=FLOOR),
            sigma=mf.Schedule(floor=FLOOR),
        ),
        dt=DT_ADAPTIVE,
        duration=DURATION,
        record_every=round(1e-3 / DT_ADAPTIVE),
    )
    write(
        "ur5-table-adaptive",
        adaptive,
        [
            "The UR5 holding tool0 on a table with 10 N while its tool traces a 10 cm circle "
            "at 0.5 Hz, adaptive law (15)-(16)",
            f"c_hat(0) = 0, gamma_i = {GAMMA}, sigma = delta = max(1/(1+t)^2, {FLOOR}) "
            "(Remark 1's floor); dt = 1e-4 (the stiffness ratio peaks at 1.06);",
            "controller.bounds holds the estimated c1..c5 of ur5-table for the Theorem 3 check "
            "only (the law never reads them).",
            *common,
        ],
    )


if __name__ == "__main__":
    main()
