"""The build-order check every built-in generator runs on the designs it makes.

A generator that is given a sequencer (``GenerationConstraints.sequencer``) checks each
stable design with a short search (the sequencer's ``quick_check``), and re-tiles or props
what the cell cannot place (:func:`repair_design`); the candidate then carries the design
the order is for, the order, and what was changed (:func:`with_build_order`). The settings
are the same fields in each generator's params (:class:`BuildabilityParams`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import AssemblySequence, Candidate, RepairReport
from p2p_core.bricks import BrickDesign
from p2p_core.generation.build import BuildResult
from p2p_core.generation.spans import support_spans
from p2p_core.generation.voxels import BoolGrid
from p2p_core.protocols import GenerationConstraints, Sequencer
from p2p_core.repair.search import RepairSettings, repair_design
from p2p_core.search_clock import search_seconds


class BuildabilityParams(BaseModel):
    """The build-order check's fields of a generator's params (inherit them)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    buildable: bool = Field(default=True, description="with a sequencer configured, check the "
                            "build order of each stable design and re-tile or prop the "
                            "bricks it cannot place (the candidate carries the order)")
    buildability_rounds: int = Field(default=6, ge=1, le=32,
                                     description="edit rounds for buildability at most")
    buildability_budget_s: float = Field(default=10.0, gt=0,
                                         description="no new edit round or layout after "
                                                     "this, from the head's start")
    buildability_search_s: float = Field(
        default=5.0, gt=0, description="time budget of each build-order search, where the "
        "sequencer can shorten its own (``quick_check``)")
    place_up_min_layer: int = Field(
        default=7, ge=0, le=64, description="in the check, no brick is pressed up from below "
        "under this layer (stricter than the cell's rules: the tool cannot reach in under a "
        "low span); 0: as the sequencer allows")
    buildability_max_share: float = Field(default=0.4, gt=0, le=1,
                                          description="most bricks edits may change, as a "
                                                      "share of the design")


class LayoutBuildabilityParams(BuildabilityParams):
    """The check's fields of a generator that tiles voxels (see :func:`first_buildable_layout`)."""

    buildability_layouts: int = Field(default=3, ge=1, le=16,
                                      description="fresh layouts of the same voxels tried "
                                                  "when no edit gives one an order")
    span_legs_below_layer: int = Field(
        default=7, ge=0, le=64, description="with ``buildable``: give spans below this layer "
        "a leg wherever they are more than ``span_reach`` studs from what they rest on (the "
        "GP4 cell pushes up from below no lower than layer 7); 0: off")
    span_reach: int = Field(default=2, ge=1, le=16,
                            description="how far a low span may reach from a leg, studs")
    closer_legs: bool = Field(
        default=True, description="when the first layout gets no order, lay the voxels out "
        "again with legs one stud closer (``span_reach - 1``), where that adds legs")


def legs_under_low_spans(voxels: BoolGrid, params: LayoutBuildabilityParams,
                         constraints: GenerationConstraints) -> list[tuple[BoolGrid, int]]:
    """The voxels to lay out in turn, each with the voxels of legs it added: with legs under
    low spans ``span_reach`` apart, then (``closer_legs``) one stud closer where that adds
    any; only the voxels as given when the design is not to be checked."""
    checking = params.buildable and getattr(constraints, "sequencer", None) is not None
    if not checking or not params.span_legs_below_layer:
        return [(voxels, 0)]
    variants = [support_spans(voxels, params.span_legs_below_layer, params.span_reach)]
    if params.closer_legs and params.span_reach > 1:
        closer = support_spans(voxels, params.span_legs_below_layer, params.span_reach - 1)
        if closer[1] > variants[0][1]:
            variants.append(closer)
    return variants


def with_legs_noted(candidate: Candidate, legs: int) -> Candidate:
    """The candidate that says how many voxels of legs went under low spans (if any)."""
    if not legs:
        return candidate
    return candidate.model_copy(update={
        "metrics": {**candidate.metrics, "span_leg_voxels": float(legs)},
        "warnings": (*candidate.warnings, f"added {legs} voxels of legs under low spans, so "
                     "that the cell can press their bricks in")})


def checking_sequencer(params: BuildabilityParams,
                       constraints: GenerationConstraints) -> Sequencer | None:
    """The sequencer of the check (its quick form where it has one), or None when the
    generator is not to check: ``buildable`` off, no sequencer configured, or the
    constraints' ``check_build_order`` false (an optional field of the protocol)."""
    sequencer: Sequencer | None = getattr(constraints, "sequencer", None)
    if not params.buildable or sequencer is None:
        return None
    if not getattr(constraints, "check_build_order", True):
        return None
    quick = getattr(sequencer, "quick_check", None)
    if quick is None:
        return sequencer
    checking: Sequencer = quick(params.buildability_search_s, params.place_up_min_layer)
    return checking


