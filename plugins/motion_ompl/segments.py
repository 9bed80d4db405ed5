"""The plan's segments, built in order, and each arm's own clock along them.

Every move and dwell of the plan becomes one :class:`MotionSegment` here, numbered as it
comes. An arm's clock is the sum of its segments' durations: a station's restock is timed
on it (:meth:`SegmentBuilder.restocked_at`), as every schedule of the graph keeps it.
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np

from p2p_core.artifacts.motion import (
    MotionSegment,
    MotionStatus,
    SceneEvent,
    SegmentKind,
    Trajectory,
)
from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.motion.timing import thin_samples
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.context import Contacts, PlanContext
from p2p_plugins.motion_ompl.timing import TimedPath

NO_CONTACTS = Contacts()
SegmentTiming = Literal["closed_form", "toppra", "none"]


class SegmentBuilder:
    def __init__(self, context: PlanContext):
        self.context = context
        self.segments: list[MotionSegment] = []
        self.arm_time = [0.0] * context.n_arms  # each arm's own time in the plan so far
        self.restocked_at: dict[str, float] = {}  # station slot -> its arm's time at restock

    def add_timed(self, call: SkillCall, timed: TimedPath, *, kind: SegmentKind,
                  status: MotionStatus, contacts: Contacts, began: float,
                  events: tuple[SceneEvent, ...] = (), pieces: int = 1, start: str = "",
                  goal: str = "", message: str = "") -> None:
        """A timed move of ``call``'s arm; its planning time runs from ``began`` to now."""
        trajectory = self.from_timed(call.arm, timed)
        self.add(call, kind=kind, status=status, trajectory=trajectory,
                 duration_s=timed.duration, timing=timed.timing, contacts=contacts,
                 events=events, pieces=pieces, planning_s=time.perf_counter() - began,
                 start=start, goal=goal, message=message)

    def add_dwell(self, call: SkillCall, duration_s: float, message: str = "") -> None:
        """``call``'s arm standing where it is for ``duration_s``."""
        q = self.context.q[call.arm]
        trajectory = self.trajectory(call.arm, np.array([0.0, duration_s]), np.stack([q, q]))
        self.add(call, kind="dwell", status="dwell", trajectory=trajectory,
                 duration_s=duration_s, timing="none", message=message)

    def add(self, call: SkillCall, *, kind: SegmentKind, status: MotionStatus,
            trajectory: Trajectory, duration_s: float, timing: SegmentTiming,
            contacts: Contacts = NO_CONTACTS, events: tuple[SceneEvent, ...] = (),
            pieces: int = 1, planning_s: float = 0.0, start: str = "", goal: str = "",
            message: str = "") -> None:
        self.arm_time[call.arm] += duration_s
        self.restocked_at.update({e.key: self.arm_time[call.arm] for e in events
                                  if e.kind == "restock"})
        self.segments.append(MotionSegment(
            index=len(self.segments), skill=call.id, skill_name=call.skill, arm=call.arm,
            step=call.step, kind=kind, start=start, goal=goal, status=status,
            trajectory=trajectory, duration_s=float(round(duration_s, 6)),
            allowed=tuple(sorted(contacts.tool)), allowed_held=tuple(sorted(contacts.held)),
            events=events, pieces=pieces, timing=timing,
            planning_time_s=planning_s, message=message,
        ))

    def from_timed(self, arm: int, timed: TimedPath) -> Trajectory:
        """A straight path timed on a fine grid (spaced with a bound that holds for every
        configuration) is thinned with the actual motion of the arm's body corners."""
        if timed.fine_m <= 0:
            return self.trajectory(arm, timed.times, timed.positions)
        points = self.context.world.body_points(arm, timed.positions)
        times, positions = thin_samples(timed.times, timed.positions, points, timed.fine_m,
                                        self.context.settings.sample_spacing_m)
        return self.trajectory(arm, times, positions)

    def trajectory(self, arm: int, times: Array, positions: Array) -> Trajectory:
        return Trajectory(
            joint_names=self.context.world.joint_names(arm),
            times_s=tuple(float(t) for t in np.round(times, 6)),
            positions=tuple(tuple(float(v) for v in row) for row in positions),
        )
