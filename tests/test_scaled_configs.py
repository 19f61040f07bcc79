"""A configuration that validates but is badly scaled: every plant and controller
number of every built-in scenario at 1e300 and at 1e-300, in both loop modes. Each
run works, or fails with a ConfigError naming a key of the configuration; never
with a singular derived matrix or a divergence that names nothing the user wrote
(docs/errors.md, "Numbers out of scale")."""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterator
from typing import Any

import pytest

import motionforce as mf
from motionforce.cli import main

EXTREMES = (1e300, 1e-300)
STEPS = 3  # the diagnosis covers a run's first steps; three are enough to fail in


def _leaves(table: dict[str, Any], prefix: str) -> Iterator[tuple[str, Any]]:
    """``(key, value)`` for every change tried under ``table``: each number, the
    first entry of a list of numbers and the whole list, a matrix as a whole."""
    for name, v in table.items():
        key = f"{prefix}.{name}"
        if isinstance(v, bool) or isinstance(v, str):
            continue
        if isinstance(v, (int, float)):
            yield key, lambda x, v=v: x
        elif isinstance(v, dict):
            yield from _leaves(v, key)
        elif isinstance(v, list) and v and all(isinstance(e, (int, float)) for e in v):
            yield key, lambda x, v=v: [x, *v[1:]]
            yield key, lambda x, v=v: [x] * len(v)
        elif isinstance(v, list) and v and all(isinstance(e, list) for e in v):
            yield key, lambda x, v=v: [[e * x for e in row] for row in v]


def _keys(table: dict[str, Any], prefix: str = "") -> set[str]:
    """Every dotted key of ``table``, nested tables included."""
    out = set()
    for name, v in table.items():
        key = f"{prefix}.{name}" if prefix else name
        out.add(key)
        if isinstance(v, dict):
            out |= _keys(v, key)
    return out


def _short(cfg: mf.Config, mode: str) -> mf.Config:
    cfg = cfg.replace(mode=mode)
    step = cfg.control_period if mode == "sampled" else cfg.dt
    return cfg.replace(duration=STEPS * step, record_every=1)


