"""An assembly order: per step the brick, the skill, the press point and any support."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact

Skill = Literal["place_down", "place_up"]
Proof = Literal["lp", "columns"]


class _Part(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Support(_Part):
    """Where the other arm holds the structure while a brick is pressed.

    ``kind="bottom"``: the arm pushes up under cell ``(x, y)`` of the brick on layer ``z``,
    through the empty column below it (a rigid grounded pillar in the force model).
    ``kind="top"``: the arm holds down cell ``(x, y)`` of the brick on layer ``z`` from above.
    """

    kind: Literal["bottom", "top"]
    x: int
    y: int
    z: int = Field(description="layer of the brick cell the arm touches")
    brick: int | None = Field(default=None, description="index of the brick the arm touches")


class PressFootprint(_Part):
    """A press footprint on the pressed face: ``h`` x ``w`` studs from cell ``(x, y)``;
    for a place-up option, the support from the top over that cell's stack."""

    x: int
    y: int
    h: int = Field(ge=1)
    w: int = Field(ge=1)
    support: Support | None = None


class AssemblyStep(_Part):
    brick: int = Field(description="index into the design's bricks")
    skill: Skill
    press_x: int
    press_y: int
    press_side: Literal["top", "bottom"]
    press_h: int = Field(default=1, ge=1, description="press footprint along x, studs")
    press_w: int = Field(default=2, ge=1, description="press footprint along y, studs")
    support: Support | None = None
    margin: float = Field(description="lowest brick score of the structure under the press")
    proof: Proof = Field(
        default="lp",
        description="'lp': the force model was solved for this press; 'columns': the press "
        "goes straight down (or up) solid columns, so the step stands iff the structure does",
    )
    press_options: tuple[PressFootprint, ...] = Field(
        default=(),
        description="other footprints on the same face that the same proof covers: for an "
        "unsupported place-down over solid columns or checked in the force model; for a "
        "place-up each cell held from the top over its own stack (with that support): the "
        "arm may press at any of them instead",
    )


class UnplaceableBrick(_Part):
    brick: int
    reason: str


class AssemblySequence(Artifact):
    kind: Literal["AssemblySequence"] = "AssemblySequence"
    found: bool
    order: tuple[int, ...] = ()
    steps: tuple[AssemblyStep, ...] = ()
    unplaceable: tuple[UnplaceableBrick, ...] = ()
    reason: str = ""
    sequencer: str = ""
    seed: int = 0
    stability_evaluations: int = 0
    time_s: float = Field(default=0.0, ge=0)
    press_options_time_s: float = Field(default=0.0, ge=0, description="of time_s, spent "
                                        "checking press options after the order was found")
    press_options_evaluations: int = Field(default=0, ge=0, description="of "
                                           "stability_evaluations, those of the press options")
    stability_solver: str = ""
    stability_batches: int = Field(default=0, description="calls to the stability plugin")
    states_expanded: int = Field(default=0, description="sub-structures the search expanded")
    backtracks: int = 0
    timed_out: bool = False
    replayed: bool = Field(default=False, description="the order was given (by the generator "
                           "that made the design) and replayed here instead of searched")
