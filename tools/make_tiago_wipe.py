"""Writes the scenario tiago-wipe: TIAGo of example-robot-data on its
differential-drive base drives 1 m straight along a table while its hand (fingers
and head locked) holds 10 N on the table and traces a small circle, under the
adaptive robust law (15)-(16) with PI force control of the normal force: a mixed
plant (the surface's holonomic constraint and the base's three rolling ones).

The reference: the wheel angles of the base's line (motionforce.basepath), and
the arm's tracked joints from the inverse kinematics of the tool's circle taken
relative to the moving base (motionforce.toolpath, the base held at each time
where its path puts it); the torso lift is the joint the surface solves for. Run
from the repository's root with the robots extra installed:

    python tools/make_tiago_wipe.py           # the scenario
    python tools/make_tiago_wipe.py --study   # examples/study-tiago-wipe-payload.toml
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
from scenario_file import payload_bounds, save_study, write

import motionforce as mf
from motionforce import _core, basepath, toolpath
from motionforce.config import DifferentialDriveBase

PATH = "robot:tiago_description/robots/tiago.urdf"
WHEELS = ("wheel_left_joint", "wheel_right_joint")
ARM = ("torso_lift_joint", *(f"arm_{i}_joint" for i in range(1, 8)))
TIP = "hand_tool_link"
DEPENDENT = "torso_lift_joint"
"""The joint the surface solves for: the lift moves the hand straight along the table's normal."""
POSTURE = {
    "torso_lift_joint": 0.15,
    "arm_1_joint": 1.5,
    "arm_2_joint": 0.0,
    "arm_3_joint": -1.5,
    "arm_4_joint": 1.8,
    "arm_5_joint": 1.5,
    "arm_6_joint": -1.0,
    "arm_7_joint": 0.0,
}
"""The arm's start (rad, m): the hand at the robot's left, pointing down."""
TABLE = 0.80
"""The table's height (m): the plane z = 0.80, the hand a little below its posture's height."""
LENGTH = 1.0
"""The base's drive along its heading (m)."""
DRIVE = 8.0
"""The drive's duration (s), at rest at both ends."""
RADIUS = 0.03
"""The tool's circle in the base's frame (m)."""
FREQUENCY = 0.25
"""Turns per second (Hz)."""
RAMP = 1.0
"""The circle's angular speed rises from 0 over the first second."""
DURATION = 10.0
SAMPLE = 0.01
"""The reference's table spacing (s)."""
FORCE = 10.0
"""The normal force (N) the table pushes back with."""
DT = 1e-4
K = 100.0
"""The gain K (N m s/rad): the arm's tracking error under gravity, which the law
meets with no model, is about 0.1 rad with it (0.19 rad with K = 50)."""
RHO = 5.0
K_I = 20.0
GAMMA = 1.0
DELTA_FLOOR = 2.0
"""delta's floor (W) (Remark 1): the robust term's gain grows as 1/delta, and with a
floor of 0.05 it crosses RK4's limit at dt = 1e-4 from t = 2.6 s."""
FLOOR = 0.05
"""sigma's floor (1/s)."""
MARGIN = 0.1
"""The bounds' position ranges: each tracked coordinate's range over the reference widened
by this much (rad, m) either side."""
VELOCITY = 2.0
"""The bounds' largest output rate sampled (rad/s)."""
SAMPLES = 5000
SAFETY = 1.5


def names() -> list[str]:
    """The moving joints, in the order of q after x, y, theta."""
    fixed = mf.UrdfRobot(path=PATH, tip="base_footprint")  # type: ignore[attr-defined]
    return [n for n in fixed.joint_names if n in ARM or n in WHEELS]


def plant(q0: list[float]) -> mf.UrdfRobot:
    fixed = mf.UrdfRobot(path=PATH, tip="base_footprint")  # type: ignore[attr-defined]
    locked = {n: 0.0 for n in fixed.joint_names if n not in ARM and n not in WHEELS}
    return mf.UrdfRobot(  # type: ignore[attr-defined]
        path=PATH,
        tip=TIP,
        locked=locked,
        base=DifferentialDriveBase(left=WHEELS[0], right=WHEELS[1]),
        surface={"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": TABLE},
        dependent=[DEPENDENT],
        q0=q0,
        qdot0=[0.0] * len(q0),
    )


