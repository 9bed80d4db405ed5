"""The bounds every design reader enforces, and the one-line errors that say so.

Documented in ``docs/core.md`` (Formats: limits). Each bound is checked while reading, before
the work it bounds is done: bricks are counted as LDraw sub-files are expanded (a 2 KB
``.mpd`` can describe 2^40 bricks), and sub-files may nest only so deep.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from p2p_core.bricks import Brick
from p2p_core.errors import FormatError

MAX_FILE_BYTES = 16 * 1024 * 1024
# Ten times the largest design the stability solver is asked to take (10,000 bricks); an
# LDraw file of 100,000 bricks reads in about 3 s here, a text file in about 2 s.
MAX_BRICKS = 100_000
# Real models nest sub-models a handful of levels; the bound keeps expansion iterative work
# over a short stack.
MAX_SUBFILE_DEPTH = 64


def too_many_bricks(max_bricks: int, *, source: str, line: int | None = None) -> FormatError:
    return FormatError(f"more than {max_bricks:,} bricks, over the limit for a design",
                       file=source, line=line)


def make_brick(fields: dict[str, Any], *, label: str, source: str,
               line: int | None = None) -> Brick:
    """A :class:`Brick` from ``fields``, or a FormatError naming the brick and the field."""
    try:
        return Brick.model_validate(fields, strict=True)
    except ValidationError as exc:
        raise FormatError(brick_problem(exc, label), file=source, line=line) from None


def brick_problem(exc: ValidationError, label: str) -> str:
    """``brick 3: z: Input should be less than 4096 (got 2400001)``: the first field only,
    since one bad value is what a user fixes first, on one line."""
    first = exc.errors()[0]
    field = ".".join(str(p) for p in first["loc"]) or "brick"
    shown = repr(first.get("input"))
    got = f" (got {shown[:40]})" if first["type"] not in ("missing", "extra_forbidden") else ""
    return f"{label}: {field}: {first['msg']}{got}"
