"""What every stage's artifact must satisfy, as plain functions a plugin's own tests call.

Each ``check_*`` raises ``AssertionError`` naming the broken rule; the conformance suites
(:mod:`p2p_core.testing.suites`) call them on the answers to small hand-made inputs, and a
plugin author may call them on any answer of their plugin (``docs/plugins.md`` lists the
rules). None of them imports an engine: they read the artifacts and the design's geometry.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import pairwise

from p2p_core.artifact import Artifact
from p2p_core.artifacts import (
    AssemblySequence,
    Candidate,
    ExecutionReport,
    MotionPlan,
    Ranking,
    RepairReport,
    StabilityReport,
    TaskPlan,
    TemporalPlanGraph,
)
from p2p_core.artifacts.execution import RecoveryAction
from p2p_core.bricks import BrickDesign, Inventory, WorldSize
from p2p_core.geometry import DesignGeometry
from p2p_core.learning.trainer import TrainingRequest, TrainingResult
from p2p_core.validation import design_problems

TOLERANCE_S = 1e-6  # schedule times are sums of floats


def _round_trips(artifact: Artifact) -> None:
    cls = type(artifact)
    assert cls.from_json_text(artifact.to_json_text()) == artifact, \
        f"a {cls.__name__} must round-trip JSON exactly"


def floating_bricks(design: BrickDesign) -> set[int]:
    """Bricks with no chain of studs down to the plate or a fixed brick."""
    return {i for component in DesignGeometry(design).floating() for i in component}


# -- stability -------------------------------------------------------------------------------


def check_stability_report(report: StabilityReport, design: BrickDesign) -> None:
    """A report of ``checker.check(design)`` with no request (every brick scored)."""
    n = len(design.bricks)
    assert report.bricks is None or len(report.bricks) == len(report.scores)
    assert len(report.scores) == n, "one score per brick of the design, input order"
    assert all(math.isfinite(s) and s <= 1.0 + 1e-9 for s in report.scores), "scores <= 1"
    assert set(report.failing) <= set(range(n)), "failing holds design indices"
    assert not report.stable or report.status == "solved", "stable only when solved"
    assert not (report.stable and report.failing), "a stable design has no failing brick"
    if report.failing:
        assert report.worst_brick in report.failing, "the worst brick is a failing one"
    floating = floating_bricks(design)
    assert floating <= set(report.failing), \
        f"floating-brick rule: bricks {sorted(floating)} touch nothing that holds them"
    assert all(report.scores[i] <= 0 for i in floating), "a floating brick scores 0"
    _round_trips(report)


# -- generation and ranking ------------------------------------------------------------------


def check_candidate(candidate: Candidate, *, prompt: str, seed: int, generator: str,
                    inventory: Inventory, world: WorldSize) -> None:
    assert candidate.prompt == prompt and candidate.seed == seed, "prompt and seed echoed"
    assert candidate.generator == generator, "generator names the plugin"
    problems = design_problems(candidate.design, inventory, world)
    assert problems == [], f"the design keeps the inventory and the world: {problems[:3]}"
    order = candidate.build_order
    if order is not None and order.found:
        check_sequence(order, candidate.design)
    _round_trips(candidate)


def check_ranking(ranking: Ranking, candidates: Sequence[Candidate], *, ranker: str,
                  prompt: str) -> None:
    assert ranking.ranker == ranker and ranking.prompt == prompt
    ranked = sorted(e.candidate for e in ranking.entries)
    assert ranked == list(range(len(candidates))), "every candidate ranked exactly once"
    scores = [e.score for e in ranking.entries]
    assert all(math.isfinite(s) for s in scores), "scores are finite"
    assert scores == sorted(scores, reverse=True), "entries are best first"
    assert all(math.isfinite(v) for e in ranking.entries for v in e.terms.values())
    _round_trips(ranking)


# -- sequencing and repair -------------------------------------------------------------------


def check_sequence(sequence: AssemblySequence, design: BrickDesign) -> None:
    """``found``: every loose brick once, in ``order`` = the steps' bricks, each step leaving
    nothing floating; else a reason (and, where a brick is to blame, which)."""
    if not sequence.found:
        assert sequence.reason, "a sequence not found says why"
        _round_trips(sequence)
        return
    loose = [i for i, b in enumerate(design.bricks) if not b.fixed]
    assert sorted(sequence.order) == loose, "the order places every loose brick once"
    assert [s.brick for s in sequence.steps] == list(sequence.order), "a step per brick"
    placed = [i for i, b in enumerate(design.bricks) if b.fixed]
    for brick in sequence.order:
        placed.append(brick)
        part = BrickDesign(bricks=tuple(design.bricks[i] for i in placed))
        assert not floating_bricks(part), f"placing brick {brick} leaves a brick floating"
    _round_trips(sequence)


def check_repair_report(report: RepairReport, original: BrickDesign, *,
                        repairer: str) -> None:
    assert report.repairer == repairer
    assert report.original_bricks == len(original.bricks)
    assert report.repaired == (report.design != original), "repaired iff the design changed"
    if not report.repaired:
        assert report.edits == (), "no edit on a design left as it was"
    if report.buildable:
        assert report.sequence is not None and report.sequence.found
        check_sequence(report.sequence, report.design)
    else:
        assert report.reason, "a design left unbuildable says why"
    _round_trips(report)


# -- robotics --------------------------------------------------------------------------------


def check_task_plan(plan: TaskPlan, sequence: AssemblySequence, *, allocator: str) -> None:
    assert plan.allocator == allocator
    if not plan.feasible:
        assert plan.reason, "an infeasible task plan says why"
        _round_trips(plan)
        return
    arms = range(len(plan.arms))
    assert [s.brick for s in plan.steps] == list(sequence.order), "a task step per step"
    assert all(s.place_arm in arms and s.pick_arm in arms for s in plan.steps)
    ids = [c.id for c in plan.skills]
    assert len(set(ids)) == len(ids), "skill call ids are unique"
    assert all(c.arm in arms for c in plan.skills)
    assert all(d.before in ids and d.after in ids for d in plan.dependencies)
    assert len(plan.home_q_rad) == len(plan.arms), "a home configuration per arm"
    _round_trips(plan)


def check_motion_plan(plan: MotionPlan, task_plan: TaskPlan, *, planner: str,
                      seed: int) -> None:
    assert plan.planner == planner and plan.seed == seed
    if not plan.found:
        assert plan.failure, "a plan not found names the step and skill"
        _round_trips(plan)
        return
    skill_ids = {c.id for c in task_plan.skills}
    assert [s.index for s in plan.segments] == list(range(len(plan.segments)))
    for segment in plan.segments:
        assert segment.skill in skill_ids, "a segment belongs to a skill call of the plan"
        assert segment.arm in range(len(task_plan.arms))
        trajectory = segment.trajectory
        if trajectory is None:
            continue
        times = trajectory.times_s
        assert len(times) == len(trajectory.positions), "a position per sample time"
        assert all(b > a for a, b in pairwise(times)), "times increase"
        assert all(len(q) == len(trajectory.joint_names) for q in trajectory.positions)
    _round_trips(plan)


def check_plan_graph(graph: TemporalPlanGraph, motion_plan: MotionPlan, *,
                     scheduler: str) -> None:
    """Nodes numbered, edges between existing nodes (type 1 within an arm, type 2 across),
    the schedule keeps every edge, and it is never longer than one arm at a time."""
    assert graph.scheduler == scheduler
    if not graph.found:
        assert graph.reason, "a graph not built says why"
        return
    arm = {n.id: n.arm for n in graph.nodes}
    start = {n.id: n.start_s for n in graph.nodes}
    assert sorted(arm) == list(range(len(graph.nodes))), "node ids are 0..n-1"
    for edge in graph.edges:
        assert edge.src in arm and edge.dst in arm, "edges join existing nodes"
        same_arm = arm[edge.src] == arm[edge.dst]
        assert same_arm == (edge.type == 1), "type 1 within one arm, type 2 across arms"
        assert start[edge.dst] >= start[edge.src] - TOLERANCE_S, "the schedule keeps edges"
    assert graph.acyclic
    assert graph.makespan_tpg_s <= graph.makespan_sequential_s + TOLERANCE_S
    assert len(graph.segment_start_s) == len(motion_plan.segments), "a start per segment"
    _round_trips(graph)


def check_execution_report(report: ExecutionReport, *, backend: str) -> None:
    assert report.backend == backend
    if report.success and report.executed:
        assert report.collisions == 0 and report.bricks_off_target == ()
        assert all(f.recovered for f in report.failures if f.detected)
    counts = report.failure_counts()
    assert counts["recovered"] <= counts["detected"] <= len(report.failures)
    _round_trips(report)


def check_recovery_action(action: RecoveryAction) -> None:
    assert action.delay_s >= 0 and action.by, "a delay and who acted"


def check_training_result(result: TrainingResult, request: TrainingRequest, *,
                          trainer: str) -> None:
    assert result.trainer == trainer
    assert result.steps >= 0 and result.time_s >= 0
    assert result.model_dir, "the final model's folder"
    assert result.train_examples >= 0 and result.validation_examples >= 0
    _round_trips(result)


__all__ = [
    "check_candidate", "check_execution_report", "check_motion_plan", "check_plan_graph",
    "check_ranking", "check_recovery_action", "check_repair_report", "check_sequence",
    "check_stability_report", "check_task_plan", "check_training_result", "floating_bricks",
]
