"""Every stage has a conformance suite; the rules the suites check catch what they name; the
plugin contract imports no engine, and its types keep their old import paths."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import numpy as np
import pytest

from p2p_core.artifacts import AssemblySequence, Ranking, StabilityReport
from p2p_core.artifacts.ranking import RankedCandidate
from p2p_core.artifacts.sequence import AssemblyStep
from p2p_core.protocols import (
    BatchStabilityChecker,
    CollisionWorld,
    PlannerWorld,
    SchedulerWorld,
)
from p2p_core.registry import GROUPS
from p2p_core.testing.conformance import FLOATING, TOWER
from p2p_core.testing.design_stages import RankerConformance
from p2p_core.testing.invariants import check_ranking, check_sequence, check_stability_report
from p2p_core.testing.suites import SUITES


def test_every_stage_group_has_a_conformance_suite() -> None:
    assert set(SUITES) == set(GROUPS)
    assert all(name.endswith("Conformance") for name in (s.__name__ for s in SUITES.values()))


def _report(stable: bool, scores: tuple[float, ...], failing: tuple[int, ...] = ()
            ) -> StabilityReport:
    return StabilityReport(stable=stable, scores=scores, failing=failing,
                           worst_brick=failing[0] if failing else None, solver="broken",
                           solve_time_s=0.0)


def test_the_floating_brick_rule_fails_a_checker_that_holds_a_floating_brick_up() -> None:
    with pytest.raises(AssertionError, match="floating-brick rule"):
        check_stability_report(_report(True, (1.0, 1.0)), FLOATING)
    with pytest.raises(AssertionError, match="scores 0"):
        check_stability_report(_report(False, (1.0, 0.5), failing=(1,)), FLOATING)
    check_stability_report(_report(False, (1.0, 0.0), failing=(1,)), FLOATING)


def test_a_report_without_a_score_per_brick_is_refused() -> None:
    with pytest.raises(AssertionError, match="one score per brick"):
        check_stability_report(_report(True, (1.0,)), TOWER)


def _step(brick: int) -> AssemblyStep:
    return AssemblyStep(brick=brick, skill="place_down", press_x=0, press_y=0,
                        press_side="top", margin=1.0)


def test_an_order_that_places_a_brick_before_what_holds_it_is_refused() -> None:
    bottom_up = AssemblySequence(found=True, order=(0, 1, 2), steps=tuple(map(_step, (0, 1, 2))))
    check_sequence(bottom_up, TOWER)
    top_first = AssemblySequence(found=True, order=(0, 2, 1), steps=tuple(map(_step, (0, 2, 1))))
    with pytest.raises(AssertionError, match="placing brick 2 leaves a brick floating"):
        check_sequence(top_first, TOWER)
    with pytest.raises(AssertionError, match="says why"):
        check_sequence(AssemblySequence(found=False), TOWER)


def test_a_ranking_that_is_not_best_first_is_refused() -> None:
    entries = (RankedCandidate(candidate=0, score=0.2), RankedCandidate(candidate=1, score=0.9))
    ranking = Ranking(ranker="r", prompt="p", entries=entries)
    with pytest.raises(AssertionError, match="best first"):
        check_ranking(ranking, [None, None], ranker="r", prompt="p")  # type: ignore[list-item]


class _ReversedRanker:
    """Ranks every candidate, worst first: what the ranker suite must catch."""

    name = "reversed"

    def rank(self, prompt: str, candidates: Any) -> Ranking:
        entries = tuple(RankedCandidate(candidate=k, score=float(k))
                        for k in range(len(candidates)))
        return Ranking(ranker=self.name, prompt=prompt, entries=entries)


def test_the_ranker_suite_fails_a_ranker_that_is_not_best_first() -> None:
    with pytest.raises(AssertionError, match="best first"):
        RankerConformance().test_every_candidate_is_ranked_once_best_first(_ReversedRanker())


def test_the_plugin_contract_imports_no_engine() -> None:
    code = ("import sys, p2p_core.protocols; "
            "print(' '.join(m for m in sys.modules if m.startswith('p2p_core.')))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout.split()
    engines = [m for m in loaded if not m.startswith(("p2p_core.artifact", "p2p_core.bricks",
                                                       "p2p_core.contract_types",
                                                       "p2p_core.protocols"))
               and m not in {"p2p_core.errors", "p2p_core.bounded", "p2p_core.pydantic_errors"}]
    assert engines == []


def test_the_contract_types_keep_their_old_import_paths() -> None:
    from p2p_core import contract_types
    from p2p_core.motion import scene
    from p2p_core.protocols import Joints
    from p2p_core.robotics import spatial

    assert (scene.Scene, scene.Box, scene.Held) == (contract_types.Scene, contract_types.Box,
                                                    contract_types.Held)
    assert spatial.Array is contract_types.Array and Joints is contract_types.Joints


class _PlannerOnlyWorld:
    """A world built for a motion planner alone: the planner view, no pair checks."""

    name, arm_margin_m, scene_margin_m, resolution_m = "cell", 0.01, 0.01, 0.005

    def set_scene(self, scene: Any) -> None: ...
    def tool_pose(self, arm: int, q: Any) -> Any: return np.eye(4)
    def valid_many(self, arm: int, qs: Any, others: bool = True) -> Any: ...
    def valid_edge(self, arm: int, q0: Any, q1: Any, others: bool = True) -> bool: ...
    def lever_arms(self, arm: int) -> Any: ...
    def body_points(self, arm: int, qs: Any) -> Any: ...
    def joint_names(self, arm: int) -> tuple[str, ...]: return ()
    def joint_limits(self, arm: int) -> Any: ...
    def valid(self, arm: int, q: Any) -> bool: return True
    def valid_motion(self, arm: int, q0: Any, q1: Any, others: bool = True) -> Any: ...


def test_a_world_for_one_stage_needs_only_that_stages_view() -> None:
    world = _PlannerOnlyWorld()
    assert isinstance(world, PlannerWorld)
    assert not isinstance(world, SchedulerWorld) and not isinstance(world, CollisionWorld)


def _protocols() -> dict[str, type]:
    from p2p_core import protocols
    from p2p_core.learning.trainer import Trainer

    return {"generator": protocols.Generator, "ranker": protocols.Ranker,
            "stability": protocols.StabilityChecker, "repairer": protocols.Repairer,
            "sequencer": protocols.Sequencer, "allocator": protocols.Allocator,
            "motion_planner": protocols.MotionPlanner, "scheduler": protocols.PlanScheduler,
            "robot": protocols.RobotBackend, "renderer": protocols.Renderer,
            "recovery": protocols.Recovery, "trainer": Trainer}


def test_the_core_docs_protocol_table_matches_the_code() -> None:
    """docs/core.md: a row per stage with its group, its Protocol and the Protocol's verbs
    with their parameters in order."""
    import inspect
    import re
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "core.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\w+) \| `(p2p\.\w+)` \| `(\w+)`: (.+) \|$", text, re.MULTILINE)
    assert {stage: group for stage, group, _, _ in rows} == GROUPS
    protocols = _protocols()
    for stage, _, name, verbs in rows:
        protocol = protocols[stage]
        assert protocol.__name__ == name, stage
        for verb, args in re.findall(r"`(\w+)\(([^)]*)\)", verbs):
            owner = protocol if hasattr(protocol, verb) else BatchStabilityChecker  # optional
            parameters = list(inspect.signature(getattr(owner, verb)).parameters)[1:]
            documented = [a.strip().split("=")[0].lstrip("*") for a in args.split(",")]
            assert [a for a in documented if a] == [p for p in parameters if p != "self"], \
                f"{stage}: {verb}"
