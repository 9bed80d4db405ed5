"""Skipped homes: an arm that went home only to set out again for its next skill goes there
directly.

In the sequential plan every arm goes home after its skill, so that the other arm finds the
way clear; then, after its perception dwells, it sets out for its next skill. Executed as a
graph the other arm may not need that room, and the home visit is time on the arm's own
chain. For each such visit (a transit to ``home``, only dwells after it, then the transit
into the arm's next skill, none with scene events) the move from where the arm was, ``A``,
to where its next transit ends, ``P``, replaces the home transit: straight, or where that
is blocked, through a point of the way home (``via_fractions`` of the way along the home
transit's own path, which may go around something; the arm stops there): the fastest way
that passes the checks below. The dwells then happen at ``P``, and the next transit stands
still for no time.

The rewritten sequential plan must stay valid, since the graph's collision edges rest on it
(each segment was checked against where the other arm stood while it ran):

1. the new move is free of the scene of that moment (bricks, held brick, contact sets),
   the other arm left out;
2. its samples keep the graph's margin from the other arm where it stands then (a first
   piece along a straight home transit, the other arm where it stood in the plan as
   planned, was checked by the planner: the graph accepts such rest pairs at the planner's
   margin);
3. at ``P``, the arm keeps the graph's margin from every sample of the other arm's
   segments until the next transit (with the bricks those hold), and stays free of the
   scene after each of their scene events.

Samples are at most ``sample_spacing_m`` apart and one arm stands still, so checking them at
the graph's margin keeps the arms ``margin - sample_spacing_m`` apart (12 mm by default)
in between, more than the planner's margin. Skips are decided in the sequential order, each
against the plan with the earlier ones in place.

A station's restock wait counts on the picking arm's own time since the pick that emptied
the slot; where skips in between shorten that time below the operator's ``restock_s``, the
latest of them has its arm wait the difference where it stands still (:mod:`.restock`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.motion import MotionPlan, MotionSegment
from p2p_core.contract_types import HOME_GOAL
from p2p_core.motion.scene import Scene, SceneTracker, box_from_artifact
from p2p_core.protocols import SchedulerWorld
from p2p_core.robotics.spatial import Array
from p2p_core.tpg.moves import (
    polyline_duration,
    polyline_segment,
    resting_segment,
    segment_end,
    segment_samples,
    segment_start,
)
from p2p_core.tpg.restock import wait_for_restocks


@dataclass(frozen=True)
class HomeSkipOptions:
    enabled: bool = True
    via_fractions: tuple[float, ...] = (0.1, 0.2, 0.3, 0.5, 0.75)
    min_gain_s: float = 0.05


@dataclass(frozen=True)
class _Visit:
    """A home visit: the transit home, the dwells after it, the next skill's transit."""

    home: int
    dwells: tuple[int, ...]
    onward: int


@dataclass
class HomeSkips:
    segments: list[MotionSegment]
    replaced: dict[int, MotionSegment] = field(default_factory=dict)
    onward: list[int] = field(default_factory=list)  # the skips' standing transits
    visits: int = 0
    skipped: int = 0
    saved_s: float = 0.0  # the arms' busy time, summed


def skip_homes(plan: MotionPlan, world: SchedulerWorld, margin: float,
               options: HomeSkipOptions, restock_s: dict[str, float] | None = None
               ) -> HomeSkips:
    """``restock_s``: per station slot (``supply:N``), the operator's time to refill it."""
    segments = list(plan.segments)
    result = HomeSkips(segments)
    if not options.enabled or len(plan.arms) != 2:
        return result
    visits = {v.home: v for v in _visits(segments)}
    result.visits = len(visits)
    tracker = SceneTracker.start(len(plan.arms), [box_from_artifact(b) for b in plan.scene])
    q = [np.asarray(home, dtype=float) for home in plan.home_q_rad]
    planned = [v.copy() for v in q]  # where the arms stand in the plan as planned
    for index in range(len(segments)):
        visit = visits.get(index)
        if visit is not None:
            other = 1 - segments[index].arm
            skip = _try_skip(plan, world, margin, options, result.segments, visit, tracker, q,
                             bool(np.array_equal(q[other], planned[other])))
            if skip is not None:
                gain = _duration(result.segments, visit) - _duration(skip, visit)
                for k in (visit.home, *visit.dwells, visit.onward):
                    result.replaced[k] = skip[k]
                result.onward.append(visit.onward)
                result.segments = skip
                result.skipped += 1
                result.saved_s += gain
        segment = result.segments[index]
        for event in segment.events:
            tracker.apply(event)
        q[segment.arm] = segment_end(segment)
        planned[segment.arm] = segment_end(segments[index])
    for k, waiting in wait_for_restocks(result.segments, result.onward,
                                        restock_s or {}).items():
        result.saved_s -= waiting.duration_s - result.segments[k].duration_s
        result.replaced[k] = result.segments[k] = waiting
    return result


def _visits(segments: list[MotionSegment]) -> list[_Visit]:
    by_arm: dict[int, list[int]] = {}
    for index, segment in enumerate(segments):
        by_arm.setdefault(segment.arm, []).append(index)
    found = []
    for chain in by_arm.values():
        for position, index in enumerate(chain):
            segment = segments[index]
            if segment.kind != "transit" or segment.goal != HOME_GOAL or segment.events:
                continue
            after = position + 1
            while after < len(chain) and segments[chain[after]].kind == "dwell" \
                    and not segments[chain[after]].events:
                after += 1
            if after >= len(chain):
                continue
            onward = segments[chain[after]]
            if onward.kind == "transit" and onward.goal != HOME_GOAL and not onward.events:
                found.append(_Visit(index, tuple(chain[position + 1:after]), chain[after]))
    return found


