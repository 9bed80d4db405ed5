"""Repairs of a legolized design: re-brick a failing region, or widen it with a support.

* **Re-brick**: take the failing bricks and their neighbours (two studs around, one layer
  above and below), and tile those cells again with fresh seeded noise and the other
  orientation phase. The shape stays exactly the same; only the layout changes.
* **Widen**: add a one-stud column of bricks under the failing part, down to the nearest
  grounded brick or the baseplate (the shortest such column), or, where such a column would
  be long, thicken the region by one layer on top so that the new layer ties it to its
  grounded neighbours. The shape grows by those voxels, and the candidate reports how many
  were added.
* **Trim**: a floating scrap of a few cells at an edge (a rim corner that overhangs by two
  studs) is simply left out; the candidate reports how many voxels were dropped.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

from p2p_core.bricks import Brick, BrickDesign, Inventory
from p2p_core.generation.tiling import (
    BoolGrid,
    TilingWeights,
    footprints_of,
    occupancy,
    state_from_bricks,
    tile_layer,
)
from p2p_core.geometry import DesignGeometry

REGION_MARGIN = 2  # studs around a failing brick that are re-bricked with it


def floating_components(bricks: list[Brick]) -> list[list[int]]:
    """Groups of bricks (indices) joined to neither the baseplate nor a grounded brick."""
    return DesignGeometry(BrickDesign(bricks=tuple(bricks))).floating()


def region_around(bricks: list[Brick], seeds: Iterable[int], margin: int = REGION_MARGIN,
                  layers: int = 1) -> set[int]:
    """The seed bricks plus every movable brick within ``margin`` studs, ``layers`` layers
    above and below (a fixed pedestal brick is never re-bricked)."""
    boxes = [bricks[i] for i in seeds]
    chosen: set[int] = set()
    for index, other in enumerate(bricks):
        for b in boxes:
            if not other.fixed and abs(other.z - b.z) <= layers and (
                other.x < b.x + b.h + margin and b.x - margin < other.x + other.h
                and other.y < b.y + b.w + margin and b.y - margin < other.y + other.w
            ):
                chosen.add(index)
                break
    return chosen


def rebrick(bricks: list[Brick], failing: Iterable[int], inventory: Inventory,
            rng: np.random.Generator, shape: tuple[int, int, int],
            weights: TilingWeights | None = None) -> tuple[list[Brick], int]:
    """Tile the failing region again; returns the bricks and how many were removed."""
    return retile_region(bricks, region_around(bricks, failing), inventory, rng, shape, weights)


def retile_region(bricks: list[Brick], region: set[int], inventory: Inventory,
                  rng: np.random.Generator, shape: tuple[int, int, int],
                  weights: TilingWeights | None = None) -> tuple[list[Brick], int]:
    """Tile the cells of the ``region`` bricks again (the same voxels, a new layout with
    fresh seeded noise); returns the bricks and how many were removed."""
    if not region:
        return bricks, 0
    kept = [b for i, b in enumerate(bricks) if i not in region]
    removed = [bricks[i] for i in sorted(region)]
    cells = occupancy(removed, shape)
    colors = {(b.x, b.y, b.z): b.color for b in removed}
    color = next(iter(colors.values()), None)
    state = state_from_bricks(shape, kept)
    footprints = footprints_of(inventory)
    phase = int(rng.integers(2))
    for z in sorted({b.z for b in removed}):
        first_new = len(state.bricks)
        tile_layer(state, cells[:, :, z], z, footprints, weights or TilingWeights(), phase, rng,
                   color)
        for index in range(first_new, len(state.bricks)):
            state.link_above(index)
    return list(state.bricks), len(removed)


def owner_grid(bricks: list[Brick], shape: tuple[int, int, int]) -> npt.NDArray[np.int64]:
    """Index of the brick in each cell, -1 where empty."""
    owner = np.full(shape, -1, dtype=np.int64)
    for index, b in enumerate(bricks):
        owner[b.x:b.x + b.h, b.y:b.y + b.w, b.z] = index
    return owner


def _column_below(owner: np.ndarray, grounded: np.ndarray, i: int, j: int,
                  z: int) -> list[tuple[int, int, int]] | None:
    """Empty cells under (i, j, z) down to a grounded brick or the baseplate; None when the
    column ends on a brick that is not grounded itself."""
    column: list[tuple[int, int, int]] = []
    for k in range(z - 1, -1, -1):
        below = int(owner[i, j, k])
        if below >= 0:
            return column if grounded[below] else None
        column.append((i, j, k))
    return column


def _pillar(owner: np.ndarray, grounded: np.ndarray, brick: Brick) -> list[tuple[int, int, int]]:
    """The shortest support column under one of the brick's cells; empty when none fits."""
    best: list[tuple[int, int, int]] = []
    for i in range(brick.x, brick.x + brick.h):
        for j in range(brick.y, brick.y + brick.w):
            column = _column_below(owner, grounded, i, j, brick.z)
            if column and (not best or len(column) < len(best)):
                best = column
    return best


