"""A sequential motion plan planned in parts: the same plan on any number of processes,
each part starting where the calls before it leave the arms and the scene."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from motion_cases import backend, plan_content, roofed, task_plan, tower

from p2p_core.config import load_config
from p2p_flows.cli.commands.plan import planning_config
from p2p_flows.stages import Stages
from p2p_plugins.motion_ompl import RRTConnectParams, RRTConnectPlanner
from p2p_plugins.motion_ompl.parts import part_bounds


def _plan(design: Any, plan: Any, **params: Any) -> Any:
    planner = RRTConnectPlanner(RRTConnectParams(**params))
    return planner.plan(design, plan, backend().world(design), 0)


@given(st.lists(st.floats(0.1, 10.0), min_size=1, max_size=60), st.integers(1, 8))
def test_parts_are_runs_of_consecutive_calls_covering_all_of_them(
        weights: list[float], parts: int) -> None:
    bounds = part_bounds(weights, parts)
    assert len(bounds) == min(parts, len(weights))
    assert bounds[0][0] == 0 and bounds[-1][1] == len(weights)
    assert all(start < stop for start, stop in bounds)
    assert all(a[1] == b[0] for a, b in itertools.pairwise(bounds))


@given(st.integers(1, 300), st.integers(1, 8))
def test_calls_of_equal_weight_are_shared_out_evenly(calls: int, parts: int) -> None:
    sizes = [stop - start for start, stop in part_bounds([1.0] * calls, parts)]
    assert max(sizes) - min(sizes) <= 1


def test_heavier_calls_make_their_part_shorter() -> None:
    assert part_bounds([1.0, 1.0, 1.0, 1.0, 4.0, 4.0], 2) == [(0, 5), (5, 6)]


def test_a_plan_in_parts_is_the_same_on_one_process_and_on_two() -> None:
    design = tower()
    plan = task_plan(design)
    alone = _plan(design, plan, parts=3, workers=1)
    side_by_side = _plan(design, plan, parts=3, workers=2)
    assert alone.found, alone.failure
    assert plan_content(side_by_side) == plan_content(alone)
    assert [s.index for s in alone.segments] == list(range(len(alone.segments)))


def test_the_first_part_begins_the_whole_plan_and_each_arm_moves_on_from_where_it_was(
) -> None:
    design = tower()
    plan = task_plan(design)
    whole = _plan(design, plan, parts=1)
    in_parts = _plan(design, plan, parts=3)
    assert whole.found and in_parts.found, (whole.failure, in_parts.failure)
    calls = sorted(c.id for c in plan.skills)
    first_part = set(calls[:part_bounds([1.0] * len(calls), 3)[0][1]])
    begun = [s for s in plan_content(whole) if s["skill"] in first_part]
    assert plan_content(in_parts)[:len(begun)] == begun
    # every segment starts where the arm's previous one ended, across the parts too
    last = [np.asarray(q, dtype=float) for q in plan.home_q_rad]
    for segment in in_parts.segments:
        positions = np.asarray(segment.trajectory.positions)
        assert np.allclose(positions[0], last[segment.arm], atol=1e-6), segment.index
        last[segment.arm] = positions[-1]
    targets = sorted(t.key for t in in_parts.targets)
    placed = sorted(e.key for s in in_parts.segments for e in s.events if e.kind == "detach")
    assert placed == targets


def test_a_failure_in_a_part_is_the_plans_first_failure() -> None:
    design = roofed()
    plan = task_plan(design)
    whole = _plan(design, plan, parts=1, probe_first=False, rrt_time_limit_s=1.0)
    in_parts = _plan(design, plan, parts=3, probe_first=False, rrt_time_limit_s=1.0)
    assert not whole.found and not in_parts.found
    assert (in_parts.failed_step, in_parts.failed_skill, in_parts.failure) == (
        whole.failed_step, whole.failed_skill, whole.failure)
    assert len(in_parts.failures) == 1


def test_station_supply_is_planned_in_one_part() -> None:
    # the operator's restock is timed on the arm's own time, which runs through the parts
    design = tower()
    stages = Stages(planning_config(load_config(
        None, overrides=["allocator.params.supply_mode=stations"]), 0))
    plan = stages.allocate(design, stages.sequence(design))
    slow = tuple(b.model_copy(update={"restock_s": 60.0}) for b in plan.supply)
    plan = plan.model_copy(update={"supply": slow})
    assert any(brick.station for brick in plan.supply)
    whole = _plan(design, plan, parts=1)
    assert any("restock" in s.message for s in whole.segments), "an arm waits for a refill"
    assert plan_content(_plan(design, plan, parts=3)) == plan_content(whole)
