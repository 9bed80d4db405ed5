"""The temporal plan graph: both arms' timed nodes, the edges that order them, the schedule.

Node ``k`` of an arm is a configuration on its trajectory (sample ``sample`` of motion
segment ``segment``); the arm reaches it at ``start_s`` in the schedule (``seq_s`` in the
sequential plan). Type-1 edges join consecutive nodes of one arm; a type-2 edge ``src ->
dst`` joins nodes of different arms: the arm of ``dst`` may reach ``dst`` only once the arm
of ``src`` has reached ``src``.

Execution: segment ``k`` of the motion plan starts at ``segment_start_s[k]`` and then runs
its trajectory without stopping (arms wait only where they are at rest, between segments).
Segments replaced by shortcuts and skipped home visits are in ``replaced``; they take the
place of the motion plan's segments with the same ``index``.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifact import Artifact
from p2p_core.artifacts.motion import MotionSegment


class TPGNode(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    id: int
    arm: int
    skill: int = Field(description="SkillCall id")
    duration_s: float = Field(ge=0, description="time to the arm's next node")
    start_s: float = Field(default=0.0, ge=0, description="arrival in the schedule")
    segment: int = Field(default=0, description="motion segment index")
    sample: int = Field(default=0, description="sample of that segment's trajectory")
    seq_s: float = Field(default=0.0, ge=0, description="arrival in the sequential plan")


class TPGEdge(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    src: int
    dst: int
    type: Literal[1, 2]
    reason: str = ""


class TemporalPlanGraph(Artifact):
    kind: Literal["TemporalPlanGraph"] = "TemporalPlanGraph"
    nodes: tuple[TPGNode, ...] = ()
    edges: tuple[TPGEdge, ...] = ()
    makespan_sequential_s: float = 0.0
    makespan_tpg_s: float = 0.0
    waiting_s: tuple[float, ...] = Field(default=(), description="per arm, in the schedule")
    busy_s: tuple[float, ...] = Field(default=(), description="per arm: moving or sensing")
    time_s: float = Field(default=0.0, ge=0)
    found: bool = True
    reason: str = ""
    scheduler: str = ""
    segment_start_s: tuple[float, ...] = ()
    replaced: tuple[MotionSegment, ...] = ()
    margin_m: float = Field(default=0.0, description="arm-to-arm distance the graph keeps "
                            "between nodes of the two arms that may run at the same time")
    n_task_edges: int = Field(default=0, description="type-2 edges from task dependencies, "
                              "before the transitive reduction")
    n_collision_edges: int = Field(default=0, description="type-2 edges from collisions, "
                                   "before the reduction")
    n_edges_before_reduction: int = Field(default=0, description="type-2 edges before the "
                                          "reduction (the graph keeps those in edges)")
    pair_checks: int = 0
    shortcuts: int = 0
    shortcut_saved_s: float = 0.0
    home_visits: int = Field(default=0, description="transits home followed by only dwells "
                             "and the arm's next transit")
    homes_skipped: int = Field(default=0, description="home visits the arm goes past, "
                               "straight to its next skill (their segments are in replaced)")
    home_skip_saved_s: float = Field(default=0.0, description="busy time the skipped homes "
                                     "save, both arms together")
    acyclic: bool = True
    critical_path: tuple[int, ...] = Field(default=(), description="node ids, last first")
