"""From one design to a robot plan: verify → sequence → allocate → motion → TPG → simulate.

Wiring only: each step is a stage task; the chain stops at the first stage whose typed
result says "no" (unstable, no sequence, infeasible, no path) and reports which and why.
A stage set to null in the config ends the chain there without failing it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from p2p_core.artifact import Artifact
from p2p_core.artifacts import AssemblySequence
from p2p_core.bricks import BrickDesign
from p2p_core.runs import RunFolder
from p2p_core.stage_table import CHAIN, StageSpec, spec
from p2p_flows import tasks
from p2p_flows.progress import Attempt, ended, started
from p2p_flows.stages import Stages


@dataclass
class ChainResult:
    design: BrickDesign
    artifacts: dict[str, Artifact] = field(default_factory=dict)
    times_s: dict[str, float] = field(default_factory=dict)
    failed_stage: str | None = None
    reason: str = ""

    @property
    def repaired(self) -> bool:
        """The design taken on is the repairer's, not the one given."""
        return bool(getattr(self.artifacts.get("repair"), "repaired", False))

    @property
    def stable(self) -> bool | None:
        report = self.artifacts.get("stability")
        return None if report is None else bool(getattr(report, "stable", False))

    @property
    def simulated(self) -> bool | None:
        report = self.artifacts.get("simulation")
        return None if report is None else bool(getattr(report, "success", False))

    @property
    def buildable(self) -> bool:
        """A sequence and a motion plan were found (the published 'robot-buildable')."""
        return self.failed_stage is None and "motion" in self.artifacts


def _verdict(stage: StageSpec, artifact: Any) -> str | None:
    """The reason this stage's result stops the chain, or None when it passed (the stage
    table says which stages' "no" ends the chain and how to read it)."""
    return stage.reason(artifact) if stage.ends_chain else None


def _move(stages: Stages, result: ChainResult, folder: RunFolder, prefix: str) -> Any:
    """The motion plan, re-allocating without each choice it fails on; the task plan kept
    (and its file) is the one the motions were planned for."""
    design = result.design
    sequence = result.artifacts["sequence"]
    moved = stages.move(
        design, sequence, result.artifacts["allocation"],
        allocate=lambda avoid: tasks.named(tasks.allocate, prefix)(stages, design, sequence,
                                                                   avoid),
        plan_motion=lambda plan: tasks.named(tasks.plan_motion, prefix)(stages, design, plan))
    if moved.plan is not result.artifacts["allocation"]:
        result.artifacts["allocation"] = moved.plan
        allocation = spec("allocator")
        folder.artifact(f"{prefix}{allocation.role}", moved.plan, f"{prefix}{allocation.file}")
    return moved.motion


def _repair(stages: Stages, result: ChainResult, folder: RunFolder, prefix: str,
            attempt: Attempt | None) -> str | None:
    """After a failed sequence: the repairer's design and order take over when it found one
    (the original stays in the run folder); the reason the chain stops otherwise."""
    started("repair", attempt)
    start = time.perf_counter()
    report = tasks.named(tasks.repair, prefix)(stages, result.design)
    result.times_s["repair"] = time.perf_counter() - start
    result.artifacts["repair"] = report
    folder.artifact(f"{prefix}repair", report, f"{prefix}repair.json")
    if not report.buildable:
        ended("repair", f"no edit made it buildable: {report.reason}",
              result.times_s["repair"], failed=True, attempt=attempt)
        return f"{result.reason}; repair: {report.reason}"
    folder.design(f"{prefix}repaired", report.design, f"{prefix}repaired")
    if stages.enabled("renderer"):  # the picture after the edits, beside the original's
        folder.binary(f"{prefix}repaired.png", f"{prefix}repaired.png",
                      tasks.named(tasks.render, f"{prefix}repaired-")(stages, report.design))
    folder.artifact(f"{prefix}sequence-original", result.artifacts["sequence"],
                    f"{prefix}sequence-original.json")  # why the design as given failed
    result.design = report.design
    result.artifacts["sequence"] = report.sequence
    folder.artifact(f"{prefix}sequence", report.sequence, f"{prefix}sequence.json")
    ended("repair", f"{len(report.edits)} edits, {report.bricks_changed} bricks changed",
          result.times_s["repair"], attempt=attempt)
    return None


def run_chain(stages: Stages, design: BrickDesign, folder: RunFolder, prefix: str,
              given: AssemblySequence | None = None,
              attempt: Attempt | None = None) -> ChainResult:
    """``given``: the order the generator checked while it made the design, replayed before
    any search; a design whose generator already tried to make it buildable and found no
    order (``given`` not found) is not repaired again. ``prefix`` names the files and the
    task runs ("c5-" makes ``c5-sequence.json`` and the task run ``sequence-c5``);
    ``attempt``: which candidate this is, for the progress display."""
    result = ChainResult(design=design)
    repair = stages.enabled("repairer") and (given is None or given.found)
    verify, sequence, allocate, schedule, simulate = (
        tasks.named(t, prefix) for t in (tasks.verify, tasks.sequence, tasks.allocate,
                                         tasks.schedule, tasks.simulate))
    calls = {
        "stability": lambda: verify(stages, result.design),
        "sequencer": lambda: sequence(stages, result.design, given),
        "allocator": lambda: allocate(stages, result.design, result.artifacts["sequence"]),
        "motion_planner": lambda: _move(stages, result, folder, prefix),
        "scheduler": lambda: schedule(stages, result.artifacts["allocation"],
                                      result.artifacts["motion"]),
        "robot": lambda: simulate(stages, result.design, result.artifacts["motion"],
                                  result.artifacts["tpg"]),
    }
    for row in CHAIN:
        if not stages.enabled(row.name):
            break
        stage = row.step
        started(stage, attempt)
        start = time.perf_counter()
        artifact = calls[row.name]()
        result.times_s[stage] = time.perf_counter() - start
        result.artifacts[stage] = artifact
        folder.artifact(f"{prefix}{row.role}", artifact, f"{prefix}{row.file}")
        reason = _verdict(row, artifact)
        ended(stage, reason or "ok", result.times_s[stage], failed=reason is not None,
              attempt=attempt)
        if reason is not None and stage == "sequence" and repair:
            result.reason = reason
            reason = _repair(stages, result, folder, prefix, attempt)
        if reason is not None:
            result.failed_stage, result.reason = stage, reason
            break
    return result
