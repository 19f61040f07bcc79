"""The TOML reader (the core's, ``rust/toml_text.rs``) against Python's own
(tomllib, kept here only as an independent oracle): the same values on
generated configurations and on random texts, the line of every key as the
writer of the text knows it, and the limits that keep it fast."""

from __future__ import annotations

import ctypes
import datetime
import math
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import motionforce as mf
from motionforce import _core
from motionforce.config import MAX_DEPTH, MAX_KEY_PARTS, locate, parse_assignment

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def canonical(value, order: bool = True):
    """``value`` with every number tagged by its type (so that 1, 1.0 and True
    differ), NaN made equal to itself and, if ``order``, each table's order of
    keys made part of it."""
    if isinstance(value, dict):
        return {k: canonical(v, order) for k, v in value.items()}, list(value) if order else None
    if isinstance(value, list):
        return [canonical(v, order) for v in value]
    if isinstance(value, float):
        return ("float", "nan" if math.isnan(value) else repr(value))
    return (type(value).__name__, value)


def has_datetime(value) -> bool:
    if isinstance(value, dict):
        return any(has_datetime(v) for v in value.values())
    if isinstance(value, list):
        return any(has_datetime(v) for v in value)
    return isinstance(value, (datetime.date, datetime.time))


# -- generated configurations, written by a writer that knows its lines -------

bare_keys = st.from_regex(r"[A-Za-z_][A-Za-z0-9_-]{0,8}", fullmatch=True)
quoted_keys = st.text(
    st.characters(min_codepoint=32, max_codepoint=0x2FF, exclude_characters='"\\\x7f'),
    max_size=6,
)
keys = st.one_of(bare_keys, quoted_keys)

scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(st.characters(exclude_categories=("Cs",)), max_size=12),
)


def key_text(key: str) -> str:
    bare = key and all(c.isascii() and (c.isalnum() or c in "_-") for c in key)
    return key if bare else '"' + key + '"'


def string_text(s: str) -> str:
    out = []
    for c in s:
        if c in '"\\':
            out.append("\\" + c)
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def scalar_text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v) if ("e" in repr(v) or "." in repr(v)) else repr(v) + ".0"
    return string_text(v)


def inline_text(v) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key_text(k)} = {inline_text(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(inline_text(x) for x in v) + "]"
    return scalar_text(v)


leaves = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(keys, inner, min_size=1, max_size=3)
    ),
    max_leaves=8,
)

documents = st.recursive(
    st.dictionaries(keys, leaves, max_size=4),
    lambda inner: st.dictionaries(
        keys,
        st.one_of(leaves, inner, st.lists(inner.filter(bool), min_size=1, max_size=3)),
        max_size=4,
    ),
    max_leaves=12,
)


