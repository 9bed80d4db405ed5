"""Printing for the CLI: one JSON document with --json, short human lines otherwise.

With ``--json`` the command's stdout carries that one document and nothing else: while the
command runs, whatever else writes to stdout (a solver's C library printing a debug line, a
stray ``print``) is sent to stderr instead (:func:`stdout_for_json_only`), so that scripts
can always parse stdout.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any

# The descriptor of the real stdout while stdout_for_json_only is open (None: not open).
_JSON_FD: ContextVar[int | None] = ContextVar("p2p_json_fd", default=None)


@contextmanager
def stdout_for_json_only(active: bool) -> Iterator[None]:
    """While open (and ``active``), file descriptor 1 is stderr, and :func:`emit` writes the
    JSON document to the real stdout. Nothing changes when ``sys.stdout`` is not descriptor 1
    (a caller that captures it in Python, as pytest's ``capsys`` does)."""
    if not active or not _stdout_is_descriptor_1():
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    token = _JSON_FD.set(saved)
    try:
        yield
    finally:
        _JSON_FD.reset(token)
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _stdout_is_descriptor_1() -> bool:
    try:
        return sys.stdout.fileno() == 1
    except (AttributeError, OSError, ValueError):  # io.UnsupportedOperation is an OSError
        return False


def emit(data: dict[str, Any], *, as_json: bool, human: str) -> None:
    if not as_json:
        sys.stdout.write(human.rstrip("\n") + "\n")
        return
    document = (json.dumps(data, default=str) + "\n").encode("utf-8")
    fd = _JSON_FD.get()
    if fd is None:
        sys.stdout.write(document.decode("utf-8"))
        return
    sys.stdout.flush()
    view = memoryview(document)
    while view:
        view = view[os.write(fd, view):]


def warn(line: str) -> None:
    """One note for the user on stderr (stdout stays the --json document's)."""
    print(f"p2p: note: {line}", file=sys.stderr)
