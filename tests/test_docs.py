"""The documentation: every relative link resolves inside the repository, every
page is in the site's navigation, the generated configuration reference covers
every key with its default, and the pages hold no history."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import re
import sys
import typing
import unicodedata
from pathlib import Path
from typing import Any

import pytest

from motionforce.config import PLANT_SCHEMAS, Config, ControllerModel, Schedule

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.rglob("*.md"))
TEXTS = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *PAGES]

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def load_hook(name: str) -> Any:
    spec = importlib.util.spec_from_file_location(name, DOCS / "hooks" / f"{name}.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def strip_code(text: str) -> str:
    """The text without its fenced blocks and code spans (which hold no links)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def relative_links(path: Path) -> list[str]:
    links = LINK.findall(strip_code(path.read_text(encoding="utf-8")))
    return [link for link in links if not re.match(r"[a-z]+:", link) and not link.startswith("#")]


def test_pages_have_links_to_check():
    assert len(PAGES) > 20 and sum(len(relative_links(p)) for p in TEXTS) > 100


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves_in_the_repository(path):
    broken = []
    for link in relative_links(path):
        target = (path.parent / link.split("#", 1)[0]).resolve()
        if not target.is_relative_to(ROOT) or not target.exists():
            broken.append(link)
    assert not broken, broken


SNIPPET = re.compile(r'^--8<-- "([^":]+)(?::[\w-]+)?"$', re.M)
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def page_text(path: Path) -> str:
    """A page as the site builds it: its snippets included, its generated
    references (the configuration's, the signals') expanded."""
    text = path.read_text(encoding="utf-8")
    text = SNIPPET.sub(lambda m: (ROOT / m[1]).read_text(encoding="utf-8"), text)
    return str(load_hook("config_reference").on_page_markdown(text))


def slug(heading: str) -> str:
    """A heading's anchor as Python-Markdown's toc makes it (GitHub's agrees for
    the headings these pages have): the text of code spans and links, without
    punctuation, lower case, runs of spaces and hyphens one hyphen."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.replace("`", ""))
    text = unicodedata.normalize("NFKD", text)
    text = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"[-\s]+", "-", text)


def anchors(path: Path) -> set[str]:
    """The anchors of a page's headings; a repeated heading's also with ``_1``,
    ``_2``... (Python-Markdown) and ``-1``, ``-2``... (GitHub)."""
    text = re.sub(r"^```.*?^```", "", page_text(path), flags=re.S | re.M)
    out: set[str] = set()
    for heading in HEADING.findall(text):
        base = slug(heading)
        n = 0
        while (name := base if n == 0 else f"{base}_{n}") in out:
            n += 1
        out |= {name, name.replace("_", "-")}
    return out


def test_slugs_are_the_sites():
    assert slug("Limits, and what it never returns") == "limits-and-what-it-never-returns"
    assert slug('`kind = "urdf"`') == "kind-urdf"
    assert slug("Section V-A: the arm on a circle") == "section-v-a-the-arm-on-a-circle"


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_anchor_is_a_heading_of_its_page(path):
    broken = []
    for link in LINK.findall(strip_code(page_text(path))):
        if re.match(r"[a-z]+:", link) or "#" not in link:
            continue
        file, _, anchor = link.partition("#")
        target = (path.parent / file).resolve() if file else path
        if target.suffix == ".md" and target.exists() and anchor not in anchors(target):
            broken.append(link)
    assert not broken, broken


# A section named in prose: the README's "Quick start in Python", docs/theory.md,
# "The stiffness ratio", conventions.md's "...", "Soft constraints" below.
SECTION_NAMED = re.compile(
    r"""(?:the\s+(?P<readme>README)'s|(?P<file>[\w./-]+\.md)(?:,|'s))\s+"(?P<title>[^"]+)\""""
    r"""|"(?P<here>[^"]+)"\s+(?:below|above)"""
)
SOURCES = sorted([*(ROOT / "python").rglob("*.py"), *(ROOT / "rust").rglob("*.rs")])


def prose(path: Path) -> str:
    """A file's text as one line of words, comment markers dropped (a section
    named in a doc comment may be split across its lines)."""
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".rs":
        text = re.sub(r"^\s*//[/!]?", "", text, flags=re.M)
    return " ".join(text.split())


def cited_page(path: Path, name: str) -> Path | None:
    """The page a citation names: beside the citing file, from the repository's
    top (docs/theory.md) or inside docs/ (theory.md)."""
    for base in (path.parent, ROOT, DOCS):
        if (base / name).is_file():
            return (base / name).resolve()
    return None


def test_prose_names_sections_to_check():
    assert sum(len(SECTION_NAMED.findall(prose(p))) for p in [*TEXTS, *SOURCES]) >= 5


@pytest.mark.parametrize("path", [*TEXTS, *SOURCES], ids=lambda p: str(p.relative_to(ROOT)))
def test_every_section_named_in_prose_exists(path):
    broken = []
    for m in SECTION_NAMED.finditer(prose(path)):
        if m["here"]:
            if path.suffix != ".md":
                continue
            target, title = path, m["here"]
        else:
            target = ROOT / "README.md" if m["readme"] else cited_page(path, m["file"])
            title = m["title"]
        if target is None or slug(title) not in anchors(target):
            broken.append(m[0])
    assert not broken, broken


def nav_pages(node: Any) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, list):
        return [page for item in node for page in nav_pages(item)]
    if isinstance(node, dict):
        return [page for value in node.values() for page in nav_pages(value)]
    return []


