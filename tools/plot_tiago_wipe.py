"""Draws docs/tiago-wipe.png from a run of the scenario tiago-wipe: the base's path
and the hand's on the floor, the hand's circle in the base's frame, the normal
force on the table, and the ground's forces on the wheels. Run from the
repository's root with the robots extra installed:

    python tools/plot_tiago_wipe.py [OUT]
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import motionforce as mf  # noqa: E402
from motionforce import _core  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "tiago-wipe.png"


def main(out: Path = OUT) -> None:
    cfg = mf.scenario("tiago-wipe")
    r = mf.simulate(cfg)
    model = _core.urdf_robot(cfg._for_core())[0]
    t, q, lam = np.asarray(r.t), np.asarray(r.q), np.asarray(r.lam)
    tip = np.array([model.tip_position(row.tolist()) for row in q])
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    rel = tip[:, :2] - q[:, :2]
    local = np.column_stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]])
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    ax[0, 0].plot(q[:, 0], q[:, 1], label="base (x, y)")
    ax[0, 0].plot(tip[:, 0], tip[:, 1], label="hand on the table")
    ax[0, 0].set(xlabel="x (m)", ylabel="y (m)", title="paths on the floor")
    ax[0, 0].axis("equal")
    ax[0, 0].legend()
    ax[0, 1].plot(local[:, 0], local[:, 1])
    ax[0, 1].set(xlabel="forward (m)", ylabel="left (m)", title="the hand in the base's frame")
    ax[0, 1].axis("equal")
    ax[1, 0].plot(t, lam[:, 0], label="lambda_h")
    ax[1, 0].axhline(cfg.reference.lambda_d[0], color="k", lw=0.8, ls="--", label="lambda_d")
    ax[1, 0].set(xlabel="t (s)", ylabel="N", title="the table's normal force on the hand")
    ax[1, 0].set_ylim(0.0, 2.0 * cfg.reference.lambda_d[0])
    ax[1, 0].legend()
    for k, name in enumerate(("lateral (axle)", "longitudinal, left", "longitudinal, right")):
        ax[1, 1].plot(t, lam[:, 1 + k], label=name)
    ax[1, 1].set(xlabel="t (s)", ylabel="N", title="the ground's forces on the wheels")
    ax[1, 1].legend()
    fig.suptitle("tiago-wipe: the base drives 1 m while the hand holds 10 N and draws a circle")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print("wrote", out)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else OUT)