class Writer:
    """Writes a document as TOML in one of several styles, keeping the line of
    every key and list element it writes."""

    def __init__(self, draw):
        self.draw = draw
        self.out: list[str] = []
        self.lines: dict[str, int] = {}

    def emit(self, text: str) -> int:
        self.out.append(text)
        return len(self.out)

    def note(self, path: str, line: int) -> None:
        self.lines.setdefault(path, line)

    def value_lines(self, path: str, value, line: int) -> None:
        """Every path inside a value written on one line."""
        self.note(path, line)
        if isinstance(value, dict):
            for k, v in value.items():
                self.value_lines(f"{path}.{k}", v, line)
        elif isinstance(value, list):
            for i, v in enumerate(value):
                self.value_lines(f"{path}[{i}]", v, line)

    def table(self, table: dict, names: list[str], prefix: str | None) -> None:
        """The keys of ``table`` (at the path ``prefix``, under the header of
        key parts ``names``; ``None`` for the document); sub-tables inline, as
        dotted keys, or under their own headers after the keys."""
        later = []
        for k, v in table.items():
            path = k if prefix is None else f"{prefix}.{k}"
            is_table = isinstance(v, dict) and v
            is_aot = isinstance(v, list) and v and all(isinstance(x, dict) for x in v)
            style = self.draw(st.sampled_from(["inline", "later", "dotted"]))
            flat = is_table and all(not isinstance(x, dict) for x in v.values())
            if (is_table or is_aot) and style == "later":
                later.append((k, v))
            elif flat and style == "dotted":
                for kk, vv in v.items():
                    line = self.emit(f"{key_text(k)}.{key_text(kk)} = {inline_text(vv)}")
                    self.note(path, line)
                    self.value_lines(f"{path}.{kk}", vv, line)
            elif isinstance(v, list) and v and self.draw(st.booleans()):
                # a list over several lines, one element a line
                self.note(path, self.emit(f"{key_text(k)} = ["))
                for i, x in enumerate(v):
                    self.value_lines(f"{path}[{i}]", x, self.emit(f"  {inline_text(x)},"))
                self.emit("]")
            else:
                self.value_lines(path, v, self.emit(f"{key_text(k)} = {inline_text(v)}"))
        for k, v in later:
            sub = [*names, k]
            name = ".".join(key_text(p) for p in sub)
            path = k if prefix is None else f"{prefix}.{k}"
            if isinstance(v, dict):
                self.note(path, self.emit(f"[{name}]"))
                self.table(v, sub, path)
            else:
                for i, item in enumerate(v):
                    line = self.emit(f"[[{name}]]")
                    self.note(path, line)
                    self.note(f"{path}[{i}]", line)
                    self.table(item, sub, f"{path}[{i}]")


def plain_keys(value) -> bool:
    """Whether no key holds a dot or a bracket (which would make paths ambiguous)."""
    if isinstance(value, dict):
        return all(not set(k) & set(".[]") and plain_keys(v) for k, v in value.items())
    if isinstance(value, list):
        return all(plain_keys(v) for v in value)
    return True


def written(draw, doc):
    w = Writer(draw)
    w.table(doc, [], None)
    return "\n".join(w.out) + "\n", w.lines


@st.composite
def texts(draw):
    doc = draw(documents)
    text, lines = written(draw, doc)
    return doc, text, lines


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(texts())
def test_generated_documents_read_as_tomllib_reads_them(case):
    doc, text, lines = case
    expected = tomllib.loads(text)
    assert canonical(expected, False) == canonical(doc, False), text  # the writer is right
    assert canonical(_core.toml_loads(text)) == canonical(expected), text
    # every key and element is found on the line it was written on
    if plain_keys(doc):
        for path, line in lines.items():
            assert locate(text, path) == line, (path, line, text)


# -- random texts --------------------------------------------------------------

pieces = st.sampled_from(
    [
        "a", "b", "c", " ", "=", "\n", "[", "]", "{", "}", ".", ",", "'", '"', '"""', "'''",
        "#", "1", "0", "-", "+", "_", "e", "x", "o", "inf", "nan", "true", "false", "\\",
        "\\u00e9", "é", "\t", "1979-05-27", "T", "07:32:00", "Z", ":", "\r\n", "0x", "1e400",
    ]
)  # fmt: skip


# lines of key = value with values of random tokens, so that many texts are TOML
value_tokens = st.sampled_from(
    [
        "1", "-0.5e3", "+inf", "nan", "1_000", "0x1F", "0o17", "0b101", "true", "1979-05-27",
        "07:32:00", r'"é\u00e9\t\""', r"'lit\'", '"""\nx\\\n  y"""', "'''a\nb'''", "[", "]",
        ",", "{", "}", "a = ", "b.c = ", '"k" = ', " ", "\n", "# c\n",
    ]
)  # fmt: skip
lines = st.one_of(
    st.lists(pieces, max_size=8).map("".join),
    st.tuples(
        st.sampled_from(["a", "b", "c.d", '"é"', "'x y'", "a-b", '""']),
        st.lists(value_tokens, min_size=1, max_size=10).map("".join),
    ).map(" = ".join),
    st.sampled_from(["[t]", "[t.u]", "[[r]]", '["q"."p"]']),
)


