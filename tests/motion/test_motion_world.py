"""The pybullet collision world: geometry matches pybullet's own links, margins, contacts."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from motion_cases import backend

from p2p_core.bricks import BrickDesign
from p2p_core.motion.scene import Box, Held, Scene
from p2p_core.protocols import CollisionWorld
from p2p_core.robotics.spatial import pose


def _world():  # type: ignore[no-untyped-def]
    return backend().world(BrickDesign())


def _scene(world, boxes=(), held=(None, None), allowed=None, q=None):  # type: ignore[no-untyped-def]
    none = (frozenset(), frozenset())
    arm_q = q or tuple(tuple(a.home_q) for a in world.cell.arms)
    return Scene(tuple(boxes), tuple(held), arm_q, allowed or none, none)


def test_the_world_implements_the_protocol() -> None:
    assert isinstance(_world(), CollisionWorld)


def test_proxy_bodies_follow_pybullets_own_links() -> None:
    world = _world()
    rng = np.random.default_rng(3)
    for arm, robot in enumerate(world.robots):
        joints = [j for j in range(pybullet.getNumJoints(robot, physicsClientId=world.client))
                  if pybullet.getJointInfo(robot, j, physicsClientId=world.client)[2]
                  == pybullet.JOINT_REVOLUTE]
        lower, upper, _ = world.joint_limits(arm)
        for q in rng.uniform(np.maximum(lower, -3), np.minimum(upper, 3), (10, 6)):
            pybullet.resetJointStatesMultiDof(robot, joints, [[v] for v in q],
                                              physicsClientId=world.client)
            frames = world.bodies[arm].link_frames(q[None])
            for index in range(pybullet.getNumJoints(robot, physicsClientId=world.client)):
                name = pybullet.getJointInfo(robot, index,
                                             physicsClientId=world.client)[12].decode()
                state = pybullet.getLinkState(robot, index, computeForwardKinematics=1,
                                              physicsClientId=world.client)
                rotation = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                assert frames[name][0, :3, 3] == pytest.approx(state[4], abs=1e-6)
                assert frames[name][0, :3, :3] == pytest.approx(rotation, abs=1e-6)


def test_home_is_valid_and_a_box_on_the_tool_is_not() -> None:
    world = _world()
    world.set_scene(_scene(world))
    home = world.cell.arms[0].home_q
    assert world.valid(0, home) and world.valid(1, world.cell.arms[1].home_q)
    tcp = world.tool_pose(0, home)
    block = Box("design:0", (0.02, 0.02, 0.02), pose(None, tcp[:3, 3]))
    world.set_scene(_scene(world, boxes=[block]))
    assert not world.valid(0, home)
    assert "tool vs design:0" in world.obstacles(0, home)
    world.set_scene(_scene(world, boxes=[block], allowed=(frozenset({"design:0"}), frozenset())))
    assert world.valid(0, home), "an allowed contact is not checked"


def test_margins_and_held_brick() -> None:
    world = _world()
    home = world.cell.arms[0].home_q
    tcp = world.tool_pose(0, home)
    below = pose(None, tcp[:3, 3] - np.array([0.0, 0.0, 0.006 + 0.0048]))  # 6 mm under the tcp
    world.set_scene(_scene(world, boxes=[Box("design:0", (0.016, 0.032, 0.0096), below)]))
    assert world.valid(0, home), "6 mm is more than the 4 mm margin"
    held = Held("design:1", (0.016, 0.032, 0.0096), pose(None, [0.0, 0.0, 0.0048]))
    world.set_scene(_scene(world, boxes=[Box("design:0", (0.016, 0.032, 0.0096), below)],
                           held=(held, None)))
    assert not world.valid(0, home), "the brick in the tool reaches down onto the box"


def test_valid_pairs_sees_the_arms_meet() -> None:
    world = _world()
    world.set_scene(_scene(world))
    homes = [a.home_q for a in world.cell.arms]
    assert world.valid_pair(homes[0], homes[1])
    target = pose(np.diag([1.0, -1.0, -1.0]), [0.44, 0.0, 0.30])  # tool pointing down
    solved = [arm.ik_world(target[None], arm.home_q[None]) for arm in world.cell.arms]
    assert all(bool(s.reachable[0]) for s in solved)
    both_there = world.valid_pairs(np.stack([homes[0], solved[0].q[0]]),
                                   np.stack([homes[1], solved[1].q[0]]))
    assert both_there.tolist() == [True, False], "two tools at one point collide"


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-0.5, 0.5), min_size=6, max_size=6))
def test_lever_arms_bound_how_far_any_corner_moves(dq: list[float]) -> None:
    world = _world()
    world.set_scene(_scene(world))
    start = world.cell.arms[0].home_q
    end = start + np.asarray(dq)
    path = start + np.linspace(0, 1, 50)[:, None] * (end - start)
    points = world.body_points(0, path)
    moved = np.linalg.norm(points - points[0], axis=-1).max()
    assert moved <= np.abs(end - start) @ world.lever_arms(0) + 1e-9


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-1.5, 1.5), min_size=6, max_size=6),
       st.floats(0.05, 0.3), st.floats(0.05, 0.3))
def test_a_blocked_straight_move_reports_its_first_blocked_sample_and_edge_check_agrees(
        dq: list[float], wall_x: float, wall_y: float) -> None:
    from p2p_core.motion.timing import displacement_bound, samples_needed

    world = _world()
    wall = Box("wall", (0.02, 0.02, 0.6), pose(None, [wall_x, wall_y, 0.45]))
    world.set_scene(_scene(world, boxes=[wall]))
    start = np.asarray(world.cell.arms[0].home_q, dtype=float)
    if not world.valid(0, start):
        return
    end = start + np.asarray(dq)
    ok, fraction = world.valid_motion(0, start, end)
    count = samples_needed(float(displacement_bound(end - start, world.lever_arms(0))),
                           world.resolution_m)
    s = np.linspace(0.0, 1.0, count + 1)
    every = world.valid_many(0, start + s[:, None] * (end - start))
    assert ok == bool(every.all())
    assert fraction == (1.0 if ok else float(s[np.argmin(every)]))
    assert world.valid_edge(0, start, end) == ok


def test_a_scene_with_the_same_content_gets_the_same_answers_and_a_moved_box_new_ones() -> None:
    from p2p_plugins.robot_pybullet.answers import Answers

    world = _world()
    answers, asked = Answers(), []

    def compute() -> bool:
        asked.append(1)
        return True

    def wall(x: float) -> Box:  # a fresh object each time, as another scene tracker makes
        return Box("wall", (0.02, 0.02, 0.6), pose(None, [x, 0.1, 0.45]))

    for scene in (_scene(world, boxes=[wall(0.15)]), _scene(world, boxes=[wall(0.15)])):
        answers.new_scene()
        answers.get(scene, ("valid", 0), compute)
    assert len(asked) == 1
    answers.new_scene()
    answers.get(_scene(world, boxes=[wall(0.16)]), ("valid", 0), compute)
    answers.new_scene()
    answers.get(_scene(world, boxes=[wall(0.15)]), ("valid", 1), compute)  # the other arm
    assert len(asked) == 3


def test_the_world_answers_a_repeated_query_as_it_did_first() -> None:
    world = _world()
    wall = Box("wall", (0.02, 0.02, 0.6), pose(None, [0.15, 0.15, 0.45]))
    world.set_scene(_scene(world, boxes=[wall]))
    start = np.asarray(world.cell.arms[0].home_q, dtype=float)
    end = start + np.array([1.2, 0.3, 0.2, 0.0, 0.0, 0.0])
    first = world.valid_motion(0, start, end), world.valid_edge(0, start, end)
    assert not first[0][0] and not first[1]
    world.set_scene(_scene(world, boxes=[Box("wall", wall.size, wall.pose.copy())]))
    assert (world.valid_motion(0, start, end), world.valid_edge(0, start, end)) == first
    world.set_scene(_scene(world))  # the wall gone: the answers change with the scene
    assert world.valid_motion(0, start, end) == (True, 1.0) and world.valid_edge(0, start, end)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), rows=st.integers(1, 40), distinct=st.integers(1, 8),
       collide=st.booleans())
def test_unique_rows_agrees_with_numpy(seed: int, rows: int, distinct: int,
                                       collide: bool) -> None:
    from p2p_core.robotics.spatial import unique_rows

    rng = np.random.default_rng(seed)
    base = rng.uniform(-3, 3, (distinct, 6))
    if collide and distinct > 1:  # two different rows with the same one-dimensional key
        weights = 1.0 + np.arange(6) * 0.6180339887
        base[1] = base[0] + np.array([weights[1], -weights[0], 0, 0, 0, 0]) * 0.01
    values = base[rng.integers(0, distinct, rows)]
    unique, inverse = unique_rows(values)
    assert np.array_equal(unique[inverse], values)
    assert len(unique) == len(np.unique(values, axis=0))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), rows=st.integers(1, 10), bodies=st.integers(1, 5),
       margin=st.floats(0.0, 0.05))
def test_near_body_pairs_are_the_overlapping_box_pairs(seed: int, rows: int, bodies: int,
                                                       margin: float) -> None:
    from p2p_core.robotics.spatial import boxes_overlap, near_body_pairs

    rng = np.random.default_rng(seed)

    def boxes() -> np.ndarray:
        lo = rng.uniform(0, 1, (rows, bodies, 3))
        return np.concatenate([lo, lo + rng.uniform(0, 0.3, (rows, bodies, 3))], axis=-1)

    a, b = boxes(), boxes()
    expected = np.nonzero(boxes_overlap(a[:, :, None], b[:, None], margin))
    found = near_body_pairs(a, b, margin)
    assert [x.tolist() for x in found] == [x.tolist() for x in expected]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), count=st.integers(1, 20), flip=st.booleans())
def test_quaternions_of_many_matrices_match_one_at_a_time(seed: int, count: int,
                                                          flip: bool) -> None:
    from p2p_core.robotics.spatial import (
        matrices_to_quaternions,
        matrix_to_quaternion,
        quaternion_to_matrix,
    )

    rng = np.random.default_rng(seed)
    quats = rng.normal(size=(count, 4))
    if flip:  # rotations by about half a turn: the trace is near -1, w near 0
        quats[:, 3] *= 1e-6
    rotations = np.stack([quaternion_to_matrix(q) for q in quats])
    many = matrices_to_quaternions(rotations)
    assert many.shape == (count, 4)
    for rotation, quat in zip(rotations, many, strict=True):
        one = matrix_to_quaternion(rotation)
        assert min(np.abs(quat - one).max(), np.abs(quat + one).max()) < 1e-9
        assert np.allclose(quaternion_to_matrix(quat), rotation, atol=1e-9)
