"""An independent check of a scheduled two-arm execution (written apart from the builder).

From the artifacts alone (motion plan, the graph's schedule and replaced segments, task
plan) it replays the execution in time: segment ``k`` starts at ``segment_start_s[k]`` and
follows its trajectory, linear between samples; an arm not moving stands where its last
segment ended. Then:

1. **sweep**: at every instant of a fine time grid (plus every segment start and end) both
   arms are checked in the injected world, against the bricks present at that instant (boxes
   appear and move as picks, places and handovers happen, in schedule time) and against each
   other, with the contact sets of the segment each arm is in (or last finished);
2. **edges**: every type-2 edge ``u -> v``: the motion toward ``v`` starts no earlier than
   the arrival at ``u`` (times recomputed from the schedule, not read from the nodes); every
   task-plan dependency: the dependent skill's own motion starts after the other ends; one
   arm's segments never overlap;
3. **bricks**: the box poses are recomputed from the arms' tool poses at each attach, detach
   and handover; at the end every design brick lies at its target: no corner of its box is
   farther from the target box's corners than ``position_tolerance_m`` plus its half
   diagonal times ``angle_tolerance_rad`` (a box and its target may be given in different
   but symmetric frames: a 2x4 turned a quarter turn with its sizes swapped is the same box).

Give it a world built with the margins the check should keep (zero: any contact that is not
an allowed one is a collision).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.motion import MotionPlan, MotionSegment
from p2p_core.artifacts.taskplan import TaskPlan
from p2p_core.artifacts.tpg import TemporalPlanGraph
from p2p_core.motion.scene import Box, Held, Scene, pose_to_matrix, restocked_box
from p2p_core.protocols import SchedulerWorld
from p2p_core.robotics.spatial import Array, invert


@dataclass
class ExecutionCheck:
    collisions: list[str] = field(default_factory=list)
    edge_violations: list[str] = field(default_factory=list)
    off_target: list[str] = field(default_factory=list)
    instants: int = 0
    makespan_s: float = 0.0

    @property
    def ok(self) -> bool:
        return not (self.collisions or self.edge_violations or self.off_target)

    def summary(self) -> str:
        parts = [f"{len(self.collisions)} collisions", f"{len(self.edge_violations)} edge "
                 f"violations", f"{len(self.off_target)} bricks off target"]
        first = (self.collisions + self.edge_violations + self.off_target)[:3]
        return ", ".join(parts) + (f": {'; '.join(first)}" if first else "")


@dataclass(frozen=True)
class _Run:
    """One segment as executed: its arm, start and end time, timed samples."""

    segment: MotionSegment
    start: float
    times: Array
    positions: Array

    @property
    def end(self) -> float:
        return self.start + float(self.times[-1])

    def at(self, t: float) -> Array:
        local = np.clip(t - self.start, 0.0, float(self.times[-1]))
        k = int(np.searchsorted(self.times, local, side="right"))
        if k >= len(self.times):
            last: Array = self.positions[-1]
            return last
        span = self.times[k] - self.times[k - 1]
        w = 0.0 if span <= 0 else (local - self.times[k - 1]) / span
        result: Array = self.positions[k - 1] + w * (self.positions[k] - self.positions[k - 1])
        return result


def _runs(plan: MotionPlan, tpg: TemporalPlanGraph) -> list[_Run]:
    swap = {s.index: s for s in tpg.replaced}
    runs = []
    for segment in plan.segments:
        executed = swap.get(segment.index, segment)
        trajectory = executed.trajectory
        assert trajectory is not None
        runs.append(_Run(executed, float(tpg.segment_start_s[segment.index]),
                         np.asarray(trajectory.times_s), np.asarray(trajectory.positions)))
    return runs


class _Timeline:
    """Where each arm is, and which segment's contact sets apply, at any time."""

    def __init__(self, plan: MotionPlan, runs: list[_Run]):
        self.n_arms = len(plan.arms)
        self.home = [np.asarray(q, dtype=float) for q in plan.home_q_rad]
        self.by_arm = [[r for r in runs if r.segment.arm == a] for a in range(self.n_arms)]
        self.starts = [np.array([r.start for r in rs]) for rs in self.by_arm]

    def state(self, arm: int, t: float) -> tuple[Array, MotionSegment | None]:
        runs = self.by_arm[arm]
        k = int(np.searchsorted(self.starts[arm], t, side="right")) - 1
        if k < 0:
            return self.home[arm], None
        return runs[k].at(t), runs[k].segment


