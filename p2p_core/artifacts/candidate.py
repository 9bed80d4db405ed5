"""A generated design with the record of how it was made."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from p2p_core.artifact import Artifact
from p2p_core.artifacts.sequence import AssemblySequence
from p2p_core.bricks import BrickDesign


class Candidate(Artifact):
    kind: Literal["Candidate"] = "Candidate"
    prompt: str
    design: BrickDesign
    generator: str
    generator_params: dict[str, Any] = Field(default_factory=dict)
    seed: int
    head: int = 0
    bricks_proposed: int = 0
    rejected: dict[str, int] = Field(default_factory=dict, description="reason -> count")
    rollbacks: int = 0
    regenerations: int = 0
    wall_time_s: float = Field(default=0.0, ge=0)
    stable: bool | None = None
    confidence: float | None = Field(default=None, description="e.g. mean log-probability")
    stop_reason: str | None = None
    warnings: tuple[str, ...] = ()
    build_order: AssemblySequence | None = Field(
        default=None, description="an executable order the generator found for ``design`` "
        "while making it (the sequencer replays it before searching); None: not checked")
    metrics: dict[str, float] = Field(
        default_factory=dict,
        description="generator-specific measurements, e.g. voxel_iou, added_voxels",
    )
