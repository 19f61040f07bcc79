"""A griffe extension: the API reference reads the source, but some of the public API
is made when the package is imported, and this hands that part to it.

- A class a module lists in ``__all__`` that its source does not define gets an
  entry with its docstring and constructor signature.
- An object whose source gives no docstring gets the one it has at run time.

mkdocs.yml loads it for the mkdocstrings handler; ``tests/test_api_reference.py``
builds the site and checks that every public name has its entry.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import inspect
from pathlib import Path
from typing import Any

import griffe

PACKAGE = "motionforce"


def _runtime_doc(value: Any) -> str | None:
    """``value``'s own docstring, or None where it has none (a dataclass without one
    gets its signature as ``__doc__``, which is no documentation)."""
    doc = getattr(value, "__doc__", None)
    if not isinstance(doc, str) or not doc.strip():
        return None
    if inspect.isclass(value) and dataclasses.is_dataclass(value):
        if doc.startswith(f"{value.__name__}("):
            return None
    return inspect.cleandoc(doc)


def _docstring(text: str, parent: griffe.Object, loader: griffe.GriffeLoader) -> griffe.Docstring:
    return griffe.Docstring(
        text,
        parent=parent,
        parser=loader.docstring_parser,
        parser_options=loader.docstring_options,
    )


def _parameter_kind(kind: inspect._ParameterKind) -> griffe.ParameterKind:
    return griffe.ParameterKind(kind.description)


def _dataclass_defaults(value: type) -> dict[str, str]:
    """A dataclass's defaults made by factories, as their values' reprs (the
    signature alone shows ``<factory>``)."""
    if not dataclasses.is_dataclass(value):
        return {}
    return {
        f.name: repr(f.default_factory())
        for f in dataclasses.fields(value)
        if f.default_factory is not dataclasses.MISSING
    }


def _class(value: type, loader: griffe.GriffeLoader) -> griffe.Class:
    """A griffe class for a class made at run time: its docstring and ``__init__``."""
    cls = griffe.Class(value.__name__)
    if doc := _runtime_doc(value):
        cls.docstring = _docstring(doc, cls, loader)
    if dataclasses.is_dataclass(value):
        cls.labels.add("dataclass")
    with contextlib.suppress(TypeError, ValueError):
        signature = inspect.signature(value)
        defaults = _dataclass_defaults(value)
        parameters = [griffe.Parameter("self", kind=griffe.ParameterKind.positional_or_keyword)]
        for p in signature.parameters.values():
            annotation = p.annotation
            if annotation is not inspect.Parameter.empty and not isinstance(annotation, str):
                annotation = getattr(annotation, "__name__", None) or repr(annotation)
            parameters.append(
                griffe.Parameter(
                    p.name,
                    annotation=None if annotation is inspect.Parameter.empty else annotation,
                    kind=_parameter_kind(p.kind),
                    default=defaults.get(p.name)
                    or (None if p.default is inspect.Parameter.empty else repr(p.default)),
                )
            )
        cls.set_member(
            "__init__", griffe.Function("__init__", parameters=griffe.Parameters(*parameters))
        )
    _methods(cls, value, loader)
    return cls


def _methods(cls: griffe.Class, value: type, loader: griffe.GriffeLoader) -> None:
    """The public methods and properties the package's source gives a class made at
    run time (through a base class it defines), each with its docstring."""
    for name in dir(value):
        if name.startswith("_"):
            continue
        attr = inspect.getattr_static(value, name, None)
        function = attr.fget if isinstance(attr, property) else attr
        if not inspect.isfunction(function) or not function.__module__.startswith(PACKAGE):
            continue
        member: griffe.Object
        if isinstance(attr, property):
            member = griffe.Attribute(name)
            member.labels.add("property")
        else:
            with contextlib.suppress(TypeError, ValueError):
                signature = inspect.signature(function)
            member = griffe.Function(
                name,
                parameters=griffe.Parameters(
                    *(
                        griffe.Parameter(p.name, kind=_parameter_kind(p.kind))
                        for p in signature.parameters.values()
                    )
                ),
            )
        if doc := _runtime_doc(function):
            member.docstring = _docstring(doc, member, loader)
        cls.set_member(name, member)


def _fill_docstrings(obj: griffe.Object, value: Any, loader: griffe.GriffeLoader) -> None:
    """Gives ``obj`` and its members, where their source has no docstring, the one
    their run-time counterpart ``value`` has."""
    if obj.docstring is None and (doc := _runtime_doc(value)):
        obj.docstring = _docstring(doc, obj, loader)
    if not isinstance(obj, griffe.Class):
        return
    for name, member in obj.members.items():
        if member.is_alias or name.startswith("__"):
            continue
        attr = inspect.getattr_static(value, name, None)
        if isinstance(attr, (classmethod, staticmethod)):
            attr = attr.__func__
        if attr is not None and not member.is_attribute:
            _fill_docstrings(member, attr, loader)  # type: ignore[arg-type]


def _core_constants_docs(pkg: griffe.Module, loader: griffe.GriffeLoader) -> None:
    """The compiled core's constants with the docstrings its stub ``_core.pyi`` gives.
    griffe may inspect the built module (merging the stub's types into it), which
    hands a constant its type's docstring (``int``'s) over the stub's."""
    core = pkg.members.get("_core")
    stub = Path(str(pkg.filepath)).parent / "_core.pyi"
    if core is None or core.is_alias or core.filepath == stub or not stub.exists():
        return
    stubs = griffe.visit(
        "_core",
        filepath=stub,
        code=stub.read_text(encoding="utf-8"),
        docstring_parser=loader.docstring_parser,
        docstring_options=loader.docstring_options,
    )
    runtime = importlib.import_module(core.path)
    for name, member in core.members.items():
        if member.is_alias or not member.is_attribute or member.docstring is None:
            continue
        if member.docstring.value == _runtime_doc(type(getattr(runtime, name, None))):
            declared = stubs.members.get(name)
            text = declared.docstring.value if declared and declared.docstring else None
            member.docstring = _docstring(text, member, loader) if text else None


class RuntimeDocs(griffe.Extension):
    """Adds what the package makes at import time to what griffe read from its source."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        if pkg.name != PACKAGE:
            return
        _core_constants_docs(pkg, loader)
        for module in [pkg, *pkg.modules.values()]:
            if module.is_alias or (module.name.startswith("_") and module.name != "_core"):
                continue
            try:
                runtime = importlib.import_module(module.path)
            except ImportError:
                continue  # an optional dependency missing: its source is all there is
            for name in getattr(runtime, "__all__", ()):
                value = getattr(runtime, name, None)
                if name not in module.members and inspect.isclass(value):
                    module.set_member(name, _class(value, loader))
            for name, member in module.members.items():
                if member.is_alias or member.is_module or name.startswith("_"):
                    continue
                if (value := getattr(runtime, name, None)) is not None:
                    _fill_docstrings(member, value, loader)  # type: ignore[arg-type]
