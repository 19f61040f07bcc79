"""The names and units the plots and summaries print agree with what a run records:
for every built-in scenario, one unit per entry of each signal (or one for all), as
many input units as ``tau`` has columns, and the constraint kind the core built."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import motionforce as mf
from conftest import needs_robot
from motionforce.units import plant_units, signal_units


def _case(name):
    marks = [needs_robot("tiago_description/robots/tiago.urdf")] if "tiago" in name else []
    if name.startswith("ur5"):
        marks = [needs_robot("ur_description/urdf/ur5_robot.urdf")]
    return pytest.param(name, marks=marks, id=name)


@pytest.mark.parametrize("name", [_case(n) for n in mf.scenarios()])
def test_units_have_the_widths_of_the_recorded_signals(name):
    cfg = mf.scenario(name)
    cfg = cfg.replace(duration=10 * cfg.dt, record_every=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = mf.simulate(cfg)
    u = plant_units(cfg)
    assert u.holonomic == cfg.holonomic, name
    assert len(u.coordinates) == np.asarray(result.q).shape[1]
    assert len(u.tracked) == np.asarray(result.e).shape[1]
    for signal, units in signal_units(cfg).items():
        values = np.asarray(getattr(result, signal))
        width = 1 if values.ndim == 1 else values.shape[1]
        assert len(units) in (1, width), (name, signal, units, width)
    assert len(u.input_units) == np.asarray(result.tau).shape[1], name
