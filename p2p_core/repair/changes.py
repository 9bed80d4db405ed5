"""What an edit changed: bricks taken out and put in, voxels added and removed."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from p2p_core.bricks import Brick


def _box(b: Brick) -> tuple[int, int, int, int, int]:
    return (b.x, b.y, b.z, b.h, b.w)


def _cells(bricks: list[Brick] | tuple[Brick, ...]) -> set[tuple[int, int, int]]:
    return {cell for b in bricks for cell in b.cells()}


@dataclass(frozen=True)
class Change:
    bricks_removed: int
    bricks_added: int
    voxels_added: int
    voxels_removed: int

    @property
    def bricks_changed(self) -> int:
        """Bricks of the original that are gone, plus new bricks that are not a move of one."""
        return max(self.bricks_removed, self.bricks_added)


def change_between(before: list[Brick] | tuple[Brick, ...],
                   after: list[Brick] | tuple[Brick, ...]) -> Change:
    """The difference of two brick lists, by position and footprint (order and colour aside)."""
    old, new = Counter(map(_box, before)), Counter(map(_box, after))
    old_cells, new_cells = _cells(before), _cells(after)
    return Change(
        bricks_removed=sum((old - new).values()),
        bricks_added=sum((new - old).values()),
        voxels_added=len(new_cells - old_cells),
        voxels_removed=len(old_cells - new_cells),
    )
