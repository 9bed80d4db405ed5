"""Conformance suites of the robot stages: allocators, motion planners, schedulers, robot
backends and recovery.

Subclass the suite of your stage and provide its fixtures (each suite's docstring names
them; *default* ones are provided and may be overridden). The stages upstream of yours are
fixtures too: a scheduler's suite needs a ``planner`` to make its input motion plan and a
``robot`` backend for the collision world, say; pass the built-in ones
(``registry.create("robot", "pybullet")``) or your own. The design is a two-brick tower,
its sequence the file order and its task plan the core's allocation on the default cell
(:func:`p2p_core.robotics.allocation.allocate`): override ``task_plan`` for another cell.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from p2p_core.artifacts import (
    AssemblySequence,
    ExecutionReport,
    MotionPlan,
    TaskPlan,
    TemporalPlanGraph,
)
from p2p_core.artifacts.execution import Detection, RecoveryAction
from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.contract_types import HOME_GOAL
from p2p_core.protocols import (
    Allocator,
    CollisionWorld,
    MotionPlanner,
    PlannerWorld,
    PlanScheduler,
    Recovery,
    RobotBackend,
    SchedulerWorld,
)
from p2p_core.robotics.allocation import allocate, file_order_sequence
from p2p_core.robotics.cell import Workcell, default_cell_path
from p2p_core.testing.invariants import (
    check_execution_report,
    check_motion_plan,
    check_plan_graph,
    check_recovery_action,
    check_task_plan,
)

SMALL_TOWER = BrickDesign(bricks=(Brick(h=2, w=4, x=0, y=0, z=0),
                                  Brick(h=2, w=4, x=0, y=0, z=1)))
NO_ORDER = AssemblySequence(found=False, reason="conformance: no order was found")


def _plan_content(plan: MotionPlan) -> list[dict[str, Any]]:
    return [s.model_dump(exclude={"planning_time_s"}) for s in plan.segments]


class _Upstream:
    """The inputs of the robot stages that need no plugin, made once per test class (the
    ones made by your fixtures are made per test, whatever their scope)."""

    @pytest.fixture(scope="class")
    @classmethod
    def design(cls) -> BrickDesign:
        return SMALL_TOWER

    @pytest.fixture(scope="class")
    @classmethod
    def sequence(cls, design: BrickDesign) -> AssemblySequence:
        return file_order_sequence(design)

    @pytest.fixture(scope="class")
    @classmethod
    def task_plan(cls, design: BrickDesign, sequence: AssemblySequence) -> TaskPlan:
        """Default: the core's allocation on the default cell."""
        return allocate(design, sequence, Workcell.load(default_cell_path()))


class AllocatorConformance(_Upstream):
    """Every ``p2p.allocators`` plugin. Fixture: ``allocator``."""

    def test_it_is_an_allocator_with_a_name(self, allocator: Any) -> None:
        assert isinstance(allocator, Allocator) and allocator.name

    def test_every_step_gets_arms_and_skills(self, allocator: Any, design: BrickDesign,
                                             sequence: AssemblySequence) -> None:
        plan = allocator.allocate(design, sequence)
        assert isinstance(plan, TaskPlan)
        assert plan.feasible, plan.reason
        check_task_plan(plan, sequence, allocator=allocator.name)

    def test_a_sequence_not_found_is_an_infeasible_plan_not_an_error(
            self, allocator: Any, design: BrickDesign) -> None:
        plan = allocator.allocate(design, NO_ORDER)
        assert not plan.feasible
        check_task_plan(plan, NO_ORDER, allocator=allocator.name)

    def test_choices_to_avoid_are_accepted(self, allocator: Any, design: BrickDesign,
                                           sequence: AssemblySequence) -> None:
        first = allocator.allocate(design, sequence).steps[0]
        avoid = (AvoidedChoice(step=first.step, arm=first.place_arm, kind="place",
                               grasp=first.grasp, reason="conformance"),)
        plan = allocator.allocate(design, sequence, avoid)
        check_task_plan(plan, sequence, allocator=allocator.name)


class MotionPlannerConformance(_Upstream):
    """Every ``p2p.motion_planners`` plugin. Fixtures: ``planner``, ``robot`` (the backend
    whose collision world it plans in); *default* ``task_plan``."""

    @pytest.fixture
    def world(self, robot: Any, design: BrickDesign) -> Any:
        return robot.world(design)

    def test_it_is_a_motion_planner_with_a_name(self, planner: Any) -> None:
        assert isinstance(planner, MotionPlanner) and planner.name

    def test_every_skill_gets_its_motions(self, planner: Any, world: Any,
                                          design: BrickDesign, task_plan: TaskPlan) -> None:
        plan = planner.plan(design, task_plan, world, 0)
        assert isinstance(plan, MotionPlan)
        assert plan.found, plan.failure
        check_motion_plan(plan, task_plan, planner=planner.name, seed=0)

    def test_home_visits_are_named_so_and_end_at_home(
            self, planner: Any, world: Any, design: BrickDesign, task_plan: TaskPlan) -> None:
        plan = planner.plan(design, task_plan, world, 0)
        for segment in plan.segments:
            if segment.goal == HOME_GOAL and segment.trajectory is not None:
                home = task_plan.home_q_rad[segment.arm]
                assert np.allclose(segment.trajectory.positions[-1], home, atol=1e-6)

    def test_an_infeasible_task_plan_is_a_plan_not_found(self, planner: Any, world: Any,
                                                         design: BrickDesign) -> None:
        infeasible = TaskPlan(feasible=False, reason="conformance")
        plan = planner.plan(design, infeasible, world, 0)
        assert not plan.found and plan.failure

    def test_the_same_seed_gives_the_same_plan(self, planner: Any, world: Any,
                                               design: BrickDesign,
                                               task_plan: TaskPlan) -> None:
        first = planner.plan(design, task_plan, world, 4)
        again = planner.plan(design, task_plan, world, 4)
        assert _plan_content(first) == _plan_content(again)


