"""Configuration: TOML round trips, overrides, and clear errors for bad input."""

from __future__ import annotations

import math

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


# (change to the paper scenario, exception class, field named in the message)
BAD = [
    (dict(dt=0.0), mf.ConfigError, "dt"),
    (dict(dt=-1e-3), mf.ConfigError, "dt"),
    (dict(dt=math.nan), mf.ConfigError, "dt"),
    (dict(duration=math.inf), mf.ConfigError, "duration"),
    (dict(duration=1.00005), mf.ConfigError, "duration"),
    (dict(mode="sampled", control_period=1.5e-4), mf.ConfigError, "control_period"),
    (dict(mode="sideways"), mf.ConfigError, "mode"),
    (dict(integrator="rk45"), mf.ConfigError, "integrator"),
    (dict(record_every=0), mf.ConfigError, "record_every"),
    ({"controller.K": [[1.0, 0.0], [0.0, -0.5]]}, mf.ConfigError, "controller.K"),
    ({"controller.K": [[1.0, 0.0]]}, mf.ConfigError, "controller.K"),
    ({"controller.K": [[math.nan, 0.0], [0.0, 1.0]]}, mf.ConfigError, "controller.K[0][0]"),
    ({"controller.K_lambda": [-1.0]}, mf.ConfigError, "controller.K_lambda[0]"),
    ({"controller.K_lambda": [0.1, 0.2]}, mf.ConfigError, "controller.K_lambda"),
    ({"controller.K_I": [-1.0]}, mf.ConfigError, "controller.K_I[0]"),
    ({"controller.rho": [0.0]}, mf.ConfigError, "controller.rho[0]"),
    ({"controller.gamma": [0.1, 0.1, 0.0, 0.1, 0.1]}, mf.ConfigError, "controller.gamma[2]"),
    ({"controller.law": "fuzzy"}, mf.ConfigError, "controller.law"),
    ({"controller.delta.scale": 0.0}, mf.ConfigError, "controller.delta.scale"),
    ({"controller.sigma.kind": "sometimes"}, mf.ConfigError, "controller.sigma.kind"),
    ({"plant.q0": [1.0, 0.0]}, mf.ConfigError, "plant.q0"),
    ({"plant.qdot0": [0.0, 0.5]}, mf.ConfigError, "plant.qdot0"),
    ({"plant.q0": [1.0]}, mf.ConfigError, "plant.q0"),
    ({"plant.r": 3.0}, mf.ConfigError, "plant.r"),
    ({"plant.m1": -1.0}, mf.ConfigError, "plant.m1"),
    ({"reference.lambda_d": [math.inf]}, mf.ConfigError, "reference.lambda_d[0]"),
    ({"reference.kind": "table"}, mf.ConfigError, "reference.values"),
    ({"disturbance.kind": "sinusoid"}, mf.ConfigError, "disturbance.amplitude"),
]


def apply(cfg, change):
    for key, value in change.items():
        cfg = cfg.with_value(key, value)
    return cfg


@pytest.mark.parametrize("change,exc,field", BAD, ids=[str(c[0]) for c in BAD])
def test_bad_configuration_is_a_clear_value_error(paper, change, exc, field):
    cfg = apply(paper, change)
    with pytest.raises(exc) as info:
        mf.simulate(cfg)
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, mf.MotionForceError)
    assert err.field == field, str(err)
    assert str(err).startswith(f"{field}: ")


@pytest.mark.parametrize(
    "text,field",
    [
        ("dt = 1e-4\nbogus = 1\n", "bogus"),
        ("[controller]\nKp = 1\n", "controller.Kp"),
        ('dt = "fast"\n', "dt"),
        ("[plant]\nkind = 'pendulum'\n", "plant.kind"),
        ("dt = [1\n", "toml"),
    ],
)
def test_bad_toml_names_the_key(text, field):
    with pytest.raises(mf.ConfigError) as info:
        mf.Config.from_toml(text)
    assert info.value.field == field


def test_divergence_keeps_what_was_recorded(paper):
    cfg = paper.replace(duration=5.0, max_state=1.5, record_every=1)
    with pytest.raises(mf.DivergenceError) as info:
        mf.simulate(cfg)
    err = info.value
    assert "(bound 1.5)" in err.quantity and 0 < err.t < 5.0
    assert f"t = {err.t} s" in str(err)
    partial = err.partial
    assert isinstance(partial, mf.Result) and len(partial) > 10
    assert partial.t[-1] < err.t
    # the rows kept are exactly those of the same run without the bound
    full = mf.simulate(cfg.replace(max_state=1e6))
    k = len(partial)
    assert np.array_equal(full.q[:k], partial.q) and np.array_equal(full.tau[:k], partial.tau)
