"""The plant tables are declared once, in the core: the Python classes, their
defaults and docs, ``PLANTS`` and ``NONHOLONOMIC`` are held to that declaration
here, so that the two views cannot drift."""

from __future__ import annotations

import dataclasses
import typing

import pytest

import motionforce as mf
from motionforce.config import _PYTHON_TYPES, NONHOLONOMIC, PLANT_SCHEMAS, PLANTS


def defaults(cls) -> dict[str, object]:
    out = {}
    for f in dataclasses.fields(cls):
        if f.metadata.get("callback"):
            continue
        if f.default is not dataclasses.MISSING:
            out[f.name] = f.default
        else:
            out[f.name] = f.default_factory()
    return out


def test_every_kind_of_the_registry_has_a_class_and_no_other():
    assert set(PLANTS) == set(PLANT_SCHEMAS) - {"python"}
    assert NONHOLONOMIC == {k for k, s in PLANT_SCHEMAS.items() if s["holonomic"] is False}
    for kind, cls in PLANTS.items():
        assert cls.__name__ == PLANT_SCHEMAS[kind]["class_name"]
        assert getattr(mf, cls.__name__) is cls and cls.__name__ in mf.__all__


@pytest.mark.parametrize("kind", sorted(PLANT_SCHEMAS))
def test_a_plant_class_has_the_cores_fields_types_defaults_and_docs(kind):
    schema = PLANT_SCHEMAS[kind]
    cls = mf.PythonPlant if kind == "python" else PLANTS[kind]
    got = defaults(cls)
    assert got.pop("kind") == kind
    fields = schema["table"]["fields"]
    assert list(got) == [f["name"] for f in fields]
    hints = typing.get_type_hints(cls)
    for f in fields:
        assert got[f["name"]] == f["default"], f["name"]
        assert hints[f["name"]] == _PYTHON_TYPES.get(f["ty"], str), f["name"]
        assert f["doc"], f"{kind}.{f['name']} has no doc in the core"
    if kind != "python":
        assert cls.__doc__.startswith(schema["table"]["doc"])
        for f in fields:
            assert f"``{f['name']}``: {f['doc']}" in cls.__doc__


def test_a_key_that_is_not_the_kinds_is_refused_by_the_core():
    cfg = mf.scenario("paper-holonomic")
    text = cfg.to_toml().replace("[plant]\n", "[plant]\nwheel_radius = 1.0\n")
    with pytest.raises(mf.ConfigError, match="wheel_radius"):
        mf.Config.from_toml(text, "mine.toml").validate()
