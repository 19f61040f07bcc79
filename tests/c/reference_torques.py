"""What tests/test_c_library.py's C and C++ programs must print, computed by the
installed package's StandaloneController (this script runs in that installation):

    python reference_torques.py OUT

For each scenario (the paper's arm, the UR5 on its table), OUT/NAME.toml is its
configuration (0.2 s of it), OUT/NAME.txt its run's states at each control period,
with periods that vary (each line t, period, q, qdot, lam as the hex bits of doubles, as
tests/c/test_controller.c reads them) and OUT/NAME.expected the torques of
StandaloneController.update and the final states, as that program prints them.
OUT/shape.expected is what examples/ros2_control_shape.cpp's loop ends with: its
last torque (float.hex, the program's %a) and its count of drift warnings."""

from __future__ import annotations

import math
import struct
import sys
import warnings
from collections.abc import Iterable
from pathlib import Path

import motionforce as mf


def bits(values: Iterable[float]) -> str:
    """The values' f64 bit patterns, as test_controller.c prints them."""
    return "".join(f" {struct.unpack('<Q', struct.pack('<d', float(x)))[0]:016x}" for x in values)


def scenario(name: str, out: Path) -> None:
    cfg = mf.scenario(name)
    # 0.2 s of the run, its state recorded at every control period
    cfg = cfg.replace(duration=0.2, record_every=round(cfg.control_period / cfg.dt))
    run = mf.simulate(cfg)
    ctrl = mf.StandaloneController(cfg)
    inputs, want = [], []
    for k, (t, q, qdot, lam) in enumerate(zip(run.t, run.q, run.qdot, run.lam, strict=True)):
        period = cfg.control_period * (1.0 + 0.25 * (k % 3))
        inputs.append(bits([t, period]) + bits(q) + bits(qdot) + bits(lam))
        want.append("tau" + bits(ctrl.update(t, q, qdot, lam, period)))
    want.append("state" + bits(ctrl.e_int))
    want.append("c_hat" + bits(ctrl.c_hat))
    (out / f"{name}.toml").write_text(cfg.to_toml())
    (out / f"{name}.txt").write_text("\n".join(inputs) + "\n")
    (out / f"{name}.expected").write_text("\n".join(want) + "\n")


def shape(out: Path) -> None:
    """examples/ros2_control_shape.cpp's loop on the paper's arm, step for step."""
    ctrl = mf.StandaloneController(mf.scenario("paper-holonomic"))
    ctrl.reset()
    period = 1e-3
    q, qdot, lam = [1.0, 1.5707963267948966], [0.0, 0.0], [10.0]
    tau = [0.0, 0.0]
    for k in range(1000):
        tau = [float(x) for x in ctrl.update(k * period, q, qdot, lam, period)]
        qdot[0] = 1e-3 * tau[0]
        q[0] += period * qdot[0]
    assert all(math.isfinite(x) for x in tau)
    (out / "shape.expected").write_text(
        f"{tau[0].hex()} {tau[1].hex()} drift warnings: {ctrl.drift_count}\n"
    )


def main() -> None:
    out = Path(sys.argv[1])
    warnings.simplefilter("ignore")  # drift warnings: the torques are what is compared
    for name in ("paper-holonomic", "ur5-table"):
        scenario(name, out)
    shape(out)


if __name__ == "__main__":
    main()