def start() -> list[float]:
    """q0: the base at the origin facing x, the arm at POSTURE with the lift moved
    to put the hand on the table."""
    guess = [0.0, 0.0, 0.0] + [POSTURE.get(n, 0.0) for n in names()]
    cfg = mf.Config(plant=plant(guess))  # type: ignore[arg-type]
    return [float(x) for x in _core.urdf_place(cfg._for_core())]


def config() -> mf.Config:
    q0 = np.asarray(start())
    cfg = mf.Config(plant=plant(q0.tolist()))  # type: ignore[arg-type]
    data = cfg._for_core()
    model, tracked, dependent, _, _ = _core.urdf_robot(data)
    outputs = json.loads(_core.urdf_base(data))["outputs"]
    times = np.round(np.arange(0.0, DURATION + 1.0 + SAMPLE / 2, SAMPLE), 12)
    line = basepath.Line(length=LENGTH, duration=DRIVE)
    wheels = basepath.base_path_reference(cfg, line, times.tolist())
    floor = basepath.floor_path(cfg, line, times.tolist())
    # the tool's circle in the base's frame, from where the hand starts
    p0 = np.asarray(model.tip_position(q0.tolist()))
    phase = 2.0 * math.pi * basepath._ramped(FREQUENCY, RAMP, times)
    local = np.column_stack(
        [p0[0] + RADIUS * (np.cos(phase) - 1.0), p0[1] + RADIUS * np.sin(phase)]
    )
    c, s = np.cos(floor[:, 2]), np.sin(floor[:, 2])
    world = np.column_stack(
        [
            floor[:, 0] + c * local[:, 0] - s * local[:, 1],
            floor[:, 1] + s * local[:, 0] + c * local[:, 1],
            np.full(len(times), TABLE),
        ]
    )
    values = np.asarray(wheels.values)
    arm = [k for k in tracked if k >= 3 and k in outputs[2:]] + list(dependent)
    q = q0.copy()
    z = np.asarray(wheels.values)
    for i, t in enumerate(times):
        q[:3] = floor[i]
        q[[outputs[0], outputs[1]]] = z[i, :2]
        q = toolpath._solve_one(model, world[i], q, q0, float(t), free=arm)
        values[i] = q[outputs]
    ref = mf.Reference(kind="table", times=times.tolist(), values=values.tolist())
    ref.lambda_d = [FORCE]
    n, r = len(q0), len(outputs)
    controller = mf.Controller(
        law="adaptive",
        K=(K * np.eye(n)).tolist(),
        rho=[RHO] * r,
        gamma=[GAMMA] * 5,
        c_hat0=[0.0] * 5,
        bounds=[0.0] * 5,
        K_lambda=[0.1],
        K_I=[K_I],
        delta=mf.Schedule(floor=DELTA_FLOOR),
        sigma=mf.Schedule(floor=FLOOR),
    )
    return cfg.replace(
        reference=ref,
        controller=controller,
        duration=DURATION,
        dt=DT,
        record_every=round(0.01 / DT),
    )


PAYLOADS = (0.0, 0.5, 1.0)
"""The payloads (kg) in the hand the study's bounds cover: the bounds are the largest of
the estimates at each."""
STUDY = Path(__file__).resolve().parents[1] / "examples" / "study-tiago-wipe-payload.toml"
STUDY_DURATION = 2.0
"""Each study run's duration (s): the start's transient, the circle and the drive under way."""


