"""The sequential motion plan: every skill call of a task plan, one arm moving at a time.

For each skill call, in id order (the task plan's execution order):

- a perception skill is a dwell where the arm stands;
- a skill with waypoints starts with a *transit* from where the arm is to its first waypoint
  (straight in joint space when that is collision-free, else RRT-Connect), then moves
  straight between its waypoints (*contact* segments) with the skill's contact set allowed;
- an arm that ended a skill pressing on the structure (a support) first backs out along that
  skill's own waypoints (*retreat*) before its next transit.

Scene events: a pick attaches its supply brick at the ``down`` waypoint (it becomes the
design brick it is for), a place (or a relay put) detaches it at ``down``/``up``, a handover
moves it to the receiving arm's tool at the giver's ``down``. Every segment is checked in the
world against the scene of that moment (the other arm standing where it is). The first step
that cannot be planned ends the plan with a status and a message naming step and skill.

:class:`SequentialPlanner` wires the parts, each a module of its own: the shared state
(:mod:`.context`), the skill interpreter (:mod:`.interpreter`), what each skill touches
(:mod:`.skill_contacts`), free moves and their strategies (:mod:`.transit`), contact moves
(:mod:`.contact_moves`), clear poses and making way (:mod:`.clearance`), tool moves by
inverse kinematics (:mod:`.tool_moves`), timing (:mod:`.timer`), the segments
(:mod:`.segments`) and the probe's replay (:mod:`.replay`).
"""

from __future__ import annotations

import time
from collections.abc import MutableMapping
from dataclasses import dataclass
from typing import Any

from p2p_core.artifacts.motion import MotionPlan, MotionSegment, SkillFailure
from p2p_core.artifacts.taskplan import SkillCall, TaskPlan
from p2p_core.bricks import BrickDesign
from p2p_core.motion.scene import box_to_artifact
from p2p_core.protocols import PlannerWorld
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.skill_sets import FROM_ABOVE_SKILLS, PERCEPTION_SKILLS, SUPPORT_SKILLS
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.clearance import Clearance
from p2p_plugins.motion_ompl.contact_moves import ContactMoves
from p2p_plugins.motion_ompl.context import PlanContext
from p2p_plugins.motion_ompl.failures import PlanFailure
from p2p_plugins.motion_ompl.interpreter import SkillInterpreter
from p2p_plugins.motion_ompl.replay import replay, walk
from p2p_plugins.motion_ompl.segments import SegmentBuilder
from p2p_plugins.motion_ompl.settings import Settings
from p2p_plugins.motion_ompl.skill_contacts import SkillContacts
from p2p_plugins.motion_ompl.timer import PathTimer
from p2p_plugins.motion_ompl.tool_moves import MoveKey, ToolMoves
from p2p_plugins.motion_ompl.transit import Transit
from p2p_plugins.motion_ompl.waypoints import WAYPOINT_TOLERANCE_M, pose_to_matrix_from

# the names this module gave these before they moved (kept importable)
PERCEPTION, FROM_ABOVE, SUPPORTS = PERCEPTION_SKILLS, FROM_ABOVE_SKILLS, SUPPORT_SKILLS


@dataclass(frozen=True)
class PartPlan:
    """What one part of a plan gives (:meth:`SequentialPlanner.run_part`): its segments
    (numbered from 0), failures, transits that were planned or straight, collision checks."""

    segments: tuple[MotionSegment, ...]
    failures: tuple[SkillFailure, ...]
    n_planned: int
    n_straight: int
    checks: int


