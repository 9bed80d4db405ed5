"""The temporal plan graph: graph algorithms, schedule, and the independent execution check."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from motion_cases import backend, planned, scheduled, strict_backend

from p2p_core.artifacts import TemporalPlanGraph
from p2p_core.config import P2PConfig
from p2p_core.formats import load_design
from p2p_core.protocols import PlanScheduler
from p2p_core.tpg.build import TPGOptions, task_edges
from p2p_core.tpg.collisions import (
    PairStats,
    _Candidates,
    _overlap,
    _pairs_near,
    _segment_edges,
    _single_precision,
    collision_edges,
    independent_runs,
    node_boxes,
    rest_node,
    seen_side_by_side,
)
from p2p_core.tpg.graph import Edge, latest_predecessors, reduce_edges, topological_order
from p2p_core.tpg.nodes import ArmNodes, NodeLoad, PlanNodes, build_nodes
from p2p_core.tpg.verify import verify_execution
from p2p_flows.cli.commands.plan import planning_config
from p2p_flows.stages import Stages
from p2p_plugins.sched_tpg import TpgParams, TpgScheduler

from p2p_test_support import structure_path


def test_reduction_keeps_only_edges_no_other_implies() -> None:
    edges = [Edge(0, 5, 1, 3, "a"), Edge(0, 4, 1, 4, "implied by a"),
             Edge(0, 7, 1, 6, "b"), Edge(0, 7, 1, 9, "implied by b"),
             Edge(1, 2, 0, 9, "other direction")]
    kept = reduce_edges(edges)
    assert sorted(e.reason for e in kept) == ["a", "b", "other direction"]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), pairs=st.integers(1, 12), bodies=st.integers(1, 5),
       margin=st.floats(0.0, 0.05))
def test_the_broad_phase_agrees_with_every_body_pair(seed: int, pairs: int, bodies: int,
                                                     margin: float) -> None:
    rng = np.random.default_rng(seed)

    def boxes(n: int) -> np.ndarray:
        lo = rng.uniform(0, 1, (n, bodies, 3))
        return np.concatenate([lo, lo + rng.uniform(0, 0.3, (n, bodies, 3))], axis=-1)

    a, b = boxes(pairs), boxes(pairs)
    naive = [any(all(a[p, i, k] <= b[p, j, k + 3] + margin and b[p, j, k] <= a[p, i, k + 3]
                     + margin for k in range(3)) for i in range(bodies) for j in range(bodies))
             for p in range(pairs)]
    assert _overlap(a, b, margin).tolist() == naive
    # broadcast against one box set, as the segment filter asks
    assert _overlap(a, b[:1], margin).shape == (pairs,)
    near = _pairs_near(a, b, margin)
    assert near.shape == (pairs, pairs)
    assert np.diag(near).tolist() == naive


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), n_u=st.integers(1, 60), n_v=st.integers(1, 6),
       wants=st.lists(st.integers(1, 40), min_size=1, max_size=4),
       floor=st.integers(-1, 60))
def test_candidates_refined_on_demand_are_the_body_near_ones_in_order(
        seed: int, n_u: int, n_v: int, wants: list[int], floor: int) -> None:
    """However far the search asks, each v's refined candidates are exactly the first of
    its body-near u's (latest first) at or above the floor, as if all were refined at once."""
    rng = np.random.default_rng(seed)

    def boxes(n: int) -> np.ndarray:
        lo = rng.uniform(0, 1, (n, 3, 3))
        return np.concatenate([lo, lo + rng.uniform(0, 0.3, (n, 3, 3))], axis=-1)

    box_u, box_v, margin = boxes(n_u), boxes(n_v), 0.02
    near = _pairs_near(box_u, box_v, margin)
    coarse = [np.arange(n_u)[::-1] for _ in range(n_v)]  # every u a whole-arm candidate
    candidates = _Candidates(coarse, box_u, box_v, np.arange(n_v), margin)
    floors = np.full(n_v, floor)
    for count in sorted(wants):
        candidates.refine(dict.fromkeys(range(n_v), count), floors)
        for v in range(n_v):
            expected = [u for u in range(n_u - 1, -1, -1) if near[u, v] and u >= floor]
            got = candidates.fine[v].tolist()
            assert got == expected[:len(got)]  # a prefix, in order
            assert len(got) >= min(count, len(expected))
            if len(got) < count:
                assert candidates.exhausted(v)