def add_support(bricks: list[Brick], failing: Iterable[int],
                shape: tuple[int, int, int]) -> tuple[list[Brick], int]:
    """A 1x1 column under the lowest failing brick that can get one; returns the bricks and
    how many voxels were added (0: no column fits)."""
    geometry = DesignGeometry(BrickDesign(bricks=tuple(bricks)))
    grounded = np.zeros(len(bricks), bool)
    for component in geometry.components():
        if geometry.grounded[component].any():
            grounded[component] = True
    owner = owner_grid(bricks, shape)
    for index in sorted(failing, key=lambda i: (bricks[i].z, i)):
        column = _pillar(owner, grounded, bricks[index])
        if column:
            color = bricks[index].color
            added = [Brick(h=1, w=1, x=i, y=j, z=k, color=color) for i, j, k in column]
            return bricks + added, len(added)
    return bricks, 0


def grid_of(bricks: list[Brick], shape: tuple[int, int, int]) -> BoolGrid:
    return occupancy(bricks, shape)


def thicken(bricks: list[Brick], component: list[int], inventory: Inventory,
            rng: np.random.Generator, shape: tuple[int, int, int],
            weights: TilingWeights | None = None) -> tuple[list[Brick], int]:
    """Add a layer on top of a floating part and its neighbours, then re-brick both layers;
    returns the bricks and how many voxels were added (0: no room above)."""
    top = max(bricks[i].z for i in component)
    if top + 1 >= shape[2]:
        return bricks, 0
    region = {i for i in region_around(bricks, [i for i in component if bricks[i].z == top])
              if bricks[i].z == top}
    grid = occupancy(bricks, shape)
    new = np.zeros(shape, bool)
    for index in region:
        b = bricks[index]
        new[b.x:b.x + b.h, b.y:b.y + b.w, top + 1] = True
    new &= ~grid
    added = int(new.sum())
    if added == 0:
        return bricks, 0
    above = {i for i, b in enumerate(bricks) if b.z == top + 1
             and new[b.x:b.x + b.h, b.y:b.y + b.w, top + 1].any()}
    color = bricks[component[0]].color
    filler = [Brick(h=1, w=1, x=int(i), y=int(j), z=top + 1, color=color)
              for i, j in zip(*np.nonzero(new[:, :, top + 1]), strict=True)]
    merged = bricks + filler
    seeds = sorted(region | above | set(range(len(bricks), len(merged))))
    rebuilt, _ = rebrick(merged, seeds, inventory, rng, shape, weights)
    return rebuilt, added


def trim(bricks: list[Brick], component: list[int]) -> tuple[list[Brick], int]:
    """Leave a floating scrap out; returns the bricks and how many voxels were dropped."""
    dropped = set(component)
    cells = sum(bricks[i].h * bricks[i].w for i in dropped)
    return [b for i, b in enumerate(bricks) if i not in dropped], cells


def support_length(bricks: list[Brick], component: list[int],
                   shape: tuple[int, int, int]) -> int | None:
    """Cells of the shortest support column under the component (None: none fits)."""
    geometry = DesignGeometry(BrickDesign(bricks=tuple(bricks)))
    grounded = np.zeros(len(bricks), bool)
    for group in geometry.components():
        if geometry.grounded[group].any():
            grounded[group] = True
    owner = owner_grid(bricks, shape)
    lengths = [len(column) for i in component if (column := _pillar(owner, grounded, bricks[i]))]
    return min(lengths) if lengths else None
