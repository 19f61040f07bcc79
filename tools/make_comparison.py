"""Regenerates docs/comparison.md's tables and figures: runs each
``motionforce compare ...`` command of the page (a ``sh`` block) from the
repository's root, and puts what it printed in the ``text`` block under it (its
``--plot`` writes the figure the page shows).

    python tools/make_comparison.py                # every command of the page
    python tools/make_comparison.py ur5-table      # those whose scenario is named
    python tools/make_comparison.py "--payload 0"  # or which hold this text

Each command takes a few minutes on two cores; CI runs none of them
(tests/test_compare.py checks the page's commands parse and their figures exist).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "comparison.md"

BLOCK = re.compile(r"```sh\n(motionforce compare [^\n]*)\n```\n\n```text\n(.*?)```", re.S)
"""A command and the block of its output."""


def commands(text: str) -> list[tuple[str, str]]:
    """The page's (command, printed output) pairs, in order."""
    return [(m[1], m[2]) for m in BLOCK.finditer(text)]


def run(command: str) -> str:
    """What ``command`` prints, run here from the repository's root."""
    from motionforce.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(shlex.split(command)[1:])
    if code != 0:
        raise SystemExit(f"{command}: exit status {code}")
    return out.getvalue()


def main(names: list[str]) -> None:
    os.chdir(ROOT)
    text = PAGE.read_text(encoding="utf-8")

    def replace(m: re.Match[str]) -> str:
        command = m[1]
        words = shlex.split(command)
        if names and not any(n == words[2] or n in command for n in names):
            return m[0]
        print(command, file=sys.stderr)
        return f"```sh\n{command}\n```\n\n```text\n{run(command)}```"

    PAGE.write_text(BLOCK.sub(replace, text), encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1:])
