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
from pydantic import Field

from p2p_core.artifacts import Candidate
from p2p_core.errors import StageError
from p2p_core.generation.build import BuildResult, RepairBudget, build_design
from p2p_core.generation.prompt import MAX_PROMPT_CHARS, PromptSpec, parse_prompt
from p2p_core.generation.shapes import draw
from p2p_core.generation.voxels import BoolGrid
from p2p_core.protocols import GenerationConstraints
from p2p_core.repair.buildability import (
    LayoutBuildabilityParams,
    first_buildable_layout,
    legs_under_low_spans,
    with_build_order,
    with_legs_noted,
)
from p2p_core.search_clock import search_seconds
from p2p_core.validation import design_problems


class ProceduralParams(LayoutBuildabilityParams):
    strict: bool = Field(default=False, description="an unknown object is an error, not a "
                         "warning with the nearest category")
    max_prompt_chars: int = Field(default=MAX_PROMPT_CHARS, ge=1)
    connect_rounds: int = Field(default=6, ge=0, description="connectivity repairs per layout")
    stability_checks: int = Field(default=3, ge=1, description="solver calls per layout")
    layouts: int = Field(default=3, ge=1, description="fresh layouts before giving up")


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
        variants = legs_under_low_spans(shape.voxels, self.params, constraints)
        meta = {"category": spec.category, "prompt_match": spec.match, "shape": shape.params,
                "seed": seed}
        result, repair, which = first_buildable_layout(
            lambda grid, layout_seed, layout_meta: self._build(grid, constraints, layout_seed,
                                                               spec, layout_meta),
            [grid for grid, _ in variants], build_seed, self.params.buildability_layouts,
            self.params, constraints, seed, search_seconds() + self.params.buildability_budget_s,
            f"{self.name}-buildability", meta)
        legs = variants[which][1]
        design = repair.design if repair is not None and repair.buildable else result.design
        problems = design_problems(design, constraints.inventory, constraints.world)
        if problems:  # the tiler only places inventory bricks in free cells: this is a bug
            raise StageError(problems[0], stage="generator", plugin=self.name, item=prompt)
        candidate = _candidate(prompt, seed, spec, result, self.params, self.name,
                               time.perf_counter() - started, int(shape.voxels.sum()))
        candidate = with_legs_noted(candidate, legs)
        return with_build_order(candidate, repair) if repair is not None else candidate

    def _build(self, voxels: BoolGrid, constraints: GenerationConstraints,
               layout_seed: np.random.SeedSequence, spec: PromptSpec,
               meta: dict[str, Any]) -> BuildResult:
        p = self.params
        return build_design(
            voxels, constraints, np.random.default_rng(layout_seed), color=spec.color,
            budget=RepairBudget(p.connect_rounds, p.stability_checks, p.layouts),
            source=f"p2p procedural generator: {spec.category}", meta=meta)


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