def test_every_page_is_in_the_navigation():
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    listed = set(re.findall(r":\s*([\w/.-]+\.md)\s*$", text, re.M))
    pages = {str(p.relative_to(DOCS)) for p in PAGES}
    assert pages - listed == set() and listed - pages == set()


HISTORY = re.compile(
    r"\b(rounds?|sessions?|spells?)\b"  # words of a lab notebook
    r"|\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b"  # commit hashes
    r"|DESIGN\.md|shared/paper|/work/",  # files users do not have
    re.I,
)


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_pages_describe_what_is(path):
    text = path.read_text(encoding="utf-8")
    assert [m[0] for m in HISTORY.finditer(text)] == []


def test_citation_names_this_version():
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    cff = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    version = re.search(r'^version = "([^"]+)"$', pyproject, re.M)
    assert version and re.search(rf"^version: {re.escape(version[1])}$", cff, re.M)
    assert re.search(r"^license: MIT$", cff, re.M)


# -- the configuration reference --------------------------------------------------


def rows(markdown: str) -> dict[str, list[dict[str, str]]]:
    """The reference's table rows by the heading above them: key, default, unit."""
    out: dict[str, list[dict[str, str]]] = {}
    heading = ""
    for line in markdown.splitlines():
        if line.startswith("#"):
            heading = line.lstrip("# ").strip()
            out[heading] = []
        elif m := re.match(r"^\| `([\w]+)` \| [^|]+ \| (.+?) \| ([^|]*) \| ", line):
            out[heading].append({"key": m[1], "default": m[2], "unit": m[3].strip()})
    return out


def default_of(cell: str) -> Any:
    assert cell.startswith("`") and cell.endswith("`"), cell
    return json.loads(cell[1:-1])


def expected_sections() -> dict[str, tuple[type, Any]]:
    cfg = Config()
    return {
        "Top level": (Config, cfg),
        "`[controller]`": (type(cfg.controller), cfg.controller),
        "`[controller.model]`": (ControllerModel, ControllerModel()),
        "`[controller.delta]` and `[controller.sigma]`": (Schedule, Schedule()),
        "`[reference]`": (type(cfg.reference), cfg.reference),
        "`[disturbance]`": (type(cfg.disturbance), cfg.disturbance),
    }


def test_reference_lists_every_key_with_its_default():
    table = rows(load_hook("config_reference").reference())
    for heading, (cls, instance) in expected_sections().items():
        hints = typing.get_type_hints(cls)
        got = {row["key"]: row for row in table[heading]}
        keys = [f.name for f in dataclasses.fields(cls)]
        if cls is Config:  # its tables have sections of their own, checked here too
            keys = [k for k in keys if k != "plant" and not dataclasses.is_dataclass(hints[k])]
        assert sorted(got) == sorted(keys), heading
        for key in keys:
            if hints[key] in (Schedule, ControllerModel):
                continue  # delta, sigma and model: sections of their own
            assert default_of(got[key]["default"]) == getattr(instance, key), key


def test_reference_lists_every_plant_key_with_its_default():
    table = rows(load_hook("config_reference").reference())
    for kind, schema in PLANT_SCHEMAS.items():
        if kind == "python":
            assert f'`kind = "{kind}"`' not in table
            continue
        got = {row["key"]: row for row in table[f'`kind = "{kind}"`']}
        assert default_of(got["kind"]["default"]) == kind
        for f in schema["table"]["fields"]:
            assert default_of(got[f["name"]]["default"]) == f["default"], (kind, f["name"])


def test_reference_units_are_the_stated_ones():
    hook = load_hook("config_reference")
    table = rows(hook.reference())
    units = {row["key"]: row["unit"] for row in table["Top level"]}
    assert units["duration"] == "s" and units["dt"] == "s" and units["record_every"] == ""
    units = {row["key"]: row["unit"] for row in table["`[controller]`"]}
    assert units["K"] == "N m s/rad" and units["rho"] == "1/s"
    assert units["bounds"] == "kg m^2, kg m^2/s, kg m^2, N m, N m"
    assert hook.unit("a count (10 of them). Default 10.") == ""


# -- the install sizes --------------------------------------------------------------


def test_getting_started_gives_the_measured_size_of_every_extra():
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"][
        "optional-dependencies"
    ]
    text = (DOCS / "getting-started.md").read_text(encoding="utf-8")
    assert "python tools/extra_sizes.py" in text
    rows = dict(re.findall(r"^\| `\[([\w-]+)\]` adds \| (\d+) \|", text, re.M))
    assert sorted(rows) == sorted(extras)
    assert re.search(r"^\| `pip install \.`: the dependencies \| \d+ \|", text, re.M)


def test_the_size_tool_follows_requirements_extras_and_markers():
    sys.path.insert(0, str(ROOT / "tools"))
    from extra_sizes import closure

    missing: set[str] = set()
    assert {"pytest", "pluggy", "iniconfig"} <= closure(["pytest>=8"], missing)
    # a marker false here pulls in nothing; an extra of a requirement pulls in its own
    assert closure(['numpy; python_version < "3"'], missing) == set()
    assert closure(["no-such-distribution-here"], missing) == set()
    assert "no-such-distribution-here" in missing
    pytest.importorskip("distributed")
    assert "distributed" in closure(["dask[distributed]"], missing)
    assert "distributed" not in closure(["dask"], missing)