def verify_execution(task_plan: TaskPlan, plan: MotionPlan, tpg: TemporalPlanGraph,
                     world: SchedulerWorld, *, dt_s: float = 0.01,
                     position_tolerance_m: float = 0.001,
                     angle_tolerance_rad: float = 0.0175) -> ExecutionCheck:
    check = ExecutionCheck()
    runs = _runs(plan, tpg)
    check.makespan_s = max((r.end for r in runs), default=0.0)
    _check_edges(task_plan, tpg, runs, check)
    timeline = _Timeline(plan, runs)
    final = _sweep(plan, runs, timeline, world, dt_s, check)
    _check_targets(plan, final, position_tolerance_m, angle_tolerance_rad, check)
    return check


# -- edges and order ----------------------------------------------------------------------------


def _check_edges(task_plan: TaskPlan, tpg: TemporalPlanGraph, runs: list[_Run],
                 check: ExecutionCheck) -> None:
    eps = 1e-6
    for arm in {r.segment.arm for r in runs}:
        mine = [r for r in runs if r.segment.arm == arm]
        for a, b in itertools.pairwise(mine):
            if b.start < a.end - eps:
                check.edge_violations.append(
                    f"arm {arm}: segment {b.segment.index} starts at {b.start:.3f} s before "
                    f"segment {a.segment.index} ends at {a.end:.3f} s")
    nodes = {n.id: n for n in tpg.nodes}

    def arrival(node_id: int) -> float:
        node = nodes[node_id]
        if node.segment < 0:
            return 0.0
        run = runs[node.segment]
        return run.start + float(run.times[node.sample])

    def departure(node_id: int) -> float:
        node = nodes[node_id]
        run = runs[node.segment]
        return run.start + float(run.times[node.sample - 1])

    for edge in tpg.edges:
        if edge.type == 2 and departure(edge.dst) < arrival(edge.src) - eps:
            check.edge_violations.append(
                f"edge {edge.src} -> {edge.dst} ({edge.reason}): the move to {edge.dst} "
                f"starts at {departure(edge.dst):.3f} s, before {edge.src} is reached at "
                f"{arrival(edge.src):.3f} s")
    by_call: dict[int, list[_Run]] = {}
    for run in runs:
        by_call.setdefault(run.segment.skill, []).append(run)
    for dep in task_plan.dependencies:
        before, after = by_call.get(dep.before), by_call.get(dep.after)
        if not before or not after:
            continue
        own = [r for r in after if r.segment.kind != "transit"] or after
        if own[0].start < before[-1].end - eps:
            check.edge_violations.append(
                f"skill {dep.after} starts at {own[0].start:.3f} s before skill {dep.before} "
                f"ends at {before[-1].end:.3f} s ({dep.reason})")


# -- the sweep ----------------------------------------------------------------------------------


def _instants(runs: list[_Run], dt_s: float) -> Array:
    end = max((r.end for r in runs), default=0.0)
    grid = np.arange(0.0, end + dt_s, dt_s)
    marks = [t for r in runs for t in (r.start, r.end)]
    result: Array = np.unique(np.concatenate([grid, marks]))
    return result


def _sweep(plan: MotionPlan, runs: list[_Run], timeline: _Timeline, world: SchedulerWorld,
           dt_s: float, check: ExecutionCheck) -> dict[str, Box]:
    boxes: dict[str, Box] = {b.key: Box(b.key, b.size_m, pose_to_matrix(b.pose))
                             for b in plan.scene}
    held: list[Held | None] = [None] * timeline.n_arms
    events = sorted(((r.end, r.segment.index, r) for r in runs if r.segment.events),
                    key=lambda e: (e[0], e[1]))
    instants = _instants(runs, dt_s)
    check.instants = len(instants)
    cursor = 0
    group: list[float] = []
    for t in instants:
        while cursor < len(events) and events[cursor][0] < t - 1e-9:
            _flush(group, world, boxes, held, timeline, check)
            group = []
            _apply(events[cursor][2], timeline, boxes, held, world)
            cursor += 1
        group.append(float(t))
    _flush(group, world, boxes, held, timeline, check)
    while cursor < len(events):
        _apply(events[cursor][2], timeline, boxes, held, world)
        cursor += 1
    return boxes