class _Planned(_Upstream):
    @pytest.fixture
    def world(self, robot: Any, design: BrickDesign) -> Any:
        return robot.world(design)

    @pytest.fixture
    def motion_plan(self, planner: Any, world: Any, design: BrickDesign,
                    task_plan: TaskPlan) -> MotionPlan:
        plan: MotionPlan = planner.plan(design, task_plan, world, 0)
        assert plan.found, plan.failure
        return plan


class SchedulerConformance(_Planned):
    """Every ``p2p.schedulers`` plugin. Fixtures: ``scheduler``, ``planner`` and ``robot``
    (they make its input); *default* ``task_plan``."""

    def test_it_is_a_scheduler_with_a_name(self, scheduler: Any) -> None:
        assert isinstance(scheduler, PlanScheduler) and scheduler.name

    def test_the_graph_orders_both_arms_and_is_never_slower(
            self, scheduler: Any, task_plan: TaskPlan, motion_plan: MotionPlan,
            world: Any) -> None:
        graph = scheduler.build(task_plan, motion_plan, world)
        assert isinstance(graph, TemporalPlanGraph)
        assert graph.found, graph.reason
        check_plan_graph(graph, motion_plan, scheduler=scheduler.name)

    def test_a_motion_plan_not_found_is_a_graph_not_found(
            self, scheduler: Any, task_plan: TaskPlan, world: Any) -> None:
        graph = scheduler.build(task_plan, MotionPlan(found=False, failure="conformance"),
                                world)
        assert not graph.found and graph.reason

    def test_the_same_plan_gives_the_same_schedule(self, scheduler: Any, task_plan: TaskPlan,
                                                   motion_plan: MotionPlan,
                                                   world: Any) -> None:
        first = scheduler.build(task_plan, motion_plan, world)
        again = scheduler.build(task_plan, motion_plan, world)
        assert (again.nodes, again.edges) == (first.nodes, first.edges)


class RobotBackendConformance(_Planned):
    """Every ``p2p.robots`` plugin. Fixtures: ``robot``, ``planner`` and ``scheduler``
    (they make the plan it executes); *default* ``task_plan``."""

    def test_it_is_a_robot_backend_with_a_name(self, robot: Any) -> None:
        assert isinstance(robot, RobotBackend) and robot.name

    def test_its_world_serves_planners_and_schedulers(self, world: Any,
                                                      task_plan: TaskPlan) -> None:
        assert isinstance(world, CollisionWorld)
        assert isinstance(world, PlannerWorld) and isinstance(world, SchedulerWorld)
        assert world.n_arms == len(task_plan.arms)
        assert world.name == task_plan.cell, "the world names the cell it models"

    def test_the_plan_runs_or_is_exported_with_a_report(
            self, robot: Any, scheduler: Any, design: BrickDesign, task_plan: TaskPlan,
            motion_plan: MotionPlan, world: Any) -> None:
        graph = scheduler.build(task_plan, motion_plan, world)
        report = robot.execute(design, motion_plan, graph, 0)
        assert isinstance(report, ExecutionReport)
        check_execution_report(report, backend=robot.name)
        assert report.success or not report.executed or report.collisions \
            or report.bricks_off_target or report.failures or report.notes, \
            "a run that failed says why"


DETECTIONS = (
    Detection(skill="detect_place", arm=0, time_s=1.0, brick=0, key="b0",
              problem="displaced", expected="placed"),
    Detection(skill="detect_pick", arm=1, time_s=2.0, brick=1, key="b1",
              problem="not_held", expected="held"),
    Detection(skill="detect_anomaly", arm=0, time_s=3.0, brick=0, key="b0",
              problem="loose", expected="placed"),
    Detection(skill="detect_error", arm=1, time_s=4.0, brick=-1, key="s0",
              problem="missing", expected="supply"),
)


class RecoveryConformance:
    """Every ``p2p.recovery`` plugin. Fixture: ``recovery``."""

    def test_it_is_a_recovery_with_a_name(self, recovery: Any) -> None:
        assert isinstance(recovery, Recovery) and recovery.name

    def test_every_detection_gets_an_action(self, recovery: Any) -> None:
        for detection in DETECTIONS:
            action = recovery.recover(detection, 0)
            assert isinstance(action, RecoveryAction)
            check_recovery_action(action)

    def test_the_same_seed_gives_the_same_action(self, recovery: Any) -> None:
        for seed in (0, 1, 2):
            first = [recovery.recover(d, seed) for d in DETECTIONS]
            assert [recovery.recover(d, seed) for d in DETECTIONS] == first


__all__ = [
    "DETECTIONS", "NO_ORDER", "SMALL_TOWER", "AllocatorConformance",
    "MotionPlannerConformance", "RecoveryConformance", "RobotBackendConformance",
    "SchedulerConformance",
]
