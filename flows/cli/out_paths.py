"""Output paths checked before any work: a file where a folder is wanted, a folder where a file
is wanted, or a place nothing can be written (``/proc/...``, a read-only mount) is one line
naming the path and exit 2, not a ``FileExistsError`` after minutes of stages.

Nothing is created here. Whether a folder takes files is found by making (and removing) a
temporary file in the nearest folder that exists: permission bits say nothing for root, and
nothing about ``/proc`` or a read-only file system.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from p2p_core.errors import InputError


def check_output_dir(path: Path, flag: str) -> None:
    """``path`` is a folder that takes files, or one that can be made."""
    try:
        if path.exists() and not path.is_dir():
            raise InputError(f"{_named(flag, path)}: exists and is not a folder")
    except OSError as exc:
        raise InputError(f"{_named(flag, path)}: cannot use this folder ({_reason(exc)})") from None
    _check_writable_from(path, flag, path, "folder")


def check_output_file(path: Path, flag: str) -> None:
    """``path`` is not a folder, and its folder takes files or can be made."""
    try:
        is_dir, exists = path.is_dir(), path.exists()
        regular = path.is_file()
    except OSError as exc:
        raise InputError(f"{_named(flag, path)}: cannot use this file ({_reason(exc)})") from None
    if is_dir:
        raise InputError(f"{_named(flag, path)}: is a folder, not a file")
    if exists and not regular:  # an atomic write would rename over /dev/null itself
        raise InputError(f"{_named(flag, path)}: exists and is not a regular file")
    _check_writable_from(path.parent, flag, path, "file")


def _check_writable_from(start: Path, flag: str, path: Path, what: str) -> None:
    """The nearest folder that exists at or above ``start`` is a folder that takes files."""
    try:
        existing = _nearest_existing(start)
    except OSError as exc:
        raise InputError(f"{_named(flag, path)}: cannot use this {what} ({_reason(exc)})"
                         ) from None
    if not existing.is_dir():
        raise InputError(f"{_named(flag, path)}: {existing} is a file, not a folder")
    _probe(existing, flag, path)


def _nearest_existing(path: Path) -> Path:
    current = path.absolute()
    while not current.exists() and current != current.parent:
        current = current.parent
    return current


def _probe(folder: Path, flag: str, path: Path) -> None:
    try:
        fd, name = tempfile.mkstemp(prefix=".p2p-write-check-", dir=folder)
    except OSError as exc:
        where = "" if folder == path.absolute() else f" in {folder}"
        raise InputError(f"{_named(flag, path)}: cannot write{where} ({_reason(exc)})") from None
    os.close(fd)
    os.unlink(name)


def _named(flag: str, path: Path) -> str:
    return f"{flag} {path}" if flag else str(path)


def _reason(exc: OSError) -> str:
    return exc.strerror or exc.__class__.__name__
