"""Bricks as collision boxes in the workcell, and which bricks a tool may touch.

Every brick is a box: its footprint less 0.2 mm (0.1 mm each side, the real clearance between
neighbouring bricks) by one brick height (9.6 mm), knobs left out. Boxes are named by key:

- ``fixed:i`` a fixed brick ``i`` of the design (a pedestal), always on the plate;
- ``design:i`` movable design brick ``i`` wherever it is (in a tool, on the relay slot, placed);
- ``supply:s`` supply brick ``s`` of the task plan while it still lies in the supply;
- ``plate`` and ``table``, the fixed surfaces.

The *contact sets* of a target say what may touch while a skill works on it (everything
else keeps the clearance margins):

- the **held brick** may touch the bricks it slides past or is pressed onto: every brick one
  layer below the target, in its layer, or any number of layers above it (it comes down its
  column past them) whose footprint touches the target's, except the bricks in the way of
  the insertion (over the target for a brick pressed down; mirrored for one pressed up),
  and the plate (and the table 3.2 mm under it) for a target on the plate;
- the **tool** may touch the target and every brick within two studs of it, two layers down
  to two layers up, and the plate: the cell's tool (a 30 mm column ending in a 16 mm tip,
  wider than the real lever) hangs over the studs around the target and leans with the
  twist (APEX-MR likewise allows its tool to touch the target, side and above bricks). The
  sequencer keeps taller bricks out of that reach (``tool_side_studs``, docs/sequence.md).

A brick that blocks the insertion is therefore still caught by the held brick's check.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from p2p_core.artifacts.taskplan import SupplyBrick, TaskPlan
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.robotics.cell import PlateSpec, RelaySpec
from p2p_core.robotics.placement import BrickPose, PlateFrame
from p2p_core.robotics.spatial import Array, pose, rot_z

Footprint = tuple[int, int, int, int, int]  # x, y, layer, h, w in plate studs

BRICK_CLEARANCE_M = 0.0002
PLATE = "plate"
TABLE = "table"


def design_key(index: int, brick: Brick) -> str:
    return f"fixed:{index}" if brick.fixed else f"design:{index}"


def supply_key(supply: int) -> str:
    return f"supply:{supply}"


def brick_box(plate: PlateSpec, footprint: Footprint
              ) -> tuple[tuple[float, float, float], Array]:
    """Size (world x, y, z before the plate's yaw) and centre pose of a brick box.

    ``footprint`` is ``(x, y, z, h, w)`` in plate studs and layers (min corner).
    """
    x, y, z, h, w = footprint
    frame = PlateFrame(plate)
    centre_xy = frame.studs_to_world_xy(np.array([x + h / 2.0, y + w / 2.0]))
    pitch, height = plate.stud_pitch_m, plate.brick_height_m
    size = (h * pitch - BRICK_CLEARANCE_M, w * pitch - BRICK_CLEARANCE_M, height)
    centre = [centre_xy[0], centre_xy[1], frame.layer_bottom_z(z) + height / 2.0]
    return size, pose(rot_z(plate.yaw_rad), centre)


def design_footprint(brick: Brick, offset: tuple[int, int]) -> Footprint:
    placed = BrickPose.of(brick, offset)
    return placed.x, placed.y, placed.z, placed.h, placed.w


def supply_footprint(brick: SupplyBrick) -> Footprint:
    return brick.x, brick.y, 0, brick.h, brick.w


def relay_footprint(relay: RelaySpec, brick: Brick) -> Footprint:
    """The relay slot holds a brick with its long side along the slot's ``long_axis``."""
    short, long = min(brick.h, brick.w), max(brick.h, brick.w)
    h, w = (long, short) if relay.long_axis == "x" else (short, long)
    return relay.x_stud, relay.y_stud, 0, h, w


TOOL_GAP_STUDS = 2
TOOL_LAYERS = 2


def _overlaps(a: Footprint, b: Footprint
              ) -> tuple[int, int]:
    """Overlap of two footprints along x and y in studs (negative: the gap)."""
    ax, ay, _, ah, aw = a
    bx, by, _, bh, bw = b
    return min(ax + ah, bx + bh) - max(ax, bx), min(ay + aw, by + bw) - max(ay, by)


def held_touches(target: Footprint, other: Footprint,
                 pressed_down: bool) -> bool:
    """``other`` touches the brick being inserted at ``target`` without blocking it."""
    dz = other[2] - target[2]
    if not pressed_down:
        dz = -dz  # from below, the brick comes up its column past the bricks under it
    if dz < -1:
        return False
    ox, oy = _overlaps(target, other)
    if ox < 0 or oy < 0:
        return False
    in_the_way = ox > 0 and oy > 0 and dz >= 1
    return not in_the_way


def near_tool(target: Footprint, other: Footprint
              ) -> bool:
    """``other`` lies where the tool working on ``target`` hangs over or leans."""
    ox, oy = _overlaps(target, other)
    return abs(other[2] - target[2]) <= TOOL_LAYERS and min(ox, oy) >= -TOOL_GAP_STUDS



def _surfaces(target: Footprint) -> set[str]:
    return {PLATE, TABLE} if target[2] == 0 else set()


def held_contacts(target_key: str, target: Footprint, others: Iterable[tuple[str, Footprint]],
                  pressed_down: bool = True) -> frozenset[str]:
    keys = {key for key, footprint in others
            if key != target_key and held_touches(target, footprint, pressed_down)}
    if pressed_down:
        keys |= _surfaces(target)
    return frozenset(keys)


def tool_contacts(target_key: str, target: Footprint, others: Iterable[tuple[str, Footprint]]
                  ) -> frozenset[str]:
    keys = {target_key} | _surfaces(target)
    keys.update(key for key, footprint in others if near_tool(target, footprint))
    return frozenset(keys)


def design_footprints(design: BrickDesign, offset: tuple[int, int]
                      ) -> list[tuple[str, Footprint]]:
    return [(design_key(i, b), design_footprint(b, offset)) for i, b in enumerate(design.bricks)]


def supply_footprints(plan: TaskPlan) -> list[tuple[str, Footprint]]:
    return [(supply_key(s.id), supply_footprint(s)) for s in plan.supply]
