"""Skipped home visits in the temporal plan graph: where they are taken, where the rules
refuse them, and the timed straight moves that replace them."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from motion_cases import backend, planned, scheduled, strict_backend

from p2p_core.tpg.moves import polyline_duration, timed_polyline
from p2p_core.tpg.nodes import segments_with
from p2p_core.tpg.verify import verify_execution
from p2p_plugins.sched_tpg import TpgParams, TpgScheduler


class _Refusing:
    """The world, except that it answers no to one kind of question."""

    def __init__(self, world: Any, blocked_edges: bool = False,
                 blocked_at: np.ndarray | None = None):
        self._world, self._edges, self._at = world, blocked_edges, blocked_at

    def __getattr__(self, name: str) -> Any:
        return getattr(self._world, name)

    def valid_edge(self, arm: int, q0: Any, q1: Any, others: bool = True) -> bool:
        return not self._edges and bool(self._world.valid_edge(arm, q0, q1, others))

    def valid_pairs(self, qa: np.ndarray, qb: np.ndarray, margin_m: float | None = None
                    ) -> np.ndarray:
        ok = np.asarray(self._world.valid_pairs(qa, qb, margin_m))
        if self._at is not None:
            at = np.all(np.isclose(np.atleast_2d(qa), self._at), axis=1) | np.all(
                np.isclose(np.atleast_2d(qb), self._at), axis=1)
            ok = ok & ~at
        return ok


def _skipped_onward(tpg: Any) -> list[Any]:
    """The transits left with nothing to do: their arm is already where they ended."""
    return [s for s in tpg.replaced if s.kind == "transit" and s.duration_s == 0.0]


def test_a_home_visit_is_skipped_and_the_execution_still_checks_out() -> None:
    design, plan, motion = planned("tower")
    tpg = scheduled("tower")
    plain = TpgScheduler(TpgParams(skip_homes=False)).build(plan, motion,
                                                           backend().world(design))
    assert tpg.home_visits >= tpg.homes_skipped > 0
    assert plain.homes_skipped == 0 and not plain.replaced
    assert len(_skipped_onward(tpg)) == tpg.homes_skipped
    assert tpg.makespan_tpg_s <= plain.makespan_tpg_s + 1e-9
    executed = segments_with(motion, tpg.replaced)
    assert sum(tpg.busy_s) == pytest.approx(sum(s.duration_s for s in executed))
    assert sum(tpg.busy_s) + tpg.home_skip_saved_s == pytest.approx(
        motion.sequential_makespan_s)
    for arm in (0, 1):  # each arm's moves still join up, end to start
        own = [s for s in executed if s.arm == arm]
        for before, after in itertools.pairwise(own):
            assert np.allclose(before.trajectory.positions[-1], after.trajectory.positions[0])
    report = verify_execution(plan, motion, tpg, strict_backend().world(design), dt_s=0.01)
    assert report.ok, report.summary()


def test_no_home_is_skipped_where_no_way_is_free_of_the_scene() -> None:
    design, plan, motion = planned("tower")
    world = _Refusing(backend().world(design), blocked_edges=True)
    tpg = TpgScheduler().build(plan, motion, world)
    assert tpg.home_visits > 0 and tpg.homes_skipped == 0
    assert not tpg.replaced


def test_no_home_is_skipped_where_the_other_arm_passes_the_waiting_place() -> None:
    design, plan, motion = planned("tower")
    taken = _skipped_onward(scheduled("tower"))[0]
    waiting_place = np.asarray(taken.trajectory.positions[-1])
    world = _Refusing(backend().world(design), blocked_at=waiting_place)
    tpg = TpgScheduler().build(plan, motion, world)
    assert tpg.homes_skipped < scheduled("tower").homes_skipped
    assert all(s.index != taken.index for s in tpg.replaced)
    report = verify_execution(plan, motion, tpg, strict_backend().world(design), dt_s=0.02)
    assert report.ok, report.summary()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), vias=st.integers(0, 2), arm=st.integers(0, 1))
def test_a_timed_polyline_rests_at_its_vertices_and_keeps_the_sample_spacing(
        seed: int, vias: int, arm: int) -> None:
    design, _, motion = planned("tower")
    world = backend().world(design)
    lower, upper, _ = world.joint_limits(arm)
    home = np.asarray(motion.home_q_rad[arm])
    rng = np.random.default_rng(seed)
    span = np.minimum(upper - lower, 1.0) * 0.5
    vertices = np.clip(home + rng.uniform(-span, span, (vias + 2, len(home))), lower, upper)
    times, positions = timed_polyline(motion, world, arm, vertices)
    assert np.all(np.diff(times) >= 0) and times[0] == 0.0
    assert times[-1] == pytest.approx(polyline_duration(motion, arm, vertices))
    for vertex in vertices:  # every vertex is a sample (the arm stops there)
        assert np.min(np.abs(positions - vertex).max(axis=1)) < 1e-12
    points = world.body_points(arm, positions)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=-1).max(axis=1)
    assert steps.max() <= motion.sample_spacing_m + 1e-9


def _segment(index: int, skill: int, kind: str, duration: float,
             events: tuple[Any, ...] = ()) -> Any:
    from p2p_core.artifacts.motion import MotionSegment, Trajectory

    status = "dwell" if kind == "dwell" else "straight"
    return MotionSegment(index=index, skill=skill, arm=0, step=0, kind=kind, status=status,
                         duration_s=duration, events=events,
                         trajectory=Trajectory(joint_names=("j",), times_s=(0.0, duration),
                                               positions=((0.0,), (0.0,))))


@settings(max_examples=40, deadline=None)
@given(restock=st.floats(0.5, 20.0), durations=st.lists(st.floats(0.0, 3.0), min_size=1,
                                                        max_size=5))
def test_a_station_is_picked_again_only_once_the_operator_has_refilled_it(
        restock: float, durations: list[float]) -> None:
    from p2p_core.artifacts.motion import Pose, SceneEvent
    from p2p_core.tpg.restock import keeps_restock_times, wait_for_restocks

    there = Pose(position_m=(0.4, 0.1, 0.1), quaternion_xyzw=(0.0, 0.0, 0.0, 1.0))
    take = SceneEvent(kind="attach", object="supply:0", key="design:0", arm=0,
                      tool_from_object=there, world_pose=there)
    refill = SceneEvent(kind="restock", object="supply:0", key="supply:0", arm=0,
                        world_pose=there, size_m=(0.032, 0.016, 0.0096))
    segments = [_segment(0, 1, "contact", 0.5, (take, refill))]
    segments += [_segment(1 + k, 2 + k, "transit", d) for k, d in enumerate(durations)]
    n = len(segments)
    segments += [_segment(n, 50, "transit", 0.0), _segment(n + 1, 51, "contact", 0.3),
                 _segment(n + 2, 51, "contact", 0.2, (take,))]
    standing = [n]  # a skipped home's transit that stands still
    longer = wait_for_restocks(segments, standing, {"supply:0": restock})
    timed = [longer.get(k, s) for k, s in enumerate(segments)]
    gap = sum(s.duration_s for s in timed[1:n + 1])  # refill's segment end -> first contact
    assert gap >= restock - 1e-9
    assert set(longer) <= set(standing)
    assert sum(durations) >= restock or longer  # waits only where the plan was too short
    assert gap <= max(restock, sum(durations)) + 1e-5  # and no longer than it must
    times = {"supply:0": restock}
    assert keeps_restock_times(timed, times)  # what a shortcut must not break
    assert keeps_restock_times(segments, times) == (sum(durations) >= restock - 1e-6)