def test_cycle_is_detected() -> None:
    assert topological_order([3, 3], [Edge(0, 1, 1, 1, "")]) is not None
    assert topological_order([3, 3], [Edge(0, 2, 1, 0, ""), Edge(1, 1, 0, 1, "")]) is None


def test_the_scheduler_implements_the_protocol() -> None:
    assert isinstance(TpgScheduler(), PlanScheduler)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["tower", "two_towers"])
def test_scheduled_execution_passes_the_independent_check(name: str) -> None:
    design, plan, motion = planned(name)
    tpg = scheduled(name)
    assert tpg.found and tpg.acyclic
    assert tpg.makespan_tpg_s < tpg.makespan_sequential_s
    assert tpg.makespan_sequential_s == pytest.approx(motion.sequential_makespan_s)
    report = verify_execution(plan, motion, tpg, strict_backend().world(design), dt_s=0.01)
    assert report.ok, report.summary()
    assert report.makespan_s == pytest.approx(tpg.makespan_tpg_s)
    assert TemporalPlanGraph.from_json_text(tpg.to_json_text()) == tpg


@pytest.mark.slow
def test_the_check_fails_when_the_arms_ignore_the_graph() -> None:
    design, plan, motion = planned("tower")
    tpg = scheduled("tower")
    starts, clock = [0.0] * len(motion.segments), [0.0, 0.0]
    for segment in motion.segments:  # each arm runs back to back: nobody waits
        starts[segment.index] = clock[segment.arm]
        clock[segment.arm] += segment.duration_s
    rushed = tpg.model_copy(update={"segment_start_s": tuple(starts)})
    report = verify_execution(plan, motion, rushed, strict_backend().world(design))
    assert report.collisions and report.edge_violations


def test_two_towers_run_side_by_side() -> None:
    tpg = scheduled("two_towers")
    assert 1.0 - tpg.makespan_tpg_s / tpg.makespan_sequential_s > 0.3
    assert len(tpg.waiting_s) == 2 and all(w >= 0 for w in tpg.waiting_s)
    assert sum(tpg.busy_s) + tpg.home_skip_saved_s == pytest.approx(
        tpg.makespan_sequential_s)
    arrivals = {}
    for node in tpg.nodes:
        arrivals.setdefault(node.arm, []).append(node.start_s)
    assert all(a == sorted(a) for a in arrivals.values())


def test_without_shortcuts_the_graph_is_the_same_or_slower() -> None:
    design, plan, motion = planned("two_towers")
    plain = TpgScheduler(TpgParams(shortcuts=False)).build(plan, motion,
                                                          backend().world(design))
    assert plain.shortcuts == 0
    assert scheduled("two_towers").makespan_tpg_s <= plain.makespan_tpg_s + 1e-9


def _one_pass_edges(world, nodes, tasks, margin, boxes):  # type: ignore[no-untyped-def]
    """The collision edges as one pass over all segments would find them (no runs)."""
    found = []
    before = {(i, j): latest_predecessors(len(nodes.arms[j]), tasks, i, j)
              for i, j in ((1, 0), (0, 1))}
    for index, segment in enumerate(nodes.segments):
        j, i = segment.arm, 1 - segment.arm
        first, last = int(nodes.seg_first[index]), int(nodes.seg_last[index])
        lower = int(before[(i, j)][first]) + 1 if last >= first else 0
        upper = rest_node(nodes, i, float(nodes.seq_start[index]))
        if last < first or upper <= lower:
            continue
        for edge in _segment_edges(world, nodes, boxes, i, j, lower, upper, first, last,
                                   before[(i, j)], margin, PairStats()):
            found.append(edge)
            before[(i, j)][edge.dst:] = np.maximum(before[(i, j)][edge.dst:], edge.src)
    return found


