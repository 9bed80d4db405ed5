"""One Prefect task per stage. Each only calls :class:`p2p_flows.stages.Stages`.

Cache keys come from the stage, the task's inputs (artifacts as JSON), the effective config
and the code version, so a rerun with the same inputs reuses every finished stage, and a
change of input, config or code recomputes it. Results are persisted as tagged JSON
(cache_serializer.py), never pickle, and a stored entry is vetted before Prefect reads it
(cache_index.py): a tampered one is a cache miss with a warning.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from prefect import task
from prefect.cache_policies import CacheKeyFnPolicy
from prefect.context import TaskRunContext
from pydantic import BaseModel

from p2p_core.artifacts import (
    AssemblySequence,
    Candidate,
    ExecutionReport,
    MotionPlan,
    Ranking,
    RepairReport,
    StabilityReport,
    TaskPlan,
    TemporalPlanGraph,
)
from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.bricks import BrickDesign
from p2p_core.stage_table import STAGES
from p2p_flows.cache_index import VettedCacheIndex
from p2p_flows.cache_serializer import ArtifactJSONSerializer
from p2p_flows.stages import Stages
from p2p_flows.versioning import code_version


def _jsonable(value: Any) -> Any:
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


# task -> the stages whose plugins' code it runs: its own and those it uses (stage table)
TASK_STAGES = {spec.task: (spec.name, *spec.uses)
               for spec in STAGES if spec.task is not None and spec.configured}


def _stage_code(stages: Stages, task_name: str) -> list[str]:
    versions = []
    for stage in TASK_STAGES.get(task_name, ()):
        if stages.enabled(stage):
            versions.append(code_version(type(stages.plugin(stage)).__module__))
    return versions or [code_version()]


def stage_cache_key(context: TaskRunContext, parameters: dict[str, Any]) -> str:
    stages: Stages = parameters["stages"]
    payload = {k: _jsonable(v) for k, v in sorted(parameters.items()) if k != "stages"}
    name = context.task.name
    text = json.dumps(
        [name, stages.config.fingerprint(), _stage_code(stages, name), payload],
        sort_keys=True, default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()


# With key_storage set, Prefect keeps each entry's record apart from its result, where the
# index vets it first (the record names the serializer Prefect loads the result with).
STAGE_CACHE = CacheKeyFnPolicy(cache_key_fn=stage_cache_key, key_storage=VettedCacheIndex())


def _stage_task(name: str, retries: int = 0) -> Any:
    return task(
        name=name, cache_policy=STAGE_CACHE, persist_result=True,
        result_serializer=ArtifactJSONSerializer(), retries=retries, retry_delay_seconds=1,
    )


def named(stage_task: Any, label: str) -> Any:
    """``stage_task`` whose runs are named for what they work on, so the Prefect UI tells
    them apart: ``named(sequence, "c5-")`` runs as ``sequence-c5``, ``named(generate,
    "head-3")`` as ``generate-head-3`` (Prefect's own names are ``sequence-a41``). The task
    and its cache keys stay the same; an empty label leaves the task as it is."""
    label = label.strip("-")
    if not label:
        return stage_task
    return stage_task.with_options(task_run_name=f"{stage_task.name}-{label}")


@_stage_task("generate")
def generate(stages: Stages, prompt: str, seed: int) -> Candidate:
    return stages.generate(prompt, seed)


@_stage_task("render")
def render(stages: Stages, design: BrickDesign, scores: tuple[float, ...] | None = None) -> bytes:
    return stages.render(design, scores)


@_stage_task("rank")
def rank(stages: Stages, prompt: str, candidates: list[Candidate]) -> Ranking:
    return stages.rank(prompt, candidates)


@_stage_task("verify")
def verify(stages: Stages, design: BrickDesign) -> StabilityReport:
    return stages.verify(design)


@_stage_task("sequence")
def sequence(stages: Stages, design: BrickDesign,
             given: AssemblySequence | None = None) -> AssemblySequence:
    return stages.sequence(design, given)


@_stage_task("repair")
def repair(stages: Stages, design: BrickDesign) -> RepairReport:
    return stages.repair(design)


@_stage_task("allocate")
def allocate(stages: Stages, design: BrickDesign, seq: AssemblySequence,
             avoid: tuple[AvoidedChoice, ...] = ()) -> TaskPlan:
    return stages.allocate(design, seq, avoid)


@_stage_task("plan-motion")
def plan_motion(stages: Stages, design: BrickDesign, task_plan: TaskPlan) -> MotionPlan:
    return stages.plan_motion(design, task_plan)


@_stage_task("schedule")
def schedule(stages: Stages, task_plan: TaskPlan, motion_plan: MotionPlan) -> TemporalPlanGraph:
    return stages.schedule(task_plan, motion_plan)


@_stage_task("simulate")
def simulate(
    stages: Stages, design: BrickDesign, motion_plan: MotionPlan, tpg: TemporalPlanGraph
) -> ExecutionReport:
    return stages.execute(design, motion_plan, tpg)
