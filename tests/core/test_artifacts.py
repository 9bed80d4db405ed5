"""Artifacts: frozen, strict, exact JSON round trip, other schema versions refused."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from pydantic import ValidationError

from p2p_core.artifacts import (
    ARTIFACT_TYPES,
    AssemblySequence,
    Candidate,
    RepairEdit,
    RepairReport,
    RunSummary,
    StabilityReport,
    load_artifact,
)
from p2p_core.artifacts.sequence import AssemblyStep, Support
from p2p_core.bricks import BrickDesign
from p2p_core.errors import FormatError, SchemaVersionError
from p2p_core.formats import load_design

from p2p_test_support import structure_path
from strategies import non_overlapping_designs


def examples() -> list:
    design = load_design(structure_path("apexmr_tower")).design
    return [
        design,
        Candidate(prompt="a tower", design=design, generator="procedural", seed=3,
                  rejected={"collision": 2}, confidence=-0.25, warnings=("nearest: tower",)),
        StabilityReport(stable=False, scores=(0.5, 0.0), failing=(1,), solver="piqp",
                        solve_time_s=0.01, worst_brick=1),
        AssemblySequence(found=True, order=(1, 0), steps=(
            AssemblyStep(brick=1, skill="place_down", press_x=0, press_y=1, press_side="top",
                         support=Support(kind="bottom", x=1, y=1, z=0), margin=0.4),
        )),
        RunSummary(run_dir="runs/x", status="completed", files={"best": "best.json"}),
        RepairReport(buildable=True, repaired=True, design=design, original_bricks=4,
                     edits=(RepairEdit(kind="prop", targets=(3,), bricks_removed=0,
                                       bricks_added=1, voxels_added=2, voxels_removed=0),),
                     bricks_changed=1, share_changed=0.25, voxels_added=2),
    ]


@pytest.mark.parametrize("artifact", examples(), ids=lambda a: a.kind)
def test_json_round_trip_is_exact(artifact, tmp_path):
    path = artifact.save(tmp_path / "a.json")
    again = load_artifact(path)
    assert again == artifact
    assert again.to_json_text() == artifact.to_json_text()


def test_every_stage_has_an_artifact_type():
    assert set(ARTIFACT_TYPES) == {
        "BrickDesign", "Candidate", "Ranking", "StabilityReport", "AssemblySequence",
        "TaskPlan", "MotionPlan", "TemporalPlanGraph", "ExecutionReport", "RunSummary",
        "RepairReport",
    }


def test_artifacts_are_frozen_and_reject_unknown_fields():
    report = examples()[2]
    with pytest.raises(ValidationError):
        report.stable = True
    with pytest.raises(ValidationError):
        StabilityReport(stable=True, scores=(), solver="x", solve_time_s=0, colour="red")


def test_another_schema_version_is_refused_with_a_clear_message(tmp_path):
    data = json.loads(examples()[2].to_json_text())
    data["schema_version"] = 99
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    with pytest.raises(SchemaVersionError, match="schema version 99"):
        StabilityReport.load(path)


def test_loading_the_wrong_kind_names_both(tmp_path):
    path = examples()[2].save(tmp_path / "r.json")
    with pytest.raises(FormatError, match="holds a 'StabilityReport', not a Candidate"):
        Candidate.load(path)


@settings(max_examples=100, deadline=None)
@given(non_overlapping_designs())
def test_any_design_round_trips(design: BrickDesign):
    assert BrickDesign.from_json_text(design.to_json_text()) == design