@pytest.mark.slow
def test_runs_found_apart_and_at_once_give_the_one_pass_edges() -> None:
    design = load_design(structure_path("apexmr_cliff")).design  # handovers: many runs
    stages = Stages(planning_config(P2PConfig(), None))
    sequence = stages.sequence(design)
    moved = stages.move(design, sequence, stages.allocate(design, sequence))
    plan, motion = moved.plan, moved.motion
    assert motion.found, motion.failure
    world = stages.plugin("robot").world(design)
    nodes = build_nodes(motion)
    tasks = task_edges(nodes, plan)
    margin = TPGOptions().margin(motion)
    boxes = node_boxes(world, nodes)
    expected = _one_pass_edges(world, nodes, tasks, margin, boxes)
    ordered = {(i, j): latest_predecessors(len(nodes.arms[j]), tasks, i, j)
               for i, j in ((1, 0), (0, 1))}
    runs = independent_runs(nodes, ordered)
    assert len(runs) > 10 and expected  # the cut is exercised, and there are edges to find
    assert sorted(i for run in runs for i in run.segments) == list(range(len(nodes.segments)))
    for workers in (1, 2):
        stats = PairStats()
        assert collision_edges(world, nodes, tasks, margin, boxes, stats, workers) == expected
        assert stats.exact_pairs > 0


def test_finding_the_edges_at_once_gives_the_same_graph() -> None:
    design, plan, motion = planned("two_towers")
    world = backend().world(design)
    apart = TpgScheduler(TpgParams(workers=1)).build(plan, motion, world)
    together = TpgScheduler(TpgParams(workers=2)).build(plan, motion, world)
    assert apart.n_collision_edges > 0
    assert together.model_dump(exclude={"time_s"}) == apart.model_dump(exclude={"time_s"})


def test_a_quarter_turned_box_with_swapped_sizes_is_the_same_box() -> None:
    from p2p_core.motion.scene import Box
    from p2p_core.robotics.spatial import pose, rot_z
    from p2p_core.tpg.verify import _corner_mismatch

    target = Box("design:0", (0.032, 0.016, 0.0096), pose(None, [0.4, 0.0, 0.2]))
    turned = Box("design:0", (0.016, 0.032, 0.0096), pose(rot_z(1.5707963267948966),
                                                          [0.4, 0.0, 0.2]))
    assert _corner_mismatch(turned, target) < 1e-9
    wrong = Box("design:0", (0.032, 0.016, 0.0096), pose(rot_z(1.5707963267948966),
                                                         [0.4, 0.0, 0.2]))
    assert _corner_mismatch(wrong, target) > 0.005


def _detoured(motion, world):  # type: ignore[no-untyped-def]
    """Every transit replaced by a slower two-piece path over a raised shoulder."""
    import numpy as np

    from p2p_core.artifacts.motion import Trajectory
    from p2p_core.motion.timing import sample_straight

    segments = list(motion.segments)
    for k, segment in enumerate(segments):
        if segment.kind != "transit":
            continue
        arm = segment.arm
        velocity = np.asarray(motion.velocity_limits_rad_s[arm])
        acceleration = np.asarray(motion.acceleration_limits_rad_s2[arm])
        q = np.asarray(segment.trajectory.positions)
        mid = (q[0] + q[-1]) / 2.0
        mid[1] -= 0.3
        t1, p1 = sample_straight(q[0], mid, velocity, acceleration, world.lever_arms(arm), 0.008)
        t2, p2 = sample_straight(mid, q[-1], velocity, acceleration, world.lever_arms(arm),
                                 0.008)
        times = np.concatenate([t1, t1[-1] + t2[1:]])
        positions = np.concatenate([p1, p2[1:]])
        segments[k] = segment.model_copy(update={
            "trajectory": Trajectory(joint_names=segment.trajectory.joint_names,
                                     times_s=tuple(float(t) for t in np.round(times, 6)),
                                     positions=tuple(tuple(map(float, r)) for r in positions)),
            "duration_s": float(round(times[-1], 6)), "pieces": 2, "status": "exact"})
    return motion.model_copy(update={
        "segments": tuple(segments),
        "sequential_makespan_s": float(sum(s.duration_s for s in segments))})


