"""Typed artifacts passed between stages; :func:`load_artifact` reads any of them."""

from __future__ import annotations

import json
from pathlib import Path

from p2p_core.artifact import Artifact
from p2p_core.artifacts.candidate import Candidate
from p2p_core.artifacts.execution import ExecutionReport
from p2p_core.artifacts.motion import MotionPlan
from p2p_core.artifacts.ranking import Ranking
from p2p_core.artifacts.repair import RepairEdit, RepairReport
from p2p_core.artifacts.run import RunSummary
from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.artifacts.stability import StabilityReport
from p2p_core.artifacts.taskplan import TaskPlan
from p2p_core.artifacts.tpg import TemporalPlanGraph
from p2p_core.bricks import BrickDesign
from p2p_core.errors import FormatError

ARTIFACT_TYPES: dict[str, type[Artifact]] = {
    cls.model_fields["kind"].default: cls
    for cls in (
        BrickDesign, Candidate, Ranking, StabilityReport, AssemblySequence, TaskPlan,
        MotionPlan, TemporalPlanGraph, ExecutionReport, RunSummary, RepairReport,
    )
}


def load_artifact(path: str | Path) -> Artifact:
    """Read any artifact file, choosing the type from its ``kind``."""
    path = Path(path)
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FormatError(f"not a readable artifact ({exc.__class__.__name__})",
                          file=str(path)) from None
    kind = raw.get("kind") if isinstance(raw, dict) else None
    if kind not in ARTIFACT_TYPES:
        raise FormatError(f"unknown artifact kind {kind!r}", file=str(path))
    return ARTIFACT_TYPES[kind].from_dict(raw, source=str(path))


__all__ = [
    "ARTIFACT_TYPES", "Artifact", "AssemblySequence", "BrickDesign", "Candidate",
    "ExecutionReport", "MotionPlan", "Ranking", "RepairEdit", "RepairReport", "RunSummary",
    "StabilityReport", "TaskPlan", "TemporalPlanGraph", "load_artifact",
]
