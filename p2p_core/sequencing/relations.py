"""The finished design as bit masks: who rests on whom, who covers whom, whose columns are solid.

The search visits many sub-structures (sets of present bricks); each is one Python ``int``
with bit ``b`` set when brick ``b`` is present, so set operations and memo keys are cheap.
Everything here is computed once per design from its cells.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from p2p_core.bricks import Brick, BrickDesign

Cell = tuple[int, int, int]
Column = tuple[int, int]
EMPTY = -1


def bits(mask: int) -> Iterator[int]:
    """The indices of the set bits of ``mask``, lowest first."""
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def mask_of(indices: Iterable[int]) -> int:
    mask = 0
    for index in indices:
        mask |= 1 << index
    return mask


@dataclass(frozen=True)
class Relations:
    """Relations between the bricks of one finished design, as bit masks per brick.

    - ``rests_on[b]``: bricks directly below ``b`` that hold it by studs; ``carries[b]``: the
      bricks directly above resting on it.
    - ``side[b]``: bricks touching ``b`` sideways on its layer.
    - ``over[b]`` / ``under[b]``: every brick with a cell in ``b``'s footprint columns on a
      higher / lower layer (what a tool coming straight down from above would hit / what
      stands in the columns under ``b``); ``near_under[b]``: those of them within
      ``clearance`` layers below ``b`` (the room a place-up tool needs under it).
    - ``beside_above[b]``: bricks beside ``b``'s columns, within ``tool_side.studs`` of its
      footprint, more than ``tool_side.layers`` above it: the tool is wider than the brick,
      and it comes down beside them to the press. (From below, the tool comes in level,
      under the brick; allocation and motion planning judge that approach.)
    - ``column_owners[b][k]``: for the ``k``-th cell ``(i, j)`` of ``b``, the owner of
      ``(i, j, z)`` for ``z`` from ``b``'s layer - 1 down to 0 (``EMPTY`` where no brick is).
    """

    n: int
    z: tuple[int, ...]
    footprint: tuple[tuple[Column, ...], ...]
    owner: dict[Cell, int]
    movable: int
    fixed: int
    base: int
    rests_on: tuple[int, ...]
    carries: tuple[int, ...]
    side: tuple[int, ...]
    over: tuple[int, ...]
    under: tuple[int, ...]
    near_under: tuple[int, ...]
    beside_above: tuple[int, ...]
    clearance: int
    column_owners: tuple[tuple[tuple[int, ...], ...], ...]
    solid_below: tuple[bool, ...]
    top_down: tuple[int, ...]
    tops: dict[Column, int]
    # lowest layer whose underside a support arm can push up under (the tool and its sensor
    # must fit between the plate and the brick); 0 accepts any layer
    support_min_layer: int = 0
    # how far (studs, press centre to cell centre) a hold from the top must stay from a
    # press from the top: both tools come down, and their force sensors are wide; 0: any
    top_hold_min_studs: float = 0.0
    # lowest layer a brick may be pressed up into place from below (the placing tool and
    # its sensor come in under the brick, as a support arm does); 0 accepts any layer
    place_up_min_layer: int = 0

    @property
    def all(self) -> int:
        return (1 << self.n) - 1

    def owner_at(self, i: int, j: int, z: int) -> int:
        return self.owner.get((i, j, z), EMPTY)

    def occupied(self, present: int, i: int, j: int, z: int) -> bool:
        """Whether cell ``(i, j, z)`` holds a brick of ``present``."""
        who = self.owner.get((i, j, z), EMPTY)
        return who != EMPTY and bool(present >> who & 1)

    def column_top(self, i: int, j: int) -> int:
        """The highest layer of the finished design in column ``(i, j)``, or -1."""
        return self.tops.get((i, j), -1)


@dataclass(frozen=True)
class ToolSide:
    """How far a press tool from above reaches beside the brick it presses: ``studs`` around
    the footprint (0: the tool is no wider than the brick), and the layers above it within
    which bricks there are passed by its contact allowance."""

    studs: int = 0
    layers: int = 2


def build_relations(
    design: BrickDesign, clearance: int = 1, support_min_layer: int = 0,
    tool_side: ToolSide = ToolSide(), top_hold_min_studs: float = 0.0,
    place_up_min_layer: int = 0,
) -> Relations:
    bricks = design.bricks
    n = len(bricks)
    footprint = tuple(
        tuple((i, j) for i in range(b.x, b.x + b.h) for j in range(b.y, b.y + b.w))
        for b in bricks
    )
    owner: dict[Cell, int] = {}
    for index, brick in enumerate(bricks):
        for i, j in footprint[index]:
            owner.setdefault((i, j, brick.z), index)
    rests_on, carries, side, over, under, near_under = [], [], [], [], [], []
    column_owners, solid_below = [], []
    tops: dict[Column, int] = {}
    for (i, j, z) in owner:
        tops[(i, j)] = max(tops.get((i, j), -1), z)
    for index, brick in enumerate(bricks):
        z = brick.z
        cells = footprint[index]
        rests_on.append(_owners_mask(owner, ((i, j, z - 1) for i, j in cells), index))
        carries.append(_owners_mask(owner, ((i, j, z + 1) for i, j in cells), index))
        side.append(_owners_mask(owner, _side_cells(cells, z), index))
        over.append(_owners_mask(
            owner, ((i, j, k) for i, j in cells for k in range(z + 1, tops[(i, j)] + 1)), index))
        columns = tuple(
            tuple(owner.get((i, j, k), EMPTY) for k in range(z - 1, -1, -1)) for i, j in cells
        )
        column_owners.append(columns)
        under.append(mask_of(o for col in columns for o in col if o != EMPTY))
        near_under.append(mask_of(o for col in columns for o in col[:clearance] if o != EMPTY))
        solid_below.append(all(o != EMPTY for col in columns for o in col))
    beside_above = _beside_above(bricks, footprint, owner, tool_side)
    fixed = mask_of(i for i, b in enumerate(bricks) if b.fixed)
    base = mask_of(i for i, b in enumerate(bricks) if b.z == 0 or b.fixed)
    return Relations(
        n=n,
        z=tuple(b.z for b in bricks),
        footprint=footprint,
        owner=owner,
        movable=((1 << n) - 1) & ~fixed,
        fixed=fixed,
        base=base,
        rests_on=tuple(rests_on),
        carries=tuple(carries),
        side=tuple(side),
        over=tuple(over),
        under=tuple(under),
        near_under=tuple(near_under),
        beside_above=beside_above,
        clearance=clearance,
        support_min_layer=support_min_layer,
        top_hold_min_studs=top_hold_min_studs,
        place_up_min_layer=place_up_min_layer,
        column_owners=tuple(column_owners),
        solid_below=tuple(solid_below),
        top_down=tuple(sorted(range(n), key=lambda k: -bricks[k].z)),
        tops=tops,
    )


def _beside_above(bricks: tuple[Brick, ...], footprint: tuple[tuple[Column, ...], ...],
                  owner: dict[Cell, int], tool: ToolSide) -> tuple[int, ...]:
    above = [0] * len(bricks)
    if tool.studs <= 0:
        return tuple(above)
    by_column: dict[Column, list[tuple[int, int]]] = {}
    for (i, j, z), who in owner.items():
        by_column.setdefault((i, j), []).append((z, who))
    g = tool.studs
    for index, brick in enumerate(bricks):
        own = set(footprint[index])
        for i in range(brick.x - g, brick.x + brick.h + g):
            for j in range(brick.y - g, brick.y + brick.w + g):
                if (i, j) in own:
                    continue
                for z, who in by_column.get((i, j), ()):
                    if z > brick.z + tool.layers:
                        above[index] |= 1 << who
    return tuple(above)


def _owners_mask(owner: dict[Cell, int], cells: Iterable[Cell], me: int) -> int:
    mask = 0
    for cell in cells:
        who = owner.get(cell, EMPTY)
        if who != EMPTY and who != me:
            mask |= 1 << who
    return mask


def _side_cells(cells: tuple[Column, ...], z: int) -> Iterator[Cell]:
    own = set(cells)
    for i, j in cells:
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if (i + di, j + dj) not in own:
                yield (i + di, j + dj, z)
