"""LDraw ``.ldr`` / ``.mpd`` import (sub-files flattened) and export (``0 STEP`` per step).

Rules (see ``docs/formats.md``): 20 LDU per stud, 24 LDU per brick layer, -Y up; the part
origin is the centre of the top face of the body; our ``(x, y, z)`` is LDraw ``(X, Z, -Y)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from p2p_core.bricks import DEFAULT_INVENTORY, Brick, BrickDesign, Inventory
from p2p_core.errors import FormatError
from p2p_core.formats.limits import MAX_BRICKS, MAX_SUBFILE_DEPTH, make_brick, too_many_bricks

LDU_PER_STUD = 20.0
LDU_PER_LAYER = 24.0
GRID_TOLERANCE_LDU = 0.5
ROTATION_TOLERANCE = 0.01
MAIN_COLOR = 16  # "the colour of the including model": our bricks with no colour
# Direct colours are 0x2RRGGBB (0x3RRGGBB in old files); nothing valid is larger.
MAX_COLOR = 0x3FFFFFF
# A number in an editor's file has a few dozen characters at most; a longer one is junk
# that would only cost time to convert.
MAX_NUMBER_CHARS = 64

# 3x3 matrices are 9-tuples (row-major) and vectors 3-tuples of floats: plain Python is
# several times faster than numpy on arrays this small, and a file may hold 100,000 parts.
Matrix = tuple[float, ...]
Vector = tuple[float, float, float]
IDENTITY: Matrix = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
ORIGIN: Vector = (0.0, 0.0, 0.0)


def _compose(a: Matrix, b: Matrix) -> Matrix:
    if a is IDENTITY:
        return b
    return tuple(a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]
                 for i in range(3) for j in range(3))


def _place(a: Matrix, v: Vector, t: Vector) -> Vector:
    """``a·v + t``."""
    return (a[0] * v[0] + a[1] * v[1] + a[2] * v[2] + t[0],
            a[3] * v[0] + a[4] * v[1] + a[5] * v[2] + t[1],
            a[6] * v[0] + a[7] * v[1] + a[8] * v[2] + t[2])


@dataclass(frozen=True)
class PlacedPart:
    part: str
    color: int
    rotation: Matrix
    position: Vector
    line: int


def _split_files(text: str) -> tuple[str, dict[str, list[tuple[int, str]]]]:
    """The main file's name and each ``0 FILE`` block's numbered lines that are not
    comments or blank (plain .ldr: one block)."""
    blocks: dict[str, list[tuple[int, str]]] = {}
    main = ""
    current: list[tuple[int, str]] | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        tokens = line.split(maxsplit=2)
        if not tokens:
            continue
        if tokens[0] == "0":
            keyword = tokens[1].upper() if len(tokens) > 1 else ""
            if keyword == "FILE" and len(tokens) == 3:
                name = " ".join(tokens[2].split()).lower()
                current = blocks.setdefault(name, [])
                main = main or name
            elif keyword == "NOFILE":
                current = None
            elif not main:  # a comment first: a plain .ldr, whose one block is the main one
                main = "<main>"
                current = blocks.setdefault(main, [])
            continue
        if current is None:
            if main:
                continue
            main = "<main>"
            current = blocks.setdefault(main, [])
        current.append((number, line))
    return main, blocks


def _parse_type1(tokens: list[str], number: int,
                 source: str) -> tuple[int, Matrix, Vector, str]:
    if len(tokens) < 15:
        raise FormatError(
            f"type-1 line needs 15 fields, found {len(tokens)}", file=source, line=number
        )
    color_token = tokens[1]
    if max(map(len, tokens[1:14])) > MAX_NUMBER_CHARS:
        raise FormatError(f"type-1 line has a number longer than {MAX_NUMBER_CHARS} characters",
                          file=source, line=number)
    try:
        color = int(color_token, 0) if not color_token.startswith("#") else MAIN_COLOR
        values = [float(t) for t in tokens[2:14]]
    except ValueError:
        raise FormatError("type-1 line has a non-numeric field", file=source, line=number) from None
    if not 0 <= color <= MAX_COLOR:
        raise FormatError(f"colour {color} is not an LDraw colour code (0 to {MAX_COLOR:#x})",
                          file=source, line=number)
    if not math.isfinite(sum(values)):  # inf or nan anywhere (or sums beyond 1e308: junk)
        raise FormatError("type-1 line has a non-finite number", file=source, line=number)
    position = (values[0], values[1], values[2])
    rotation = tuple(values[3:12])
    part = " ".join(tokens[14:]).strip().lower().replace("\\", "/")
    return color, rotation, position, part


@dataclass(frozen=True)
class _Reference:
    """One type-1 line of a block: a part, or another block of the same file."""

    part: str
    color: int
    rotation: Matrix
    position: Vector
    line: int


class _Blocks:
    """The blocks of a file, each line parsed once, when first reached: a file over the
    brick limit is refused after the limit's worth of lines, and unused blocks are never
    read."""

    def __init__(self, blocks: dict[str, list[tuple[int, str]]], source: str):
        self._raw = blocks
        self._parsed: dict[str, list[_Reference]] = {}
        self.source = source

    def __contains__(self, name: str) -> bool:
        return name in self._raw

    def size(self, name: str) -> int:
        return len(self._raw[name])

    def reference(self, name: str, index: int) -> _Reference:
        parsed = self._parsed.setdefault(name, [])
        while len(parsed) <= index:
            parsed.append(self._reference(*self._raw[name][len(parsed)]))
        return parsed[index]

    def references(self, name: str) -> list[_Reference]:
        if self.size(name):
            self.reference(name, self.size(name) - 1)
        return self._parsed.get(name, [])

    def _reference(self, number: int, line: str) -> _Reference:
        tokens = line.split()
        if tokens[0] in {"2", "3", "4", "5"}:
            raise FormatError(f"line type {tokens[0]} (raw geometry) is not a brick",
                              file=self.source, line=number)
        if tokens[0] != "1":
            raise FormatError(f"unknown LDraw line type {tokens[0][:10]!r}", file=self.source,
                              line=number)
        color, rotation, position, part = _parse_type1(tokens, number, self.source)
        return _Reference(part, color, rotation, position, number)


def _count_bricks(blocks: _Blocks, main: str, max_bricks: int) -> None:
    """Refuse a file whose sub-files nest too deep, include themselves, or expand to more
    than ``max_bricks`` bricks, before expanding anything.

    Each block's brick count is found once (depth first, with an explicit stack) and reused
    wherever the block is included again, so a file whose 41 sub-files each include the next
    twice (2^40 bricks) is refused after 82 lines, not after expanding them.
    """
    source = blocks.source
    counts: dict[str, int] = {}
    frames: list[list[Any]] = [[main, 0, 0]]  # block, next reference, bricks so far
    on_path = {main}
    while frames:
        frame = frames[-1]
        name, index, total = frame
        if index == blocks.size(name):
            frames.pop()
            on_path.discard(name)
            counts[name] = total
            if frames:
                parent = frames[-1]
                parent[2] += total
                _check_total(parent[2], max_bricks, source,
                             blocks.reference(parent[0], parent[1] - 1).line)
            continue
        reference = blocks.reference(name, index)
        frame[1] = index + 1
        part = reference.part
        if part not in blocks:
            frame[2] += 1
        elif part in counts:
            frame[2] += counts[part]
        elif part in on_path:
            raise FormatError(f"sub-file {part!r} includes itself", file=source,
                              line=reference.line)
        elif len(frames) >= MAX_SUBFILE_DEPTH:
            raise FormatError(f"sub-files nest deeper than {MAX_SUBFILE_DEPTH} levels",
                              file=source, line=reference.line)
        else:
            frames.append([part, 0, 0])
            on_path.add(part)
            continue
        _check_total(frame[2], max_bricks, source, reference.line)


def _check_total(total: int, max_bricks: int, source: str, line: int) -> None:
    if total > max_bricks:
        raise too_many_bricks(max_bricks, source=source, line=line)


def _flatten(blocks: _Blocks, main: str) -> list[PlacedPart]:
    """Every part of the main block with its sub-files expanded, in file order (an explicit
    stack: the nesting is bounded by :func:`_count_bricks`, which has run)."""
    placed: list[PlacedPart] = []
    frames = [(iter(blocks.references(main)), IDENTITY, ORIGIN, MAIN_COLOR)]
    while frames:
        references, rotation, position, color = frames[-1]
        reference = next(references, None)
        if reference is None:
            frames.pop()
            continue
        child_color = color if reference.color == MAIN_COLOR else reference.color
        world_rot = _compose(rotation, reference.rotation)
        world_pos = _place(rotation, reference.position, position)
        if reference.part in blocks:
            frames.append((iter(blocks.references(reference.part)), world_rot, world_pos,
                           child_color))
        else:
            placed.append(PlacedPart(reference.part, child_color, world_rot, world_pos,
                                     reference.line))
    return placed


def _footprint_axes(rotation: Matrix, line: int, source: str) -> bool:
    """True when the part's long side (local X) lies along world X; checks the rotation."""
    if rotation == IDENTITY:  # what exporters write for most bricks
        return True
    # composed sub-file transforms may overflow to inf or nan: no rotation at all
    if not all(math.isfinite(v) for v in rotation) or max(
            abs(v - round(v)) for v in rotation) > ROTATION_TOLERANCE:
        raise FormatError("rotation is not a multiple of 90 degrees", file=source, line=line)
    r = [round(v) for v in rotation]
    if r[4] != 1 or r[3] or r[5] or r[1] or r[7]:
        raise FormatError(
            "brick is not upright (rotation about a horizontal axis)", file=source, line=line
        )
    # the XZ block (r0 r2 / r6 r8) must be a signed permutation
    rows = (abs(r[0]) + abs(r[2]), abs(r[6]) + abs(r[8]))
    columns = (abs(r[0]) + abs(r[6]), abs(r[2]) + abs(r[8]))
    if rows != (1, 1) or columns != (1, 1):
        raise FormatError("rotation is not a signed permutation", file=source, line=line)
    if r[0] * r[8] - r[2] * r[6] != 1:  # the determinant, with the middle row (0, 1, 0)
        raise FormatError("rotation is mirrored", file=source, line=line)
    return abs(r[0]) == 1


