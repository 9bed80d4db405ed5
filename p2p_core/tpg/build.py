"""Build the temporal plan graph of a sequential motion plan, shortcut it, schedule it.

1. Nodes: each arm's timed configurations (:mod:`.nodes`); type-1 edges follow each arm.
2. Task edges: every cross-arm dependency of the task plan (support before press, handover
   order, the previous brick checked before the next is pressed): from the last node of the
   skill that must finish to the first node of the other skill's own motion (after the
   transit that brings the arm there, which may run early).
3. Collision edges between node pairs of the two arms not yet ordered (:mod:`.collisions`).
4. Transitive reduction and cycle check (:mod:`.graph`).
   Before the graph is built, home visits the arm does not need are skipped
   (:mod:`.home_skip`), where the rewritten sequential plan stays valid; a graph with a
   cycle falls back to the plan as planned.
5. Shortcuts on the critical path (:mod:`.shortcut`), each kept only when it is
   collision-free and the makespan drops.
6. Earliest-start schedule (:mod:`.schedule`): makespan against the sequential plan, and
   each arm's waiting time.

Margin: the arms may run side by side only at node pairs at least ``margin`` apart; any point
of an arm moves at most ``sample_spacing_m`` between two nodes, so during execution the arms
stay at least ``margin - 2 * sample_spacing_m`` apart wherever the graph let them overlap in
time (pairs that the sequential plan already had side by side keep the planner's margin).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.motion import MotionPlan, MotionSegment
from p2p_core.artifacts.taskplan import TaskPlan
from p2p_core.artifacts.tpg import TemporalPlanGraph, TPGEdge, TPGNode
from p2p_core.protocols import SchedulerWorld
from p2p_core.tpg.collisions import PairStats, collision_edges, node_boxes
from p2p_core.tpg.graph import Edge, reduce_edges, topological_order
from p2p_core.tpg.home_skip import HomeSkipOptions, HomeSkips, skip_homes
from p2p_core.tpg.nodes import PlanNodes, build_nodes
from p2p_core.tpg.restock import restock_times
from p2p_core.tpg.schedule import Schedule, earliest_schedule
from p2p_core.tpg.shortcut import ShortcutOptions, ShortcutResult, shortcut_critical


@dataclass(frozen=True)
class TPGOptions:
    clearance_m: float = 0.004
    shortcuts: ShortcutOptions = field(default_factory=ShortcutOptions)
    home_skips: HomeSkipOptions = field(default_factory=HomeSkipOptions)
    scheduler: str = "tpg"
    workers: int = 2  # processes finding collision edges, run by run (:mod:`.collisions`)

    def margin(self, plan: MotionPlan) -> float:
        return self.clearance_m + 2.0 * plan.sample_spacing_m


def task_edges(nodes: PlanNodes, task_plan: TaskPlan) -> list[Edge]:
    by_call: dict[int, list[int]] = {}
    for index, segment in enumerate(nodes.segments):
        by_call.setdefault(segment.skill, []).append(index)
    edges = []
    for dep in task_plan.dependencies:
        before = _last_segment(nodes, by_call, dep.before)
        after = _own_segment(nodes, by_call, dep.after)
        if before is None or after is None:
            continue
        src_arm = nodes.segments[before].arm
        dst_arm = nodes.segments[after].arm
        if src_arm == dst_arm:
            continue
        edges.append(Edge(src_arm, int(nodes.seg_last[before]), dst_arm,
                          int(nodes.seg_first[after]), f"task: {dep.reason}"))
    return edges


def _last_segment(nodes: PlanNodes, by_call: dict[int, list[int]], call: int) -> int | None:
    """The call's last segment; for a call without motion, the arm's latest segment before
    it (the call then happens where that segment ended)."""
    if call in by_call:
        return by_call[call][-1]
    earlier = [i for i, s in enumerate(nodes.segments) if s.skill < call]
    return earlier[-1] if earlier else None


def _own_segment(nodes: PlanNodes, by_call: dict[int, list[int]], call: int) -> int | None:
    """The call's first segment that is not the transit bringing the arm to it."""
    if call not in by_call:
        later = [i for i, s in enumerate(nodes.segments) if s.skill > call]
        return later[0] if later else None
    segments = by_call[call]
    for index in segments:
        if nodes.segments[index].kind != "transit":
            return index
    return segments[0]


def critical_path(nodes: PlanNodes, schedule: Schedule) -> list[int]:
    """Segments on the critical path, last first: from the segment that ends last, back
    along whatever set each segment's start (an edge's source, else the arm's previous
    segment)."""
    ends = schedule.segment_start + np.array([s.duration_s for s in nodes.segments])
    if not len(ends):
        return []
    current: int | None = int(np.argmax(ends))
    path = []
    previous_of: dict[int, int | None] = {}
    last: dict[int, int] = {}
    for index, segment in enumerate(nodes.segments):
        previous_of[index] = last.get(segment.arm)
        last[segment.arm] = index
    while current is not None:
        path.append(current)
        bound = schedule.binding.get(current)
        if bound is not None:
            arm, node = bound
            source = int(nodes.arms[arm].segment[node])
            current = source if source >= 0 else None
        else:
            current = previous_of[current]
    return path