def write_study(cfg: mf.Config, ranges: list[tuple[float, float]]) -> None:
    """The study of Theorem 3 along tiago-wipe with an unknown payload in the hand."""
    c = payload_bounds(cfg, PAYLOADS, ranges, VELOCITY, SAMPLES, SAFETY)
    text = f"""# Theorem 3 along tiago-wipe with an unknown payload in the hand, drawn within the
# bounds:
# the adaptive law (15)-(16) (it never reads the bounds) with the true bounds c1..c5 = {c}, the
# largest of motionforce.bounds' estimates ({SAMPLES} states each, safety factor {SAFETY}, the
# ranges of tiago-wipe) at the payloads {list(PAYLOADS)} kg, for the check of V against its bound;
# each run's payload is drawn uniformly in [0, {PAYLOADS[-1]}] kg.
# Written by tools/make_tiago_wipe.py.
#   motionforce study examples/study-tiago-wipe-payload.toml --out study-tiago.csv
base = "tiago-wipe"
runs = 50
seed = 29
batch = 10
windows = [[0.0, 1.0], [1.0, {STUDY_DURATION}]]

[overrides]
duration = {STUDY_DURATION}
controller.bounds = {c}

[params."plant.payload"]
dist = "uniform"
low = 0.0
high = {PAYLOADS[-1]}
"""
    save_study(STUDY, text)


def main() -> None:
    cfg = config()
    values = np.asarray(cfg.reference.values)
    q0 = np.asarray(cfg.plant.q0)  # type: ignore[attr-defined]
    data = cfg._for_core()
    _, tracked, _, _, _ = _core.urdf_robot(data)
    # the bounds' ranges over the position state q1 (x, y, theta, wheels, arm)
    outputs = json.loads(_core.urdf_base(data))["outputs"]
    ranges = []
    for k in tracked:
        col = values[:, outputs.index(k)] if k in outputs else None
        if k == 0:
            ranges.append((-0.5, LENGTH + 0.5))
        elif k in (1, 2):
            ranges.append((-0.5, 0.5))
        elif col is not None:
            ranges.append((float(col.min()) - MARGIN, float(col.max()) + MARGIN))
        else:
            ranges.append((float(q0[k]) - MARGIN, float(q0[k]) + MARGIN))
    if "--study" in sys.argv[1:]:
        write_study(cfg, ranges)
        return
    est = mf.bounds(cfg, ranges=ranges, velocity=VELOCITY, samples=SAMPLES, safety=SAFETY)
    c = [float(f"{x:.4g}") for x in est.c]
    cfg = cfg.replace(controller=dataclasses.replace(cfg.controller, bounds=c))
    write(
        "tiago-wipe",
        cfg,
        [
            f"TIAGo drives {LENGTH} m along a table while its hand holds {FORCE} N on it and "
            f"traces a circle of {RADIUS} m radius at {FREQUENCY} Hz, adaptive law (15)-(16)",
            "A mixed plant: the table's holonomic constraint on hand_tool_link (z = "
            f"{TABLE} m, lambda_h the normal force in N) and the base's three rolling ones",
            "(lambda_n: the ground's lateral force on the axle, its longitudinal forces on the "
            "left and the right wheel, in N). Head and fingers locked at 0.",
            "q = [x, y, theta, torso, arm_1..7, wheel_left, wheel_right]; nu = the wheels' "
            "rates, then arm_1..7's; the torso lift is the joint the table solves for.",
            f"The reference every {SAMPLE} s: the wheel angles of the {LENGTH} m line over "
            f"{DRIVE} s (motionforce.basepath), and the arm's joints from the inverse",
            "kinematics of the hand's circle relative to the moving base (motionforce.toolpath, "
            f"the base where its path puts it), its angular speed rising over {RAMP} s.",
            f"Gains ours: K = {K} I, rho = {RHO}, K_lambda = 0.1, K_I = {K_I} 1/s, gamma_i = "
            f"{GAMMA}, delta = max(1/(1+t)^2, {DELTA_FLOOR}), sigma = max(1/(1+t)^2, {FLOOR}) "
            f"(Remark 1's floors); dt = {DT}.",
            f"controller.bounds = {c}: motionforce.bounds over {SAMPLES} states times {SAFETY}; "
            "the law never reads them: they are for the Theorem 3 check only.",
            "Written by tools/make_tiago_wipe.py (needs the robots extra); see "
            "docs/guide/wheeled-base.md.",
        ],
    )


if __name__ == "__main__":
    main()
