"""Reading a run folder: each candidate's artifacts by stage, the best one's by default."""

from __future__ import annotations

from pathlib import Path

import pytest

from p2p_core.artifacts import AssemblySequence, RunSummary, TaskPlan
from p2p_core.errors import InputError
from p2p_core.run_folder import RunFiles, candidate_prefix, summary_file
from p2p_core.runs import RunFolder
from p2p_core.stage_table import spec

FOUND = AssemblySequence(found=True, order=(0,), sequencer="first")
OTHER = AssemblySequence(found=False, reason="floats", sequencer="second")


def _prompt_run(root: Path, best: int) -> RunFiles:
    """Two candidates' sequences, as the prompt flow writes them (``c<i>-`` prefixed)."""
    folder = RunFolder(root)
    role = spec("sequencer").role
    for index, sequence in ((2, FOUND), (5, OTHER)):
        prefix = candidate_prefix(index)
        folder.artifact(f"{prefix}{role}", sequence, f"{prefix}{spec('sequencer').file}")
    summary = RunSummary(run_dir=str(root), status="completed", best=best, files=folder.files)
    summary.save(root / "summary.json")
    return RunFiles.read(root)


def test_the_best_candidates_artifact_unless_another_is_asked_for(tmp_path: Path) -> None:
    files = _prompt_run(tmp_path, best=2)
    assert files.load("sequence", AssemblySequence) == FOUND
    assert files.load("sequence", AssemblySequence, candidate=5) == OTHER
    assert (tmp_path / "c5-sequence.json").is_file()
    assert files.load("motion", AssemblySequence) is None  # the run wrote none


def test_a_run_of_one_design_has_no_prefix(tmp_path: Path) -> None:
    folder = RunFolder(tmp_path)
    folder.artifact("sequence", FOUND, "sequence.json")
    summary = RunSummary(run_dir=str(tmp_path), status="completed", files=folder.files)
    assert summary_file(summary, "sequence") == "sequence.json"
    assert RunFiles(tmp_path, summary).load("sequence", AssemblySequence) == FOUND


def test_without_a_summary_the_stage_tables_file_is_read_and_the_old_plan_name_too(
        tmp_path: Path) -> None:
    FOUND.save(tmp_path / "sequence.json")
    assert RunFiles.read(tmp_path).load("sequence", AssemblySequence) == FOUND
    plan = TaskPlan(feasible=False, reason="old")
    plan.save(tmp_path / "taskplan.json")  # what `p2p plan` wrote before the stage table
    assert RunFiles.read(tmp_path).require("allocation", TaskPlan).reason == "old"


def test_a_summary_that_points_outside_the_folder_is_not_followed(tmp_path: Path) -> None:
    FOUND.save(tmp_path / "outside.json")
    run = tmp_path / "run"
    run.mkdir()
    summary = RunSummary(run_dir=str(run), status="completed",
                         files={"sequence": "../outside.json"})
    assert RunFiles(run, summary).load("sequence", AssemblySequence) is None


def test_a_missing_artifact_names_its_file_and_why_the_run_stopped(tmp_path: Path) -> None:
    summary = RunSummary(run_dir=str(tmp_path), status="failed", error="no assembly sequence")
    with pytest.raises(InputError, match=r"motion\.json.*no assembly sequence"):
        RunFiles(tmp_path, summary).require("motion", AssemblySequence)
