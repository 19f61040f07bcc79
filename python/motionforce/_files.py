"""Writing files atomically: a file is either its old self or its whole new self.

Every writer of the library (results, configurations, study tables, figures)
goes through :func:`atomic_open`, which writes a temporary file in the target's
folder and renames it over the target only once it is complete, so an
interrupted write (Ctrl-C, a full disk, a killed process) leaves the old file
intact.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from .errors import ConfigError, FileError, InputError

NAME_MAX = 255
"""The longest file name (bytes) where the system does not say."""

_TEMP_NAME = 100
"""The most bytes of the target's name in a temporary file's name (the rest of it,
``.`` + ``.`` + 8 random characters + ``.part``, takes 15 more)."""


def as_path(path: object, name: str = "path") -> Path:
    """``path`` (a ``str``, ``bytes`` or ``os.PathLike``) as a :class:`Path`;
    anything else, or a name with a null byte, raises :class:`InputError` naming
    the argument ``name``."""
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not isinstance(path, (str, os.PathLike)):
        raise InputError.at(
            name, f"expected a file path (a str or os.PathLike), got {type(path).__name__}"
        )
    try:
        out = Path(path)
    except TypeError:  # an os.PathLike whose __fspath__ gives neither str nor bytes
        raise InputError.at(name, f"{type(path).__name__} gives no file path") from None
    if "\0" in str(out):
        raise InputError.at(name, f"{str(out)!r} holds a null byte, which no file name can")
    return out


def name_max(folder: Path) -> int:
    """The longest file name (bytes) the file system under ``folder`` takes."""
    try:
        return int(os.pathconf(folder if folder.is_dir() else ".", "PC_NAME_MAX"))
    except (OSError, ValueError):
        return NAME_MAX


def check_name_length(path: Path, extra: str = "", why: str = "") -> None:
    """Raises :class:`FileError` naming ``path`` if its name, with ``extra`` added
    (``.partial``; ``why`` says what for), is longer than its file system takes."""
    length = len(os.fsencode(path.name)) + len(os.fsencode(extra))
    longest = name_max(path.parent)
    if length > longest:
        shown = f" with {extra} added ({why})" if extra else ""
        raise FileError.at(
            path, f"the file name is {length} bytes long{shown}; at most {longest} here"
        )


def _stat(path: Path) -> os.stat_result | None:
    """``path``'s status, ``None`` if there is no such file; :class:`FileError`
    naming it for a path the system refuses (a name too long, a loop of links)."""
    try:
        return path.stat()
    except (FileNotFoundError, NotADirectoryError):
        return None
    except OSError as exc:
        raise FileError.at(path, exc.strerror or str(exc)) from None


def open_for_reading(path: str | Path, what: str = "") -> IO[bytes]:
    """``path`` opened for reading in binary; :class:`FileError` naming it if it is
    missing, a directory (``what`` says what was expected there) or unreadable."""
    p = as_path(path)
    path = os.fsdecode(path) if isinstance(path, bytes) else path  # as errors show it
    # a FIFO or a device would block or never end: only regular files are read
    st = _stat(p)
    if st is not None and not stat.S_ISDIR(st.st_mode) and not stat.S_ISREG(st.st_mode):
        raise FileError.at(path, "not a regular file")
    try:
        # opened without blocking and checked again, so that a FIFO put in the
        # file's place after the check above is refused rather than waited on
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
        mode = os.fstat(fd).st_mode
        if stat.S_ISDIR(mode):
            os.close(fd)
            raise IsADirectoryError(path)
    except FileNotFoundError:
        raise FileError.at(path, "file not found") from None
    except IsADirectoryError:
        reason = f"is a directory, not {what}" if what else "is a directory"
        raise FileError.at(path, reason) from None
    except OSError as exc:
        raise FileError.at(path, exc.strerror or str(exc)) from None
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise FileError.at(path, "not a regular file")
    return os.fdopen(fd, "rb")


def read_text(path: str | Path, what: str = "", limit: int | None = None) -> str:
    """The UTF-8 text of the file ``path``; :class:`FileError` naming it if it is
    missing, a directory, unreadable or not UTF-8. A file of more than ``limit``
    bytes (a configuration or study file, which is a few kB) raises
    :class:`ConfigError` naming it, without being read past the limit."""
    as_path(path)
    path = os.fsdecode(path) if isinstance(path, bytes) else path  # as errors show it
    with open_for_reading(path, what) as f:
        try:
            data = f.read() if limit is None else f.read(limit + 1)
        except OSError as exc:  # a directory on some systems, a failing disk
            raise FileError.at(path, exc.strerror or str(exc)) from None
    if limit is not None and len(data) > limit:
        raise ConfigError.at("toml", f"{path}: {too_large(limit)}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError.at(
            path, f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None


def read_urdf(path: str | Path) -> bytes:
    """The bytes of the URDF file ``path``: a regular file of at most
    ``motionforce._core.URDF_MAX_BYTES`` (64 MiB; the core reads URDFs under the
    same rules), read no further than that. :class:`FileError` naming it
    otherwise."""
    import motionforce._core as _core

    limit = _core.URDF_MAX_BYTES
    with open_for_reading(path, "a URDF file") as f:
        try:
            data = f.read(limit + 1)
        except OSError as exc:
            raise FileError.at(path, exc.strerror or str(exc)) from None
    if len(data) > limit:
        raise FileError.at(path, f"more than {limit >> 20} MiB, the most a URDF file may have")
    return data


def too_large(limit: int) -> str:
    """What is wrong with a TOML text of more than ``limit`` bytes."""
    size = f"{limit // 2**20} MiB" if limit % 2**20 == 0 else f"{limit} bytes"
    return f"more than {size}, the most a configuration or study file may have"


def _new_file_mode(path: Path) -> int:
    """The permission bits the written file gets: the old file's, or what the
    umask leaves of rw-rw-rw- (what ``open(path, "w")`` would have given)."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def check_writable(path: str | Path, suffixes: tuple[str, ...] | None = None) -> Path:
    """Checks, before any work, that ``path`` can be written: its folder exists
    and is writable, it is not a directory, and (if ``suffixes`` is given) its
    extension is one of them. Raises :class:`FileError` naming the path."""
    if isinstance(path, str) and not path:
        raise FileError.at("''", "an empty path: give a file's name")
    path = as_path(path)
    check_name_length(path)
    st = _stat(path)
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise FileError.at(path, "is a directory")
    if st is not None and not stat.S_ISREG(st.st_mode):
        # renaming over a device or a FIFO would replace it with a file
        raise FileError.at(path, "not a regular file")
    if suffixes is not None and path.suffix.lower() not in suffixes:
        shown = path.suffix or "no extension"
        raise FileError.at(path, f"{shown}: the file name must end in {', '.join(suffixes)}")
    folder = path.parent
    st = _stat(folder)
    if st is None or not stat.S_ISDIR(st.st_mode):
        raise FileError.at(path, f"the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise FileError.at(path, f"the folder {str(folder)!r} is not writable")
    return path


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "wb", **kwargs: Any) -> Iterator[IO[Any]]:
    """Opens a temporary file beside ``path`` for writing (``mode`` ``"wb"`` or
    ``"w"``); when the block ends without an exception the file is flushed to disk
    and renamed over ``path`` in one step, else it is removed and ``path`` is left
    as it was. An ``OSError`` becomes a :class:`FileError` naming ``path``."""
    # through a symbolic link, the file it names is written, not the link replaced
    path = Path(os.path.realpath(as_path(path)))
    if "w" not in mode:
        raise ValueError(f"atomic_open writes; mode {mode!r}")
    st = _stat(path)
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise FileError.at(path, "not a regular file")
    # the temporary name stays short whatever the target's: a name of 250 bytes
    # is a valid target, its temporary file's name would not be
    stem = os.fsdecode(os.fsencode(path.name)[:_TEMP_NAME])
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{stem}.", suffix=".part")
    except OSError as exc:
        raise FileError.at(path, exc.strerror or str(exc)) from None
    try:
        with os.fdopen(fd, mode, **kwargs) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _new_file_mode(path))
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, FileError):
            raise FileError.at(path, exc.strerror or str(exc)) from exc
        raise
