"""The API reference lists everything public. The public names are read from the
modules themselves: what ``motionforce`` and each public submodule export (``__all__``,
or where a module has none the classes and functions it defines without a leading
underscore), and the public methods and properties of those classes, including those
they inherit from the compiled core's private classes (``StandaloneController.update``
is ``_core.Controller``'s). Each needs a docstring, and the built site (its
``objects.inv``, which lists every entry the reference renders) an entry for it."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import os
import pkgutil
import subprocess
import sys
import types
import zlib
from pathlib import Path
from typing import Any

import pytest

import motionforce

ROOT = Path(__file__).resolve().parents[1]

# What a method or property is, as the class holds it (pyo3's methods and getters
# are descriptors of their own types).
_MEMBER_TYPES = (
    types.FunctionType,
    classmethod,
    staticmethod,
    property,
    types.MethodDescriptorType,
    types.ClassMethodDescriptorType,
    types.GetSetDescriptorType,
    types.BuiltinFunctionType,
)


@dataclasses.dataclass
class Name:
    """A public name: how it is imported (``shown``), the paths under which the
    reference may list it (where it is exported, where it is defined), and its
    docstring at run time (None for data, whose docstrings only the source has)."""

    shown: str
    paths: list[str]
    doc: str | None
    data: bool = False


def public_modules() -> dict[str, types.ModuleType]:
    """``motionforce`` and its submodules without a leading underscore; one whose
    optional dependency is missing is left out."""
    modules = {"motionforce": motionforce}
    for info in pkgutil.iter_modules(motionforce.__path__):
        if info.name.startswith("_"):
            continue
        try:
            modules[f"motionforce.{info.name}"] = importlib.import_module(
                f"motionforce.{info.name}"
            )
        except ImportError:
            pass
    return modules


def exported(module: types.ModuleType) -> list[str]:
    if hasattr(module, "__all__"):
        return list(module.__all__)
    return [
        name
        for name, value in vars(module).items()
        if not name.startswith("_")
        and (inspect.isclass(value) or inspect.isfunction(value))
        and value.__module__ == module.__name__
    ]


def is_private(path: str) -> bool:
    return any(part.startswith("_") for part in path.split("."))


def defined_at(value: Any) -> str | None:
    """Where a class or function of the package is defined (its module and
    qualified name), or None."""
    module = getattr(value, "__module__", None) or ""
    if (inspect.isclass(value) or inspect.isroutine(value)) and module.startswith("motionforce"):
        return f"{module}.{value.__qualname__}"
    return None


def own_doc(value: Any) -> str | None:
    """The docstring ``value`` has itself: not one a class inherits, not the
    signature a dataclass without one is given."""
    if inspect.isclass(value):
        doc = vars(value).get("__doc__")
        if dataclasses.is_dataclass(value) and doc and doc.startswith(f"{value.__name__}("):
            return None
    else:
        doc = getattr(value, "__doc__", None)
    return doc.strip() or None if isinstance(doc, str) else None


def members(cls: type) -> list[tuple[str, type, Any]]:
    """The public methods and properties of a class of the package, with the class
    that defines each: those of builtins (an exception's ``args``) and dataclass
    fields (the class's docstring lists them) aside."""
    fields = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else set()
    out = []
    for name in dir(cls):
        if name.startswith("_") or name in fields:
            continue
        owner = next((k for k in cls.__mro__ if name in vars(k)), None)
        if owner is None or not (owner.__module__ or "").startswith("motionforce"):
            continue
        attr = vars(owner)[name]
        if isinstance(attr, _MEMBER_TYPES):
            out.append((name, owner, attr))
    return out


def public_names() -> dict[str, Name]:
    names: dict[str, Name] = {}
    modules = public_modules()
    for module_name, module in modules.items():
        for name in exported(module):
            value = getattr(module, name)
            shown = f"{module_name}.{name}"
            paths = [shown]
            if (where := defined_at(value)) is not None:
                paths.append(where)
            is_data = not (inspect.isclass(value) or inspect.isroutine(value))
            names.setdefault(
                shown, Name(shown, paths, None if is_data else own_doc(value), is_data)
            )
            if not inspect.isclass(value) or defined_at(value) is None:
                continue
            for member, owner, attr in members(value):
                member_paths = [f"{p}.{member}" for p in paths]
                owner_path = defined_at(owner)
                if owner_path and not is_private(owner_path):
                    # inherited from a public class: documented there
                    member_paths.append(f"{owner_path}.{member}")
                names.setdefault(
                    f"{shown}.{member}", Name(f"{shown}.{member}", member_paths, own_doc(attr))
                )
    return names


NAMES = public_names()


def test_the_walk_finds_the_public_api():
    # the walk is not empty where it matters: names of the package, of its
    # submodules, its plant classes and the methods the core's classes give
    for shown in [
        "motionforce.simulate",
        "motionforce.UrdfRobot",
        "motionforce.CartOnRail",
        "motionforce.TwoLinkCircle",
        "motionforce.StandaloneController.update",
        "motionforce.StandaloneController.torque",
        "motionforce.StandaloneController.advance",
        "motionforce.StandaloneController.rates",
        "motionforce.Simulator.step",
        "motionforce.Result.save",
        "motionforce.toolpath.Circle",
        "motionforce.toolpath.tool_path_reference",
        "motionforce.units.plant_units",
        "motionforce.theory.theorem_bound",
        "motionforce.robots.path",
        "motionforce.plotting.plot",
        "motionforce.errors.ConfigError",
    ]:
        assert shown in NAMES, shown
    assert len(NAMES) > 200


def test_every_public_name_has_a_docstring():
    # a member inherited from a public class is reported once, where it is defined
    missing = sorted({n.paths[-1] for n in NAMES.values() if not n.data and n.doc is None})
    assert not missing, "\n".join(missing)


def read_inventory(path: Path) -> dict[str, str]:
    """The names an ``objects.inv`` (Sphinx's inventory, version 2) lists, each with
    the name of the entry it points at (itself, or the object it is an alias of)."""
    header, _, body = path.read_bytes().partition(b"zlib.\n")
    assert header.startswith(b"# Sphinx inventory version 2"), header[:40]
    entries = {}
    for line in zlib.decompress(body).decode().splitlines():
        name, _role, _priority, uri, *_ = line.split(" ")
        anchor = uri.rpartition("#")[2]
        entries[name] = name if anchor == "$" else anchor
    return entries


@pytest.fixture(scope="module")
def inventory(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """The site built from this tree (the docs extra: mkdocs, mkdocstrings), its
    pages reading the same package as this test."""
    for package in ("mkdocs", "mkdocstrings", "mkdocstrings_handlers.python", "material"):
        pytest.importorskip(package, reason="the docs extra builds the site")
    site = tmp_path_factory.mktemp("site")
    package_dir = str(Path(motionforce.__file__).resolve().parents[1])
    env = {
        **os.environ,
        "NO_MKDOCS_2_WARNING": "1",
        "PYTHONPATH": os.pathsep.join([package_dir, os.environ.get("PYTHONPATH", "")]),
    }
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--site-dir", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-4000:]
    return read_inventory(site / "objects.inv")


def documented(name: Name, inventory: dict[str, str]) -> bool:
    """Whether the site has an entry for ``name`` outside a private object: a
    method the core's private class gives, listed only under ``_core``, is not."""
    return any(p in inventory and not is_private(inventory[p]) for p in name.paths)


def test_every_public_name_has_an_entry_in_the_site(inventory):
    missing = sorted(n.shown for n in NAMES.values() if not documented(n, inventory))
    assert not missing, "\n".join(missing)