@settings(max_examples=2000, deadline=None, derandomize=True)
@given(st.one_of(st.lists(pieces, max_size=40).map("".join), st.lists(lines).map("\n".join)))
def test_random_texts_are_read_as_tomllib_reads_them_or_refused_cleanly(text):
    try:
        expected = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        expected = None
    try:
        got = _core.toml_loads(text)
    except mf.ConfigError as err:
        got = err
    if expected is None:
        return  # TOML 1.1 reads a few texts TOML 1.0 does not; refusals are fine
    if has_datetime(expected):
        assert isinstance(got, mf.ConfigError) and "date-time" in str(got), (text, got)
        return
    assert not isinstance(got, mf.ConfigError), (text, got)
    assert canonical(got) == canonical(expected), text


# -- numbers, strings, refusals ------------------------------------------------


def test_numbers_survive():
    got = _core.toml_loads(
        "a = 9223372036854775807\nb = -9223372036854775808\nc = inf\nd = -inf\ne = nan\n"
        "f = 18446744073709551616\ng = 0x7fff_ffff_ffff_ffff\nh = 5e-324\ni = 1e400\n"
    )
    assert got["a"] == 2**63 - 1 and got["b"] == -(2**63) and got["f"] == 2**64
    assert got["c"] == math.inf and got["d"] == -math.inf and math.isnan(got["e"])
    assert got["g"] == 2**63 - 1 and got["h"] == 5e-324 and got["i"] == math.inf
    assert all(type(got[k]) is int for k in "abfg")
    assert list(got) == list("abcdefghi")  # the text's order


def test_a_datetime_is_refused_naming_its_key():
    with pytest.raises(mf.ConfigError, match=r"^reference\.times\[1\]: a date-time.*line 3\)$"):
        mf.Config.from_toml("[reference]\nkind = 'table'\ntimes = [0, 1979-05-27]\n", "bad.toml")
    with pytest.raises(mf.ConfigError, match=r"^dt: a date-time"):
        parse_assignment("dt=07:32:00")


def test_syntax_errors_name_line_and_column():
    with pytest.raises(mf.ConfigError, match=r"^toml: bad.toml: line 2, column 5: ") as info:
        mf.Config.from_toml("dt = 1e-4\nx = @\n", "bad.toml")
    assert info.value.line == 2
    with pytest.raises(mf.ConfigError, match=r"^toml: bad.toml: line 3, column 1: duplicate key"):
        mf.Config.from_toml("[controller]\nlaw = 'pd'\nlaw = 'pd'\n", "bad.toml")


def nest(n: int, open_: str = "[", close: str = "]", inner: str = "") -> str:
    return open_ * n + inner + close * n


def parts(n: int) -> str:
    return ".".join("a" * n)


DEEP = f"nested more than {MAX_DEPTH} deep"
LONG = f"a key of more than {MAX_KEY_PARTS} dotted parts"


@pytest.mark.parametrize(
    ("within", "beyond", "message"),
    [
        (f"a = {nest(32)}", f"a = {nest(33)}", DEEP),
        (f"a = {nest(32, '{a = ', '}', '1')}", f"a = {nest(33, '{a = ', '}', '1')}", DEEP),
        # a table under a header nests as deep as the header has parts
        (f"[{parts(31)}]\nb = 1", f"[{parts(32)}]\nb = [1]", DEEP),
        (f"[{parts(32)}]\nb = 1", f"[{parts(33)}]\nb = 1", LONG),
        # an array of tables is an array and a table
        (f"[[{parts(31)}]]", f"[[{parts(32)}]]", DEEP),
        (f"x = {{{parts(32)} = 1}}", f"x = {{{parts(33)} = 1}}", LONG),
        ("a = " + "9" * 4300, "a = " + "9" * 4301, "an integer of more than 4300 digits"),
    ],
)
def test_limits_are_refused_with_their_line(within, beyond, message):
    assert _core.toml_loads(within)
    # the line where the limit is passed: the deepest value's, for tables
    line = 2 if "b = [1]" in beyond else 1
    where = rf"^toml: bad.toml: line {line}(, column \d+)?: "
    with pytest.raises(mf.ConfigError, match=rf"{where}{message}$"):
        mf.Config.from_toml(beyond, "bad.toml")


