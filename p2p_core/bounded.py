"""Reading untrusted files and JSON within bounds: bytes read, file kind, nesting, numbers.

Every design and artifact file a user names goes through here, so a hostile file costs a
bounded amount of time and memory and gets one :class:`FormatError` line (file and line),
never a hang, a ``RecursionError`` or an unbounded read:

- only regular files are opened (a FIFO would block forever, ``/dev/zero`` never ends), and
  at most ``limit + 1`` bytes are read whatever ``st_size`` says (``/proc`` files say 0);
- JSON may nest at most :data:`MAX_JSON_DEPTH` levels, integers have at most
  :data:`MAX_INT_DIGITS` digits, numbers are finite (no ``NaN``, ``Infinity``, ``1e400``)
  and strings are text (no lone surrogate such as ``"\\ud800"``, which cannot be written back
  as UTF-8).
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
from collections.abc import Callable
from pathlib import Path
from typing import Any

from p2p_core.errors import FormatError

# Far more than any real design or artifact nests (a design's meta, a plan's waypoints),
# and far below the recursion limits of Python's JSON decoder and pydantic's serializer.
MAX_JSON_DEPTH = 64
# An int64 has 19 digits; the rest is room for ids and seeds. Python refuses to convert
# more than 4,300 digits at all, with a ValueError that is no FormatError.
MAX_INT_DIGITS = 64
_BIG = 10**MAX_INT_DIGITS

_KINDS = (
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def mib(limit: int) -> str:
    """``16 MiB`` for 16 * 1024 * 1024 (limits are documented in MiB)."""
    return f"{limit / (1024 * 1024):g} MiB"


def read_regular_file(path: Path, limit: int) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, else one FormatError line.

    The kind is checked on the path (after symlinks) before opening and again on the open
    descriptor, which is opened non-blocking: a file swapped for a FIFO in between cannot
    block the open, and is refused by the second check.
    """
    name = str(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise FormatError("no such file", file=name) from None
    except OSError as exc:
        raise FormatError(f"cannot read ({exc.strerror or exc.__class__.__name__})",
                          file=name) from None
    _check_kind(info.st_mode, name)
    if info.st_size > limit:
        raise FormatError(f"file is {info.st_size / 1e6:.0f} MB, over the {mib(limit)} limit",
                          file=name)
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        descriptor = os.open(path, flags)
    except OSError as exc:
        raise FormatError(f"cannot read ({exc.strerror or exc.__class__.__name__})",
                          file=name) from None
    with os.fdopen(descriptor, "rb") as handle:
        _check_kind(os.fstat(handle.fileno()).st_mode, name)
        data = handle.read(limit + 1)
    if len(data) > limit:
        raise FormatError(f"file is over the {mib(limit)} limit", file=name)
    return data


def _check_kind(mode: int, name: str) -> None:
    if stat.S_ISDIR(mode):
        raise FormatError("is a folder, not a file", file=name)
    if not stat.S_ISREG(mode):
        kind = next((text for test, text in _KINDS if test(mode)), "not a plain file")
        raise FormatError(f"is {kind}, not a regular file", file=name)


class _Constant(ValueError):
    pass


def _refuse_constant(name: str) -> Any:
    raise _Constant(name)


def loads_json(text: str, *, source: str) -> Any:
    """``json.loads`` within the bounds above; every violation is a FormatError with a line."""
    try:
        value = json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise FormatError(f"not valid JSON ({exc.msg})", file=source, line=exc.lineno) from None
    except _Constant as exc:
        raise FormatError(f"{exc} is not a JSON number", file=source,
                          line=_line_of(text, _is_constant(str(exc)))) from None
    except RecursionError:
        raise _too_deep(text, source) from None
    except ValueError:  # over Python's own limit of 4,300 digits for an int
        raise _too_long(text, source) from None
    problem = _first_problem(value)
    if problem == "depth":
        raise _too_deep(text, source)
    if problem == "int":
        raise _too_long(text, source)
    if problem == "float":
        raise FormatError("a number too large to be finite", file=source,
                          line=_line_of(text, _is_infinite_number))
    if problem == "surrogate":
        raise FormatError("a string holds a lone surrogate (an escape like \\ud800 that is "
                          "not text)", file=source, line=_line_of(text, _has_lone_surrogate))
    return value


def _first_problem(value: Any) -> str | None:
    """What breaks a bound in a decoded document, walking it without recursion."""
    stack: list[tuple[Any, int]] = [([value], 0)]  # the document is at depth 1
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict):
            if any(not key.isascii() and _is_not_text(key) for key in node):
                return "surrogate"
            node = node.values()
        for item in node:
            if isinstance(item, (dict, list)):
                if depth + 1 > MAX_JSON_DEPTH:
                    return "depth"
                stack.append((item, depth + 1))
            elif isinstance(item, str):
                if not item.isascii() and _is_not_text(item):
                    return "surrogate"
            elif isinstance(item, bool):
                continue
            elif isinstance(item, int):
                if not -_BIG < item < _BIG:
                    return "int"
            elif isinstance(item, float) and not math.isfinite(item):
                return "float"
    return None


def _is_not_text(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def _too_deep(text: str, source: str) -> FormatError:
    return FormatError(f"nested deeper than {MAX_JSON_DEPTH} levels", file=source,
                       line=_line_of(text, None))


def _too_long(text: str, source: str) -> FormatError:
    def long_int(token: str) -> bool:
        digits = token.lstrip("-")
        return digits.isdigit() and len(digits) > MAX_INT_DIGITS

    return FormatError(f"an integer of more than {MAX_INT_DIGITS} digits", file=source,
                       line=_line_of(text, long_int))


# Only for finding the line of a problem already known to be there: strings, brackets,
# numbers and bare words, with line breaks counted between them.
_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[{]|[\]}]|\n|-?[0-9][0-9.eE+-]*|[A-Za-z-]+')


def _line_of(text: str, bad: Callable[[str], bool] | None) -> int | None:
    """The line of the first token ``bad`` accepts, or (``bad`` None) where the nesting
    first goes deeper than the limit."""
    line, depth = 1, 0
    for match in _TOKEN.finditer(text):
        token = match.group()
        if token == "\n":
            line += 1
        elif token in ("[", "{"):
            depth += 1
            if bad is None and depth > MAX_JSON_DEPTH:
                return line
        elif token in ("]", "}"):
            depth -= 1
        elif bad is not None and bad(token):
            return line
    return None


def _is_constant(name: str) -> Callable[[str], bool]:
    return lambda token: token == name


def _is_infinite_number(token: str) -> bool:
    try:
        return not math.isfinite(float(token))
    except ValueError:
        return False


def _has_lone_surrogate(token: str) -> bool:
    if not token.startswith('"'):
        return False
    try:
        decoded = json.loads(token)
    except ValueError:
        return False
    return isinstance(decoded, str) and _is_not_text(decoded)
