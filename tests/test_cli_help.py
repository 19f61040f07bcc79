"""The command line's help: every command listed with a line of its own, each
option's default shown, no markup leaked from docstrings, and the version."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import pytest

import motionforce as mf
from motionforce.cli import COMMANDS, _parser, main

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def help_text(capsys, *argv: str) -> str:
    assert main([*argv, "--help"]) == 0
    return capsys.readouterr().out


def subparsers() -> dict[str, argparse.ArgumentParser]:
    (action,) = [a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(action.choices)


def test_main_help_lists_every_command_with_a_description(capsys):
    text = help_text(capsys)
    assert set(subparsers()) == set(COMMANDS)
    for name in COMMANDS:
        # the command, then its description on the same line
        assert re.search(rf"^ {{2,}}{name} +\w.+$", text, re.M), (name, text)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_each_command_help_shows_its_defaults(capsys, name):
    text = " ".join(help_text(capsys, name).split())  # argparse wraps long lines
    for action in subparsers()[name]._actions:
        if action.default is None or action.default is False or not action.option_strings:
            continue
        if action.default == argparse.SUPPRESS:
            continue
        assert f"(default: {action.default})" in text, (name, action.dest, text)


def test_the_defaults_shown_are_the_ones_used(capsys):
    # the figures the help states, against the parsed namespace (and the docs)
    rt = " ".join(help_text(capsys, "realtime").split())
    assert "(default: 1000.0)" in rt and "(default: 5.0)" in rt
    args = _parser().parse_args(["realtime", "paper-holonomic"])
    assert (args.rate, args.duration) == (1000.0, 5.0)
    bd = " ".join(help_text(capsys, "bounds").split())
    for shown in ("(default: 2000)", "(default: 1.2)", "(default: 0)"):
        assert shown in bd
    # the region's defaults come from the model: its URDF's limits, else pi and 1
    assert "default: a URDF's velocity limits, else 1" in bd
    assert "default: a URDF's joint limits, else pi" in bd
    args = _parser().parse_args(["bounds", "paper-holonomic"])
    assert (args.ranges, args.velocity) == (None, None)
    assert (args.samples, args.safety, args.seed) == (2000, 1.2, 0)


@pytest.mark.parametrize("argv", [(), *[(name,) for name in sorted(COMMANDS)]])
def test_help_has_no_markup(capsys, argv):
    text = help_text(capsys, *argv)
    for markup in ("`", ":class:", ":func:", "**", "](", ".. "):
        assert markup not in text, (argv, markup)


def test_version(capsys):
    with open(ROOT / "pyproject.toml", "rb") as f:
        version = tomllib.load(f)["project"]["version"]
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"motionforce {version}"
    assert mf.__version__ == version
