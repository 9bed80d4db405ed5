"""The geometric action mask: can a tool reach a brick, where it presses, where an arm supports.

All questions are asked about ``present``, the structure right after the brick is placed
(the brick itself included), exactly as the disassembly search sees it.

- **place-down** (press from above) needs every cell above the brick's footprint empty: the
  brick and the tool come straight down.
- **place-up** (hold from below, press up) needs the ``clearance`` layers under the footprint
  empty (down to the plate where that is nearer; never on the plate itself), a brick above to
  press it into, and a support from the top (see :func:`top_support_over`). The tool reaches
  into that gap from the side, as the real cell did for the last brick of the APEX-MR letter
  S (a 3-layer gap under bricks). The default clearance of 1 layer is the published action
  mask's rule (a brick covered right above and right below cannot be pressed in).
- A brick covered both above and below has neither skill. In disassembly order no placement
  can block a later brick: every later brick was checked with this one already present.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal

from p2p_core.artifacts.stability import SupportPillar, VirtualLoad
from p2p_core.sequencing.relations import EMPTY, Column, Relations, bits

ColumnKind = Literal["solid", "pillar", "open"]


@dataclass(frozen=True)
class Press:
    """Where the tool presses: footprint ``h`` x ``w`` at ``(x, y)`` on the brick's ``side``."""

    x: int
    y: int
    h: int
    w: int
    side: Literal["top", "bottom"]

    @property
    def centre(self) -> tuple[float, float]:
        return (self.x + self.h / 2, self.y + self.w / 2)

    def cells(self) -> list[Column]:
        return [(i, j) for i in range(self.x, self.x + self.h)
                for j in range(self.y, self.y + self.w)]

    def load(self, brick_z: int, mass_kg: float) -> VirtualLoad:
        """The virtual press brick, one layer above the pressed brick."""
        return VirtualLoad(x=self.x, y=self.y, z=brick_z + 1, mass_kg=mass_kg,
                           h=self.h, w=self.w)


@dataclass(frozen=True)
class Skills:
    down: bool
    up: bool


class BrickGeometry:
    """Per-brick geometry the mask needs, computed on first use."""

    def __init__(self, rel: Relations, index: int):
        self.rel = rel
        self.index = index
        self.z = rel.z[index]
        self.cells = rel.footprint[index]

    @cached_property
    def centre(self) -> tuple[float, float]:
        xs = [i for i, _ in self.cells]
        ys = [j for _, j in self.cells]
        return ((min(xs) + max(xs) + 1) / 2, (min(ys) + max(ys) + 1) / 2)

    @cached_property
    def windows(self) -> tuple[tuple[Press, tuple[int, ...]], ...]:
        """Every press footprint on the top face (1x2 either way; 1x1 on a 1x1 brick),
        with the positions of its cells in :attr:`cells`, nearest the centre first."""
        return self._windows([(1, 2), (2, 1)] if len(self.cells) > 1 else [(1, 1)])

    @cached_property
    def single_studs(self) -> tuple[tuple[Press, tuple[int, ...]], ...]:
        """1x1 press footprints, one per cell (the optional small press)."""
        return self._windows([(1, 1)])

    def _windows(self, shapes: list[tuple[int, int]]
                 ) -> tuple[tuple[Press, tuple[int, ...]], ...]:
        position = {cell: k for k, cell in enumerate(self.cells)}
        found = []
        for i, j in self.cells:
            for h, w in shapes:
                press = Press(i, j, h, w, "top")
                if all(c in position for c in press.cells()):
                    found.append((press, tuple(position[c] for c in press.cells())))
        cx, cy = self.centre
        found.sort(key=lambda pk: (_dist(pk[0].centre, (cx, cy)), pk[0].h, pk[0].x, pk[0].y))
        return tuple(found)


