"""``motionforce show``: a configuration as commented TOML, every key of its
tables under its meaning and unit, lists on one line, read back to the same
configuration."""

from __future__ import annotations

import math
import re

import pytest

import motionforce as mf
from motionforce.cli import main
from motionforce.config import PLANT_SCHEMAS, TABLE_SCHEMAS
from motionforce.config_text import commented_toml, meaning, value_text


def keys_by_table(text: str) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {"": []}
    table = ""
    for line in text.splitlines():
        if m := re.match(r"^\[([\w.-]+)\]$", line):
            table = m[1]
            out[table] = []
        elif m := re.match(r"^([\w-]+) = ", line):
            out[table].append(m[1])
    return out


@pytest.mark.parametrize("name", sorted(mf.scenarios()))
def test_show_reads_back_to_the_scenario_with_every_key_commented(name, capsys):
    assert main(["show", name]) == 0
    text = capsys.readouterr().out
    cfg = mf.scenario(name)
    assert mf.Config.from_toml(text, "show") == cfg
    tables = keys_by_table(text)
    data = cfg.to_dict()
    expected = {
        "": [k for k, v in data.items() if not isinstance(v, dict)],
        "plant": list(data["plant"]),
        "controller": [k for k, v in data["controller"].items() if not isinstance(v, dict)],
        "controller.delta": list(data["controller"]["delta"]),
        "controller.sigma": list(data["controller"]["sigma"]),
        "reference": list(data["reference"]),
        "disturbance": list(data["disturbance"]),
    }
    assert tables == expected
    assert "signals" in tables[""] and "K_z" in tables["controller"]
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if re.match(r"^[\w-]+ = ", line) and not line.startswith("kind = "):
            assert lines[i - 1].startswith("# "), line  # its meaning above it
        if line.startswith("q0 = "):
            assert line.endswith("]") and "\n" not in line  # lists on one line


TABLES = ("PlantConfig", "ControllerConfig", "ReferenceConfig", "DisturbanceConfig")


def test_the_comments_are_the_cores_docs_with_their_units():
    text = commented_toml(mf.scenario("paper-holonomic"))
    for table, fields in [
        ("Config", TABLE_SCHEMAS["Config"]["fields"]),
        ("plant", PLANT_SCHEMAS["two-link-circle"]["table"]["fields"]),
    ]:
        for f in fields:
            if f["ty"] in TABLES:
                continue
            assert f"# {meaning(f['doc'])}\n{f['name']} = " in text, (table, f["name"])
    assert "# Gain K, n x n rows, positive definite (N m s/rad).\nK = [[1.0, 0.0], [0.0, 1.0]]" in (
        text
    )


def test_values_are_written_exactly():
    for value in [0.1, 1e-300, 2.0**60, -0.0, math.pi, 5e-324]:
        text = f"x = {value_text(value, 'x')}\n"
        got = mf._core.toml_loads(text)["x"]
        assert got == value and math.copysign(1, got) == math.copysign(1, value)
    assert value_text([[1.0, 2.0], []], "K") == "[[1.0, 2.0], []]"
    assert value_text({"kind": "plane", "a b": 1}, "s") == '{ kind = "plane", "a b" = 1 }'
    assert value_text('a "quoted"\tname\n', "s") == '"a \\"quoted\\"\\tname\\n"'
    odd = "é\u0001"
    assert mf._core.toml_loads("s = " + value_text(odd, "s"))["s"] == odd
    cfg = mf.scenario("paper-holonomic").replace(duration=math.inf)
    assert mf.Config.from_toml(commented_toml(cfg)).duration == math.inf


def test_every_kind_of_a_tagged_table_is_shown_and_read_back():
    base = mf.scenario("paper-holonomic")
    for reference in [
        mf.Reference(kind="constant", offset=[0.3]),
        mf.Reference(kind="table", times=[0.0, 1.0, 2.0], values=[[0.0], [0.5], [0.2]]),
    ]:
        for disturbance in [
            mf.Disturbance(kind="constant", amplitude=[0.1, 0.2]),
            mf.Disturbance(kind="random", amplitude=[0.1, 0.2], seed=4, components=3),
        ]:
            cfg = base.replace(reference=reference, disturbance=disturbance)
            cfg.controller.delta = mf.Schedule(kind="exponential", rate=0.5, floor=1e-3)
            text = commented_toml(cfg)
            assert mf.Config.from_toml(text) == cfg
            assert "amplitude" not in keys_by_table(text)["reference"]


def test_a_python_plant_cannot_be_shown():
    cfg = mf.scenario("paper-holonomic").replace(plant=mf.PythonPlant())
    with pytest.raises(mf.ConfigError, match="plant: a Python plant"):
        commented_toml(cfg)


def test_show_takes_the_same_set_as_run(capsys):
    assert (
        main(["show", "paper-holonomic", "--set", "controller.K_I=[2.5]", "--set", "dt=2e-4"]) == 0
    )
    text = capsys.readouterr().out
    shown = mf.Config.from_toml(text, "show")
    assert shown == mf.scenario("paper-holonomic").with_values(
        [("controller.K_I", [2.5]), ("dt", 2e-4)]
    )
    # the scenario's opening comments stay
    assert text.startswith("#")


@pytest.mark.parametrize("command", ["show", "run", "bounds"])
@pytest.mark.parametrize(
    "key, meant",
    [
        ("controller.KI", "K_I"),
        ("controller.k_i", "K_I"),
        ("controller.K-I", "K_I"),
        ("controller.klambda", "K_lambda"),
        ("controller.Rho", "rho"),
        ("controller.delta.Scale", "scale"),
        ("Controller.rho", "controller"),
        ("controller.kii", "K_I"),
    ],
)
def test_an_unknown_key_suggests_the_key_it_may_mean(command, key, meant, capsys):
    assert main([command, "paper-holonomic", "--set", f"{key}=[2.0]"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith(f"did you mean {meant}?"), err


def test_an_unknown_key_in_a_file_suggests_too():
    with pytest.raises(mf.ConfigError, match=r"controller\.KI: unknown key; did you mean K_I\?"):
        mf.Config.from_toml("[controller]\nKI = [1.0]\n", "bad.toml")
    with pytest.raises(mf.ConfigError, match=r"Dt: unknown key; did you mean dt\?"):
        mf.scenario("paper-holonomic").replace(Dt=1e-4)
    # nothing close: no suggestion
    with pytest.raises(mf.ConfigError, match=r"controller\.zzz: no such key$"):
        mf.scenario("paper-holonomic").with_value("controller.zzz", 1)
