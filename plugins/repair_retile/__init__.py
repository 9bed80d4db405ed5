"""``retile``: re-tile around the bricks the sequencer cannot place, then prop them.

A thin plugin over :mod:`p2p_core.repair`; this class owns the settings a config can
change. The sequencer and the stability checker are injected: the repaired design is judged
by exactly the rules every other design is.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import RepairReport
from p2p_core.bricks import DEFAULT_INVENTORY, BrickDesign, Inventory
from p2p_core.protocols import Sequencer, StabilityChecker
from p2p_core.repair import RepairSettings, repair_design


class RetileParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    rounds: int = Field(default=6, ge=1, le=64, description="edit rounds at most")
    time_budget_s: float = Field(default=60.0, gt=0, description="no new round after this")
    targets_per_round: int = Field(default=4, ge=1, le=64,
                                   description="unplaceable bricks propped per round")
    max_share_changed: float = Field(default=0.25, gt=0, le=1,
                                     description="most bricks an edit may change, as a share "
                                                 "of the original bricks")
    retile: bool = Field(default=True, description="first try the same voxels laid out with "
                                                   "other bricks")
    props: bool = Field(default=True, description="add 1x1 props under presses that break")


class RetileRepairer:
    name = "retile"
    Params = RetileParams

    def __init__(self, params: RetileParams | None = None):
        self.params = params or RetileParams()

    def settings(self) -> RepairSettings:
        p = self.params
        return RepairSettings(rounds=p.rounds, time_budget_s=p.time_budget_s,
                              targets_per_round=p.targets_per_round,
                              max_share_changed=p.max_share_changed, retile=p.retile,
                              props=p.props)

    def repair(self, design: BrickDesign, sequencer: Sequencer, stability: StabilityChecker,
               seed: int, inventory: Inventory = DEFAULT_INVENTORY) -> RepairReport:
        return repair_design(design, lambda d: sequencer.sequence(d, stability, seed),
                             inventory, seed, self.settings(), repairer=self.name)


__all__ = ["RetileParams", "RetileRepairer"]
