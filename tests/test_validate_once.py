"""A configuration is validated once, in the core: Python hands it the tables
as Python objects (NaN and the infinities kept, numpy arrays and scalars read
as lists and numbers), reports the core's error, and builds its classes from
what the core accepted; a TOML text's errors name the key and its line, found
by the core; each operation crosses into the core once."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce import _core

DATA = Path(__file__).parent / "data"

# the core's entry points that read a configuration's tables (or a JSON text of them)
CONFIG_ENTRIES = (
    "check_config",
    "check_toml_values",
    "config_json",
    "validate",
    "simulate",
    "simulate_many",
    "urdf_joint_names",
    "urdf_joints",
    "urdf_start",
    "urdf_place",
    "urdf_robot",
    "urdf_notes",
)
# and those that read TOML text
ENTRIES = (*CONFIG_ENTRIES, "config_toml", "toml_loads", "toml_line", "toml_value")


@pytest.fixture
def calls(monkeypatch):
    """The calls into the core's configuration entry points, by name; a
    configuration handed over as JSON text (serialized in Python) counts as
    ``NAME(text)``."""
    seen: Counter[str] = Counter()
    for name in ENTRIES:
        real = getattr(_core, name)

        def counted(*args, _real=real, _name=name, **kwargs):
            texts = _name in CONFIG_ENTRIES and any(
                isinstance(a, str) or (isinstance(a, list) and a and isinstance(a[0], str))
                for a in args[:1]
            )
            seen[f"{_name}(text)" if texts else _name] += 1
            return _real(*args, **kwargs)

        monkeypatch.setattr(_core, name, counted)
    return seen


PAPER = mf.scenario("paper-holonomic").replace(duration=0.01)


def test_each_operation_crosses_into_the_core_once(calls):
    data = PAPER.to_dict()
    cfg = mf.Config.from_dict(data)
    assert calls == {"check_config": 1}
    calls.clear()
    text = PAPER.to_toml()
    assert calls == {"check_toml_values": 1}  # the core refuses what TOML cannot hold
    calls.clear()
    assert mf.Config.from_toml(text, "p.toml") == cfg
    assert calls == {"config_toml": 1}
    calls.clear()
    mf.scenario("paper-holonomic")
    assert calls == {"config_toml": 1}
    calls.clear()
    cfg.validate()
    assert calls == {"validate": 1}
    calls.clear()
    mf.simulate(cfg)
    assert calls == {"simulate": 1}
    calls.clear()
    with pytest.raises(mf.ConfigError):
        mf.Config.from_toml('dt = "fast"\n', "p.toml")
    assert calls == {"config_toml": 1}  # the line too comes from that one call


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"dt": math.nan}, r"dt: NaN: must be finite"),
        ({"duration": -math.inf}, r"duration: -inf: must be finite"),
        (
            {"controller": {"K": np.array([[1.0, 0.0], [0.0, np.nan]])}},
            r"controller.K\[1\]\[1\]: NaN: must be finite",
        ),
        ({"controller": {"rho": np.float64(math.inf)}}, r"controller.rho\[0\]: inf: must be"),
    ],
)
def test_a_non_finite_value_is_named_by_the_core(changes, message):
    # the tables cross as Python objects, so the core sees the NaN itself
    cfg = mf.Config.from_dict(changes)
    with pytest.raises(mf.ConfigError, match=message):
        cfg.validate()
    with pytest.raises(mf.ConfigError, match=message):
        _core.validate(changes)


def test_numpy_values_are_read_as_lists_and_numbers():
    cfg = mf.Config.from_dict(
        {
            "dt": np.float64(1e-4),
            "record_every": np.int64(5),
            "controller": {"rho": np.array([5.0]), "K": np.eye(2), "K_I": (1.5,)},
            "reference": {"lambda_d": 8},
        }
    )
    assert type(cfg.dt) is float and cfg.dt == 1e-4
    assert cfg.record_every == 5
    assert cfg.controller.rho == [5.0] and type(cfg.controller.rho) is list
    assert cfg.controller.K == [[1.0, 0.0], [0.0, 1.0]]
    assert cfg.controller.K_I == [1.5]
    assert cfg.reference.lambda_d == [8.0] and type(cfg.reference.lambda_d[0]) is float
    cfg.validate()


@pytest.mark.parametrize(
    ("data", "field", "reason"),
    [
        ({"dt": "fast"}, "dt", "expected a number, got 'fast'"),
        ({"duration": True}, "duration", "expected a number, got True"),
        ({"duration": None}, "duration", "expected a number, got None"),
        ({"record_every": 1.5}, "record_every", "expected an integer, got 1.5"),
        ({"record_every": -1}, "record_every", "-1: expected an integer from 0 to"),
        ({"duration": 10**400}, "duration", "about 1e400: too large for a float"),
        ({"controller": {"rho": "five"}}, "controller.rho", "expected a list, got 'five'"),
        ({"controller": {"KI": [1.0]}}, "controller.KI", "unknown key; did you mean K_I?; known"),
        ({"controller": 3}, "controller", "expected a table, got 3"),
        ({"plant": {"kind": "pendulum"}}, "plant.kind", "unknown plant 'pendulum'; known: "),
        ({"plant": {"kind": [1]}}, "plant.kind", "expected a string, got [1]"),
        ({"plant": {"kind": "python"}}, "plant.kind", "a Python plant is built in Python"),
        ({"mode": "sampeld"}, "mode", "unknown variant `sampeld`, expected `continuous` or"),
        ({"duration": 1j}, "duration", "expected a number, a string or a list, got 1j (complex)"),
        ({"plant": {"path": "/tmp/\udcff"}}, "plant.path", "not UTF-8 text: '\\udcff' at"),
        ({"reference": {"kind": "constant", "omega": [2.0]}}, "reference.omega", "belongs to"),
        ({1: 2}, "config", "expected string keys, got 1"),
    ],
)
def test_the_core_names_the_key_of_a_table_it_refuses(data, field, reason):
    if "path" in data.get("plant", {}):
        data["plant"]["kind"] = "urdf"
    with pytest.raises(mf.ConfigError) as info:
        mf.Config.from_dict(data)
    assert info.value.field == field
    assert reason in info.value.reason, info.value.reason


def test_a_close_kind_is_suggested():
    with pytest.raises(
        mf.ConfigError, match=r"plant.kind: unknown plant .*did you mean n-link-arm"
    ):
        mf.Config.from_dict({"plant": {"kind": "n_link_arm"}})


@pytest.mark.parametrize(
    ("text", "field", "line", "reason"),
    [
        ('dt = "fast"\n', "dt", 1, "expected a number, got 'fast'"),
        ("dt = 1e-4\n[controller]\nrho = 'five'\n", "controller.rho", 3, "expected a list"),
        ("[plant]\nkind = 'n-link-arm'\nmases = [1.0]\n", "plant.mases", 3, "unknown key"),
        ("[reference]\nkind = 'constant'\n\namplitude = [0.5]\n", "reference.amplitude", 4, ""),
        ("duration = 1" + "0" * 400 + "\n", "duration", 1, "about 1e400: too large"),
        ("[plant]\nkind = 'python'\n", "plant.kind", 2, "a Python plant is built in Python"),
    ],
)
def test_a_toml_error_names_its_key_and_the_line_the_core_found(text, field, line, reason):
    with pytest.raises(mf.ConfigError) as info:
        _core.config_toml(text, "f.toml")
    err = info.value
    assert (err.field, err.line) == (field, line)
    assert err.reason.endswith(f" (f.toml, line {line})"), err.reason
    assert reason in err.reason
    with pytest.raises(mf.ConfigError) as again:
        mf.Config.from_toml(text, "f.toml")
    assert (again.value.field, again.value.line, again.value.reason) == (field, line, err.reason)


@pytest.mark.parametrize(
    ("key", "value", "data"),
    [
        ("controller.rho", "x", {"controller": {"rho": "x"}}),
        ("controller.delta.scale", True, {"controller": {"delta": {"scale": True}}}),
        ("controller", {"KI": [1.0]}, {"controller": {"KI": [1.0]}}),
        ("reference.kind", "sine", {"reference": {"kind": "sine"}}),
    ],
)
def test_a_live_set_is_refused_in_the_words_of_a_whole_configuration(key, value, data):
    with pytest.raises(mf.ConfigError) as whole:
        mf.Config.from_dict(data)
    sim = mf.Simulator(PAPER)
    with pytest.raises(mf.ConfigError) as live:
        sim.set(key, value)
    assert (live.value.field, live.value.reason) == (whole.value.field, whole.value.reason)


def test_the_core_writes_json_and_checks_toml(calls):
    text = PAPER.to_json()
    assert calls == {"config_json": 1}
    assert text == json.dumps(PAPER._for_core())  # the form of json.dumps, whoever writes it
    calls.clear()
    assert mf.Config.from_toml(PAPER.to_toml()) == PAPER
    assert calls == {"check_toml_values": 1, "config_toml": 1}
    calls.clear()
    for bad, message in [
        (PAPER.replace(dt=math.nan), r"^dt: NaN: must be finite$"),
        (PAPER.replace(signals=["t", math.inf]), r"^signals\[1\]: inf: must be finite$"),
        (PAPER.replace(duration=1j), r"^duration: expected a number, a string or a list"),
        (PAPER.replace(duration=10**30), r"^duration: about 1e30: an integer beyond 64 bits"),
    ]:
        with pytest.raises(mf.ConfigError, match=message):
            bad.to_json()
    assert calls == {"config_json": 4}
    calls.clear()
    with pytest.raises(mf.ConfigError, match=r"^record_every: expected a number, .* got None"):
        PAPER.replace(record_every=None).to_toml()
    assert PAPER.replace(dt=math.inf).to_toml()  # TOML holds an infinity
    assert calls == {"check_toml_values": 2}


@pytest.mark.parametrize(
    "value", ['plain "quoted" \\ \n\t\b\f\x01\x7f', "é ü ∞", "emoji \U0001f600", ""]
)
def test_the_core_writes_strings_and_floats_as_json_dumps_does(value):
    floats = [
        0.0,
        -0.0,
        1.0,
        0.1,
        1e-4,
        1e-5,
        123456789.125,
        1e15,
        1e16,
        1.5e16,
        -2.5e-300,
        5e-324,
        1.7976931348623157e308,
        2.0**0.5,
        1 / 3,
    ]
    rng = np.random.default_rng(7)
    floats += (rng.standard_normal(200) * 10.0 ** rng.integers(-30, 30, 200)).tolist()
    table = {"name": value, value or "k": floats, "n": [0, -1, 2**63 - 1, 2**64 - 1], "t": True}
    table["none"] = None
    assert _core.config_json(table) == json.dumps(table)


def test_a_study_crosses_once_per_batch(calls):
    def spec(runs):
        return {
            "base": "paper-holonomic",
            "overrides": {"duration": 0.01},
            "runs": runs,
            "batch": 3,
            "params": {"plant.m1": {"dist": "uniform", "low": 0.9, "high": 1.1}},
        }

    mf.study(spec(6))
    six = Counter(calls)
    calls.clear()
    mf.study(spec(12))
    # the base is checked before any run, as often for any number of runs; then
    # one crossing per batch of tables (a batch of more runs than study._CHUNK
    # goes in chunks), none per run
    assert six["simulate_many"] == 2
    assert calls - six == {"simulate_many": 2}
    assert six - calls == {}


def test_a_tool_path_kinematics_and_a_plot_cross_once(calls):
    from motionforce import plotting, toolpath

    cfg = mf.scenario("ur5-table")
    tracked = plotting._tracked(cfg)  # reads the file's notes too, once per file
    calls.clear()
    assert plotting._tracked(cfg) == tracked
    assert calls == {"urdf_joints": 1}
    calls.clear()
    q, _ = toolpath.complete(cfg, np.asarray(cfg.plant.q0)[None, tracked])
    assert calls == {"urdf_robot": 1}
    assert np.allclose(q[0], cfg.plant.q0, atol=1e-9)
    calls.clear()
    model = mf.RigidBodyModel("robot:ur5", "tool0")
    surface = {"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": 0.0}
    model.place(cfg.plant.q0, surface)
    assert calls == {"urdf_place": 1}


def test_a_simulator_and_its_live_set_cross_with_tables(calls, monkeypatch):
    sent = []
    real = mf.Simulator.set_value

    def recorded(self, key, value):
        sent.append((key, value))
        return real(self, key, value)

    monkeypatch.setattr(mf.Simulator, "set_value", recorded)
    sim = mf.Simulator(PAPER)
    assert calls == {}  # the constructor itself is the one crossing
    sim.set("controller.rho", [6.0])
    sim.set("controller.K_I", np.array([2.0]))
    assert sent == [("controller.rho", [6.0]), ("controller.K_I", [2.0])]
    with pytest.raises(mf.ConfigError, match=r"^controller.rho\[0\]: NaN: must be finite$"):
        sim.set("controller.rho", [math.nan])
    sim.step()
    assert sim.config.controller.rho == [6.0] and sim.config.controller.K_I == [2.0]


@pytest.mark.parametrize(
    ("key", "value", "field"),
    [
        ("q0", [math.nan] * 6, "plant.q0[0]"),
        ("q0", [0.0, math.inf, 1.6, -1.87, -1.57, 0.0], "plant.q0[1]"),
        ("qdot0", [0.0] * 5 + [math.nan], "plant.qdot0[5]"),
        ("gravity", [0.0, 0.0, math.nan], "plant.gravity[2]"),
        ("surface", {"kind": "plane", "offset": math.inf}, "plant.surface.offset"),
    ],
)
def test_a_urdf_plants_non_finite_value_is_named_by_every_operation(key, value, field):
    # a list of q0 as a table by joint name is: before anything reads it as q
    import dataclasses

    from motionforce import toolpath

    cfg = mf.scenario("ur5-table")
    bad = cfg.replace(plant=dataclasses.replace(cfg.plant, **{key: value}))
    for operation in (
        bad.validate,
        lambda: toolpath.complete(bad, np.zeros((1, 5))),
        lambda: _core.urdf_joints(bad._for_core()),
        lambda: mf.simulate(bad.replace(duration=1e-4)),
    ):
        with pytest.raises(mf.ConfigError) as info:
            operation()
        assert info.value.field == field
