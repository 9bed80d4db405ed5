"""BrickGPT text: one brick a line, ``2x4 (3,5,0)``."""

from __future__ import annotations

import re
from dataclasses import dataclass

from p2p_core.bricks import DEFAULT_INVENTORY, MAX_COORD, Brick, BrickDesign, Inventory
from p2p_core.errors import FormatError
from p2p_core.formats.limits import MAX_BRICKS, too_many_bricks

_NUM = r"\s*(\d{1,5})\s*"
BRICK_LINE = re.compile(rf"^\s*(\d{{1,4}})\s*x\s*(\d{{1,4}})\s*\({_NUM},{_NUM},{_NUM}\)\s*$")


@dataclass(frozen=True)
class LineProblem:
    line: int
    text: str
    reason: str

    def __str__(self) -> str:
        return f"line {self.line}: {self.reason}: {self.text[:60]!r}"


def parse_brick_line(text: str, inventory: Inventory = DEFAULT_INVENTORY) -> Brick:
    """One brick from one line; raises ``ValueError`` with the reason."""
    match = BRICK_LINE.match(text)
    if match is None:
        raise ValueError("not a brick line (expected like '2x4 (3,5,0)')")
    h, w, x, y, z = (int(g) for g in match.groups())
    if inventory.type_of(h, w) is None:
        raise ValueError(f"size {h}x{w} is not in the inventory ({', '.join(inventory.names)})")
    for name, value in (("x", x), ("y", y), ("z", z)):
        if value >= MAX_COORD:
            raise ValueError(f"{name}={value} is beyond the largest coordinate {MAX_COORD - 1}")
    return Brick(h=h, w=w, x=x, y=y, z=z)


def parse_text(
    text: str,
    *,
    source: str = "<input>",
    inventory: Inventory = DEFAULT_INVENTORY,
    lenient: bool = False,
    max_bricks: int = MAX_BRICKS,
) -> tuple[BrickDesign, list[LineProblem]]:
    """Parse BrickGPT text. Blank lines and ``#`` comments are skipped.

    Strict (default): the first bad line raises :class:`FormatError`. Lenient: good lines are
    kept and the bad ones returned, by line number. More than ``max_bricks`` bricks is an
    error in both.
    """
    bricks: list[Brick] = []
    problems: list[LineProblem] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if len(bricks) == max_bricks and BRICK_LINE.match(stripped):
            raise too_many_bricks(max_bricks, source=source, line=number)
        try:
            bricks.append(parse_brick_line(stripped, inventory))
        except ValueError as exc:
            if not lenient:
                raise FormatError(f"{exc}: {stripped[:60]!r}", file=source, line=number) from None
            problems.append(LineProblem(number, stripped, str(exc)))
    return BrickDesign(bricks=tuple(bricks)), problems


def format_text(design: BrickDesign) -> str:
    return design.to_text()
