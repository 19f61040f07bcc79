"""Overrides reach every key a table may hold, not only those it holds: a URDF
plant's ``q0`` by joint name (``plant.q0.shoulder_lift_joint``), a locked joint
(``plant.locked.NAME``) and a surface of another kind with that kind's keys
(``plant.surface.kind = "sphere"`` and its centre and radius, in any order) are set
alike by ``Config.with_values``, a study's ``[overrides]`` and the command line's
``--set``; a key that no table may hold is still refused, with the closest names."""

from __future__ import annotations

import json

import numpy as np
import pytest

import motionforce as mf
from motionforce.cli import main
from motionforce.config import parse_assignment


def ur5() -> mf.Config:
    return mf.scenario("ur5-table").replace(duration=0.002)


# a sphere through the tip at the scenario's q0, (0.583, 0.109, 0.300) m
SPHERE = {
    "plant.surface.kind": "sphere",
    "plant.surface.center": [0.58300217, 0.10921554, -0.2],
    "plant.surface.radius": 0.50037811,
}

# each case: the overrides, and what the configuration they give holds
CASES = {
    "q0 by joint": ({"plant.q0.shoulder_pan_joint": 0.3}, None),
    "two joints of q0 and qdot0": (
        {"plant.q0.shoulder_pan_joint": 0.3, "plant.qdot0.wrist_3_joint": 0.1},
        None,
    ),
    "a locked joint": (
        {
            "plant.locked.wrist_3_joint": 0.2,
            "plant.q0": [0.0, -1.3, 1.6, -1.87, -1.57],
            "plant.qdot0": [0.0] * 5,
        },
        None,
    ),
    "sphere, kind first": (SPHERE, None),
    "sphere, kind last": (dict(reversed(list(SPHERE.items()))), None),
}


def check(case: str, cfg: mf.Config) -> None:
    """``cfg`` holds what the case's overrides set."""
    base = ur5()
    names = base.plant.joint_names
    q0, qdot0 = base.plant.start()
    if case == "q0 by joint":
        q0[names.index("shoulder_pan_joint")] = 0.3
    if case == "two joints of q0 and qdot0":
        q0[names.index("shoulder_pan_joint")] = 0.3
        qdot0[names.index("wrist_3_joint")] = 0.1
    if case == "a locked joint":
        assert cfg.plant.locked == {"wrist_3_joint": 0.2}
        assert "wrist_3_joint" not in cfg.plant.joint_names
        return
    if case.startswith("sphere"):
        surface = cfg.plant.surface
        assert isinstance(surface, mf.config.SphereSurface)
        assert surface.kind == "sphere"
        assert (surface.center, surface.radius) == (SPHERE["plant.surface.center"], 0.50037811)
        return
    got_q0, got_qdot0 = cfg.plant.start()
    np.testing.assert_array_equal(got_q0, q0)
    np.testing.assert_array_equal(got_qdot0, qdot0)
    assert cfg.plant.surface == base.plant.surface


@pytest.mark.parametrize("case", sorted(CASES))
def test_with_values_sets_a_joint_a_locked_joint_and_a_surface_of_another_kind(case):
    changes, _ = CASES[case]
    base = ur5()
    before = base.to_json()
    cfg = base.with_values(changes)
    check(case, cfg)
    assert base.to_json() == before  # the copy shares nothing with the original
    if case != "a locked joint":  # (one joint fewer: the controller's sizes change too)
        mf.simulate(cfg)  # the tip on the surface: a run


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_studys_overrides_set_them_too(case):
    changes, _ = CASES[case]
    lines = "\n".join(f"{k} = {json.dumps(v)}" for k, v in changes.items())
    text = f'base = "ur5-table"\nruns = 1\n[overrides]\nduration = 0.002\n{lines}\n'
    if case == "a locked joint":
        # the lock took: the base checked before any draw has one joint fewer than its gains
        with pytest.raises(mf.ConfigError, match="must be 5 x 5") as info:
            mf.Study.from_dict(mf.config.loads_toml(text, "s.toml"))
        assert info.value.field == "base.controller.K"
        return
    study = mf.Study.from_dict(mf.config.loads_toml(text, "s.toml"))
    check(case, study.base)


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_command_lines_set_sets_them_too(case, capsys):
    changes, _ = CASES[case]
    args = ["show", "ur5-table", "--set", "duration=0.002"]
    for key, value in changes.items():
        args += ["--set", f"{key}={json.dumps(value)}"]
    assert main(args) == 0, capsys.readouterr().err
    shown = capsys.readouterr().out
    check(case, mf.Config.from_toml(shown, "shown.toml"))
    # and the assignments as --set parses them are the same overrides
    assign = [parse_assignment(f"{k}={json.dumps(v)}") for k, v in changes.items()]
    check(case, ur5().with_values(assign))


