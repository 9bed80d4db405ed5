"""``disassembly``: assembly by disassembly with a physics-aware action mask.

A thin plugin over :mod:`p2p_core.sequencing` (the search lives in the core so it is tested
without any plugin); this class owns the settings a config can change.
"""

from __future__ import annotations

import time
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import AssemblySequence
from p2p_core.bricks import BrickDesign
from p2p_core.errors import DesignError
from p2p_core.protocols import StabilityChecker
from p2p_core.sequencing import SearchSettings, ToolSide, replay_sequence, sequence_design
from p2p_core.sequencing.cell_rules import cell_rule_problems


class DisassemblyParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    time_budget_s: float = Field(default=60.0, gt=0, description="search time limit")
    batch_size: int = Field(default=1, ge=1, le=64,
                            description="candidates evaluated at once at first (doubles "
                                        "each time none passes)")
    max_batch_size: int = Field(default=16, ge=1, le=256)
    support_candidates: int = Field(
        default=1, ge=1, le=32,
        description="support points tried in the first batch of a press (doubles each time "
                    "none passes)")
    max_supports: int = Field(default=32, ge=1, le=256,
                              description="support points tried at most per press")
    press_mass_kg: float = Field(default=2.2, gt=0,
                                 description="the robot's press as a virtual 1x2 brick")
    give_up_after: int = Field(
        default=40, ge=0,
        description="stop when a brick never placed failed its press in this many "
                    "sub-structures (0: search until the time budget)")
    small_press: bool = Field(
        default=False,
        description="also press with a 1x1 footprint where no 1x2 press rests on the brick "
                    "at both studs (e.g. a 1x2 held by one stud)")
    place_up_clearance_layers: int = Field(
        default=1, ge=1, le=64,
        description="free layers a place-up tool needs right under the brick")
    tool_side_studs: int = Field(
        default=3, ge=0, le=16,
        description="how far a press tool from above reaches beside the brick, in studs "
                    "(the GP4 cell's tool with its twist: 3; 0: no wider than the brick)")
    tool_side_layers: int = Field(
        default=2, ge=0, le=64,
        description="bricks that far beside the pressed brick may stand this many layers "
                    "above it (below, for place-up), not more")
    press_options: Literal["solid", "checked"] = Field(
        default="checked",
        description="other press footprints each unsupported place-down may use, so the "
                    "allocation can grasp from more sides: 'solid' only those over solid "
                    "columns (free), 'checked' also one per side of the brick that passes "
                    "the force model (one batch after the search)")
    support_from_below_min_layer: int = Field(
        default=0, ge=0, le=64,
        description="lowest layer a support arm may push up under (0: any); the GP4 cell's "
                    "tool and sensor need about 7 layers between the plate and the brick")
    place_up_min_layer: int = Field(
        default=0, ge=0, le=64,
        description="lowest layer a brick may be pressed up into place from below (0: any); "
                    "the placing tool and its sensor come in under the brick as a support "
                    "arm does")
    recheck_budget_s: float = Field(
        default=5.0, gt=0,
        description="search time for a design given with an order that was not found (the "
                    "generator's check already searched it under these rules or stricter ones, "
                    "and edited it): such a candidate fails in this, not time_budget_s")
    replay_workers: int = Field(
        default=2, ge=1, le=64,
        description="processes answering the stability questions of a given order's "
                    "replay at once (the same answers whatever the number; 1: this process)")
    top_hold_min_distance_studs: float = Field(
        default=0.0, ge=0.0, le=1000.0,
        description="how far a hold from the top stays from a press from the top, press "
                    "centre to held cell, in studs (0: any); the GP4 cell's sensors are "
                    "116 mm across, so its two tools side by side need about 16 studs")


class DisassemblySequencer:
    name = "disassembly"
    Params = DisassemblyParams

    def __init__(self, params: DisassemblyParams | None = None):
        self.params = params or DisassemblyParams()

    def settings(self) -> SearchSettings:
        p = self.params
        return SearchSettings(
            time_budget_s=p.time_budget_s, batch_size=p.batch_size,
            max_batch_size=max(p.max_batch_size, p.batch_size),
            support_candidates=p.support_candidates, max_supports=p.max_supports,
            press_mass_kg=p.press_mass_kg,
            place_up_clearance_layers=p.place_up_clearance_layers,
            support_from_below_min_layer=p.support_from_below_min_layer,
            top_hold_min_distance_studs=p.top_hold_min_distance_studs,
            place_up_min_layer=p.place_up_min_layer,
            give_up_after=p.give_up_after, small_press=p.small_press,
            tool_side=ToolSide(p.tool_side_studs, p.tool_side_layers),
            press_options=p.press_options,
        )

    def quick_check(self, seconds: float, place_up_min_layer: int = 0) -> DisassemblySequencer:
        """The same rules with a shorter search, for a generator's check while it makes a
        design: the time budget capped at ``seconds``, the give-up count cut in proportion,
        and presses from below kept at or above ``place_up_min_layer`` where that is stricter
        (an order found so holds under these rules too)."""
        p = self.params
        budget = min(p.time_budget_s, seconds)
        give_up = p.give_up_after
        if give_up:
            give_up = max(4, round(give_up * budget / p.time_budget_s))
        return DisassemblySequencer(p.model_copy(update={
            "time_budget_s": budget, "give_up_after": give_up,
            "place_up_min_layer": max(p.place_up_min_layer, place_up_min_layer)}))

    def sequence(
        self, design: BrickDesign, stability: StabilityChecker, seed: int,
        given: AssemblySequence | None = None,
    ) -> AssemblySequence:
        """An order for ``design``: ``given`` (one found while the design was made) when it
        replays under these rules, else one searched for; where ``given`` says the
        generator found none, only a re-check of ``recheck_budget_s``."""
        if given is not None and given.found:
            replayed = self.replay(design, given, stability)
            if replayed is not None:
                return replayed
        if given is None or given.found:
            return sequence_design(design, stability, seed, self.settings(),
                                   sequencer=self.name)
        budget = self.params.recheck_budget_s
        found = sequence_design(design, stability, seed, self.quick_check(budget).settings(),
                                sequencer=self.name)
        if found.found:
            return found
        return found.model_copy(update={
            "reason": f"{found.reason} (a {budget:g} s re-check: the generator's own check "
                      "had found no order for this design)"})

    def replay(self, design: BrickDesign, given: AssemblySequence,
               stability: StabilityChecker) -> AssemblySequence | None:
        """``given`` marked replayed when every step passes the independent replay and the
        cell's support rules; None when any fails."""
        p = self.params
        started = time.perf_counter()
        if cell_rule_problems(design, given, p.support_from_below_min_layer,
                              p.top_hold_min_distance_studs, p.place_up_min_layer):
            return None
        try:
            report = replay_sequence(design, given, stability, press_mass_kg=p.press_mass_kg,
                                     place_up_clearance_layers=p.place_up_clearance_layers,
                                     tool_side_studs=p.tool_side_studs,
                                     tool_side_layers=p.tool_side_layers, batch=True,
                                     workers=p.replay_workers)
        except DesignError:  # an order for another design: a press lands inside a brick
            return None
        if not report.ok:
            return None
        return given.model_copy(update={
            "replayed": True, "time_s": time.perf_counter() - started,
            "stability_evaluations": report.evaluations, "sequencer": self.name})


__all__ = ["DisassemblyParams", "DisassemblySequencer"]
