"""One line for a pydantic ValidationError: every problem, each blamed on where it came from.

``run.heads: Input should be greater than or equal to 1`` is only useful when it names the
place the user has to edit: the config file, a ``--set`` or a ``P2P__...`` variable. Callers
pass ``origins`` (key path -> who set it, from the layers they merged) and a ``source`` for
the rest; the longest matching key path wins. Every problem is kept: fixing one at a time and
rerunning to see the next is what a user should not have to do. Only a file with more than
:data:`MAX_PROBLEMS` problems (a hostile one, or the wrong kind of file) is cut, with a count.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping

from pydantic import ValidationError

Loc = tuple[str | int, ...]
MAX_PROBLEMS = 50


def one_line(text: str) -> str:
    """``text`` with line breaks and other control characters written out."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else json.dumps(c)[1:-1] for c in text)


def key_path(loc: Iterable[str | int]) -> str:
    """``run.world.x``; a key that holds a dot, a space or a control character is quoted."""
    parts = []
    for part in loc:
        text = str(part)
        plain = text and text.isprintable() and not any(c in text for c in ". :;\"'")
        parts.append(text if plain else json.dumps(text))
    return ".".join(parts)


def problems(exc: ValidationError, prefix: Loc = ()) -> list[tuple[Loc, str]]:
    """Every problem as (full key path, message), in pydantic's order."""
    found = []
    for error in exc.errors(include_url=False):
        message = "unknown key" if error["type"] == "extra_forbidden" else error["msg"]
        found.append(((*prefix, *error["loc"]), one_line(str(message))))
    return found


def describe(
    exc: ValidationError,
    source: str | None = None,
    *,
    prefix: Loc = (),
    origins: Mapping[tuple[str, ...], str] | None = None,
) -> str:
    """``SOURCE: key: reason; key: reason; OTHER SOURCE: key: reason`` on one line.

    ``prefix``: the key path of the validated data inside the whole (a plugin's params are
    ``generator.params``); ``origins``: who set which key path, else ``source`` did."""
    groups: dict[str | None, list[str]] = {}
    found = problems(exc, prefix)
    for loc, message in found[:MAX_PROBLEMS]:
        where = blame(loc, origins or {}) or source
        groups.setdefault(where, []).append(f"{key_path(loc) or '(top level)'}: {message}")
    text = "; ".join(
        f"{one_line(where)}: {'; '.join(lines)}" if where else "; ".join(lines)
        for where, lines in groups.items()
    )
    more = len(found) - MAX_PROBLEMS
    return f"{text} (and {more} more)" if more > 0 else text


def blame(loc: Loc, origins: Mapping[tuple[str, ...], str]) -> str | None:
    """Who set the key path ``loc``, from ``origins``; None: nobody there (the file did)."""
    keys = tuple(str(p) for p in loc)
    for n in range(len(keys), 0, -1):
        if keys[:n] in origins:
            return origins[keys[:n]]
    # A problem of a whole section (an unknown one, a model's own check) that overrides
    # reach into is theirs: ``--set seeed.x=1`` made the section ``seeed``.
    below = [origin for key, origin in origins.items() if keys and key[: len(keys)] == keys]
    return " and ".join(dict.fromkeys(below)) or None
