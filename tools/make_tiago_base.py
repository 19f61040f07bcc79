"""Writes the scenario tiago-base: TIAGo of example-robot-data on its
differential-drive base (every joint but the two wheels locked, so the base alone
moves) following a circle of 1 m radius at 0.2 m/s under the adaptive robust law
(20)-(21). The outputs z are the two wheel angles; their reference is the base
path's (motionforce.basepath). Run from the repository's root with the robots
extra installed:

    python tools/make_tiago_base.py
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scenario_file import write

import motionforce as mf
from motionforce import basepath
from motionforce.config import DifferentialDriveBase

PATH = "robot:tiago_description/robots/tiago.urdf"
WHEELS = ("wheel_left_joint", "wheel_right_joint")
RADIUS = 1.0
"""The circle's radius (m)."""
SPEED = 0.2
"""The base's speed along it (m/s)."""
RAMP = 2.0
"""The speed rises from 0 over the first 2 s."""
DURATION = 32.0
"""A little over one turn (2 pi / 0.2 = 31.4 s)."""
SAMPLE = 0.02
"""The reference's table spacing (s)."""
DT = 5e-4
"""The step (s): the stiffness ratio dt lambda_max(K_W + G I, D_W) peaks at 1.06, under RK4's 2.785
(at dt = 1e-3 it reaches 2.12)."""
K_Z = 2.0
"""The reduced gain K_z (N m s/rad) on each wheel."""
RHO = 2.0
GAMMA = 0.1
FLOOR = 0.01
"""delta (W) and sigma (1/s): the paper's 1/(1+t)^2 down to this floor (Remark 1)."""
RANGES = [(-3.0, 3.0), (-3.0, 3.0), (-np.pi, np.pi), (-100.0, 100.0), (-100.0, 100.0)]
"""The bounds' position ranges over q (m, m, rad, rad, rad): the floor around the circle, every
heading, the wheels' angles over the run."""
VELOCITY = 5.0
"""The bounds' largest wheel speed sampled (rad/s): the circle's wheels turn at about 2 rad/s."""
SAMPLES = 20000
SAFETY = 1.5


def plant() -> mf.UrdfRobot:
    fixed = mf.UrdfRobot(path=PATH, tip="base_footprint")  # type: ignore[attr-defined]
    locked = {n: 0.0 for n in fixed.joint_names if n not in WHEELS}
    base = DifferentialDriveBase(left=WHEELS[0], right=WHEELS[1])
    # q = [x, y, theta, wheel_left_joint, wheel_right_joint]: the base at the origin, facing x
    return mf.UrdfRobot(  # type: ignore[attr-defined]
        path=PATH, locked=locked, base=base, q0=[0.0] * 5, qdot0=[0.0] * 5
    )


def config() -> mf.Config:
    cfg = mf.Config(plant=plant())  # type: ignore[arg-type]
    times = np.round(np.arange(0.0, DURATION + 1.0 + SAMPLE / 2, SAMPLE), 12)
    ref = basepath.base_path_reference(
        cfg, basepath.Circle(radius=RADIUS, speed=SPEED, ramp=RAMP), times.tolist()
    )
    controller = mf.Controller(
        law="adaptive",
        K=np.eye(5).tolist(),
        K_z=(K_Z * np.eye(2)).tolist(),
        rho=[RHO, RHO],
        gamma=[GAMMA] * 5,
        c_hat0=[0.0] * 5,
        bounds=[0.0] * 5,
        K_lambda=[],
        K_I=[],
        delta=mf.Schedule(floor=FLOOR),
        sigma=mf.Schedule(floor=FLOOR),
    )
    return cfg.replace(
        reference=ref,
        controller=controller,
        duration=DURATION,
        dt=DT,
        record_every=round(0.01 / DT),
    )


def main() -> None:
    cfg = config()
    est = mf.bounds(cfg, ranges=RANGES, velocity=VELOCITY, samples=SAMPLES, safety=SAFETY)
    c = [float(f"{x:.4g}") for x in est.c]
    cfg = cfg.replace(controller=dataclasses.replace(cfg.controller, bounds=c))
    write(
        "tiago-base",
        cfg,
        [
            f"TIAGo's differential-drive base following a circle of {RADIUS} m radius at "
            f"{SPEED} m/s, adaptive robust law (20)-(21)",
            "Every joint but the two wheels is locked at 0: the base alone moves. "
            "q = [x, y, theta, wheel_left, wheel_right],",
            "z = the two wheel angles (a Chaplygin choice); x, y, theta follow from them with "
            "no feedback on them.",
            "The reference: the wheel angles of the circle (motionforce.basepath) every "
            f"{SAMPLE} s, the speed rising from 0 over {RAMP} s.",
            f"Gains ours: K_z = {K_Z} I (N m s/rad), rho = {RHO}, gamma_i = {GAMMA}, "
            f"delta = sigma = max(1/(1+t)^2, {FLOOR}) (Remark 1's floor); dt = {DT} (the "
            "stiffness ratio peaks at 1.06; docs/theory.md).",
            f"controller.bounds = {c}: motionforce.bounds over {SAMPLES} states "
            f"(x, y in [-3, 3] m, wheels up to {VELOCITY} rad/s),",
            f"times {SAFETY}; the law never reads them: they are for the Theorem 3 check only.",
            "Written by tools/make_tiago_base.py (needs the robots extra); see docs/robots.md.",
        ],
    )


if __name__ == "__main__":
    main()