def _try_skip(plan: MotionPlan, world: SchedulerWorld, margin: float,
              options: HomeSkipOptions, segments: list[MotionSegment], visit: _Visit,
              tracker: SceneTracker, q: list[Array], other_as_planned: bool
              ) -> list[MotionSegment] | None:
    """``other_as_planned``: the other arm stands where it stood in the plan as planned
    (no skip of its own has moved it), so the planner's checks of the home transit hold."""
    home, onward = segments[visit.home], segments[visit.onward]
    start, goal = segment_start(home), segment_end(onward)
    before = _duration(segments, visit)
    trial = list(segments)
    for k in visit.dwells:
        trial[k] = resting_segment(segments[k], goal, segments[k].duration_s,
                                   "at the next skill's start: its home visit was skipped")
    trial[visit.onward] = resting_segment(onward, goal, 0.0, "already here: the way home "
                                          "was skipped")
    ways = [np.asarray([start, goal])]
    ways += [np.asarray([start, _along(segment_samples(home), f), goal])
             for f in options.via_fractions]
    timed = sorted((polyline_duration(plan, home.arm, w), k) for k, w in enumerate(ways))
    ways = [ways[k] for duration, k in timed if duration < before - options.min_gain_s]
    waiting_checked = False
    for way in ways:
        world.set_scene(_loaded(tracker, q, home))
        if not all(world.valid_edge(home.arm, a, b, others=False)
                   for a, b in itertools.pairwise(way)):
            continue
        if not waiting_checked:  # the same for every way there: checked once
            if not _stays_clear(world, margin, trial, visit, tracker, q, goal):
                return None
            waiting_checked = True
        moved = polyline_segment(plan, world, home, way,
                                 "straight to the next skill, home skipped" if len(way) == 2
                                 else "to the next skill, part of the way home first; home "
                                 "skipped")
        unchecked = _unchecked(home, moved, way) if other_as_planned else segment_samples(moved)
        if _pairs_clear(world, home.arm, unchecked, q[1 - home.arm], margin):
            trial[visit.home] = moved
            return trial
    return None


def _unchecked(home: MotionSegment, moved: MotionSegment, way: Array) -> Array:
    """The samples of the new move the planner has not checked against the other arm
    standing where it stood: all of them, but where the home transit was straight and the
    way starts along it (to a via point), the planner checked that first piece already
    (continuously, at its own margin, which the graph accepts for such rest pairs)."""
    samples = segment_samples(moved)
    if home.pieces > 1 or len(way) < 3:
        return samples
    via = int(np.argmin(np.abs(samples - way[1]).max(axis=1)))
    return samples[via:]


def _stays_clear(world: SchedulerWorld, margin: float, trial: list[MotionSegment],
                 visit: _Visit, tracker: SceneTracker, q: list[Array], goal: Array) -> bool:
    """Rule 3: the arm waiting at ``goal`` while the other arm runs until the next transit.
    The other arm's samples go to the world a run at a time: segments with the same contact
    sets, up to a scene event (which may change what it holds)."""
    arm = trial[visit.home].arm
    other = 1 - arm
    tracker = tracker.copy()
    q = [v.copy() for v in q]
    q[arm] = goal

    def free_there() -> bool:  # the waiting arm against the scene as it is now
        world.set_scene(_loaded(tracker, q, None))
        return bool(world.valid_many(arm, goal[None], others=False).all())

    if not free_there():
        return False
    run: list[MotionSegment] = []

    def run_clear() -> bool:
        if not run:
            return True
        world.set_scene(_loaded(tracker, q, run[0]))
        samples = np.concatenate([segment_samples(s) for s in run])
        run.clear()
        return _pairs_clear(world, other, samples, goal, margin)

    for segment in (trial[k] for k in range(visit.home + 1, visit.onward)):
        if segment.arm != other:
            continue
        same_sets = not run or (run[0].allowed, run[0].allowed_held) == (
            segment.allowed, segment.allowed_held)
        if not same_sets and not run_clear():
            return False
        run.append(segment)
        if not segment.events:
            continue
        if not run_clear():
            return False
        for event in segment.events:
            tracker.apply(event)
        if not free_there():
            return False
    return run_clear()


def _pairs_clear(world: SchedulerWorld, arm: int, samples: Array, still: Array,
                 margin: float) -> bool:
    others = np.repeat(still[None], len(samples), axis=0)
    qa, qb = (samples, others) if arm == 0 else (others, samples)
    return bool(world.valid_pairs(qa, qb, margin).all())


def _loaded(tracker: SceneTracker, q: list[Array], segment: MotionSegment | None) -> Scene:
    """The scene of that moment, with the moving segment's contact sets (none: no arm's)."""
    arm_q = [v.tolist() for v in q]
    if segment is None:
        return tracker.scene(arm_q)
    return tracker.scene_moving(arm_q, segment.arm, segment.allowed, segment.allowed_held)


def _along(path: Array, fraction: float) -> Array:
    """The point ``fraction`` of the way along the path's samples (joint-space length)."""
    lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
    reach = np.concatenate([[0.0], np.cumsum(lengths)])
    target = fraction * reach[-1]
    k = int(np.clip(np.searchsorted(reach, target, side="right") - 1, 0, len(path) - 2))
    share = 0.0 if lengths[k] <= 0 else (target - reach[k]) / lengths[k]
    point: Array = path[k] + share * (path[k + 1] - path[k])
    return point


def _duration(segments: list[MotionSegment], visit: _Visit) -> float:
    return segments[visit.home].duration_s + segments[visit.onward].duration_s
