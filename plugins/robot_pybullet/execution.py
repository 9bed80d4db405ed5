"""Executing a temporal plan graph in the digital twin, in simulated time.

One executor per arm runs the arm's segments in order, each as soon as the graph allows
(:mod:`.timeline`). Between fixed steps of ``dt_s`` everything that happens is an *event*
at its exact time, processed in time order:

- the end of a segment with scene events: a pick attaches the brick to the tool, a press
  releases it (fixed where it is: clutch is not simulated), a handover moves it to the other
  tool; injected *offset* and *knock* failures happen here;
- an injected *drop* during a transit;
- the start of a perception dwell: the skill looks at the twin (:mod:`.perception`) and
  reports at the dwell's end; a finding calls the recovery plugin and blocks the arm (the
  dwell ends when the recovery is done, which the plugin's delay says at once);
- a recovery done: the brick is put where the plan needs it.

At every step the arms are set to their timed configurations, the held bricks follow, the
collision monitor checks the step (:mod:`.monitor`) and the camera renders a frame when one
is due (:mod:`.video`).
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from p2p_core.artifacts.execution import ExecutionReport
from p2p_core.artifacts.motion import MotionPlan, SceneEvent
from p2p_core.artifacts.tpg import TemporalPlanGraph
from p2p_core.bricks import BrickDesign
from p2p_core.motion.scene import Box
from p2p_core.protocols import CollisionWorld, Recovery
from p2p_core.robotics.cell import Workcell
from p2p_core.robotics.spatial import Array
from p2p_plugins.robot_pybullet.failures import FailureLog
from p2p_plugins.robot_pybullet.injection import (
    FailurePlan,
    Injected,
    knocked_pose,
    landing_pose,
    offset_pose,
)
from p2p_plugins.robot_pybullet.monitor import CollisionMonitor, ContactSets
from p2p_plugins.robot_pybullet.perception import (
    Finding,
    Perception,
    Tolerance,
    brick_index,
)
from p2p_plugins.robot_pybullet.settings import ExecutionParams
from p2p_plugins.robot_pybullet.timeline import Timeline
from p2p_plugins.robot_pybullet.twin import TwinScene
from p2p_plugins.robot_pybullet.video import Camera, Recorder
from p2p_plugins.robot_pybullet.world import PybulletWorld

EPS = 1e-9
# Event priorities at equal times: a recovery first, then scene changes, then perception.
FIXED, SCENE, DWELL = 0, 1, 2
NOTES = (
    "clutch is not simulated: a pressed brick is fixed where the tool released it",
    "a picked brick is attached kinematically to the tool (no grip physics)",
    "perception compares brick poses in the twin with the plan (pose tolerance)",
)


@dataclass(order=True)
class _Event:
    time: float
    priority: int
    order: int
    kind: str = field(compare=False)
    payload: Any = field(compare=False)


class Execution:
    """One run of a plan in a twin; :meth:`run` returns the report."""

    def __init__(self, cell: Workcell, plan: MotionPlan, tpg: TemporalPlanGraph, seed: int,
                 params: ExecutionParams, recovery: Recovery, world: CollisionWorld,
                 backend: str = "pybullet"):
        self.cell, self.plan, self.tpg, self.seed = cell, plan, tpg, seed
        self.params, self.recovery, self.backend = params, recovery, backend
        self.timeline = Timeline.of(plan, tpg)
        self.twin = TwinScene(cell, plan)
        self.monitor = CollisionMonitor(world, len(plan.arms))
        tolerance = Tolerance(params.position_tolerance_m,
                              float(np.radians(params.angle_tolerance_deg)))
        self.perception = Perception(self.twin, plan,
                                     lambda arm, q: cell.arms[arm].fk_world(q), tolerance)
        self.tolerance = tolerance
        self.injected = FailurePlan.draw(params.inject, seed, plan)
        self.recorder = self._recorder()
        self._queue: list[_Event] = []
        self._order = itertools.count()
        self.placed: set[str] = set()
        self.fixing: set[str] = set()
        self.given_up: set[str] = set()
        self.failures = FailureLog()
        self._knocks: list[Injected] = []
        self._sets = [(frozenset(s.allowed), frozenset(s.allowed_held))
                      for s in self.timeline.segments]
        self.stalled = ""

    def _recorder(self) -> Recorder:
        p = self.params
        video = Path(p.video) if p.video else None
        keys = Path(p.key_frames) if p.key_frames else (
            video.with_name(f"{video.stem}_frames") if video is not None else None)
        camera = Camera.for_cell(self.cell, p.frame_width, p.frame_height)
        return Recorder(self.twin, camera, p.frame_period_s, video, keys)

    # -- the loop -------------------------------------------------------------------------------

    def run(self) -> ExecutionReport:
        try:
            self._commit(0.0)
            self.monitor.scene_changed(self.twin.scene_boxes(), self.twin.held_boxes())
            self._loop()
            self.monitor.flush()
            self.recorder.key_frame("final")
            off = self._off_target()
        finally:
            self.recorder.close()
            self.twin.close()
        return self._report(off)

    def _loop(self) -> None:
        dt = self.params.dt_s
        limit = 10.0 * max(self.tpg.makespan_tpg_s, 1.0) + 3600.0
        tick, last = 0, -1.0
        while True:
            t_tick = tick * dt
            t = min(t_tick, self.recorder.next_frame_time())
            if self.timeline.done and not self._queue:
                end = self.timeline.makespan()
                if t > end + EPS:
                    if last < end - EPS:  # the final state is checked (and shown) too
                        self._instant(end, check=True, frame=False)
                    self._pose(end)
                    return
            elif not self._queue:
                self.stalled = self._stall_reason(t)
                self._pose(t)
                return
            if t > limit:
                self.stalled = f"stopped at {t:.1f} s of simulated time (limit)"
                self._pose(t)
                return
            self._process_until(t)
            is_tick = abs(t - t_tick) <= EPS
            self._instant(t, check=is_tick,
                          frame=abs(t - self.recorder.next_frame_time()) <= EPS)
            last = t
            if is_tick:
                tick += 1

    def _instant(self, t: float, *, check: bool, frame: bool) -> None:
        qs = [self.timeline.q_at(a, t) for a in range(self.timeline.n_arms)]
        if check:  # the monitor's own world poses the arms: the twin's bodies need not move
            self.monitor.record(t, qs, self._contact_sets(t))
        if frame:
            self.twin.set_arms(qs)
            self.recorder.frame()

    def _pose(self, t: float) -> None:
        """The twin's arms (and what they hold) where they are at ``t``: the twin is
        kinematic, so its bodies are posed only where they are read (events, pictures, the
        end), never at every step."""
        self.twin.set_arms([self.timeline.q_at(a, t) for a in range(self.timeline.n_arms)])

    def _contact_sets(self, t: float) -> ContactSets:
        empty: tuple[frozenset[str], frozenset[str]] = (frozenset(), frozenset())
        sets = []
        for arm in range(self.timeline.n_arms):
            index = self.timeline.current(arm, t)
            sets.append(empty if index is None else self._sets[index])
        return tuple(sets)

    def _stall_reason(self, t: float) -> str:
        waiting = self.timeline.pending()
        first = self.timeline.segments[waiting[0]]
        return (f"execution stalled at {t:.2f} s: {len(waiting)} segments never ran, the "
                f"first segment {first.index} ({first.skill_name}, arm {first.arm}) waits on "
                "a node that is never reached")

    # -- events ---------------------------------------------------------------------------------

    def _push(self, time: float, priority: int, kind: str, payload: Any) -> None:
        heapq.heappush(self._queue, _Event(time, priority, next(self._order), kind, payload))

    def _commit(self, now: float) -> None:
        for index in self.timeline.commit(now):
            start = self.timeline.start[index]
            assert start is not None
            duration = self.timeline.duration(index)
            segment = self.timeline.segments[index]
            if segment.kind == "dwell":
                self._push(start, DWELL, "observe", index)
            if segment.events:
                self._push(start + duration, SCENE, "events", index)
            drop = self.injected.drops.get(index)
            if drop is not None:
                self._push(start + drop.fraction * duration, SCENE, "drop", drop)

    def _process_until(self, t: float) -> None:
        while self._queue and self._queue[0].time <= t + EPS:
            event = heapq.heappop(self._queue)
            now = event.time
            self._pose(now)
            handler = getattr(self, f"_on_{event.kind}")
            changed = handler(now, event.payload)
            if changed:
                self.monitor.scene_changed(self.twin.scene_boxes(), self.twin.held_boxes())
            self._commit(now)

    def _on_events(self, now: float, index: int) -> bool:
        segment = self.timeline.segments[index]
        for event in segment.events:
            if event.kind == "attach":
                self._attach(event)
            elif event.kind == "restock":
                self.twin.restock(event)
            elif event.kind == "detach":
                self._press(now, segment.step, event)
            else:
                assert event.to_arm is not None
                self.twin.hand_over(event.arm, event.to_arm)
        return True

    def _attach(self, event: SceneEvent) -> None:
        brick = self.twin.bricks.get(event.object)
        if brick is not None and brick.holder is None:
            self.twin.attach(event.arm, event.object, event.key)

    def _press(self, now: float, step: int, event: SceneEvent) -> None:
        """A press: the held brick stays (one stud off for an injected offset); earlier
        bricks waiting to be knocked loose are knocked by it."""
        self.placed.add(event.key)
        key = self.twin.release(event.arm)
        for knock in self._knocks:
            self.twin.move_brick(knock.key, knocked_pose(self.twin.brick_pose(knock.key)))
            self._inject(knock, now)
        self._knocks = []
        if key is None:
            return
        offset = self.injected.offsets.get(key)
        if offset is not None:
            target = (self.perception.body_target(key) if key in self.perception.targets
                      else self.twin.brick_pose(key))
            self.twin.move_brick(key, offset_pose(self.cell, target, offset.direction))
            self._inject(offset, now)
        elif key in self.injected.knocks:
            self._knocks.append(self.injected.knocks[key])
        self.recorder.key_frame(f"placed_{key.replace(':', '_')}")

    def _on_drop(self, now: float, drop: Injected) -> bool:
        if self.twin.held[drop.arm] != drop.key:
            return False
        brick = self.twin.bricks[drop.key]
        falling = Box(drop.key, brick.size, self.twin.brick_pose(drop.key))
        self.twin.release(drop.arm)
        others = [b for b in self.twin.scene_boxes() if b.key != drop.key]
        self.twin.move_brick(drop.key, landing_pose(self.cell, falling, others))
        self._inject(drop, now)
        self.recorder.key_frame(f"dropped_{drop.key.replace(':', '_')}")
        return True

    def _inject(self, injected: Injected, now: float) -> None:
        self.failures.injected(injected, now)

    def _on_observe(self, now: float, index: int) -> bool:
        """A perception dwell begins: the skill looks now and reports when the dwell ends.
        A finding calls the recovery plugin, whose delay runs from the report: the dwell
        (and with it everything in the graph waiting on it) ends when the fix is done."""
        segment = self.timeline.segments[index]
        reported = now + self.timeline.duration(index)
        skip = self.fixing | self.given_up
        findings = self.perception.run(segment.skill_name, index, segment.arm, now,
                                       self.placed, skip, self._press_q)
        end = reported
        if findings:
            self.recorder.key_frame(f"detected_{findings[0].detection.key.replace(':', '_')}")
        for finding in findings:
            action = self.recovery.recover(finding.detection, self.seed)
            self.failures.detected(finding.detection, segment.step)
            self.fixing.add(finding.detection.key)
            end = max(end, reported + action.delay_s)
            self._push(reported + action.delay_s, FIXED, "fixed", (finding, action.fixed))
        self.timeline.finish(index, end)
        return False

    def _press_q(self, index: int) -> Array:
        result: Array = self.timeline.positions[index][-1]
        return result

    def _on_fixed(self, now: float, payload: tuple[Finding, bool]) -> bool:
        finding, fixed = payload
        key = finding.detection.key
        self.fixing.discard(key)
        self.failures.handled(key, self.recovery.name, now if fixed else None)
        if not fixed:
            self.given_up.add(key)
            return False
        fix = finding.fix
        if fix.expected == "held":
            self.twin.hold(fix.arm, key, fix.pose)
        else:
            self.twin.move_brick(key, fix.pose)
        self.recorder.key_frame(f"recovered_{key.replace(':', '_')}")
        return True

    # -- the report -----------------------------------------------------------------------------

    def _off_target(self) -> list[int]:
        off = []
        for key, target in self.perception.targets.items():
            if key not in self.twin.bricks:
                off.append(brick_index(key))
                continue
            problem, _, _ = self.perception.compare(key, target)
            if problem is not None or self.twin.bricks[key].holder is not None:
                off.append(brick_index(key))
        return sorted(off)

    def _report(self, off: list[int]) -> ExecutionReport:
        timeline = self.timeline
        times = [timeline.arm_times(a) for a in range(timeline.n_arms)]
        failures = self.failures.events()
        recovered = all(f.recovered for f in failures if f.detected)
        success = (timeline.done and not self.stalled and self.monitor.collisions == 0
                   and not off and recovered and all(f.detected for f in failures))
        notes = list(NOTES)
        notes.append(f"collisions checked every {self.params.dt_s:g} s with a "
                     f"{self.params.collision_margin_m * 1000:g} mm margin")
        if self.stalled:
            notes.append(self.stalled)
        return ExecutionReport(
            success=success, backend=self.backend, makespan_s=round(timeline.makespan(), 6),
            planned_makespan_s=self.tpg.makespan_tpg_s,
            busy_s=tuple(round(b, 6) for b, _, _ in times),
            blocked_s=tuple(round(b, 6) for _, b, _ in times),
            waiting_s=tuple(round(w, 6) for _, _, w in times),
            collisions=self.monitor.collisions, collision_notes=tuple(self.monitor.notes),
            failures=failures, injection=self.params.inject, recovery=self.recovery.name,
            bricks_off_target=tuple(off),
            segments_run=sum(e is not None for e in timeline.end),
            steps_checked=self.monitor.steps, dt_s=self.params.dt_s,
            perception_checks=dict(self.perception.counts),
            max_detect_error_mm=round(self.perception.max_error_m * 1000.0, 4),
            seed=self.seed, notes=tuple(notes),
            video_path=str(self.params.video) if self.params.video else None,
            frames=self.recorder.frames, frame_period_s=self.params.frame_period_s,
            key_frames=tuple(self.recorder.key_frames))


def execute_plan(cell: Workcell, design: BrickDesign, plan: MotionPlan,
                 tpg: TemporalPlanGraph, seed: int, params: ExecutionParams,
                 recovery: Recovery, *, backend: str = "pybullet") -> ExecutionReport:
    """Execute a found plan in a fresh twin of ``cell``; checks collisions in a world of the
    cell with the params' margin. A plan that cannot run gives a report that says why."""
    problem = _unrunnable(cell, design, plan, tpg)
    if problem:
        return ExecutionReport(success=False, backend=backend, seed=seed, notes=(problem,),
                               injection=params.inject, recovery=recovery.name)
    began = time.perf_counter()
    margin = params.collision_margin_m
    with PybulletWorld(cell, scene_margin_m=margin, arm_margin_m=margin) as world:
        report = Execution(cell, plan, tpg, seed, params, recovery, world, backend).run()
    wall = time.perf_counter() - began
    factor = report.makespan_s / wall if wall > 0 else 0.0
    return report.model_copy(update={"wall_time_s": round(wall, 4),
                                     "real_time_factor": round(factor, 3)})


def _unrunnable(cell: Workcell, design: BrickDesign, plan: MotionPlan,
                tpg: TemporalPlanGraph) -> str:
    if not plan.found:
        return f"nothing to execute: no motion plan ({plan.failure})"
    if not tpg.found:
        return f"nothing to execute: no temporal plan graph ({tpg.reason})"
    if plan.cell and plan.cell != cell.name:
        return f"the plan is for cell {plan.cell!r}, this backend simulates {cell.name!r}"
    if len(tpg.segment_start_s) != len(plan.segments):
        return (f"the temporal plan graph has {len(tpg.segment_start_s)} segments, the motion "
                f"plan {len(plan.segments)}: they are not of the same plan")
    if plan.design is not None and plan.design.bricks != design.bricks:
        return "the motion plan was made for another design"
    return ""