def _dist(a: tuple[float, float], b: tuple[float, float]) -> float:
    return float((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2)


def skills(rel: Relations, index: int, present: int) -> Skills:
    """Which skills have a free tool path for ``index`` in ``present``."""
    down = not (rel.over[index] | rel.beside_above[index]) & present
    up = (rel.z[index] > 0 and rel.z[index] >= rel.place_up_min_layer
          and not rel.near_under[index] & present
          and bool(rel.carries[index] & present))
    return Skills(down=down, up=up)


def column_kind(rel: Relations, index: int, k: int, present: int) -> tuple[ColumnKind, int]:
    """What is under cell ``k`` of brick ``index`` in ``present``.

    ``("solid", -1)``: every cell down to the plate is occupied. ``("pillar", top_z)``: an
    occupied run under the brick, then a gap a support arm can stand in (see
    :func:`gap_below`), filled by a pillar on layers ``..top_z``. ``("open", -1)``: weight
    cannot go straight down and no arm can reach in.
    """
    owners = rel.column_owners[index][k]
    depth = 0
    while depth < len(owners) and owners[depth] != EMPTY and present >> owners[depth] & 1:
        depth += 1
    if depth == len(owners):
        return ("solid", -1)
    i, j = rel.footprint[index][k]
    top = rel.z[index] - 1 - depth
    if gap_below(rel, i, j, top + 1, present):
        return ("pillar", top)
    return ("open", -1)


def gap_below(rel: Relations, i: int, j: int, z: int, present: int) -> bool:
    """Whether a support arm can push up under cell ``(i, j, z)``: the cells under it are
    empty down to the plate, or empty for at least ``clearance`` layers with solid bricks
    from there down to the plate (the arm reaches into the gap from the side; the force
    model's pillar then fills exactly the gap)."""
    if z <= 0:
        return False
    bottom = z - 1
    while bottom >= 0 and not rel.occupied(present, i, j, bottom):
        bottom -= 1
    if bottom < 0:
        return True
    if z - 1 - bottom < rel.clearance:
        return False
    return all(rel.occupied(present, i, j, k) for k in range(bottom))


def bottom_supports(rel: Relations, i: int, j: int, present: int) -> list[SupportPillar]:
    """Every place in column ``(i, j)`` where an arm can push up under a present brick."""
    found = []
    for z in range(max(1, rel.support_min_layer), rel.column_top(i, j) + 1):
        if (rel.occupied(present, i, j, z) and not rel.occupied(present, i, j, z - 1)
                and gap_below(rel, i, j, z, present)):
            found.append(SupportPillar(x=i, y=j, top_z=z - 1))
    return found


def top_support(rel: Relations, i: int, j: int, present: int) -> SupportPillar | None:
    """A fixed cell on top of the highest present brick of column ``(i, j)``."""
    for z in range(rel.column_top(i, j), -1, -1):
        if rel.occupied(present, i, j, z):
            return SupportPillar(x=i, y=j, top_z=z + 1, from_above=True)
    return None


def top_support_over(rel: Relations, index: int, k: int, present: int) -> SupportPillar | None:
    """For place-up at cell ``k``: a support on top of the stack above that cell.

    The press pushes the brick up into the brick above it; with the support on top of the
    unbroken stack of present bricks over that cell, the push runs straight up the stack
    into the support in pure compression.
    """
    i, j = rel.footprint[index][k]
    z = rel.z[index] + 1
    if not rel.occupied(present, i, j, z):
        return None
    while rel.occupied(present, i, j, z):
        z += 1
    for above in range(z + 1, rel.column_top(i, j) + 1):
        if rel.occupied(present, i, j, above):
            return None
    return SupportPillar(x=i, y=j, top_z=z, from_above=True)


def support_candidates(
    rel: Relations, index: int, press: Press, present: int, region: int, failing: int = 0
) -> list[SupportPillar]:
    """Every support point in ``region``, the likeliest to help first.

    Six groups, taken in turn (one from each, then the next from each, ...) so the first
    few tries are of different kinds:

    1. pushes from below on the pressed brick itself, nearest the press first (a second
       load path through the brick: the overhang held where it grows);
    2. pushes from below on the bricks under it, in its columns (the press goes straight
       down into the support);
    3. pushes from below under the bricks that failed under the unsupported press, nearest
       the press first (a prop near the load);
    4. holds from the top on those bricks where they rest on a joint, the most overhanging
       brick first, farthest from the press first (a clamp on the root of a cantilever,
       where the unloaded end would peel off);
    5. and 6. the same pushes and holds on every other brick of the region.

    Holds from the top never sit on the pressed brick: its tool is there. Beside a press
    from the top they keep ``rel.top_hold_min_studs`` from the press centre.
    """
    own = set(rel.footprint[index])
    groups: list[list[tuple[tuple[float, ...], SupportPillar]]] = [[], [], [], [], [], []]
    centre = press.centre
    # _dist is squared
    top_room = rel.top_hold_min_studs ** 2 if press.side == "top" else 0.0
    for other in bits(region):
        weak = bool(failing >> other & 1)
        overhang = _overhang(rel, other, present)
        for i, j in rel.footprint[other]:
            distance = _dist((i + 0.5, j + 0.5), centre)
            for below in bottom_supports(rel, i, j, present):
                if held_brick(rel, below) == other:
                    group = (0 if other == index else 1 if (i, j) in own
                             else 2 if weak else 4)
                    groups[group].append(((distance, i, j), below))
            if (i, j) in own or distance < top_room or not _rests(rel, other, i, j, present):
                continue
            above = top_support(rel, i, j, present)
            if above is not None and held_brick(rel, above) == other:
                groups[3 if weak else 5].append(((-overhang, -distance, i, j), above))
    ordered = [[pillar for _, pillar in sorted(g, key=lambda t: t[0])] for g in groups]
    found: list[SupportPillar] = []
    for turn in range(max((len(g) for g in ordered), default=0)):
        found.extend(g[turn] for g in ordered if turn < len(g))
    return found


def _rests(rel: Relations, index: int, i: int, j: int, present: int) -> bool:
    z = rel.z[index]
    return z == 0 or rel.occupied(present, i, j, z - 1)


def _overhang(rel: Relations, index: int, present: int) -> float:
    """The share of a brick's cells with nothing directly below them."""
    cells = rel.footprint[index]
    return sum(not _rests(rel, index, i, j, present) for i, j in cells) / len(cells)


def press_neighbours(rel: Relations, press: Press, brick_z: int, present: int) -> int:
    """Present bricks beside the press footprint on the layer above the pressed brick."""
    own = set(press.cells())
    mask = 0
    for i, j in own:
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if (i + di, j + dj) in own:
                continue
            who = rel.owner_at(i + di, j + dj, brick_z + 1)
            if who != EMPTY and present >> who & 1:
                mask |= 1 << who
    return mask


def held_brick(rel: Relations, pillar: SupportPillar) -> int:
    """The brick a support touches."""
    z = pillar.top_z - 1 if pillar.from_above else pillar.top_z + 1
    return rel.owner_at(pillar.x, pillar.y, z)