def find_order(sequencer: Sequencer, design: BrickDesign,
               constraints: GenerationConstraints, seed: int) -> AssemblySequence:
    return sequencer.sequence(design, constraints.stability, seed)


def order_or_repair(design: BrickDesign, params: BuildabilityParams,
                    constraints: GenerationConstraints, seed: int, deadline: float,
                    repairer: str, known: AssemblySequence | None = None) -> RepairReport | None:
    """The stable ``design``'s build order, re-tiling or propping what the checking
    sequencer cannot place, with no new edit round after ``deadline``
    (:func:`p2p_core.search_clock.search_seconds`); None when the generator is not to check
    (see :func:`checking_sequencer`).
    ``known``: the checking sequencer's answer for ``design`` itself, when already asked."""
    sequencer = checking_sequencer(params, constraints)
    if sequencer is None or not design.bricks:
        return None
    settings = RepairSettings(rounds=params.buildability_rounds,
                              time_budget_s=max(deadline - search_seconds(), 0.0),
                              max_share_changed=params.buildability_max_share)

    def order_of(candidate: BrickDesign) -> AssemblySequence:
        if known is not None and candidate.bricks == design.bricks:
            return known
        return find_order(sequencer, candidate, constraints, seed)

    return repair_design(
        design, order_of,
        constraints.inventory, seed, settings, repairer=repairer)


def first_buildable_layout(
        build: Callable[[BoolGrid, np.random.SeedSequence, dict[str, Any]], BuildResult],
        grids: Sequence[BoolGrid], build_seed: np.random.SeedSequence, layouts: int,
        params: BuildabilityParams, constraints: GenerationConstraints, seed: int,
        deadline: float, repairer: str,
        meta: dict[str, Any]) -> tuple[BuildResult, RepairReport | None, int]:
    """The first layout (``build(grid, layout_seed, meta)``) whose stable design gets a build
    order, or the last one tried; and which of ``grids`` it laid out. Layout k lays out
    ``grids[k]`` (the last one once they are used up), up to ``layouts`` or ``len(grids)``
    layouts; a layout with other voxels still to come leaves them their share of the time.
    Each new layout's meta says which one it is and why the one before failed."""
    started = search_seconds()
    seeds = [build_seed, *build_seed.spawn(max(layouts, len(grids)) - 1)]
    for tried, layout_seed in enumerate(seeds, start=1):
        which = min(tried, len(grids)) - 1
        own_deadline = deadline if which == len(grids) - 1 else (
            started + (deadline - started) * tried / len(grids))
        result = build(grids[which], layout_seed, meta)
        repair = (order_or_repair(result.design, params, constraints, seed, own_deadline,
                                  repairer) if result.stable else None)
        if repair is None or repair.buildable or search_seconds() > deadline:
            break
        meta = {**meta, "buildability_layouts_tried": tried + 1,
                "last_layout_failure": f"layout {tried}: {repair.reason}"[:300]}
    return result, repair, which


def with_build_order(candidate: Candidate, repair: RepairReport,
                     resampled: int = 0) -> Candidate:
    """The candidate with the design its order is for, the order, and the edits counted;
    ``resampled``: bricks the generator itself rejected for buildability before."""
    order: AssemblySequence | None = repair.sequence
    rejected = dict(candidate.rejected)
    removed = sum(e.bricks_removed for e in repair.edits) + resampled
    if removed:
        rejected["buildability"] = rejected.get("buildability", 0) + removed
    metrics = {**candidate.metrics, "buildability_edits": float(len(repair.edits)),
               "buildability_bricks_changed": float(repair.bricks_changed),
               "buildability_voxels_added": float(repair.voxels_added),
               "buildability_time_s": repair.time_s}
    if resampled:
        metrics["buildability_resampled"] = float(resampled)
    warnings = candidate.warnings
    if not repair.buildable:
        warnings = (*warnings, f"no build order the cell can execute: {repair.reason}")
    elif repair.edits:
        warnings = (*warnings, f"{len(repair.edits)} edits for buildability "
                               f"({repair.bricks_changed} bricks changed, "
                               f"{repair.voxels_added} voxels added)")
    return candidate.model_copy(update={
        "design": repair.design, "build_order": order, "rejected": rejected,
        "metrics": metrics, "warnings": warnings})
