"""The ``mesh`` generator: a mesh file becomes a stable brick design.

The prompt is the mesh file's path, unless ``params.mesh_path`` names it. The mesh is
oriented (``up_axis``), scaled to fit the world, voxelized solid or as a hollow shell, then
legolized and repaired by the same core code as the procedural generator. The candidate's
``metrics`` report how well the bricks match the shape:

* ``voxel_iou``: the design's cells against the mesh's voxels at world resolution (what
  legolization and repair changed: trimmed scraps, added supports);
* ``fine_iou``: the design against the mesh voxelized three times finer per axis (this also
  counts what the 20^3 resolution cannot show).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field

from p2p_core.artifacts import Candidate
from p2p_core.errors import InputError, StageError
from p2p_core.generation.build import BuildResult, RepairBudget, build_design
from p2p_core.generation.voxels import BoolGrid, voxel_iou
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
from p2p_plugins.gen_mesh.voxelize import fine_iou, voxelize


class MeshParams(LayoutBuildabilityParams):

    mesh_path: str | None = Field(default=None, description="mesh file; else the prompt")
    fill: Literal["solid", "hollow"] = "solid"
    up_axis: Literal["auto", "x", "y", "z"] = Field(
        default="auto", description="the mesh's up axis; auto: y for glTF/GLB, else z")
    cubic_cells: bool = Field(default=False, description="cubic voxels like BrickGPT's data "
                              "set, instead of the real 8 x 8 x 9.6 mm brick cell")
    size: int | None = Field(default=None, ge=2, description="largest extent in cells "
                             "(studs or layers); default: as large as the world allows")
    color: int | None = Field(default=None, ge=0, description="LDraw colour of every brick")
    connect_rounds: int = Field(default=6, ge=0)
    stability_checks: int = Field(default=3, ge=1)
    layouts: int = Field(default=3, ge=1)


class MeshGenerator:
    name = "mesh"
    Params = MeshParams
    HEAD_EXECUTOR = "process"  # voxelizing and tiling are CPU-bound Python

    def __init__(self, params: MeshParams | None = None):
        self.params = params or MeshParams()

    def generate(self, prompt: str, seed: int, constraints: GenerationConstraints) -> Candidate:
        started = time.perf_counter()
        path = Path((self.params.mesh_path or prompt).strip()).expanduser()
        if not str(path):
            raise InputError("no mesh file: give its path as the prompt or params.mesh_path")
        voxels = voxelize(path, constraints.world, fill=self.params.fill,
                          up=self.params.up_axis, cubic=self.params.cubic_cells,
                          size=self.params.size)
        if not voxels.grid.any():
            raise InputError(f"{path}: the mesh gives no voxels in the world")
        p = self.params
        variants = legs_under_low_spans(voxels.grid, p, constraints)

        def build(grid: BoolGrid, layout_seed: np.random.SeedSequence,
                  meta: dict[str, Any]) -> BuildResult:
            return build_design(
                grid, constraints, np.random.default_rng(layout_seed), color=p.color,
                budget=RepairBudget(p.connect_rounds, p.stability_checks, p.layouts),
                source=f"p2p mesh generator: {path.name}", meta=meta)

        result, repair, which = first_buildable_layout(
            build, [grid for grid, _ in variants], np.random.SeedSequence(seed),
            p.buildability_layouts, p, constraints, seed,
            search_seconds() + p.buildability_budget_s,
            f"{self.name}-buildability", {"mesh": str(path), "fill": p.fill, "seed": seed})
        legs = variants[which][1]
        design = repair.design if repair is not None and repair.buildable else result.design
        problems = design_problems(design, constraints.inventory, constraints.world)
        if problems:
            raise StageError(problems[0], stage="generator", plugin=self.name, item=str(path))
        log = result.log
        iou = voxel_iou(result.voxels, voxels.grid)
        warnings = []
        if log.added_voxels or log.trimmed_voxels:
            warnings.append(f"repairs added {log.added_voxels} and left out "
                            f"{log.trimmed_voxels} voxels of the mesh's shape")
        if not result.stable:
            warnings.append(f"still unstable after {log.repairs} repairs")
        candidate = Candidate(
            prompt=prompt, design=result.design, generator=self.name,
            generator_params=p.model_dump(), seed=seed,
            bricks_proposed=log.bricks_proposed, rejected=dict(log.rejected),
            rollbacks=log.repairs, regenerations=log.regenerations,
            wall_time_s=time.perf_counter() - started, stable=result.stable,
            confidence=iou, stop_reason=result.stop_reason, warnings=tuple(warnings),
            metrics={"voxel_iou": iou, "fine_iou": fine_iou(result.voxels, voxels.fine_points),
                     "mesh_voxels": float(voxels.grid.sum()),
                     "design_voxels": float(result.voxels.sum()),
                     "studs_per_mesh_unit": voxels.studs_per_unit,
                     "faces": float(voxels.faces), "added_voxels": float(log.added_voxels),
                     "trimmed_voxels": float(log.trimmed_voxels)},
        )
        candidate = with_legs_noted(candidate, legs)
        return with_build_order(candidate, repair) if repair is not None else candidate
