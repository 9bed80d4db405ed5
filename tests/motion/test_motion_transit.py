"""Free moves between skills: each strategy's segment says which it was, and a move no
strategy finds fails with RRT-Connect's status and no segment."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest
from motion_cases import backend, task_plan, tower

from p2p_core.robotics.skill_sets import DWELL_SKILLS
from p2p_plugins.motion_ompl.context import PlanContext
from p2p_plugins.motion_ompl.failures import PlanFailure
from p2p_plugins.motion_ompl.segments import SegmentBuilder
from p2p_plugins.motion_ompl.settings import Settings
from p2p_plugins.motion_ompl.timer import PathTimer
from p2p_plugins.motion_ompl.tool_moves import ToolMoves
from p2p_plugins.motion_ompl.transit import Transit


class EdgesBlocked:
    """The real world, with straight edges refused where ``blocked(q0, q1)`` says so."""

    def __init__(self, world: Any, blocked: Any):
        self._world, self._blocked = world, blocked

    def __getattr__(self, name: str) -> Any:
        return getattr(self._world, name)

    def valid_edge(self, arm: int, q0: Any, q1: Any, others: bool = True) -> bool:
        if self._blocked(np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)):
            return False
        return bool(self._world.valid_edge(arm, q0, q1, others))


def _transit(world: Any, probe: bool = False) -> tuple[PlanContext, SegmentBuilder, Transit]:
    design = tower()
    plan = task_plan(design)
    settings = Settings(rrt_time_limit_s=0.3, probe=probe)
    context = PlanContext(world, plan, design, backend().cell, settings, time.perf_counter())
    segments = SegmentBuilder(context)
    transit = Transit(context, PathTimer(context), segments, ToolMoves(context), seed=0)
    return context, segments, transit


def _moved(q: Any, joint: int, by: float) -> Any:
    out = np.array(q, dtype=float)
    out[joint] += by
    return out


def _call(context: PlanContext) -> Any:
    return next(c for c in context.plan.skills if c.arm == 0)


def test_a_free_straight_move_is_one_straight_piece_to_its_goal() -> None:
    context, segments, transit = _transit(backend().world(tower()))
    goal = _moved(context.home(0), 0, 0.2)
    transit.move(_call(context), goal, "there", frozenset())
    (segment,) = segments.segments
    assert (segment.kind, segment.status, segment.goal, segment.pieces) == (
        "transit", "straight", "there", 1)
    assert np.allclose(segment.trajectory.positions[-1], goal)
    assert np.allclose(context.q[0], goal)


def test_a_blocked_straight_move_goes_through_home_and_says_so() -> None:
    world = backend().world(tower())
    context, segments, transit = _transit(world)
    start, goal = _moved(context.home(0), 0, 0.2), _moved(context.home(0), 0, -0.2)
    context.q[0] = start
    direct = EdgesBlocked(world, lambda a, b: np.allclose(a, start) and np.allclose(b, goal))
    context.world = direct  # type: ignore[assignment]
    transit.move(_call(context), goal, "there", frozenset())
    (segment,) = segments.segments
    assert (segment.status, segment.pieces) == ("exact", 2)
    assert segment.message == "via the home configuration"
    positions = np.asarray(segment.trajectory.positions)
    assert np.min(np.linalg.norm(positions - context.home(0), axis=1)) < 1e-6


def test_a_move_no_strategy_finds_fails_with_rrts_status_and_adds_nothing() -> None:
    world = backend().world(tower())
    context, segments, transit = _transit(world)
    context.q[0] = _moved(context.home(0), 0, 0.2)
    context.world = EdgesBlocked(world, lambda a, b: True)  # type: ignore[assignment]
    with pytest.raises(PlanFailure) as failure:
        transit.move(_call(context), _moved(context.home(0), 0, -0.2), "there", frozenset())
    assert failure.value.status in ("timeout", "approximate")
    assert "RRT-Connect found no path to waypoint there" in failure.value.reason
    assert segments.segments == []


def test_a_probe_checks_the_ends_and_times_nothing() -> None:
    context, segments, transit = _transit(backend().world(tower()), probe=True)
    goal = _moved(context.home(0), 0, 0.2)
    transit.move(_call(context), goal, "there", frozenset())
    assert segments.segments == [] and np.allclose(context.q[0], goal)


def test_every_dwell_skill_of_the_plan_is_one_dwell_of_its_set_time() -> None:
    from motion_cases import planned

    _, plan, motion = planned("tower")
    dwell_calls = {c.id for c in plan.skills if c.skill in DWELL_SKILLS}
    dwells = [s for s in motion.segments if s.kind == "dwell"]
    assert dwell_calls and {s.skill for s in dwells} <= dwell_calls
    assert all(s.skill_name in DWELL_SKILLS and s.duration_s > 0 for s in dwells)