def _apply(run: _Run, timeline: _Timeline, boxes: dict[str, Box], held: list[Held | None],
           world: SchedulerWorld) -> None:
    """A segment's events, with box poses recomputed from the tool poses at its end."""
    arm = run.segment.arm
    tool = world.tool_pose(arm, tuple(run.positions[-1]))
    for event in run.segment.events:
        if event.kind == "attach":
            box = boxes.pop(event.object)
            held[arm] = Held(event.key, box.size, invert(tool) @ box.pose)
        elif event.kind == "detach":
            current = held[arm]
            assert current is not None, f"arm {arm} releases nothing"
            boxes[event.key] = Box(event.key, current.size, tool @ current.tool_from_box)
            held[arm] = None
        elif event.kind == "restock":
            boxes[event.key] = restocked_box(event)
        else:
            current = held[arm]
            assert current is not None and event.to_arm is not None
            other_q, _ = timeline.state(event.to_arm, run.end)
            other_tool = world.tool_pose(event.to_arm, tuple(other_q))
            world_pose = tool @ current.tool_from_box
            held[event.to_arm] = Held(event.key, current.size, invert(other_tool) @ world_pose)
            held[arm] = None


def _flush(times: list[float], world: SchedulerWorld, boxes: dict[str, Box],
           held: list[Held | None], timeline: _Timeline, check: ExecutionCheck) -> None:
    """Check a run of instants during which no box appears, moves or changes hands."""
    if not times:
        return
    states = [[timeline.state(a, t) for t in times] for a in range(timeline.n_arms)]
    groups: dict[tuple[tuple[frozenset[str], frozenset[str]], ...], list[int]] = {}
    for k in range(len(times)):
        key = tuple(_sets(states[a][k][1]) for a in range(timeline.n_arms))
        groups.setdefault(key, []).append(k)
    for key, members in groups.items():
        allowed = tuple(sets[0] for sets in key)
        allowed_held = tuple(sets[1] for sets in key)
        first = members[0]
        scene = Scene(tuple(boxes.values()), tuple(held),
                      tuple(tuple(float(v) for v in states[a][first][0])
                            for a in range(timeline.n_arms)),
                      allowed, allowed_held)
        world.set_scene(scene)
        qs = [np.array([states[a][k][0] for k in members]) for a in range(timeline.n_arms)]
        for arm in range(timeline.n_arms):
            ok = world.valid_many(arm, qs[arm], others=False)
            for bad in np.flatnonzero(~ok):
                check.collisions.append(f"t={times[members[bad]]:.3f} s: arm {arm} hits the "
                                        "scene or itself")
        if timeline.n_arms == 2:
            ok = world.valid_pairs(qs[0], qs[1], world.arm_margin_m)
            for bad in np.flatnonzero(~ok):
                check.collisions.append(f"t={times[members[bad]]:.3f} s: the arms collide")


def _sets(segment: MotionSegment | None) -> tuple[frozenset[str], frozenset[str]]:
    if segment is None:
        return frozenset(), frozenset()
    return frozenset(segment.allowed), frozenset(segment.allowed_held)


# -- bricks -------------------------------------------------------------------------------------


def _check_targets(plan: MotionPlan, final: dict[str, Box], position_tolerance: float,
                   angle_tolerance: float, check: ExecutionCheck) -> None:
    for target in plan.targets:
        box = final.get(target.key)
        if box is None:
            check.off_target.append(f"{target.key} was never placed")
            continue
        wanted = Box(target.key, target.size_m, pose_to_matrix(target.pose))
        reach = float(np.linalg.norm(target.size_m)) / 2.0
        mismatch = _corner_mismatch(box, wanted)
        if mismatch > position_tolerance + reach * angle_tolerance:
            check.off_target.append(f"{target.key} is {mismatch * 1000:.2f} mm (farthest "
                                    "corner) off its target")


def _corners(box: Box) -> Array:
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    local = signs * (np.asarray(box.size) / 2.0)
    result: Array = local @ box.pose[:3, :3].T + box.pose[:3, 3]
    return result


def _corner_mismatch(a: Box, b: Box) -> float:
    """How far the farthest corner of one box is from the nearest corner of the other: zero
    for the same box in space, whichever of its symmetric frames each is given in."""
    ca, cb = _corners(a), _corners(b)
    distances = np.linalg.norm(ca[:, None] - cb[None], axis=-1)
    return float(max(distances.min(axis=1).max(), distances.min(axis=0).max()))
