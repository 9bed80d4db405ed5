"""The ``procedural`` generator: prompt -> category and modifiers -> seeded shape program ->
legolization -> repair until the injected stability checker says the design stands.

One :meth:`ProceduralGenerator.generate` call is one head. Everything it draws comes from
the head's seed, so the same prompt and seed always give the same candidate; the K heads of
a run (seeds s..s+K-1) give K different proportions, styles and layouts.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import AssemblySequence, Candidate, RepairReport
from p2p_core.errors import StageError
from p2p_core.generation.build import BuildResult, RepairBudget, build_design
from p2p_core.generation.prompt import MAX_PROMPT_CHARS, PromptSpec, parse_prompt
from p2p_core.generation.shapes import draw
from p2p_core.generation.spans import support_spans
from p2p_core.generation.voxels import BoolGrid
from p2p_core.protocols import GenerationConstraints
from p2p_core.repair import RepairSettings, repair_design
from p2p_core.validation import design_problems


class ProceduralParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    strict: bool = Field(default=False, description="an unknown object is an error, not a "
                         "warning with the nearest category")
    max_prompt_chars: int = Field(default=MAX_PROMPT_CHARS, ge=1)
    connect_rounds: int = Field(default=6, ge=0, description="connectivity repairs per layout")
    stability_checks: int = Field(default=3, ge=1, description="solver calls per layout")
    layouts: int = Field(default=3, ge=1, description="fresh layouts before giving up")
    buildable: bool = Field(default=True, description="with a sequencer configured, check the "
                            "build order of each stable design and re-tile or prop the "
                            "bricks it cannot place (the candidate carries the order)")
    buildability_rounds: int = Field(default=6, ge=1, le=32,
                                     description="edit rounds for buildability at most")
    buildability_budget_s: float = Field(default=20.0, gt=0,
                                         description="no new edit round or layout after "
                                                     "this, from the head's start")
    buildability_layouts: int = Field(default=3, ge=1, le=16,
                                      description="fresh layouts of the same voxels tried "
                                                  "when no edit gives one an order")
    span_legs_below_layer: int = Field(
        default=7, ge=0, le=64, description="with ``buildable``: give spans below this layer "
        "a leg wherever they are more than ``span_reach`` studs from what they rest on (the "
        "GP4 cell pushes up from below no lower than layer 7); 0: off")
    span_reach: int = Field(default=2, ge=1, le=16,
                            description="how far a low span may reach from a leg, studs")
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


class ProceduralGenerator:
    name = "procedural"
    Params = ProceduralParams
    HEAD_EXECUTOR = "process"  # pure Python and numpy: threads would share one core

    def __init__(self, params: ProceduralParams | None = None):
        self.params = params or ProceduralParams()

    def generate(self, prompt: str, seed: int, constraints: GenerationConstraints) -> Candidate:
        started = time.perf_counter()
        spec = parse_prompt(prompt, strict=self.params.strict,
                            max_chars=self.params.max_prompt_chars)
        shape_seed, build_seed = np.random.SeedSequence(seed).spawn(2)
        shape = draw(spec, np.random.default_rng(shape_seed), constraints.world)
        voxels, legs = self._legs(shape.voxels, constraints)
        meta = {"category": spec.category, "prompt_match": spec.match, "shape": shape.params,
                "seed": seed}
        result, repair = self._layouts(voxels, constraints, build_seed, spec, meta, seed,
                                       started + self.params.buildability_budget_s)
        design = repair.design if repair is not None and repair.buildable else result.design
        problems = design_problems(design, constraints.inventory, constraints.world)
        if problems:  # the tiler only places inventory bricks in free cells: this is a bug
            raise StageError(problems[0], stage="generator", plugin=self.name, item=prompt)
        candidate = _candidate(prompt, seed, spec, result, self.params, self.name,
                               time.perf_counter() - started, int(shape.voxels.sum()))
        if legs:
            candidate = candidate.model_copy(update={
                "metrics": {**candidate.metrics, "span_leg_voxels": float(legs)},
                "warnings": (*candidate.warnings, f"added {legs} voxels of legs under low "
                             "spans, so that the cell can press their bricks in")})
        return with_build_order(candidate, repair) if repair is not None else candidate

    def _layouts(self, voxels: BoolGrid, constraints: GenerationConstraints,
                 build_seed: np.random.SeedSequence, spec: PromptSpec, meta: dict[str, Any],
                 seed: int, deadline: float) -> tuple[BuildResult, RepairReport | None]:
        """The first layout whose build order is found (or the last tried): a fresh layout
        of the same voxels is drawn when no edit gave the previous one an order."""
        seeds = [build_seed, *build_seed.spawn(self.params.buildability_layouts - 1)]
        for tried, layout_seed in enumerate(seeds, start=1):
            result = self._build(voxels, constraints, layout_seed, spec, meta)
            repair = self._buildable(result, constraints, seed, deadline)
            if repair is None or repair.buildable or time.perf_counter() > deadline:
                break
            meta = {**meta, "buildability_layouts_tried": tried + 1,
                    "last_layout_failure": f"layout {tried}: {repair.reason}"[:300]}
        return result, repair

    def _build(self, voxels: BoolGrid, constraints: GenerationConstraints,
               layout_seed: np.random.SeedSequence, spec: PromptSpec,
               meta: dict[str, Any]) -> BuildResult:
        p = self.params
        return build_design(
            voxels, constraints, np.random.default_rng(layout_seed), color=spec.color,
            budget=RepairBudget(p.connect_rounds, p.stability_checks, p.layouts),
            source=f"p2p procedural generator: {spec.category}", meta=meta)

    def _legs(self, voxels: BoolGrid, constraints: GenerationConstraints) -> tuple[BoolGrid, int]:
        """Legs under low spans, when the design is to be buildable (see ``span_legs_below_
        layer``); the voxels and how many were added."""
        p = self.params
        checking = p.buildable and getattr(constraints, "sequencer", None) is not None
        if not checking or not p.span_legs_below_layer:
            return voxels, 0
        return support_spans(voxels, p.span_legs_below_layer, p.span_reach)

    def _buildable(self, result: BuildResult, constraints: GenerationConstraints,
                   seed: int, deadline: float) -> RepairReport | None:
        """The stable design's build order, re-tiling or propping what the configured
        sequencer cannot place; None when no sequencer is configured or it is unstable."""
        sequencer = getattr(constraints, "sequencer", None)
        if not (self.params.buildable and result.stable and sequencer is not None):
            return None
        p = self.params
        settings = RepairSettings(rounds=p.buildability_rounds,
                                  time_budget_s=max(deadline - time.perf_counter(), 0.0),
                                  max_share_changed=p.buildability_max_share)
        quick = getattr(sequencer, "quick_check", None)
        if quick is not None:
            sequencer = quick(p.buildability_search_s, p.place_up_min_layer)
        return repair_design(
            result.design, lambda d: sequencer.sequence(d, constraints.stability, seed),
            constraints.inventory, seed, settings, repairer=f"{self.name}-buildability")


def with_build_order(candidate: Candidate, repair: RepairReport) -> Candidate:
    """The candidate with the design its order is for, the order, and the edits counted."""
    order: AssemblySequence | None = repair.sequence
    rejected = dict(candidate.rejected)
    removed = sum(e.bricks_removed for e in repair.edits)
    if removed:
        rejected["buildability"] = removed
    metrics = {**candidate.metrics, "buildability_edits": float(len(repair.edits)),
               "buildability_bricks_changed": float(repair.bricks_changed),
               "buildability_voxels_added": float(repair.voxels_added),
               "buildability_time_s": repair.time_s}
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


def _warnings(spec: PromptSpec, result: BuildResult) -> tuple[str, ...]:
    notes = list(spec.warnings)
    log = result.log
    if log.added_voxels:
        notes.append(f"added {log.added_voxels} voxels of support to hold loose parts")
    if log.trimmed_voxels:
        notes.append(f"left out {log.trimmed_voxels} voxels that could not be tied down")
    if log.uncovered_cells:
        notes.append(f"{log.uncovered_cells} cells could not be covered by the inventory")
    if not result.stable:
        failing = result.report.failing if result.report is not None else ()
        notes.append(f"still unstable after {log.repairs} repairs and {log.regenerations} "
                     f"regenerations ({len(failing)} failing bricks)")
    return tuple(notes)


def _candidate(prompt: str, seed: int, spec: PromptSpec, result: BuildResult,
               params: ProceduralParams, name: str, wall_time: float,
               voxels: int) -> Candidate:
    log = result.log
    report = result.report
    metrics: dict[str, float] = {
        "voxels": float(voxels), "added_voxels": float(log.added_voxels),
        "trimmed_voxels": float(log.trimmed_voxels),
        "stability_checks": float(log.stability_checks),
    }
    if report is not None and report.scores:
        metrics["min_stability_score"] = float(min(report.scores))
    return Candidate(
        prompt=prompt,
        design=result.design,
        generator=name,
        generator_params=params.model_dump(),
        seed=seed,
        bricks_proposed=log.bricks_proposed,
        rejected=dict(log.rejected),
        rollbacks=log.repairs,
        regenerations=log.regenerations,
        wall_time_s=wall_time,
        stable=result.stable,
        confidence=spec.confidence,
        stop_reason=result.stop_reason,
        warnings=_warnings(spec, result),
        metrics=metrics,
    )