def parse_ldraw(
    text: str, *, source: str = "<input>", inventory: Inventory = DEFAULT_INVENTORY,
    max_bricks: int = MAX_BRICKS,
) -> BrickDesign:
    main, raw_blocks = _split_files(text)
    if not main:
        raise FormatError("no LDraw lines", file=source)
    blocks = _Blocks(raw_blocks, source)
    _count_bricks(blocks, main, max_bricks)
    placed = _flatten(blocks, main)
    if not placed:
        raise FormatError("no bricks (no type-1 lines)", file=source)
    rows = [_grid_brick(p, inventory, source) for p in placed]
    lowest = max(row[3] for row in rows)
    min_x = min(row[1] for row in rows)
    min_y = min(row[2] for row in rows)
    shift_x, shift_y = max(0, -min_x), max(0, -min_y)
    bricks = []
    for index, ((footprint, x, y, origin_y, color, line), part) in enumerate(
            zip(rows, placed, strict=True)):
        layer = (lowest - origin_y) / LDU_PER_LAYER
        if not math.isfinite(layer) or \
                abs(layer - round(layer)) * LDU_PER_LAYER > GRID_TOLERANCE_LDU:
            raise FormatError(
                f"part {part.part} is off the layer grid (plates are not supported)",
                file=source, line=line,
            )
        fields = {"h": footprint[0], "w": footprint[1], "x": x + shift_x, "y": y + shift_y,
                  "z": round(layer), "color": None if color == MAIN_COLOR else color}
        bricks.append(make_brick(fields, label=f"brick {index} ({part.part})", source=source,
                                 line=line))
    meta = {"ldraw_shift_studs": [shift_x, shift_y]} if shift_x or shift_y else {}
    return BrickDesign(bricks=tuple(bricks), meta=meta)