PATHOLOGICAL = {
    "open-arrays": "a = " + "[" * (2**20 - 4),
    "closed-arrays": "a = " + "[" * 500_000 + "]" * 500_000,
    "inline-tables": "a = " + "{a=" * 300_000,
    "dotted-key": "a." * 500_000 + "a = 1",
    "table-header": "[" + "a." * 500_000 + "a]",
    "quotes": '"' * (2**20 - 1),
    "many-keys": "".join(f"k{i} = {i}\n" for i in range(70_000)),
    "many-tables": "".join(f"[t{i}]\nx=1\n" for i in range(70_000)),
    "many-long-keys": "".join(f"{'a.' * 31}k{i} = 1\n" for i in range(14_000)),
    "many-long-headers": "".join(f"[{'a.' * 31}k{i}]\n" for i in range(14_000)),
    "wide-array": "a = [" + "[[1]]," * 170_000 + "]",
    "long-string": "a = '" + "x" * (2**20 - 6) + "'",
}


@pytest.mark.parametrize("name", sorted(PATHOLOGICAL))
def test_pathological_texts_of_1_mib_are_read_or_refused(name):
    text = PATHOLOGICAL[name]
    assert len(text.encode()) <= 2**20
    start = time.process_time()
    try:
        got = _core.toml_loads(text)
    except mf.ConfigError as err:
        got = err
    elapsed = time.process_time() - start
    print(f"{name}: {elapsed * 1e3:.1f} ms of CPU")  # a measurement, not a check
    assert isinstance(got, (dict, mf.ConfigError))
    # and a line is found in each, or none, without failing
    assert locate(text, "a[0][0]") in (None, 1)


# -- one text, one meaning: the C interface reads what Python reads -----------

_SCENARIOS = sorted((Path(mf.__file__).parent / "scenarios").glob("*.toml"))


class _Sizes(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in ("n", "m", "r", "c")]


def _c_library() -> ctypes.CDLL:
    """The C interface, from the extension module (the same library exports it)."""
    lib = ctypes.CDLL(_core.__file__)
    lib.mf_controller_new.restype = ctypes.c_void_p
    lib.mf_controller_new.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.mf_controller_free.argtypes = [ctypes.c_void_p]
    lib.mf_controller_sizes.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Sizes)]
    lib.mf_controller_period.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)]
    p, n = ctypes.POINTER(ctypes.c_double), ctypes.c_size_t
    lib.mf_controller_torque.argtypes = [ctypes.c_void_p, ctypes.c_double, p, n, p, n, p, n, p, n]
    return lib


def _c_torque(text: str, q: np.ndarray, qdot: np.ndarray) -> tuple[_Sizes, float, np.ndarray]:
    """The C interface's controller of ``text``: its sizes, period, and its
    torque at t = 0 for ``q``, ``qdot`` and no force; ConfigError with its message."""
    lib = _c_library()
    err = ctypes.create_string_buffer(4096)
    c = lib.mf_controller_new(text.encode(), err, len(err))
    if not c:
        raise mf.ConfigError(err.value.decode())
    try:
        sizes, period = _Sizes(), ctypes.c_double()
        assert lib.mf_controller_sizes(c, ctypes.byref(sizes)) == 0
        assert lib.mf_controller_period(c, ctypes.byref(period)) == 0
        q, qdot = (np.ascontiguousarray(v, dtype=np.float64) for v in (q, qdot))
        lam, tau = np.zeros(sizes.c), np.zeros(sizes.m)
        ptr = lambda a: a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))  # noqa: E731
        code = lib.mf_controller_torque(
            c, 0.0, ptr(q), len(q), ptr(qdot), len(qdot), ptr(lam), len(lam), ptr(tau), len(tau)
        )
        assert code >= 0, code
        return sizes, period.value, tau
    finally:
        lib.mf_controller_free(c)