def build_tpg(task_plan: TaskPlan, plan: MotionPlan, world: SchedulerWorld,
              options: TPGOptions | None = None) -> TemporalPlanGraph:
    options = options or TPGOptions()
    began = time.perf_counter()
    if not plan.found:
        return TemporalPlanGraph(found=False, reason=f"no motion plan: {plan.failure}",
                                 scheduler=options.scheduler, time_s=time.perf_counter() - began)
    margin = options.margin(plan)
    stats = PairStats()
    skips = skip_homes(plan, world, margin, options.home_skips, restock_times(task_plan))
    graph = _graph(task_plan, plan, skips.segments, world, margin, stats, options.workers)
    if graph is None and skips.skipped:
        skips = HomeSkips(list(plan.segments), visits=skips.visits)
        graph = _graph(task_plan, plan, skips.segments, world, margin, stats, options.workers)
    if graph is None:
        return TemporalPlanGraph(found=False, reason="the graph has a cycle",
                                 scheduler=options.scheduler, acyclic=False,
                                 makespan_sequential_s=plan.sequential_makespan_s,
                                 time_s=time.perf_counter() - began)
    nodes, edges, n_before, n_task, schedule = graph
    replaced: dict[int, MotionSegment] = dict(skips.replaced)
    result = _shortcuts(task_plan, plan, world, margin, options, stats, nodes, edges,
                        schedule, frozenset(skips.replaced))
    if result is not None:
        replaced.update(result.replaced)
        nodes, edges, schedule = result.nodes, result.edges, result.schedule
    path = critical_path(nodes, schedule)
    tpg = _artifact(plan, nodes, edges, schedule, options, margin, stats, n_before, n_task,
                    replaced, result, path, time.perf_counter() - began)
    return tpg.model_copy(update={"home_visits": skips.visits, "homes_skipped": skips.skipped,
                                  "home_skip_saved_s": round(skips.saved_s, 6)})


def _shortcuts(task_plan: TaskPlan, plan: MotionPlan, world: SchedulerWorld, margin: float,
               options: TPGOptions, stats: PairStats, nodes: PlanNodes, edges: list[Edge],
               schedule: Schedule, settled: frozenset[int]) -> ShortcutResult | None:
    if not options.shortcuts.enabled:
        return None

    def rebuild(trial: list[MotionSegment]) -> tuple[PlanNodes, list[Edge], Schedule] | None:
        again = _graph(task_plan, plan, trial, world, margin, stats, options.workers)
        return None if again is None else (again[0], again[1], again[4])

    return shortcut_critical(task_plan, plan, world, margin, options.shortcuts, nodes, edges,
                             schedule, critical_path, stats, rebuild, settled)


def _graph(task_plan: TaskPlan, plan: MotionPlan, segments: list[MotionSegment],
           world: SchedulerWorld, margin: float, stats: PairStats, workers: int
           ) -> tuple[PlanNodes, list[Edge], int, int, Schedule] | None:
    nodes = build_nodes(plan, segments)
    tasks = task_edges(nodes, task_plan)
    boxes = node_boxes(world, nodes)
    collisions = collision_edges(world, nodes, tasks, margin, boxes, stats, workers)
    edges = reduce_edges([*tasks, *collisions])
    if topological_order([len(a) for a in nodes.arms], edges) is None:
        return None
    schedule = earliest_schedule(nodes, edges)
    if schedule is None:
        return None
    return nodes, edges, len(tasks) + len(collisions), len(tasks), schedule


def _artifact(plan: MotionPlan, nodes: PlanNodes, edges: list[Edge], schedule: Schedule,
              options: TPGOptions, margin: float, stats: PairStats, n_before: int,
              n_task: int, replaced: dict[int, MotionSegment],
              shortcuts: ShortcutResult | None,
              path: list[int], elapsed: float) -> TemporalPlanGraph:
    tpg_nodes = []
    for chain in nodes.arms:
        arrival = schedule.arrival[chain.arm]
        for k in range(len(chain)):
            segment = int(chain.segment[k])
            travel = float(chain.offset[k] - chain.offset[k - 1]) \
                if k > 0 and chain.segment[k - 1] == segment else float(chain.offset[k])
            skill = nodes.segments[segment].skill if segment >= 0 else -1
            tpg_nodes.append(TPGNode(
                id=chain.first_id + k, arm=chain.arm, skill=skill,
                duration_s=round(max(travel, 0.0), 6), start_s=round(float(arrival[k]), 6),
                segment=segment, sample=int(chain.sample[k]),
                seq_s=round(float(chain.seq_time[k]), 6)))
    tpg_edges = [TPGEdge(src=chain.first_id + k, dst=chain.first_id + k + 1, type=1)
                 for chain in nodes.arms for k in range(len(chain) - 1)]
    tpg_edges += [TPGEdge(src=nodes.global_id(e.src_arm, e.src),
                          dst=nodes.global_id(e.dst_arm, e.dst), type=2, reason=e.reason)
                  for e in edges]
    path_nodes = tuple(nodes.global_id(nodes.segments[s].arm, int(nodes.seg_last[s]))
                       for s in path)
    return TemporalPlanGraph(
        nodes=tuple(tpg_nodes), edges=tuple(tpg_edges),
        makespan_sequential_s=plan.sequential_makespan_s, makespan_tpg_s=schedule.makespan,
        waiting_s=schedule.waiting, busy_s=schedule.busy, time_s=elapsed,
        scheduler=options.scheduler,
        segment_start_s=tuple(round(float(t), 6) for t in schedule.segment_start),
        replaced=tuple(replaced[k] for k in sorted(replaced)), margin_m=margin,
        n_task_edges=n_task, n_collision_edges=n_before - n_task,
        n_edges_before_reduction=n_before, pair_checks=stats.exact_pairs,
        shortcuts=0 if shortcuts is None else len(shortcuts.replaced),
        shortcut_saved_s=0.0 if shortcuts is None else shortcuts.saved_s,
        critical_path=path_nodes,
    )
