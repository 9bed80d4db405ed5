"""Choosing a format by file extension; reading files safely (kind, size, binary, empty)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from p2p_core.atomic import write_text_atomic
from p2p_core.bounded import read_regular_file
from p2p_core.bricks import DEFAULT_INVENTORY, BrickDesign, Inventory, WorldSize
from p2p_core.errors import FormatError
from p2p_core.formats.bricklink import format_bricklink_xml
from p2p_core.formats.ldraw import format_ldraw, parse_ldraw
from p2p_core.formats.limits import MAX_BRICKS, MAX_FILE_BYTES
from p2p_core.formats.p2pjson import format_json, parse_json
from p2p_core.formats.text import LineProblem, parse_text
from p2p_core.validation import validate_design

INPUT_SUFFIXES = (".txt", ".ldr", ".mpd", ".json")
OUTPUT_SUFFIXES = (".txt", ".ldr", ".mpd", ".json", ".xml")


@dataclass(frozen=True)
class LoadedDesign:
    design: BrickDesign
    format: str
    problems: list[LineProblem] = field(default_factory=list)


def read_design_file(path: Path) -> str:
    """The file's text, refusing missing, huge, binary and empty files and anything that is
    not a regular file (a FIFO, a device) with one clear line."""
    name = str(path)
    data = read_regular_file(path, MAX_FILE_BYTES)
    if b"\x00" in data[:65536]:
        raise FormatError("binary file, not a design", file=name)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FormatError(f"not UTF-8 text (byte {exc.start})", file=name) from None
    if not text.strip():
        raise FormatError("empty file: no bricks", file=name)
    return text


def parse_design_text(
    text: str,
    suffix: str,
    *,
    source: str = "<input>",
    inventory: Inventory = DEFAULT_INVENTORY,
    lenient: bool = False,
    max_bricks: int = MAX_BRICKS,
) -> LoadedDesign:
    """Parse ``text`` by the format ``suffix`` names, with at most ``max_bricks`` bricks
    (counted while LDraw sub-files are expanded, so the bound also bounds the work)."""
    suffix = suffix.lower()
    problems: list[LineProblem] = []
    if suffix == ".txt":
        design, problems = parse_text(text, source=source, inventory=inventory, lenient=lenient,
                                      max_bricks=max_bricks)
    elif suffix in (".ldr", ".mpd"):
        design = parse_ldraw(text, source=source, inventory=inventory, max_bricks=max_bricks)
    elif suffix == ".json":
        design = parse_json(text, source=source, max_bricks=max_bricks)
    else:
        raise FormatError(
            f"unknown design format {suffix or '(no extension)'!r}; "
            f"use one of {', '.join(INPUT_SUFFIXES)}",
            file=source,
        )
    return LoadedDesign(design, suffix.lstrip("."), problems)


def load_design(
    path: str | Path,
    *,
    inventory: Inventory = DEFAULT_INVENTORY,
    world: WorldSize | None = None,
    lenient: bool = False,
    max_bricks: int = MAX_BRICKS,
) -> LoadedDesign:
    """Read, parse and validate a design file of any supported format, within the limits of
    :mod:`p2p_core.formats.limits` and :mod:`p2p_core.bounded`."""
    path = Path(path)
    if path.suffix.lower() not in INPUT_SUFFIXES:
        raise FormatError(
            f"unknown design format {path.suffix or '(no extension)'!r}; "
            f"use one of {', '.join(INPUT_SUFFIXES)}",
            file=str(path),
        )
    text = read_design_file(path)
    loaded = parse_design_text(
        text, path.suffix, source=str(path), inventory=inventory, lenient=lenient,
        max_bricks=max_bricks,
    )
    if not loaded.design.bricks:
        raise FormatError("no bricks in the file", file=str(path))
    validate_design(loaded.design, inventory, world, source=str(path))
    return loaded


def serialize_design(
    design: BrickDesign,
    suffix: str,
    *,
    steps: Sequence[Sequence[int]] | None = None,
    inventory: Inventory = DEFAULT_INVENTORY,
    name: str = "design",
) -> str:
    suffix = suffix.lower()
    if suffix == ".txt":
        return design.to_text()
    if suffix in (".ldr", ".mpd"):
        return format_ldraw(
            design, steps=steps, inventory=inventory, name=name + suffix, mpd=suffix == ".mpd"
        )
    if suffix == ".json":
        return format_json(design)
    if suffix == ".xml":
        return format_bricklink_xml(design, inventory)
    raise FormatError(
        f"unknown output format {suffix or '(no extension)'!r}; "
        f"use one of {', '.join(OUTPUT_SUFFIXES)}"
    )


def save_design(
    design: BrickDesign,
    path: str | Path,
    *,
    steps: Sequence[Sequence[int]] | None = None,
    inventory: Inventory = DEFAULT_INVENTORY,
) -> Path:
    path = Path(path)
    text = serialize_design(design, path.suffix, steps=steps, inventory=inventory, name=path.stem)
    return write_text_atomic(path, text)