def _outcome(cfg: mf.Config, keys: set[str]) -> str | None:
    """``None`` where the run works or names a key; what went wrong otherwise."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mf.simulate(cfg)
    except mf.ConfigError as err:
        if err.field.split("[")[0] in keys:
            return None
        return f"ConfigError of no key: {err}"
    except mf.MotionForceError as err:
        return f"{type(err).__name__}: {err}"
    return None


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
@pytest.mark.parametrize("name", sorted(mf.scenarios()))
def test_every_number_at_either_extreme_runs_or_names_its_key(name, mode):
    base = _short(mf.scenario(name), mode)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mf.simulate(base)  # the scenario itself runs its first steps
    data = base.to_dict()
    keys = _keys(data)
    failures = []
    for section in ("plant", "controller"):
        for key, value in _leaves(data[section], section):
            for x in EXTREMES:
                try:
                    cfg = base.with_value(key, value(x))
                except mf.ConfigError:
                    continue  # the key's own rule refuses the value, naming it
                what = _outcome(cfg, keys)
                if what is not None:
                    failures.append(f"{key} = {value(x)!r:.60}: {what[:200]}")
    assert not failures, "\n".join(failures)


# -- the cases the class was found on --------------------------------------------

FEED = r"\[D W, -J\^T \(1 \+ K_lambda\)\] is singular"
SCALED = [
    ("paper-nonholonomic", "plant.m", 1e300, FEED),
    ("paper-nonholonomic", "plant.inertia", 1e-300, FEED),
    ("knife-edge", "plant.m", 1e-300, FEED),
    ("knife-edge", "plant.inertia", 1e300, FEED),
    ("cart-on-rail", "plant.m", 1e300, FEED),
    ("cart-on-rail", "plant.inertia", 1e-300, FEED),
    ("paper-nonholonomic", "plant.wheel_radius", 1e300, r"H\^T B is singular"),
    ("paper-nonholonomic", "plant.wheel_radius", 1e-300, r"H\^T B is singular"),
    ("paper-nonholonomic", "plant.half_width", 1e300, r"H\^T B is singular"),
    ("paper-nonholonomic", "plant.half_width", 1e-300, r"H\^T B is singular"),
    ("rolling-disk", "plant.m", 1e300, r""),
    ("rolling-disk", "plant.radius", 1e-300, r""),
]


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
@pytest.mark.parametrize(("name", "key", "x", "cause"), SCALED)
def test_a_listed_scale_names_its_key_in_both_modes(name, key, x, cause, mode):
    cfg = _short(mf.scenario(name), mode).with_value(key, x)
    with pytest.raises(mf.ConfigError) as info:
        mf.simulate(cfg)
    err = info.value
    assert err.field == key
    shown = f"{x:g}".replace("e+", "e")  # the core's short form: 1e300
    assert str(err).startswith(f"{key}: {shown}: out of scale: with it the run fails at its start")
    assert re.search(cause, str(err)), str(err)
    assert f"with {key} = 1 it does not" in str(err)


def test_the_n_link_arms_first_mass_and_a_huge_force_gain_name_their_keys():
    cfg = _short(mf.scenario("n-link-wall"), "continuous")
    masses = cfg.to_dict()["plant"]["masses"]
    with pytest.raises(mf.ConfigError, match=r"^plant\.masses\[0\]: 1e\+?300: out of scale"):
        mf.simulate(cfg.with_value("plant.masses", [1e300, *masses[1:]]))
    with pytest.raises(mf.ConfigError, match=r"^plant\.masses: its largest entry 1e\+?300"):
        mf.simulate(cfg.with_value("plant.masses", [1e300] * len(masses)))
    cart = _short(mf.scenario("cart-on-rail"), "continuous")
    with pytest.raises(mf.ConfigError) as info:
        mf.simulate(cart.with_value("controller.K_lambda", [1e300]))
    assert info.value.field == "controller.K_lambda[0]"
    assert "[D W, -J^T (1 + K_lambda)] is singular at t = 0 s" in str(info.value)


def test_a_failure_no_key_causes_keeps_its_error():
    # The trolley started near its heading singularity theta = pi/2 fails in its
    # first step whatever its numbers; an out-of-scale key that plays no part
    # (drift_tol, which a simulation does not read) is tried and not blamed.
    cfg = mf.scenario("paper-nonholonomic").replace(dt=1e-3, duration=1e-2)
    cfg = cfg.with_value("plant.q0", [0.0, 4.0, 1.55]).with_value("plant.qdot0", [0.0, 0.0, 1.0])
    errors = []
    for tol in (1e-6, 1e300):
        with pytest.raises(mf.DivergenceError) as info:
            mf.simulate(cfg.with_value("controller.drift_tol", tol))
        errors.append(str(info.value))
    assert errors[0] == errors[1]
    assert errors[0].startswith("run diverged at t = 0.001 s: position[2] = ")


def test_a_tiny_value_that_acts_as_zero_is_not_blamed():
    # A trolley whose coarse Euler step diverges within its first steps, started
    # 2.2e-308 m off the x axis: the same run from 0 diverges just the same, so
    # the tiny y is no cause, and the divergence keeps its own error (a run
    # from y = 1 happens to pass, which once put the blame on plant.q0[1]).
    cfg = mf.scenario("paper-nonholonomic").replace(
        dt=0.005, control_period=0.005, duration=0.05, integrator="euler", mode="continuous"
    )
    c = cfg.controller
    c.law, c.rho, c.bounds = "adaptive", [1.0, 13.0], [0.0] * 5
    c.K = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    errors = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for y in (0.0, 2.2250738585072014e-308):
            with pytest.raises(mf.DivergenceError) as info:
                mf.simulate(cfg.with_value("plant.q0", [0.0, y, 1.25]))
            errors.append(str(info.value))
    assert errors[0] == errors[1]


def test_the_simulator_names_the_key_when_built():
    # a Simulator runs the sampled loop, whose first evaluation is made when it is built
    cfg = _short(mf.scenario("paper-nonholonomic"), "sampled").with_value("plant.m", 1e300)
    with pytest.raises(mf.ConfigError, match=r"^plant\.m: 1e300: out of scale"):
        mf.Simulator(cfg)
    # a failure at a later first step, from a gain: at the step
    cfg = _short(mf.scenario("paper-holonomic"), "sampled").with_value("controller.K_I", [1e300])
    sim = mf.Simulator(cfg)
    with pytest.raises(mf.ConfigError, match=r"^controller\.K_I\[0\]: 1e300: out of scale"):
        sim.step(3)


def test_a_standalone_controller_names_the_key_when_built():
    cfg = mf.scenario("paper-nonholonomic").with_value("plant.wheel_radius", 1e300)
    with pytest.raises(mf.ConfigError) as info:
        mf.StandaloneController(cfg)
    assert info.value.field == "plant.wheel_radius"
    assert "the controller's torque at the configured initial state fails (H^T B is singular" in (
        str(info.value)
    )


def test_an_initial_state_beyond_max_state_names_its_key():
    cfg = _short(mf.scenario("paper-nonholonomic"), "continuous")
    with pytest.raises(mf.ConfigError, match=r"^plant\.q0: gives the initial state 1e\+?300"):
        mf.simulate(cfg.with_value("plant.q0", [1e300, 4.0, 0.785]))
    with pytest.raises(
        mf.ConfigError, match=r"^controller\.c_hat0: gives the initial state 10000000,"
    ):
        mf.simulate(cfg.with_value("controller.c_hat0", [1e7, 0, 0, 0, 0]))


def test_the_command_line_gives_the_file_line_of_the_key(tmp_path, capsys):
    text = mf.scenario("paper-nonholonomic").replace(duration=1e-4).to_toml()
    text = re.sub(r"(?m)^m = .*$", "m = 1e300", text, count=1)
    line = text.splitlines().index("m = 1e300") + 1
    path = tmp_path / "heavy.toml"
    path.write_text(text)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("motionforce: error: ConfigError: plant.m: 1e300: out of scale")
    assert err[0].endswith(f"({path}, line {line})"), err[0]
    assert main(["realtime", str(path), "--duration", "0.01", "--rate", "10000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("motionforce: error: ConfigError: plant.m: 1e300: out of scale")