@pytest.mark.slow
def test_shortcuts_straighten_detours_on_the_critical_path() -> None:
    design, plan, motion = planned("two_towers")
    world = backend().world(design)
    detour = _detoured(motion, world)
    plain = TpgScheduler(TpgParams(shortcuts=False, skip_homes=False)).build(plan, detour,
                                                                             world)
    shortened = TpgScheduler(TpgParams(shortcut_tries=2, skip_homes=False)).build(
        plan, detour, world)
    assert shortened.shortcuts > 0 and shortened.shortcut_saved_s > 0
    assert shortened.makespan_tpg_s < plain.makespan_tpg_s
    assert all(s.pieces == 1 for s in shortened.replaced)
    report = verify_execution(plan, detour, shortened, strict_backend().world(design))
    assert report.ok, report.summary()


def _two_arm_nodes(held_at_dwell: object = None) -> PlanNodes:
    """Arm 0 moves through nodes 1-3 while arm 1 stands at its node 1 (configuration B);
    arm 1 then dwells at B (node 2) and moves on to C (node 3)."""
    empty = NodeLoad(None, frozenset(), frozenset())
    a, b, c = np.zeros(6), np.full(6, 0.1), np.full(6, 0.2)
    moving = ArmNodes(0, np.stack([a + k for k in range(5)]), np.arange(5), np.zeros(5),
                      np.zeros(5), np.array([0.0, 1.0, 2.0, 3.0, 6.0]), [empty] * 5)
    dwell = NodeLoad(held_at_dwell, frozenset({"r1:tool"}), frozenset())  # type: ignore[arg-type]
    resting = ArmNodes(1, np.stack([a, b, b, c]), np.arange(4), np.zeros(4), np.zeros(4),
                       np.array([0.0, 0.5, 4.0, 5.0]), [empty, empty, dwell, empty], 5)
    return PlanNodes([moving, resting], [], np.zeros(0, int), np.zeros(0, int), np.zeros(0), [])


def test_a_pair_the_planner_had_side_by_side_needs_no_edge() -> None:
    nodes = _two_arm_nodes()
    seen = seen_side_by_side(nodes, 0, 1, np.array([1, 2, 3]), np.array([1, 2, 3]))
    # only u = 2 moved (from 1 to 3) wholly while arm 1 stood at B, and only v = 2 stands
    # still at B: v = 1 arrives there moving, v = 3 is elsewhere
    assert seen.tolist() == [[False, False, False], [False, True, False],
                             [False, False, False]]
    other_brick = _two_arm_nodes(held_at_dwell=object())
    assert not seen_side_by_side(other_brick, 0, 1, np.array([2]), np.array([2])).any()


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**31), scale=st.floats(0.01, 3.0))
def test_single_precision_boxes_still_contain_their_bodies(seed: int, scale: float) -> None:
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-scale, scale, (40, 7, 3))
    boxes = np.concatenate([lo, lo + rng.uniform(0, 0.3, lo.shape)], axis=-1)
    small = _single_precision(boxes)
    assert small.dtype == np.float32
    assert (small[..., :3].astype(float) <= boxes[..., :3]).all()
    assert (small[..., 3:].astype(float) >= boxes[..., 3:]).all()