def _same_meaning(text: str) -> None:
    """``text`` read by Python and by the C interface is one controller: the same
    sizes, period and torque at the initial state."""
    cfg = mf.Config.from_toml(text)
    q, qdot = np.asarray(cfg.plant.q0, dtype=float), np.asarray(cfg.plant.qdot0, dtype=float)
    sizes, period, tau = _c_torque(text, q, qdot)
    ctrl = mf.StandaloneController(cfg)
    assert period == ctrl.period
    want = ctrl.torque(0.0, q, qdot, np.zeros(sizes.c))
    assert tau.tobytes() == want.tobytes()


@pytest.fixture
def robots_for_c(monkeypatch):
    """``robot:NAME`` found by the C interface as by Python: its folder named in
    MOTIONFORCE_ROBOTS (which the C interface reads) where example-robot-data is
    installed."""
    from motionforce import robots

    try:
        monkeypatch.setenv(robots.ENV, str(robots.folder()))
    except mf.FileError:
        pytest.skip("example-robot-data is not installed")


@pytest.mark.parametrize("path", _SCENARIOS, ids=lambda p: p.stem)
def test_every_shipped_scenario_means_the_same_through_the_c_interface(path, robots_for_c):
    _same_meaning(path.read_text())


@pytest.mark.parametrize(
    "text",
    [
        # a plant table of no kind is the paper's arm
        "[plant]\nm1 = 1.5\nq0 = [1.0, 1.5707963267948966]\n",
        'duration = 2.0\n[controller]\nlaw = "robust"\nbounds = [1, 1, 1, 1, 1]\n',
        "[controller.delta]\nscale = 2.0\n",
        # a number for a list of numbers is a list of one
        "[controller]\nrho = 3\nK_I = 2\n[reference]\nlambda_d = 12\nomega = 0.5\n",
        # a byte order mark is no part of the text
        "\ufeffduration = 2.0\n",
    ],
)
def test_texts_python_accepts_the_core_accepts_with_the_same_meaning(text):
    _same_meaning(text)


def test_texts_python_refuses_the_core_refuses_with_the_same_reason():
    for text, reason in [
        ("", "empty, no key is set"),
        ("# only a comment\n", "empty, no key is set"),
        ("duration = 2.0\n" + "#" * _core.TOML_MAX_BYTES, "more than 1 MiB"),
    ]:
        with pytest.raises(mf.ConfigError, match=reason):
            mf.Config.from_toml(text)
        with pytest.raises(mf.ConfigError, match=rf"^toml: {reason}"):
            _c_torque(text, np.zeros(2), np.zeros(2))


def test_a_robot_file_is_found_through_the_environment_by_the_c_interface(
    robots_for_c, monkeypatch
):
    text = (_SCENARIOS[0].parent / "ur5-table.toml").read_text()
    _same_meaning(text)
    # a surface of no kind is a plane, for both
    plane = '[plant.surface]\nkind = "plane"\n'
    assert plane in text
    _same_meaning(text.replace(plane, "[plant.surface]\n"))
    monkeypatch.setenv("MOTIONFORCE_ROBOTS", "/nonexistent/robots")
    with pytest.raises(mf.ConfigError, match=r"^plant\.path: robot:ur5: MOTIONFORCE_ROBOTS = "):
        _c_torque(text, np.zeros(6), np.zeros(6))
