"""Legs under low spans: a slab the cell cannot push up under gets a leg wherever it is more
than ``reach`` studs from anything it rests on.

The robot presses each brick in with 2.2 kg. Clutch cannot carry that at the tip of a
cantilever; only compression can, down a column of bricks. Under a span that is too low for a
support arm (below ``below_layer``, the GP4 cell's 7), every brick must therefore sit close to
a column, so a seat or a bed frame wider than its legs can reach is given more legs. Measured
on benches: 2x2 legs with gaps of 3 studs sequence every time, gaps of 5 half the time.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from p2p_core.generation.voxels import BoolGrid

LEG = 2  # studs: a 2x2 leg is a column of 2x2 bricks, each pressed over itself


def _drop(voxels: BoolGrid, i: int, j: int, z: int) -> int:
    """How many empty layers lie under cell (i, j, z) before a voxel or the plate."""
    k = z - 1
    while k >= 0 and not voxels[i, j, k]:
        k -= 1
    return z - 1 - k


def _far_cells(voxels: BoolGrid, z: int, reach: int) -> BoolGrid:
    """Cells of layer ``z`` farther than ``reach`` (Chebyshev) from every cell that rests on
    the layer below."""
    layer = voxels[:, :, z]
    rested = layer & voxels[:, :, z - 1]
    if not rested.any():
        return layer.copy()
    near: BoolGrid = ndimage.binary_dilation(rested, structure=np.ones((3, 3), bool),
                                             iterations=reach)
    far: BoolGrid = layer & ~near
    return far


def _leg_window(voxels: BoolGrid, z: int, i: int, j: int) -> tuple[int, int] | None:
    """The corner of a LEG x LEG window that covers (i, j), lies under the slab and over
    empty cells, preferring the slab's edge (where legs belong)."""
    layer = voxels[:, :, z]
    nx, ny = layer.shape
    best: tuple[int, tuple[int, int]] | None = None
    for x in range(i - LEG + 1, i + 1):
        for y in range(j - LEG + 1, j + 1):
            if x < 0 or y < 0 or x + LEG > nx or y + LEG > ny:
                continue
            if not layer[x:x + LEG, y:y + LEG].all() or voxels[x:x + LEG, y:y + LEG, z - 1].any():
                continue
            ring = layer[max(x - 1, 0):x + LEG + 1, max(y - 1, 0):y + LEG + 1]
            edge = int(ring.size - ring.sum())
            if best is None or edge > best[0]:
                best = (edge, (x, y))
    return None if best is None else best[1]


def _edge_first(layer: BoolGrid, cells: list[tuple[int, int]]) -> tuple[int, int]:
    padded = np.pad(layer, 1)
    return max(cells, key=lambda c: (int(9 - padded[c[0]:c[0] + 3, c[1]:c[1] + 3].sum()),
                                     -c[0], -c[1]))


def support_spans(voxels: BoolGrid, below_layer: int = 7, reach: int = 2) -> tuple[BoolGrid, int]:
    """``voxels`` with legs added under spans below ``below_layer``; and the voxels added."""
    grid = voxels.copy()
    added = 0
    for z in range(1, min(below_layer, grid.shape[2])):
        for _ in range(grid.shape[0] * grid.shape[1]):
            far = _far_cells(grid, z, reach)
            cells = [(int(i), int(j)) for i, j in zip(*np.nonzero(far), strict=True)]
            placed = False
            while cells and not placed:
                i, j = _edge_first(grid[:, :, z], cells)
                cells.remove((i, j))
                window = _leg_window(grid, z, i, j)
                if window is not None:
                    added += _fill_leg(grid, z, *window)
                    placed = True
            if not placed:
                break
    return grid, added


def _fill_leg(grid: BoolGrid, z: int, x: int, y: int) -> int:
    added = 0
    for i in range(x, x + LEG):
        for j in range(y, y + LEG):
            drop = _drop(grid, i, j, z)
            grid[i, j, z - drop:z] = True
            added += drop
    return added
