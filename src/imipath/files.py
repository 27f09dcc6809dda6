"""Generic file I/O: atomic writes, JSON objects, SHA-256 digests.

Atomic writes: readers never see a half-written file; a failed write loses nothing.

What happens at the destination depends on what is there (docs/conventions.md, "Writing files"):

- a regular file, or nothing: a temporary file beside it is written, flushed to disk and moved over
  it with ``os.replace``. A replaced file keeps its permission bits; a new file gets
  ``0o666 & ~umask``, like :func:`open`.
- a symbolic link: followed; its final target is written as above and the link stays a link.
- a character device or a FIFO (``/dev/null``, ``/dev/stdout``, a named pipe): written straight
  into, like a shell redirection; it is not replaced and not atomic.
- anything else (a folder, a block device, a socket): :class:`OSError`, nothing is touched.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import logging
import os
import stat
import tempfile
from collections.abc import Collection, Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from imipath.errors import ConfigError, ImipathError

logger = logging.getLogger(__name__)

_TMP_SUFFIX = ".tmp"
_TMP_RANDOM = 8
"""Characters :func:`tempfile.mkstemp` puts between the prefix and the suffix."""


@contextlib.contextmanager
def atomic_write(
    path: str | os.PathLike[str], mode: str = "w", **open_kwargs: Any
) -> Iterator[IO[Any]]:
    """Open ``path`` for writing so that it changes all at once, on success only.

    On an exception the temporary file is removed and ``path`` is left as it was.

    Args:
        path: the destination; its folder is created when missing (see the module docstring for
            links, devices and FIFOs).
        mode: ``"w"`` (text) or ``"wb"`` (binary).
        **open_kwargs: passed to :func:`open` (e.g. ``newline=""`` for CSV).

    Raises:
        OSError: the destination is a folder or another special file, or the write failed.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write supports modes 'w' and 'wb', got {mode!r}")
    dest = Path(os.path.realpath(path))
    try:
        st: os.stat_result | None = dest.stat()
    except FileNotFoundError:
        st = None
    if st is not None and (stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
        with open(dest, mode, **open_kwargs) as fh:
            yield fh
        return
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file"
        code = errno.EISDIR if stat.S_ISDIR(st.st_mode) else errno.EINVAL
        raise OSError(code, f"cannot write there: it is {kind}", str(path))
    dest.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, tmp = tempfile.mkstemp(dir=dest.parent, prefix=_tmp_prefix(dest), suffix=_TMP_SUFFIX)
    except OSError as exc:  # a read-only folder: name the destination, not the temporary
        raise OSError(exc.errno, exc.strerror, str(path)) from exc
    try:
        os.fchmod(fd, stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask())
        with os.fdopen(fd, mode, **open_kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, dest)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        if exc.filename is None and exc.strerror:  # a full disk names no file: name it
            raise OSError(exc.errno, exc.strerror, str(path)) from exc
        raise
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _tmp_prefix(dest: Path) -> str:
    """``.NAME.``, with NAME cut so the temporary name fits the folder's name length limit."""
    try:
        limit = os.pathconf(dest.parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    room = limit - 2 - _TMP_RANDOM - len(_TMP_SUFFIX)
    return "." + os.fsdecode(os.fsencode(dest.name)[: max(room, 1)]) + "."


def _umask() -> int:
    """The process umask, read without changing it where ``/proc`` allows."""
    with contextlib.suppress(OSError, ValueError, StopIteration):
        with open("/proc/self/status", encoding="ascii") as fh:
            line = next(ln for ln in fh if ln.startswith("Umask:"))
        return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


LOCK_FILE = ".lock"
"""The file inside a run folder that :func:`folder_lock` locks."""


_HELD: dict[str, int] = {}
"""Folders this process holds the lock of (real path -> nesting depth)."""


def check_out_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as a :class:`Path`; an empty name (which would mean the current folder) is
    refused.

    Raises:
        ConfigError: ``path`` is empty or only white space.
    """
    if not os.fspath(path).strip():
        raise ConfigError("an empty path names no folder: give a folder name (--out DIR)")
    return Path(path)


@contextlib.contextmanager
def folder_lock(folder: str | os.PathLike[str]) -> Iterator[Path]:
    """Hold an exclusive lock on a run folder (created when missing) while the block runs, so
    two runs never write into one folder at once.

    The lock is ``fcntl.flock`` on ``FOLDER/.lock``: the system releases it when the process
    ends, so a killed run leaves no stale lock. A block of this process that already holds the
    folder's lock (a command around a library call) enters at once.

    Raises:
        ConfigError: ``folder`` is empty or a file, or another process holds the lock.
    """
    path = check_out_path(folder)
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{path} is a file, not a folder: pick a new --out")
    path.mkdir(parents=True, exist_ok=True)
    key = os.path.realpath(path)
    if key in _HELD:
        _HELD[key] += 1
        try:
            yield path
        finally:
            _HELD[key] -= 1
        return
    fd = os.open(path / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(
                f"{path} is in use by another run: wait for it to end or pick a new --out"
            ) from None
        _HELD[key] = 1
        try:
            yield path
        finally:
            del _HELD[key]
    finally:
        os.close(fd)


def inside(folder: str | os.PathLike[str], name: str | os.PathLike[str]) -> Path | None:
    """``folder / name`` when it lies inside ``folder`` once links and ``..`` are resolved (the
    last part itself may be a link: removing it removes the link), else None."""
    root = os.path.realpath(folder)
    path = Path(folder) / name
    where = os.path.join(os.path.realpath(path.parent), path.name)
    if path.name in ("", ".", "..") or os.path.commonpath([root, where]) != root or where == root:
        return None
    return path


def remove_inside(folder: str | os.PathLike[str], names: Iterable[str | os.PathLike[str]]) -> None:
    """Delete the files ``names`` of ``folder`` (missing ones are fine); a name that resolves
    outside the folder (absolute, ``../x``, through a link) is left alone, with a warning."""
    for name in names:
        path = inside(folder, name)
        if path is None:
            logger.warning("not deleting %s: it is not inside %s", name, folder)
            continue
        path.unlink(missing_ok=True)


def is_folder_of(
    folder: str | os.PathLike[str], keys: Collection[str], files: Collection[str]
) -> bool:
    """True when ``FOLDER/config.json`` is absent or a JSON object with every one of ``keys``
    (the folder is a run of that kind); a config that is not JSON counts only when the folder
    holds nothing but ``files`` (hidden names aside)."""
    root = Path(folder)
    path = root / "config.json"
    if not path.exists():
        return True
    try:
        config = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return {p.name for p in root.iterdir() if not p.name.startswith(".")} <= set(files)
    return isinstance(config, dict) and set(keys) <= set(config)


def write_json(path: str | os.PathLike[str], data: dict[str, Any], *, indent: int = 2) -> None:
    """Write ``data`` as indented, key-sorted JSON with a final newline, atomically."""
    with atomic_write(path, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=indent, sort_keys=True)
        fh.write("\n")


def read_json(
    path: str | os.PathLike[str], *, error: type[ImipathError] = ImipathError
) -> dict[str, Any]:
    """Read a JSON object.

    Raises:
        ImipathError: (of type ``error``) missing or unreadable file, invalid JSON, or a JSON
            value that is not an object.
    """
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise error(f"{p} is missing") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise error(f"{p} is not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise error(f"{p} does not hold a JSON object")
    return data


def file_sha256(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file, read in 4 MiB blocks."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 22), b""):
            digest.update(block)
    return digest.hexdigest()
