"""The rrtconnect planner: plans, statuses, determinism, blocked goals, RRT-Connect."""

from __future__ import annotations

import itertools
import time

import numpy as np
import pytest
from motion_cases import backend, plan_content, planned, roofed, task_plan

from p2p_core.bricks import BrickDesign
from p2p_core.motion.scene import Box, Scene
from p2p_core.protocols import MotionPlanner
from p2p_core.robotics.spatial import pose
from p2p_plugins.motion_ompl import RRTConnectParams, RRTConnectPlanner
from p2p_plugins.motion_ompl.rrt import plan_rrt


def test_the_planner_implements_the_protocol() -> None:
    assert isinstance(RRTConnectPlanner(), MotionPlanner)


def test_tower_plan_covers_every_skill_and_places_every_brick() -> None:
    _design, plan, motion = planned("tower")
    assert motion.found, motion.failure
    moving = {c.id for c in plan.skills if c.waypoints}
    assert moving <= {s.skill for s in motion.segments}
    placed = [e.key for s in motion.segments for e in s.events if e.kind == "detach"]
    assert sorted(placed) == sorted(t.key for t in motion.targets)
    assert {s.status for s in motion.segments} <= {"straight", "exact", "dwell"}
    assert motion.sequential_makespan_s == sum(s.duration_s for s in motion.segments)
    for segment in motion.segments:
        times = np.asarray(segment.trajectory.times_s)
        assert times[0] == 0 and np.all(np.diff(times) >= 0)
        assert times[-1] == segment.duration_s
    assert MotionPlanFile.round_trip(motion)


class MotionPlanFile:
    @staticmethod
    def round_trip(motion) -> bool:  # type: ignore[no-untyped-def]
        return type(motion).from_json_text(motion.to_json_text()) == motion


def test_same_seed_same_plan() -> None:
    design, plan, first = planned("tower", seed=5)
    again = RRTConnectPlanner().plan(design, plan, backend().world(design), 5)
    assert plan_content(again) == plan_content(first)


def test_velocity_limits_come_from_the_urdf_scaled() -> None:
    _, _, motion = planned("tower")
    assert motion.velocity_limits_rad_s[0] == tuple(
        v * 0.5 for v in (4.5, 4.5, 5.2, 7.0, 7.0, 10.5))
    for segment in motion.segments:
        if segment.kind != "transit":
            continue
        q = np.asarray(segment.trajectory.positions)
        t = np.asarray(segment.trajectory.times_s)
        speed = np.abs(np.diff(q, axis=0)) / np.maximum(np.diff(t), 1e-9)[:, None]
        assert np.all(speed <= np.asarray(motion.velocity_limits_rad_s[segment.arm]) * 1.02)


def test_a_blocked_placement_names_its_step_within_the_budget() -> None:
    design = roofed()
    plan = task_plan(design)
    assert plan.feasible
    began = time.perf_counter()
    params = RRTConnectParams(rrt_time_limit_s=1.0)
    motion = RRTConnectPlanner(params).plan(design, plan, backend().world(design), 0)
    assert time.perf_counter() - began < 10.0
    assert not motion.found
    assert motion.failed_step == 1
    assert motion.failed_status in ("invalid_goal", "failed", "timeout")
    assert "step 1" in motion.failure and "place_down" in motion.failure
    assert "fixed:2" in motion.failure, "the message names what is in the way"


def test_an_infeasible_task_plan_gives_no_motion() -> None:
    design = roofed()
    plan = task_plan(design).model_copy(update={"feasible": False, "reason": "test"})
    motion = RRTConnectPlanner().plan(design, plan, backend().world(design), 0)
    assert not motion.found and "infeasible" in motion.failure


def _walled_world():  # type: ignore[no-untyped-def]
    world = backend().world(BrickDesign())
    homes = [a.home_q for a in world.cell.arms]
    away = list(homes[1])
    away[0] += 1.5  # the other arm turned away
    wall = Box("wall", (0.02, 0.02, 0.5), pose(None, [0.15, 0.15, 0.45]))
    none = (frozenset(), frozenset())
    world.set_scene(Scene((wall,), (None, None), (tuple(homes[0]), tuple(away)), none, none))
    return world, homes[0], homes[0] + np.array([1.2, 0.3, 0.2, 0.0, 0.0, 0.0])


@pytest.mark.slow
def test_rrt_connect_goes_around_a_wall_and_is_seeded() -> None:
    world, start, goal = _walled_world()
    assert not world.valid_motion(0, start, goal)[0]
    first = plan_rrt(world, 0, start, goal, seed=7, time_limit_s=10.0, range_rad=0.6)
    assert first.status == "exact"
    for a, b in zip(first.vertices[:-1], first.vertices[1:], strict=True):
        assert world.valid_motion(0, a, b)[0]
    again = plan_rrt(world, 0, start, goal, seed=7, time_limit_s=10.0, range_rad=0.6)
    assert np.array_equal(first.vertices, again.vertices)


def test_rrt_rejects_a_goal_outside_the_joint_limits_at_once() -> None:
    world, start, goal = _walled_world()
    goal = goal.copy()
    goal[4] = 3.0  # J5 is limited to +-120 degrees
    began = time.perf_counter()
    result = plan_rrt(world, 0, start, goal, seed=1, time_limit_s=5.0, range_rad=0.6)
    assert result.status == "invalid_goal" and time.perf_counter() - began < 1.0


@pytest.mark.slow
def test_an_earlier_path_serves_a_nearby_query_both_ways_and_only_while_it_is_free() -> None:
    from p2p_plugins.motion_ompl.experience import PathLibrary

    world, start, goal = _walled_world()
    planned = plan_rrt(world, 0, start, goal, seed=7, time_limit_s=10.0, range_rad=0.6)
    assert planned.status == "exact" and len(planned.vertices) > 2
    library = PathLibrary()
    library.add(0, planned.vertices)
    nearby = goal + np.array([0.0, 0.02, -0.02, 0.0, 0.0, 0.0])
    assert not world.valid_motion(0, start, nearby)[0]
    for a, b in ((start, nearby), (nearby, start)):
        path = library.reuse(world, 0, a, b)
        assert path is not None
        assert np.array_equal(path[0], a) and np.array_equal(path[-1], b)
        assert len(path) <= len(planned.vertices)
        assert all(world.valid_edge(0, p, q) for p, q in itertools.pairwise(path))

    class Blocked:  # the same world with the old path's interior now taken
        def __getattr__(self, name: str) -> object:
            return getattr(world, name)

        def valid(self, arm: int, q: np.ndarray) -> bool:
            taken = planned.vertices[1:-1]
            return bool(np.min(np.abs(taken - np.asarray(q)).max(axis=1)) > 1e-9) and \
                world.valid(arm, q)

    assert library.reuse(Blocked(), 0, start, nearby) is None  # type: ignore[arg-type]