REFUSED = [
    # (overrides, the key named, words of the message)
    (
        {"plant.surface.radios": 0.5, "plant.surface.kind": "sphere"},
        "plant.surface.radios",
        "no such key; did you mean radius?",
    ),
    (
        {"plant.surface.radius": 0.5},
        "plant.surface.radius",
        'belongs to kind "sphere", not to this table\'s kind "plane"; set plant.surface.kind',
    ),
    ({"plant.surface.bogus": 0.5}, "plant.surface.bogus", "no such key"),
    (
        {"plant.surface.kind": "sphere", "plant.surface.radius": 0.5},
        "plant.surface.center",
        "missing field `center`",
    ),
    ({"plant.surface.kind": "spere"}, "plant.surface.kind", "did you mean sphere?"),
    ({"plant.surfac.kind": "sphere"}, "plant.surfac", "no such table; did you mean surface?"),
    ({"plant.q0.shoulder_pan_joint.x": 1.0}, "plant.q0.shoulder_pan_joint", "no such table"),
    ({"plant.lockd.wrist_3_joint": 0.0}, "plant.lockd", "no such table; did you mean locked?"),
    ({"plant.q0.no_such_joint": 0.0}, "plant.q0.no_such_joint", "is not a moving joint"),
]


@pytest.mark.parametrize(("changes", "field", "words"), REFUSED)
def test_a_key_no_table_may_hold_is_still_refused(changes, field, words):
    with pytest.raises(mf.ConfigError) as info:
        mf.simulate(ur5().with_values(changes))
    assert info.value.field == field
    assert words in info.value.reason
    lines = "\n".join(f"{k} = {json.dumps(v)}" for k, v in changes.items())
    text = f'base = "ur5-table"\nruns = 1\n[overrides]\nduration = 0.002\n{lines}\n'
    with pytest.raises(mf.ConfigError) as info:
        mf.Study.from_dict(mf.config.loads_toml(text, "s.toml")).check()
    # a key of a kind the overrides set, which they do not give: the kind's override
    kind = "plant.surface.kind" if field not in changes and "plant.surface.kind" in changes else ""
    assert info.value.field == f"overrides.{kind or field}"


def test_a_q0_list_that_is_not_the_robots_joints_names_q0():
    cfg = ur5().with_value("plant.q0", [0.0, 0.0])
    with pytest.raises(mf.ConfigError, match="2 entries for the robot's 6 moving joints") as info:
        cfg.with_value("plant.q0.shoulder_pan_joint", 0.3)
    assert info.value.field == "plant.q0"


def test_replace_reads_a_table_given_as_a_dict():
    """replace(plant={...}) gives the plant's class, as from_dict does; a dict the
    core refuses raises ConfigError naming its key."""
    cfg = mf.Config().replace(plant={"kind": "trolley", "m": 0.7}, reference={"kind": "constant"})
    assert isinstance(cfg.plant, mf.config.Trolley) and cfg.plant.m == 0.7
    assert cfg.reference.kind == "constant" and not cfg.holonomic
    assert "trolley" in repr(cfg)
    with pytest.raises(mf.ConfigError, match=r"^plant\.mass: unknown key"):
        mf.Config().replace(plant={"kind": "trolley", "mass": 0.7})
