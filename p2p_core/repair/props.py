"""Props: 1x1 bricks that fill the gaps under a press footprint down to the plate.

A brick whose press breaks the structure is pressed through cantilevers; once every cell
under one of its press footprints is occupied down to the plate, the press runs straight down
in pure compression (the sequencer's column argument). The prop is the footprint that needs
the fewest new voxels.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from p2p_core.bricks import Brick
from p2p_core.generation.repair import owner_grid

Cell = tuple[int, int, int]


def press_footprints(brick: Brick) -> list[tuple[tuple[int, int], ...]]:
    """The brick's 1x2 footprints in both orientations (its one cell for a 1x1)."""
    cells = [(i, j) for i in range(brick.x, brick.x + brick.h)
             for j in range(brick.y, brick.y + brick.w)]
    if len(cells) == 1:
        return [(cells[0],)]
    inside = set(cells)
    found: list[tuple[tuple[int, int], ...]] = []
    for i, j in cells:
        for di, dj in ((1, 0), (0, 1)):
            if (i + di, j + dj) in inside:
                found.append(((i, j), (i + di, j + dj)))
    return found


def gaps_under(owner: npt.NDArray[np.int64], footprint: tuple[tuple[int, int], ...],
               z: int) -> list[Cell]:
    return [(i, j, k) for i, j in footprint for k in range(z) if owner[i, j, k] < 0]


def prop_cells(bricks: list[Brick], index: int, shape: tuple[int, int, int]) -> list[Cell]:
    """The fewest empty cells that make one more press footprint of ``bricks[index]`` stand
    on solid columns (one that already does was not enough); empty when every footprint
    does or the brick is on the plate."""
    brick = bricks[index]
    owner = owner_grid(bricks, shape)
    options = [gaps for fp in press_footprints(brick) if (gaps := gaps_under(owner, fp, brick.z))]
    return min(options, key=len) if options else []


def props_for(bricks: list[Brick], index: int, shape: tuple[int, int, int],
              pairs: bool = True) -> list[Brick]:
    """The bricks that fill :func:`prop_cells`, in the colour of the brick they carry: one
    1x2 where both cells of a layer are empty (``pairs``), else 1x1s."""
    color = bricks[index].color
    layers: dict[int, list[tuple[int, int]]] = {}
    for i, j, k in prop_cells(bricks, index, shape):
        layers.setdefault(k, []).append((i, j))
    props = []
    for k in sorted(layers):
        cells = sorted(layers[k])
        if pairs and len(cells) == 2:
            (i0, j0), (i1, j1) = cells
            props.append(Brick(h=i1 - i0 + 1, w=j1 - j0 + 1, x=i0, y=j0, z=k, color=color))
        else:
            props.extend(Brick(h=1, w=1, x=i, y=j, z=k, color=color) for i, j in cells)
    return props
