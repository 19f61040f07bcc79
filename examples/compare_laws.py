"""Run the paper's arm under each control law and compare the tracking error.

    python examples/compare_laws.py

Every law of the core (motionforce.compare.laws()), with the plant's own model
where it reads one; the robust law uses the bounds of docs/theory/bounds.md; PD
is (7) without its robust term. ``motionforce compare`` adds a study over
uncertain plants (docs/comparison.md).
"""

from __future__ import annotations

import motionforce as mf
from motionforce.compare import laws

WINDOWS = [(0.0, 10.0), (10.0, 20.0), (20.0, 30.0)]


def main() -> None:
    robust = mf.scenario("paper-holonomic-robust")
    print(f"{'law':18s}" + "".join(f"  max|e| [{a:g},{b:g}]" for a, b in WINDOWS))
    for law in laws():
        r = mf.simulate(robust.with_value("controller.law", law))
        print(f"{law:18s}" + "".join(f"  {r.max_abs('e', a, b):16.3e}" for a, b in WINDOWS))


if __name__ == "__main__":
    main()
