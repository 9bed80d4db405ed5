"""The record of a repair: the edits that made a design robot-buildable, or why none did."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact
from p2p_core.artifacts.sequence import AssemblySequence, UnplaceableBrick
from p2p_core.bricks import BrickDesign

EditKind = Literal["retile", "prop"]


class RepairEdit(BaseModel):
    """One edit: ``retile`` lays the same voxels out with other bricks and seams around the
    target bricks; ``prop`` adds 1x1 bricks under a target's press footprint down to the
    plate (voxels inside the design's footprint, below the brick)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: EditKind
    targets: tuple[int, ...] = Field(description="indices, in the design the edit was made "
                                                 "on, of the bricks it was for")
    bricks_removed: int = Field(ge=0)
    bricks_added: int = Field(ge=0)
    voxels_added: int = Field(ge=0)
    voxels_removed: int = Field(ge=0)
    note: str = ""


class RepairReport(Artifact):
    kind: Literal["RepairReport"] = "RepairReport"
    buildable: bool = Field(description="an executable order was found for ``design``")
    repaired: bool = Field(description="``design`` differs from the original")
    design: BrickDesign = Field(description="the design the order is for: the original when "
                                            "it needed no edit or no edit helped")
    sequence: AssemblySequence | None = None
    edits: tuple[RepairEdit, ...] = ()
    original_bricks: int = Field(ge=0)
    bricks_changed: int = Field(default=0, ge=0)
    share_changed: float = Field(default=0.0, ge=0, description="bricks changed / original "
                                                                 "bricks")
    voxels_added: int = Field(default=0, ge=0)
    voxels_removed: int = Field(default=0, ge=0)
    reason: str = ""
    unplaceable: tuple[UnplaceableBrick, ...] = ()
    rounds: int = Field(default=0, ge=0, description="edit rounds tried")
    sequencer_calls: int = Field(default=0, ge=0)
    repairer: str = ""
    seed: int = 0
    time_s: float = Field(default=0.0, ge=0)
