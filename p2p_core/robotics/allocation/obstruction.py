"""Which bricks stand in the way of an arm configuration, for chains posed off the design.

The allocation checks its chains for reach, joint limits and the table, not for the bricks:
those are the motion planner's job. A handover is the exception: the receiving tool is posed
beside the design wherever the giver's grasp and the place grasp put the brick, so its wrist
may reach into the structure, and the allocation would keep choosing that receive. Here each
checked link shape is boxed (axis-aligned, so never smaller than the shape) and tested against
the boxes of the bricks on the plate; a chain is usable at a step while no brick placed
before that step (or fixed) is within the margin of any of its boxes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.bricks import BrickDesign
from p2p_core.robotics.cell import Arm, PlateSpec
from p2p_core.robotics.placement import BrickPose, PlateFrame
from p2p_core.robotics.spatial import Array, boxes_overlap

ALWAYS = -1  # the step at which a fixed brick appears
NEVER = 1 << 30  # the first blocking step of a chain no brick blocks


@dataclass(frozen=True)
class PlacedBoxes:
    """World boxes ``(B, 6)`` (min xyz, max xyz) of the design's bricks on the plate and
    the step that places each (:data:`ALWAYS` for fixed bricks)."""

    boxes: Array
    step: Array


def placed_boxes(design: BrickDesign, sequence: AssemblySequence, offset: tuple[int, int],
                 plate: PlateSpec) -> PlacedBoxes:
    order = {step.brick: number for number, step in enumerate(sequence.steps)}
    frame = PlateFrame(plate)
    boxes, steps = [], []
    for index, brick in enumerate(design.bricks):
        step = ALWAYS if brick.fixed else order.get(index)
        if step is None:
            continue
        placed = BrickPose.of(brick, offset)
        x0, y0, x1, y1 = placed.x, placed.y, placed.x + placed.h, placed.y + placed.w
        # all four corners: on a turned plate any of them can be the extreme one
        corners = frame.studs_to_world_xy(np.array(
            [[x0, y0], [x1, y0], [x0, y1], [x1, y1]], dtype=float))
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        boxes.append([lo[0], lo[1], frame.layer_bottom_z(placed.z),
                      hi[0], hi[1], frame.layer_top_z(placed.z)])
        steps.append(step)
    return PlacedBoxes(np.array(boxes, dtype=float).reshape(-1, 6), np.array(steps, dtype=int))


def first_blocking_step(arm: Arm, q: Array, placed: PlacedBoxes, margin: float) -> int:
    """The first step at which a brick within ``margin`` of the arm's link boxes, at any
    configuration of ``q (k, n)``, is already on the plate: a brick placed at step ``s`` is
    there from step ``s + 1`` on, a fixed one from the start. :data:`NEVER` when none is."""
    if len(placed.step) == 0 or not np.all(np.isfinite(q)):
        return NEVER
    links = arm.shape_boxes(q).reshape(-1, 6)
    hit = boxes_overlap(links[:, None], placed.boxes[None], margin).any(axis=0)
    return int(placed.step[hit].min()) + 1 if hit.any() else NEVER


def usable_at(blocking: int, step: int) -> bool:
    """Whether a chain whose first blocking step is ``blocking`` is usable at ``step``."""
    return step < blocking