class SequentialPlanner:
    def __init__(self, world: PlannerWorld, plan: TaskPlan, design: BrickDesign,
                 cell: Workcell, settings: Settings, seed: int, planner_name: str,
                 moved_cache: MutableMapping[MoveKey, Array | None] | None = None,
                 began: float | None = None):
        self.plan, self.seed, self.planner_name = plan, seed, planner_name
        began = time.perf_counter() if began is None else began
        self.context = context = PlanContext(world, plan, design, cell, settings, began)
        self.timer = PathTimer(context)
        self.segments = SegmentBuilder(context)
        moves = ToolMoves(context, moved_cache)
        self.transit = Transit(context, self.timer, self.segments, moves, seed)
        contact_moves = ContactMoves(context, self.timer, self.segments)
        self.interpreter = SkillInterpreter(
            context, self.segments, self.transit, contact_moves,
            Clearance(context, moves, contact_moves, self.transit), SkillContacts(context))

    def run(self) -> MotionPlan:
        """The plan, or the first failure; a probe goes on past each failing skill as if
        it had worked, and reports every one (``MotionPlan.failures``)."""
        return self.assemble([self.run_part(0, None)])

    def ordered_calls(self) -> list[SkillCall]:
        """The skill calls in execution (id) order."""
        return sorted(self.plan.skills, key=lambda c: c.id)

    def run_part(self, start: int, stop: int | None) -> PartPlan:
        """The calls ``[start, stop)`` planned from where the calls before ``start`` leave
        the arms and the scene: those are walked as a probe walks them (waypoints, contact
        moves, scene events; no free move planned, nothing timed), which leaves the same
        state as planning them would. The part's path library starts empty."""
        context, world = self.context, self.context.world
        calls = self.ordered_calls()
        failures = replay(context, self.interpreter, calls[:start]) if start else []
        checks = int(getattr(world, "checks", 0))
        self.transit.first_call = start
        if not failures:
            failures = walk(context, self.interpreter, calls[start:stop])
        counts = self.transit.counts
        return PartPlan(tuple(self.segments.segments), tuple(failures),
                        counts["planned"] + counts["via_home"] + counts["reused"],
                        counts["straight"], int(getattr(world, "checks", 0)) - checks)

    def assemble(self, parts: list[PartPlan]) -> MotionPlan:
        """One motion plan of parts planned in order: up to and including the first part
        that fails (its first failure is the plan's)."""
        segments: list[MotionSegment] = []
        failures: tuple[SkillFailure, ...] = ()
        planned = straight = checks = 0
        for part in parts:
            segments += [s.model_copy(update={"index": len(segments) + s.index})
                         for s in part.segments] if segments else part.segments
            planned, straight = planned + part.n_planned, straight + part.n_straight
            checks += part.checks
            if part.failures:
                failures = part.failures
                break
        if not failures:
            return self._result(True, segments, planned, straight, checks)
        first = failures[0]
        return self._result(False, segments, planned, straight, checks,
                            failure=first.message, failed_step=first.step,
                            failed_skill=first.skill, failed_status=first.status,
                            failures=failures)

    def _result(self, found: bool, segments: list[MotionSegment], planned: int,
                straight: int, checks: int, **failure: Any) -> MotionPlan:
        context = self.context
        world, limits = context.world, self.timer.limits
        return MotionPlan(
            found=found, segments=tuple(segments), planner=self.planner_name,
            seed=self.seed, time_s=time.perf_counter() - context.began, design=context.design,
            cell=self.plan.cell, arms=self.plan.arms,
            joint_names=tuple(world.joint_names(a) for a in range(context.n_arms)),
            home_q_rad=self.plan.home_q_rad,
            scene=tuple(box_to_artifact(b) for b in context.initial),
            targets=tuple(box_to_artifact(b) for b in context.targets),
            sequential_makespan_s=float(sum(s.duration_s for s in segments)),
            sample_spacing_m=context.settings.sample_spacing_m,
            scene_margin_m=world.scene_margin_m, arm_margin_m=world.arm_margin_m,
            resolution_m=world.resolution_m,
            velocity_limits_rad_s=tuple(tuple(float(v) for v in lim.velocity)
                                        for lim in limits),
            acceleration_limits_rad_s2=tuple(tuple(float(v) for v in lim.acceleration)
                                             for lim in limits),
            n_planned=planned, n_straight=straight, collision_checks=checks,
            **failure,
        )


__all__ = ["FROM_ABOVE", "PERCEPTION", "SUPPORTS", "WAYPOINT_TOLERANCE_M", "PartPlan",
           "PlanFailure", "SequentialPlanner", "Settings", "pose_to_matrix_from"]
