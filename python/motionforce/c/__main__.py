"""``python -m motionforce.c FLAG...``: the paths and flags of the C library, on one
line, in the order asked (see :mod:`motionforce.c`). An unknown flag, or a library
that is not installed, prints one line and exits with status 2."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

from ..errors import MotionForceError
from . import cflags, cmake_dir, include_dir, library_dir, libs, pkgconfig_dir

_FLAGS: dict[str, tuple[Callable[[], object], str]] = {
    "--include": (cflags, "the compiler's -I flag (the same as --cflags)"),
    "--cflags": (cflags, "the compiler's -I flag"),
    "--libs": (libs, "the linker's flags: -L, the rpath, -lmotionforce_c"),
    "--include-dir": (include_dir, "the folder of motionforce.h"),
    "--lib-dir": (library_dir, "the folder of libmotionforce_c.so"),
    "--cmake-dir": (cmake_dir, "the folder of motionforceConfig.cmake (motionforce_DIR)"),
    "--pkgconfig-dir": (pkgconfig_dir, "the folder of motionforce.pc (PKG_CONFIG_PATH)"),
}

_USAGE = "usage: python -m motionforce.c FLAG...\n\n" + "\n".join(
    f"  {flag:<16} {what}" for flag, (_, what) in _FLAGS.items()
)


def main(argv: Sequence[str] | None = None) -> int:
    """Prints what the flags of ``argv`` (default ``sys.argv[1:]``) ask for; returns
    the exit status: 0, or 2 for an error."""
    args = list(sys.argv[1:] if argv is None else argv)
    if args and all(a in ("-h", "--help") for a in args):
        print(_USAGE)
        return 0
    if not args:
        print("motionforce.c: give one of " + ", ".join(_FLAGS), file=sys.stderr)
        return 2
    unknown = [a for a in args if a not in _FLAGS]
    if unknown:
        print(
            f"motionforce.c: unknown flag {unknown[0]!r}; the flags are " + ", ".join(_FLAGS),
            file=sys.stderr,
        )
        return 2
    try:
        print(" ".join(str(_FLAGS[a][0]()) for a in args))
    except MotionForceError as err:
        print(f"motionforce.c: error: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
