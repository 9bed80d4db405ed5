"""The artifacts a simulation needs, from what ``p2p plan --out DIR`` (or a run) wrote.

PLAN may be the folder (its ``summary.json`` names the files by role; without one,
``motion.json`` and ``tpg.json`` are looked for), the ``summary.json`` itself, or the motion
plan or TPG file (the other one is found in the same folder). In a prompt run the best
candidate's files (``c<best>-motion``) are taken. The design is the one the motion plan
carries, else the folder's design file.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from p2p_core.artifacts import MotionPlan, RunSummary, TemporalPlanGraph, load_artifact
from p2p_core.bricks import BrickDesign
from p2p_core.errors import InputError
from p2p_core.run_folder import RunFiles


@dataclass(frozen=True)
class PlanFiles:
    folder: Path
    design: BrickDesign
    motion: MotionPlan
    tpg: TemporalPlanGraph
    summary: RunSummary | None


def read_plan(path: Path) -> PlanFiles:
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    if path.is_dir():
        return _complete(RunFiles.read(path))
    artifact = load_artifact(path)
    if isinstance(artifact, RunSummary):
        return _complete(RunFiles(path.parent, artifact))
    files = RunFiles.read(path.parent)
    if isinstance(artifact, MotionPlan):
        return _complete(files, motion=artifact)
    if isinstance(artifact, TemporalPlanGraph):
        return _complete(files, tpg=artifact)
    raise InputError(f"{path}: a {type(artifact).__name__} is not a plan; give the folder of "
                     "`p2p plan --out DIR`, its summary.json, motion.json or tpg.json")


def _complete(files: RunFiles, motion: MotionPlan | None = None,
              tpg: TemporalPlanGraph | None = None) -> PlanFiles:
    """The plan of the folder's best candidate (a prompt run's ``c<best>-motion``), the
    artifacts given instead of their files."""
    motion = motion or files.require("motion", MotionPlan)
    tpg = tpg or files.require("tpg", TemporalPlanGraph)
    design = motion.design
    if design is None:
        design = files.require("design", BrickDesign)
    return PlanFiles(files.root, design, motion, tpg, files.summary)
