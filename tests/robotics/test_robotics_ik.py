"""Inverse kinematics: FK(IK(pose)) within 0.1 mm and 0.1 deg over the whole build area;
unreachable poses reported as such; limits respected; the solution nearest the reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from p2p_core.robotics.ik import IKSolver
from p2p_core.robotics.placement import PlateFrame, cell_frame
from p2p_core.robotics.spatial import pose, pose_errors, rot_y
from p2p_core.robotics.urdf import load_chain

MM, DEG = 1e-4, np.radians(0.1)
FIXTURES = [HealthCheck.function_scoped_fixture]


@st.composite
def build_area_poses(draw, cell):
    area = cell.spec.build_area
    x = draw(st.integers(*area.x_studs).filter(lambda v: v < area.x_studs[1]))
    y = draw(st.integers(*area.y_studs).filter(lambda v: v < area.y_studs[1]))
    layer = draw(st.integers(0, area.max_layers - 1))
    side = draw(st.integers(0, 3))
    twist = draw(st.one_of(st.just(0.0), st.floats(0.0, np.radians(cell.spec.skills.twist_deg))))
    contact = cell_frame(PlateFrame(cell.spec.plate), x, y, layer, side, "top")
    return contact @ pose(rot_y(twist)), twist


def _check_solution(arm, target, result):
    q = np.asarray(result.q)
    assert arm.chain.within_limits(q)
    pos, rot = pose_errors(arm.fk_world(q), target)
    assert pos <= MM and rot <= DEG


@settings(max_examples=40, deadline=None, suppress_health_check=FIXTURES)
@given(data=st.data())
def test_fk_of_ik_over_the_whole_build_area(cell, data):
    target, twist = data.draw(build_area_poses(cell))
    reached = 0
    for arm in cell.arms:
        result = arm.solver.solve(arm.base_inverse @ target, arm.home_q)
        if result.reachable:
            reached += 1
            _check_solution(arm, target, result)
        else:
            assert result.q is None and result.reason
    if twist == 0.0:
        # Contact poses: together the arms cover the whole build area at every layer. (Twisted
        # poses at the build area's top corners can be out of both arms' reach: J5's limit.)
        assert reached >= 1, "some arm must reach every contact pose of the build area"


@settings(max_examples=40, deadline=None, suppress_health_check=FIXTURES)
@given(direction=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda v: np.linalg.norm(v) > 0.1), distance=st.floats(0.85, 3.0))
def test_poses_beyond_reach_are_unreachable(cell, direction, distance):
    arm = cell.arms[0]
    target = np.eye(4)
    unit = np.asarray(direction) / np.linalg.norm(direction)
    target[:3, 3] = np.array([0, 0, 0.33]) + unit * distance
    result = arm.solver.solve(target, arm.home_q)
    assert not result.reachable and result.q is None
    assert "no joint solution" in result.reason


def test_a_reachable_position_with_an_impossible_orientation_is_unreachable(cell):
    arm = cell.arms[0]
    # Tool pointing straight up at the plate's height, 0.25 m in front of the base: the wrist
    # would have to be below the tool tip, inside the table.
    target = np.eye(4)
    target[:3, 3] = [0.25, 0.0, -0.2]
    batch = arm.ik_world(target[None], arm.home_q)
    assert not batch.reachable[0] and np.isnan(batch.q[0]).all()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_xarm6_round_trip_from_random_configurations(xarm_urdf, seed):
    chain = load_chain(xarm_urdf, "link_base", "link6")
    solver = IKSolver(chain)
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi))
    target = chain.fk(q_true)
    result = solver.solve(target, np.zeros(6))
    if result.reachable:  # a numerical solver may miss a pose; it must never be wrong
        pos, rot = pose_errors(chain.fk(np.asarray(result.q)), target)
        assert pos <= MM and rot <= DEG and chain.within_limits(np.asarray(result.q))


def test_xarm6_finds_almost_every_reachable_pose(xarm_urdf):
    chain = load_chain(xarm_urdf, "link_base", "link6")
    rng = np.random.default_rng(7)
    q = rng.uniform(np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi), (200, 6))
    batch = IKSolver(chain).solve_batch(chain.fk(q), np.zeros(6))
    assert batch.reachable.mean() >= 0.95


def test_the_solution_nearest_the_reference_is_returned(cell):
    arm = cell.arms[0]
    chain = arm.chain
    q_a = np.radians([10, 20, 30, 40, -50, 60])
    target = chain.fk(q_a)
    near = arm.solver.solve(target, q_a + 0.05)
    assert np.allclose(near.q, q_a, atol=1e-4)
    # J6 spans more than a turn: a reference a full turn away gets the wrapped solution.
    shifted = q_a.copy()
    shifted[5] += 2 * np.pi
    wrapped = arm.solver.solve(target, shifted)
    assert np.isclose(wrapped.q[5], shifted[5], atol=1e-4)


def test_batch_and_single_agree(cell):
    arm = cell.arms[1]
    plate = PlateFrame(cell.spec.plate)
    targets = np.array([cell_frame(plate, x, 24, 2, s, "top")
                        for x in (30, 34, 38) for s in (0, 2)])
    batch = arm.ik_world(targets, arm.home_q)
    for index, target in enumerate(targets):
        single = arm.solver.solve(arm.base_inverse @ target, arm.home_q)
        assert single.reachable == bool(batch.reachable[index])
        if single.reachable:
            assert np.allclose(single.q, batch.q[index], atol=1e-6)


@pytest.mark.parametrize("exhaustive", [True, False])
def test_warm_started_batches_stay_exact(cell, exhaustive):
    arm = cell.arms[0]
    plate = PlateFrame(cell.spec.plate)
    targets = np.array([cell_frame(plate, x, y, 0, 1, "top") for x in (18, 24) for y in (10, 30)])
    batch = arm.ik_world(targets, arm.home_q, exhaustive=exhaustive)
    assert batch.reachable.all()
    pos, rot = pose_errors(arm.fk_world(batch.q), targets)
    assert pos.max() <= MM and rot.max() <= DEG


@settings(max_examples=60, deadline=None, suppress_health_check=FIXTURES)
@given(angles=st.lists(st.floats(-7.0, 7.0), min_size=6, max_size=6))
def test_one_configuration_gets_the_same_frames_to_the_bit_as_a_batch(cell, xarm_urdf,
                                                                      angles):
    xarm = load_chain(xarm_urdf, "link_base", "link6")
    for chain in (cell.arms[0].chain, cell.arms[1].chain, xarm):
        q = np.asarray(angles[:chain.dof])
        single = chain.fast_frames(q)
        batched = chain.many_frames(q.reshape(-1, chain.dof).T)
        for one, many in zip(single, batched, strict=True):
            assert one.shape == many.shape[1:]
            assert np.array_equal(one, many[0])
        assert np.array_equal(chain.fk(q[None])[0], chain.fk(q))


def test_reference_only_never_jumps_to_another_branch(cell):
    arm = cell.arms[0]
    plate = PlateFrame(cell.spec.plate)
    near = arm.ik_world(cell_frame(plate, 24, 20, 0, 1, "top")[None], arm.home_q)
    assert near.reachable[0]
    q = near.q[0]
    lifted = arm.fk_world(q)
    lifted[:3, 3] += (0.0, 0.0, 0.02)
    small = arm.ik_world(lifted[None], q[None], reference_only=True)
    assert small.reachable[0] and np.abs(small.q[0] - q).max() < 0.2
    flipped = q.copy()
    flipped[0] += np.pi  # the same tool pose is far from here: no small move reaches it
    far = arm.fk_world(flipped)
    assert not arm.ik_world(far[None], q[None], reference_only=True).reachable[0]
    assert arm.ik_world(far[None], q[None]).reachable[0]