def _grid_brick(
    placed: PlacedPart, inventory: Inventory, source: str
) -> tuple[tuple[int, int], int, int, float, int, int]:
    part_id = placed.part.removesuffix(".dat")
    brick_type = inventory.by_part(part_id)
    if brick_type is None:
        known = ", ".join(t.ldraw_part for t in inventory.types)
        raise FormatError(
            f"part {placed.part} is not a basic brick of the inventory ({known})",
            file=source, line=placed.line,
        )
    along_x = _footprint_axes(placed.rotation, placed.line, source)
    ex, ez = (brick_type.long, brick_type.short) if along_x else (brick_type.short, brick_type.long)
    cx, cy, cz = placed.position
    grid = []
    for centre, extent in ((cx, ex), (cz, ez)):
        corner = (centre - LDU_PER_STUD / 2 * extent) / LDU_PER_STUD
        if not math.isfinite(corner) or \
                abs(corner - round(corner)) * LDU_PER_STUD > GRID_TOLERANCE_LDU:
            raise FormatError(f"part {placed.part} is off the stud grid", file=source,
                              line=placed.line)
        grid.append(round(corner))
    return (ex, ez), grid[0], grid[1], float(cy), placed.color, placed.line


def _rotation_for(brick: Brick) -> str:
    if brick.h >= brick.w:
        return "1 0 0 0 1 0 0 0 1"
    return "0 0 -1 0 1 0 1 0 0"


def _fmt(value: float) -> str:
    return f"{value:g}"


def format_ldraw(
    design: BrickDesign,
    *,
    steps: Sequence[Sequence[int]] | None = None,
    inventory: Inventory = DEFAULT_INVENTORY,
    name: str = "design.ldr",
    mpd: bool = False,
) -> str:
    """LDraw text; ``steps`` groups brick indices into building steps (default: one each)."""
    if steps is None:
        steps = [[i] for i in range(len(design.bricks))]
    lines = []
    if mpd:
        lines.append(f"0 FILE {name}")
    lines += [f"0 {design.source or 'p2p design'}", f"0 Name: {name}", "0 Author: p2p"]
    if design.license:
        lines.append(f"0 !LICENSE {design.license}")
    for step in steps:
        for index in step:
            lines.append(_type1_line(design.bricks[index], inventory))
        lines.append("0 STEP")
    if mpd:
        lines.append("0 NOFILE")
    return "\r\n".join(lines) + "\r\n"


def _type1_line(brick: Brick, inventory: Inventory) -> str:
    brick_type = inventory.type_of(brick.h, brick.w)
    if brick_type is None:
        raise FormatError(f"brick {brick.to_text()}: size {brick.size} has no LDraw part")
    x = LDU_PER_STUD * brick.x + LDU_PER_STUD / 2 * brick.h
    z = LDU_PER_STUD * brick.y + LDU_PER_STUD / 2 * brick.w
    y = -LDU_PER_LAYER * (brick.z + 1)
    color = MAIN_COLOR if brick.color is None else brick.color
    return (
        f"1 {color} {_fmt(x)} {_fmt(y)} {_fmt(z)} {_rotation_for(brick)} "
        f"{brick_type.ldraw_part}.dat"
    )
