"""Arguments that no float holds, speeds that draw no velocity, bounds that overflow
and arguments of the wrong kind get the library's errors naming them, never a raw
OverflowError, TypeError or AttributeError."""

from __future__ import annotations

import pytest

import motionforce as mf
import motionforce.theory as theory
from motionforce import toolpath
from motionforce.cli import main

HUGE = 10**400  # an int no float holds


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"velocity": HUGE}, "bounds.velocity"),
        ({"velocity": [1.0, HUGE]}, "bounds.velocity[1]"),
        ({"ranges": [[HUGE, 2.0]] * 5}, "bounds.ranges[0]"),
        ({"safety": HUGE}, "bounds.safety"),
        ({"velocity": 0.0}, "bounds.velocity"),
        ({"velocity": [1.0, 1.0, 0.0, 1.0, 1.0]}, "bounds.velocity[2]"),
        ({"velocity": -1.0}, "bounds.velocity"),
    ],
)
def test_bounds_arguments_no_float_holds_or_no_speed_are_named(kwargs, field):
    with pytest.raises(mf.ConfigError) as info:
        mf.bounds("ur5-table", samples=10, **kwargs)
    assert info.value.field == field


def test_bounds_that_overflow_by_the_safety_factor_are_refused():
    with pytest.raises(mf.ConfigError) as info:
        mf.bounds("paper-holonomic", samples=20, safety=1e308)
    assert info.value.field == "bounds.safety" and "overflow" in str(info.value)


def test_the_command_line_takes_a_huge_velocity_as_one_line(capsys):
    assert main(["bounds", "ur5-table", "--samples", "10", "--velocity", str(HUGE)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bounds.velocity" in err[0], err


def test_a_tiny_circle_normal_is_a_direction():
    c = toolpath.Circle([0.0, 0.0, 0.0], 0.05, 0.5, normal=[0.0, 0.0, 1e-170])
    assert list(c.normal) == [0.0, 0.0, 1e-170]
    with pytest.raises(mf.InputError) as info:
        toolpath.Circle([0.0, 0.0, 0.0], 0.05, 0.5, normal=[0.0, 0.0, 0.0])
    assert info.value.field == "normal"


@pytest.mark.parametrize("r", [None, 3, "result"])
def test_the_theorem_checks_name_a_result_that_is_none(r):
    for check in (theory.theorem_margin, theory.theorem_ratio, theory.theorem_bound):
        with pytest.raises(mf.InputError) as info:
            check(r)
        assert info.value.field == "r"


def test_mujoco_impedances_no_float_holds_are_named():
    mfm = pytest.importorskip("motionforce.mujoco")
    cfg = mf.scenario("paper-holonomic").replace(mode="sampled")
    with pytest.raises(mf.ConfigError) as info:
        mfm.model_for(cfg, solimp=(HUGE, 0.9))
    assert info.value.field == "solimp"


def test_a_rigid_body_models_locked_joints_are_named_by_strings():
    with pytest.raises(mf.ConfigError) as info:
        mf.RigidBodyModel("robot:ur5", "tool0", locked={1: 0.0})
    assert info.value.field == "locked"


def test_with_values_takes_pairs_or_a_dict_and_names_anything_else():
    base = mf.scenario("paper-holonomic")
    by_dict = base.with_values({"duration": 2.0, "controller.K_I": [1.0]})
    by_pairs = base.with_values([("duration", 2.0), ("controller.K_I", [1.0])])
    assert by_dict == by_pairs and by_dict.duration == 2.0
    for junk, field in ((3, "changes"), ("duration", "changes"), ([("duration",)], "changes[0]")):
        with pytest.raises(mf.ConfigError) as info:
            base.with_values(junk)
        assert info.value.field == field
