"""A sequential motion plan planned in parts, side by side.

The state a skill call starts from (where each arm stands, what it holds, which bricks are
placed, a support still to back out of) depends on the earlier calls' waypoints, contact
moves and scene events, never on how their free moves went: the probe's walk, which plans
no free move, reaches the same state. So each part starts a planner that walks the calls
before it as a probe would, then plans its own calls in full; the parts are independent
and run on several processes (:func:`p2p_core.side_by_side.run_side_by_side`).

A part's path library starts empty and its RRT-Connect seeds are its own, so the plan is
the same however many processes run the parts; only the number of parts changes it.
Station supply ties the parts' clocks together (an operator's restock is timed on the
arm's own time), so such a plan is planned in one part.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable, Sequence

import numpy as np

from p2p_core.artifacts import MotionPlan
from p2p_core.artifacts.taskplan import SkillCall
from p2p_core.side_by_side import run_side_by_side
from p2p_plugins.motion_ompl.sequential import PartPlan, SequentialPlanner


def part_bounds(weights: Sequence[float], parts: int) -> list[tuple[int, int]]:
    """``[start, stop)`` of each part: runs of consecutive calls of about the same total
    weight, none empty (fewer parts where there are fewer calls)."""
    parts = max(1, min(parts, len(weights)))
    total = np.cumsum(np.asarray(weights, dtype=float))
    cuts = [0]
    for k in range(1, parts):
        cut = int(np.searchsorted(total, total[-1] * k / parts)) + 1
        cuts.append(min(max(cut, cuts[-1] + 1), len(weights) - (parts - k)))
    cuts.append(len(weights))
    return list(itertools.pairwise(cuts))


def call_weights(calls: Sequence[SkillCall], n_steps: int) -> list[float]:
    """A call's expected share of the planning work: it grows with the bricks placed
    before it (more to check every configuration against, and harder free moves: on the
    fish the second half of the calls took 1.4 to 1.7 times the first)."""
    return [1.0 + call.step / max(1, n_steps) for call in calls]


def plan_in_parts(new_planner: Callable[[], SequentialPlanner], parts: int,
                  workers: int) -> MotionPlan:
    """The plan of ``parts`` parts, each on a planner of its own, on up to ``workers``
    processes; the same plan for any number of workers."""
    planner = new_planner()
    if any(brick.station for brick in planner.plan.supply):
        parts = 1
    calls = planner.ordered_calls()
    bounds = part_bounds(call_weights(calls, len(planner.plan.steps)), parts)
    if len(bounds) == 1:
        return planner.run()
    jobs = [functools.partial(_part, new_planner, start, stop) for start, stop in bounds]
    # the later parts first: each walks the calls before it, so they take longest
    done = run_side_by_side(jobs[::-1], workers)[::-1]
    return planner.assemble(done)


def _part(new_planner: Callable[[], SequentialPlanner], start: int, stop: int) -> PartPlan:
    return new_planner().run_part(start, stop)
