"""Straight moves with a skill's contacts allowed: between its waypoints (*contact*
segments), out of a support (*retreat*), into and out of a clear pose. A waypoint's scene
event (an attach, a detach, a handover, a restock) happens as the tool reaches it."""

from __future__ import annotations

import time

from p2p_core.artifacts.motion import SegmentKind
from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.context import Contacts, Event, PlanContext
from p2p_plugins.motion_ompl.segments import SegmentBuilder
from p2p_plugins.motion_ompl.timer import PathTimer


class ContactMoves:
    def __init__(self, context: PlanContext, timer: PathTimer, segments: SegmentBuilder):
        self.context, self.timer, self.segments = context, timer, segments

    def move(self, call: SkillCall, kind: SegmentKind, start: Array, goal: Array, *,
             names: tuple[str, str], contacts: Contacts, event: Event | None = None) -> None:
        """``call``'s arm straight from ``start`` to ``goal`` (``names``: their waypoints),
        ``contacts`` allowed, then ``event`` at the goal; raises :class:`.PlanFailure` where
        the goal is in collision or the move is blocked. A probe times nothing."""
        context = self.context
        arm = call.arm
        start_name, goal_name = names
        began = time.perf_counter()
        context.set_scene(arm, contacts)
        world = context.world
        if not world.valid(arm, goal):
            raise context.blocked("invalid_goal", f"waypoint {goal_name} is in collision",
                                  arm, goal)
        ok, fraction = world.valid_motion(arm, start, goal)
        if not ok:
            where = start + fraction * (goal - start)
            raise context.blocked("failed", f"the straight move {start_name} -> {goal_name} "
                                  f"is blocked at {fraction:.0%}", arm, where)
        context.q[arm] = goal
        events = tuple(event(arm, goal)) if event is not None else ()
        if event is not None:
            context.fired.add((call.id, goal_name))
        if context.settings.probe:
            return
        self.segments.add_timed(call, self.timer.contact(arm, start, goal), kind=kind,
                                status="straight", contacts=contacts, began=began,
                                events=events, start=start_name, goal=goal_name)
