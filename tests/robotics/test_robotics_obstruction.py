"""Bricks in the way of chains posed off the design (the handover receive): link boxes that
enclose every link shape, and the step from which a brick blocks a chain."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.robotics.allocation.obstruction import (
    NEVER,
    PlacedBoxes,
    first_blocking_step,
    placed_boxes,
    usable_at,
)
from p2p_core.robotics.placement import PlateFrame

FIXTURES = [HealthCheck.function_scoped_fixture]


def _surface_points(kind: str, size: tuple[float, ...]) -> np.ndarray:
    """Points on a shape's surface in its own frame (corners, rims, poles)."""
    if kind == "box":
        half = np.asarray(size) / 2.0
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
                        ) * half
    if kind == "sphere":
        r = size[0]
        return np.vstack([np.eye(3) * r, -np.eye(3) * r])
    radius, length = size
    angles = np.linspace(0.0, 2 * np.pi, 73)
    rim = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    return np.vstack([np.column_stack([rim, np.full(len(rim), z)])
                      for z in (-length / 2, length / 2)])


@settings(max_examples=30, deadline=None, suppress_health_check=FIXTURES)
@given(data=st.data())
def test_link_boxes_enclose_every_link_shape(cell, data):
    arm = cell.arms[data.draw(st.integers(0, len(cell.arms) - 1))]
    lower, upper = arm.chain.lower, arm.chain.upper
    fractions = np.array(data.draw(st.lists(st.floats(0, 1), min_size=len(lower),
                                            max_size=len(lower))))
    q = lower + fractions * (upper - lower)
    boxes = arm.shape_boxes(q)
    frames = arm.chain.link_frames(q)
    row = 0
    for link in arm.clearance_links:
        for shape in arm.chain.shapes.get(link, ()):
            world = arm.base @ frames[link] @ shape.origin
            points = _surface_points(shape.kind, shape.size) @ world[:3, :3].T + world[:3, 3]
            assert np.all(points >= boxes[row, :3] - 1e-9)
            assert np.all(points <= boxes[row, 3:] + 1e-9)
            row += 1
    assert row == boxes.shape[0]
    # the clearance model's lowest point of each shape is its box's floor
    _, lowest = arm.shape_lowest_points(q)
    np.testing.assert_allclose(boxes[:, 2], lowest, atol=1e-9)


def test_a_brick_blocks_a_chain_from_the_step_after_it_is_placed(cell):
    arm = cell.arms[0]
    q = np.stack([arm.home_q, arm.home_q])
    links = arm.shape_boxes(q).reshape(-1, 6)
    wrist = links[len(links) // 2]
    inside = np.concatenate([wrist[:3] + 0.001, wrist[:3] + 0.002])
    far = np.array([5.0, 5.0, 5.0, 5.1, 5.1, 5.1])
    placed = PlacedBoxes(np.stack([far, inside]), np.array([0, 3]))
    blocking = first_blocking_step(arm, q, placed, margin=0.005)
    assert blocking == 4
    assert usable_at(blocking, 3) and not usable_at(blocking, 4)
    fixed = PlacedBoxes(np.stack([inside]), np.array([-1]))
    assert not usable_at(first_blocking_step(arm, q, fixed, 0.005), 0)
    assert first_blocking_step(arm, q, PlacedBoxes(far[None], np.array([0])), 0.005) == NEVER
    # a margin reaches across a gap: a brick 3 mm beyond the boxes blocks at 5 mm, not at 1 mm
    lo, hi = links[:, :3].min(axis=0), links[:, 3:].max(axis=0)
    beside = np.array([hi[0] + 0.003, lo[1], lo[2], hi[0] + 0.01, hi[1], hi[2]])
    gap = PlacedBoxes(beside[None], np.array([0]))
    assert first_blocking_step(arm, q, gap, 0.005) == 1
    assert first_blocking_step(arm, q, gap, 0.001) == NEVER


def test_placed_boxes_follow_the_sequence_and_the_plate(cell):
    design = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0, fixed=True),
                                 Brick(h=2, w=4, x=0, y=0, z=1)))
    sequence = AssemblySequence(found=True, order=(1,), steps=(AssemblyStep(
        brick=1, skill="place_down", press_x=0, press_y=0, press_side="top", press_h=1,
        press_w=2, margin=0.0),))
    placed = placed_boxes(design, sequence, (10, 20), cell.spec.plate)
    assert list(placed.step) == [-1, 0]
    plate = PlateFrame(cell.spec.plate)
    pitch, height = cell.spec.plate.stud_pitch_m, cell.spec.plate.brick_height_m
    corner = plate.studs_to_world_xy(np.array([10.0, 20.0]))
    np.testing.assert_allclose(placed.boxes[1, :2], corner)
    np.testing.assert_allclose(placed.boxes[1, 3:5], corner + np.array([2, 4]) * pitch)
    assert placed.boxes[1, 2] == pytest.approx(plate.top_z + height)
    assert placed.boxes[1, 5] == pytest.approx(plate.top_z + 2 * height)
