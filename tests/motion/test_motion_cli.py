"""p2p plan: keys, artifacts, and a clear error when a stage's plugin is missing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from p2p_core.artifacts import MotionPlan, TaskPlan, TemporalPlanGraph

from p2p_test_support import run_cli, structure_path


@pytest.mark.slow
def test_plan_json_keys_and_artifacts(tmp_path: Path) -> None:
    out = tmp_path / "plan"
    result = run_cli("plan", structure_path("apexmr_tower"), "--out", out, "--json",
                     "--seed", "3")
    assert result.code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["found"] is True
    assert set(data["times_s"]) == {"sequence", "allocation", "motion", "tpg", "total"}
    assert data["makespan_s"]["tpg"] < data["makespan_s"]["sequential"]
    summary = json.loads(Path(data["plan_path"]).read_text())
    assert set(summary["files"]) >= {"design", "sequence", "allocation", "motion", "tpg"}
    motion = MotionPlan.load(out / summary["files"]["motion"])
    assert motion.seed == 3 and motion.found
    TemporalPlanGraph.load(out / summary["files"]["tpg"])


@pytest.mark.slow
def test_plan_reallocates_around_a_choice_motion_planning_fails_on(tmp_path: Path) -> None:
    out = tmp_path / "plan"
    # unpriced approaches from below, so that the first allocation fails in motion
    result = run_cli("plan", structure_path("apexmr_faucet_pedestal"), "--out", out, "--json",
                     "--set", "allocator.params.approach_penalty=0")
    assert result.code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["found"] is True and data["avoided_choices"] >= 1
    summary = json.loads(Path(data["plan_path"]).read_text())
    plan = TaskPlan.load(out / summary["files"]["allocation"])
    assert len(plan.avoided) == data["avoided_choices"]
    for choice in plan.avoided:
        assert f"step {choice.step}," in choice.reason and "collision" in choice.reason
    # the motions were planned for the task plan kept
    motion = MotionPlan.load(out / summary["files"]["motion"])
    assert motion.found and {s.skill for s in motion.segments} <= {c.id for c in plan.skills}


def test_plan_names_the_installed_plugins_when_one_is_missing(tmp_path: Path) -> None:
    result = run_cli("plan", structure_path("apexmr_tower"), "--out", tmp_path, "--json",
                     "--set", "sequencer.name=nosuch")
    assert result.code == 2
    assert result.stdout == ""
    assert "nosuch" in result.stderr and "disassembly" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
