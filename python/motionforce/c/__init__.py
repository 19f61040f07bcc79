"""The controller's C library, installed inside the package: ``libmotionforce_c.so``
(the C interface of ``include/motionforce.h``, without Python), its header, a CMake
package (``find_package(motionforce CONFIG)`` gives the target ``motionforce::motionforce``)
and a pkg-config file. The command line prints the paths and flags a build needs::

    cc main.c $(python -m motionforce.c --include --libs) -o main
    cmake -S . -B build -Dmotionforce_DIR="$(python -m motionforce.c --cmake-dir)"

The link flags and the CMake target carry an rpath to the library's folder
(:func:`library_dir`): a program finds the library there at run time, and keeps
running after the package is reinstalled at the same place.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import FileError

__all__ = [
    "LIBRARY",
    "cflags",
    "cmake_dir",
    "include_dir",
    "libs",
    "library",
    "library_dir",
    "pkgconfig_dir",
]

LIBRARY = "libmotionforce_c.so"
"""The shared library's file name (and its SONAME); link with ``-lmotionforce_c``."""

_HERE = Path(__file__).resolve().parent


def _present(path: Path) -> Path:
    if not path.exists():
        raise FileError.at(
            path,
            "not installed: this motionforce was built without its C library "
            "(pip install . builds it)",
        )
    return path


def library() -> Path:
    """The path of ``libmotionforce_c.so``; raises ``FileError`` where it is not
    installed."""
    return _present(_HERE / "lib" / LIBRARY)


def library_dir() -> Path:
    """The folder of ``libmotionforce_c.so`` (``-L`` and the rpath)."""
    return library().parent


def include_dir() -> Path:
    """The folder of ``motionforce.h`` (``-I``)."""
    return _present(_HERE / "include" / "motionforce.h").parent


def cmake_dir() -> Path:
    """The folder of ``motionforceConfig.cmake``, for ``-Dmotionforce_DIR=``."""
    library()
    return _present(_HERE / "lib" / "cmake" / "motionforce" / "motionforceConfig.cmake").parent


def pkgconfig_dir() -> Path:
    """The folder of ``motionforce.pc``, for ``PKG_CONFIG_PATH``."""
    library()
    return _present(_HERE / "lib" / "pkgconfig" / "motionforce.pc").parent


def cflags() -> str:
    """The compiler's flags: ``-I`` and the header's folder."""
    return f"-I{include_dir()}"


def libs() -> str:
    """The linker's flags: ``-L``, the rpath and ``-lmotionforce_c``."""
    folder = library_dir()
    return f"-L{folder} -Wl,-rpath,{folder} -lmotionforce_c"
