"""Atomic file writes: a temp file in the same folder, then a rename.

A writer killed between the two (SIGKILL, power loss) leaves its temp file behind;
:func:`sweep_stale_temp_files` removes those at the start of the next run into the folder.
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
import time
from pathlib import Path

# The names write_bytes_atomic gives its temp files: "." + the target's name + "." + the
# 8 characters tempfile.mkstemp draws from [a-z0-9_] + ".tmp".
TEMP_NAME = re.compile(r"\..+\.[a-z0-9_]{8}\.tmp")
# A live writer's temp file is written, synced and renamed within a second or two (the
# largest file of a run, a video, is tens of MB); one untouched for this long has no writer.
STALE_AFTER_S = 30.0


def current_umask() -> int:
    """The process's umask, read without changing it where Linux tells (``/proc``): the
    only way to ask, ``os.umask``, sets one, and another thread creating a file meanwhile
    would get it."""
    try:
        with open("/proc/self/status", encoding="ascii", errors="replace") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    # elsewhere: set the strictest mask for the moment it takes (a file another thread makes
    # then is private, as mkstemp's are), and put the real one back
    mask = os.umask(0o077)
    os.umask(mask)
    return mask


def write_bytes_atomic(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` by a temp file and a rename, with the mode a plain write
    would give (0666 less the umask; mkstemp's own is 0600, private to the user)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    # the name TEMP_NAME knows (sweep_stale_temp_files): keep the two in step
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        if hasattr(os, "fchmod"):
            os.fchmod(fd, 0o666 & ~current_umask())
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: Path, text: str) -> Path:
    return write_bytes_atomic(path, text.encode("utf-8"))


def sweep_stale_temp_files(folder: Path, older_than_s: float = STALE_AFTER_S,
                           now: float | None = None) -> list[Path]:
    """Remove the temp files of atomic writes that never finished, anywhere under ``folder``.

    Only regular files named as :func:`write_bytes_atomic` names them and not modified for
    ``older_than_s`` seconds are removed (a writer still at work touched its file moments
    ago); symlinks are neither followed nor removed. Returns the files removed.
    """
    now = time.time() if now is None else now
    removed: list[Path] = []
    for root, _dirs, names in os.walk(folder):  # does not follow symlinked folders
        for name in names:
            if not TEMP_NAME.fullmatch(name):
                continue
            path = Path(root) / name
            try:
                info = path.lstat()
                if stat.S_ISREG(info.st_mode) and now - info.st_mtime >= older_than_s:
                    path.unlink()
                    removed.append(path)
            except FileNotFoundError:  # its writer renamed or removed it meanwhile
                continue
    return removed
