"""Shortcuts on the critical path of a scheduled temporal plan graph.

In the sequential plan a free move may have had to go around the other arm standing where
it was; in the graph that arm may long have left. For each planned (multi-piece) transit on
the critical path, the straight joint-space move between its ends, timed under the same
limits, replaces it when

1. it is faster;
2. it is collision-free against the scene of that moment (bricks, held brick), the other
   arm left out (the world's ``others=False``);
3. none of its samples comes within the graph's margin of any node of the other arm that is
   not ordered before or after the transit (APEX-MR's rule: only nodes that may run at the
   same time matter);
4. it does not bring a station's next pick before the operator's restock time, counted on
   the picking arm's own time (:mod:`.restock`);
5. the graph rebuilt with it has no cycle and a shorter makespan.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from p2p_core.artifacts.motion import MotionPlan, MotionSegment
from p2p_core.artifacts.taskplan import TaskPlan
from p2p_core.motion.scene import SceneTracker, box_from_artifact
from p2p_core.protocols import SchedulerWorld
from p2p_core.tpg.collisions import PairStats, _pairs_near, _set_loads
from p2p_core.tpg.graph import Edge, latest_predecessors
from p2p_core.tpg.moves import polyline_segment
from p2p_core.tpg.nodes import NodeLoad, PlanNodes
from p2p_core.tpg.restock import keeps_restock_times, restock_times
from p2p_core.tpg.schedule import Schedule


@dataclass(frozen=True)
class ShortcutOptions:
    enabled: bool = True
    max_tries: int = 20
    min_gain_s: float = 0.05


@dataclass
class ShortcutResult:
    replaced: dict[int, MotionSegment]
    segments: list[MotionSegment]
    nodes: PlanNodes
    edges: list[Edge]
    schedule: Schedule
    saved_s: float


Rebuild = Callable[[list[MotionSegment]], "tuple[PlanNodes, list[Edge], Schedule] | None"]


def shortcut_critical(task_plan: TaskPlan, plan: MotionPlan, world: SchedulerWorld,
                      margin: float, options: ShortcutOptions, nodes: PlanNodes,
                      edges: list[Edge], schedule: Schedule,
                      critical: Callable[[PlanNodes, Schedule], list[int]],
                      stats: PairStats, rebuild: Rebuild | None = None,
                      settled: frozenset[int] = frozenset()) -> ShortcutResult | None:
    """``settled``: segments not to try (a skipped home's move was tried straight first)."""
    if rebuild is None:
        return None
    segments = list(nodes.segments)
    replaced: dict[int, MotionSegment] = {}
    tried: set[int] = set(settled)
    restock = restock_times(task_plan)
    start_makespan = schedule.makespan
    for _ in range(options.max_tries):
        candidates = [s for s in critical(nodes, schedule)
                      if s not in tried and segments[s].kind == "transit"
                      and segments[s].pieces > 1]
        if not candidates:
            break
        index = candidates[0]
        tried.add(index)
        straight = _straight(plan, world, segments[index], options)
        if straight is None:
            continue
        if not _env_free(plan, world, segments, index, straight):
            continue
        if not _arms_free(world, nodes, edges, index, straight, margin, stats):
            continue
        trial = list(segments)
        trial[index] = straight
        if not keeps_restock_times(trial, restock):
            continue
        rebuilt = rebuild(trial)
        if rebuilt is None or rebuilt[2].makespan >= schedule.makespan - options.min_gain_s:
            continue
        segments = trial
        replaced[index] = straight
        nodes, edges, schedule = rebuilt
    if not replaced:
        return None
    return ShortcutResult(replaced, segments, nodes, edges, schedule,
                          start_makespan - schedule.makespan)


def _straight(plan: MotionPlan, world: SchedulerWorld, segment: MotionSegment,
              options: ShortcutOptions) -> MotionSegment | None:
    trajectory = segment.trajectory
    assert trajectory is not None
    ends = np.asarray([trajectory.positions[0], trajectory.positions[-1]], dtype=float)
    straight = polyline_segment(plan, world, segment, ends,
                                f"shortcut of a {segment.pieces}-piece path "
                                f"({segment.duration_s:.2f} s)")
    if straight.duration_s >= segment.duration_s - options.min_gain_s:
        return None
    return straight


def _env_free(plan: MotionPlan, world: SchedulerWorld, segments: list[MotionSegment],
              index: int, straight: MotionSegment) -> bool:
    tracker = SceneTracker.start(len(plan.arms), [box_from_artifact(b) for b in plan.scene])
    for segment in segments[:index]:
        for event in segment.events:
            tracker.apply(event)
    arm = straight.arm
    world.set_scene(tracker.scene_moving(plan.home_q_rad, arm, straight.allowed,
                                         straight.allowed_held))
    trajectory = straight.trajectory
    assert trajectory is not None
    return world.valid_edge(arm, trajectory.positions[0], trajectory.positions[-1],
                            others=False)


def _arms_free(world: SchedulerWorld, nodes: PlanNodes, edges: list[Edge], index: int,
               straight: MotionSegment, margin: float, stats: PairStats) -> bool:
    """No sample of the new move near a node of the other arm that may run with it."""
    if len(nodes.arms) != 2:
        return True
    j = straight.arm
    i = 1 - j
    first, last = int(nodes.seg_first[index]), int(nodes.seg_last[index])
    before = latest_predecessors(len(nodes.arms[j]), edges, i, j)
    lower = int(before[last]) + 1
    after = [e.dst for e in edges if e.src_arm == j and e.dst_arm == i and e.src >= first]
    upper = min(after) if after else len(nodes.arms[i])
    if upper <= lower:
        return True
    chain_i, chain_j = nodes.arms[i], nodes.arms[j]
    trajectory = straight.trajectory
    assert trajectory is not None
    samples = np.asarray(trajectory.positions)
    load_j = NodeLoad(chain_j.load[last].held, frozenset(straight.allowed),
                      frozenset(straight.allowed_held))
    groups: dict[tuple[object, ...], list[int]] = {}
    for u in range(lower, upper):
        groups.setdefault(chain_i.load[u].key(), []).append(u)
    for members in groups.values():
        _set_loads(world, nodes, {i: chain_i.load[members[0]], j: load_j})
        box_u = world.link_boxes(i, chain_i.q[members])
        box_v = world.link_boxes(j, samples)
        us, vs = np.nonzero(_pairs_near(box_u, box_v, margin))
        if us.size == 0:
            continue
        qu, qv = chain_i.q[np.asarray(members)[us]], samples[vs]
        qa, qb = (qu, qv) if i == 0 else (qv, qu)
        stats.exact_pairs += len(qa)
        if not world.valid_pairs(qa, qb, margin).all():
            return False
    return True
