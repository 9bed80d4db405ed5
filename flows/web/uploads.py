"""Request bodies with a size cap, and uploaded designs read only by our own parsers.

An upload is JSON ``{"filename": ..., "content": ...}``: the browser reads the file and
sends its text. The file name only picks the parser by its extension; it is never part of a
path. The design is checked like any loaded file and then written by the server under a
name of its own (``upload.json`` in the new run folder). The readers' bounds hold
(``docs/core.md``, limits of the readers), with the server's own brick limit counted while
LDraw sub-files expand, so the work one upload costs is bounded.
"""

from __future__ import annotations

from pathlib import PurePosixPath

from starlette.requests import Request

from p2p_core.bricks import BrickDesign, Inventory, WorldSize
from p2p_core.errors import FormatError, InputError
from p2p_core.formats import INPUT_SUFFIXES, parse_design_text
from p2p_core.validation import validate_design


class TooLarge(InputError):
    """A request body over the server's limit (HTTP 413)."""


async def read_body(request: Request, limit: int) -> bytes:
    """The body, refused as soon as it passes ``limit`` bytes (declared or actual)."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > limit:
        raise TooLarge(f"the request is {int(declared)} bytes, over the limit of {limit}")
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise TooLarge(f"the request is over the limit of {limit} bytes")
        chunks.append(chunk)
    return b"".join(chunks)


def check_text(value: str, what: str) -> None:
    """Refuse a string holding a lone surrogate (a JSON escape like ``"\\ud800"``): it is no
    text, and would fail later, when written as UTF-8."""
    if value.isascii():
        return
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise InputError(f"{what}: not text (a lone surrogate at character {exc.start})") \
            from None


def upload_suffix(filename: str) -> str:
    """The extension that picks the parser; anything else is refused."""
    name = PurePosixPath(filename.replace("\\", "/")).name
    suffix = PurePosixPath(name).suffix.lower()
    if suffix not in INPUT_SUFFIXES:
        shown = suffix or "no extension"
        raise InputError(f"upload: unsupported file type ({shown}); upload a design file "
                         f"ending in {', '.join(INPUT_SUFFIXES)}")
    return suffix


def parse_upload(
    filename: str, content: str, *, limit: int, max_bricks: int, inventory: Inventory,
    world: WorldSize | None,
) -> tuple[BrickDesign, str]:
    """The uploaded design (checked) and its format; every problem an InputError."""
    suffix = upload_suffix(filename)
    if len(content.encode("utf-8", "surrogatepass")) > limit:
        raise TooLarge(f"upload: the file is over the limit of {limit} bytes")
    source = f"upload{suffix}"
    check_text(content, source)
    if "\x00" in content:
        raise FormatError("binary file, not a design", file=source)
    if not content.strip():
        raise FormatError("empty file: no bricks", file=source)
    # the brick limit is counted while parsing (an .mpd may describe 2^40 bricks in 4 KB)
    design = parse_design_text(content, suffix, source=source, inventory=inventory,
                               max_bricks=max_bricks).design
    if not design.bricks:
        raise FormatError("no bricks in the file", file=source)
    validate_design(design, inventory, world, source=source)
    return design, suffix.lstrip(".")
