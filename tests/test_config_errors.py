"""Configuration: TOML round trips, overrides, and clear errors for bad input."""

from __future__ import annotations

import copy
import dataclasses
import json

import numpy as np
import pytest

import motionforce as mf
from motionforce.config import parse_assignment


def test_toml_round_trip(paper, tmp_path):
    path = tmp_path / "c.toml"
    paper.save(path)
    again = mf.Config.load(path)
    assert again == paper
    assert mf.Config.from_toml(paper.to_toml()).to_json() == paper.to_json()


def test_defaults_are_the_paper_scenario(paper):
    assert mf.Config() == paper


def test_partial_toml_takes_defaults():
    cfg = mf.Config.from_toml('duration = 2.0\n[controller]\nlaw = "robust"\nrho = 3\n')
    assert cfg.duration == 2.0 and cfg.controller.law == "robust"
    assert cfg.controller.rho == [3.0]
    assert cfg.controller.K == [[1.0, 0.0], [0.0, 1.0]]


def test_set_dotted_key(paper):
    key, value = parse_assignment("controller.K_I=[2.0]")
    cfg = paper.with_value(key, value)
    assert cfg.controller.K_I == [2.0]
    assert paper.controller.K_I == [1.0]
    assert parse_assignment("mode=sampled") == ("mode", "sampled")


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_divergence_keeps_what_was_recorded(paper, mode):
    cfg = paper.replace(duration=5.0, max_state=1.5, record_every=1, mode=mode)
    with pytest.raises(mf.DivergenceError) as info:
        mf.simulate(cfg)
    err = info.value
    # The component that left the bound is named, with its value.
    assert err.quantity.startswith("force integral[0] = 1.50"), err.quantity
    assert "(bound 1.5)" in err.quantity and 0 < err.t < 5.0
    assert f"t = {err.t} s" in str(err)
    partial = err.partial
    assert isinstance(partial, mf.Result) and len(partial) > 10
    # The step from t_k failed at t_k+1 = err.t: its row (t_k) is not kept,
    # those before it are.
    step = cfg.control_period if mode == "sampled" else cfg.dt
    assert len(partial) == round(err.t / step) - 1
    # the rows kept are exactly those of the same run without the bound
    full = mf.simulate(cfg.replace(max_state=1e6))
    k = len(partial)
    assert np.array_equal(full.q[:k], partial.q) and np.array_equal(full.tau[:k], partial.tau)


@pytest.mark.parametrize("name", sorted(mf.scenarios()))
def test_to_dict_is_asdict_and_shares_nothing(name):
    cfg = mf.scenario(name)
    data = cfg.to_dict()
    assert data == dataclasses.asdict(cfg)
    assert cfg.to_json() == json.dumps(dataclasses.asdict(cfg))
    before = copy.deepcopy(cfg)
    data["controller"]["K"][0][0] = -1.0
    data["plant"]["kind"] = "changed"
    data["signals"].clear()
    assert cfg == before
