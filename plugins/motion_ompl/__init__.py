"""``p2p.motion_planners`` plugin ``rrtconnect``: the sequential motion plan of a task plan.

One arm moves at a time; each move between skill waypoints is planned in joint space in the
injected collision world: straight when that is collision-free, else OMPL RRT-Connect with
path simplification; timed under the arm's joint velocity and acceleration limits (closed
form for straight moves, toppra for planned paths). See :mod:`.sequential` and
``docs/motion.md``.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from p2p_core.artifacts import MotionPlan, TaskPlan
from p2p_core.bricks import BrickDesign
from p2p_core.errors import StageError
from p2p_core.memo import BoundedMemo
from p2p_core.protocols import PlannerWorld
from p2p_core.robotics.cell import Workcell, resolve_cell
from p2p_core.robotics.spatial import Array
from p2p_plugins.motion_ompl.parts import plan_in_parts
from p2p_plugins.motion_ompl.sequential import SequentialPlanner, Settings

MAX_TOOL_MOVES = 20_000  # kept inverse-kinematics answers per cell


class RRTConnectParams(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    velocity_scale: float = Field(default=0.5, gt=0, le=1, description="fraction of the "
                                  "URDF joint velocity limits for free moves")
    contact_speed_scale: float = Field(default=0.2, gt=0, le=1, description="fraction of "
                                       "the velocity limits between a skill's waypoints")
    acceleration_per_velocity: float = Field(default=2.0, gt=0, description="acceleration "
                                             "limit per joint = this x its velocity limit, "
                                             "1/s (URDF has no acceleration limits)")
    detect_error_s: float = Field(default=0.3, ge=0, description="knob-offset check")
    detect_pick_s: float = Field(default=0.3, ge=0, description="brick-in-hand check")
    detect_place_s: float = Field(default=0.3, ge=0, description="brick-released check")
    detect_anomaly_s: float = Field(default=0.5, ge=0, description="third-view check")
    sample_spacing_m: float = Field(default=0.008, gt=0, description="largest displacement "
                                    "of any point of the arm between two trajectory samples")
    rrt_time_limit_s: float = Field(default=2.0, gt=0, description="per RRT-Connect query")
    total_time_limit_s: float = Field(default=120.0, gt=0, description="whole plan")
    rrt_range_rad: float = Field(default=0.6, gt=0, description="RRT-Connect step length")
    simplify: Literal["rope", "max"] = Field(
        default="rope", description="path simplification: rope (OMPL's reduceVertices then "
        "ropeShortcutPath) or max (simplifyMax: paths about 1 % shorter for 3-4x the time)")
    timing: str = Field(default="auto", pattern="^(auto|toppra)$", description="auto: "
                        "closed form for straight moves, toppra for planned paths; toppra: "
                        "toppra for every free move")
    probe_first: bool = Field(default=True, description="first check every skill's "
                              "waypoints and contact moves without planning free moves: a "
                              "failing skill is reported in a fraction of the time")
    parts: int = Field(default=2, ge=1, description="the plan is planned in this many "
                       "parts of consecutive skill calls, each from the state the calls "
                       "before it leave, with its own path library and RRT-Connect seeds")
    workers: int = Field(default=2, ge=1, description="processes that plan the parts side "
                         "by side (the plan is the same for any number)")


class RRTConnectPlanner:
    """Implements :class:`p2p_core.protocols.MotionPlanner`."""

    name = "rrtconnect"
    Params = RRTConnectParams

    def __init__(self, params: RRTConnectParams | None = None):
        self.params = params or RRTConnectParams()
        # Inverse-kinematics answers for tool moves (back-offs, exits, clear poses), per
        # cell: a pure function of the kinematics, asked again by every re-allocation's
        # probe and plan.
        self._moves: dict[str, BoundedMemo[tuple[int, bytes, bytes], Array | None]] = {}

    def settings(self) -> Settings:
        p = self.params
        return Settings(
            velocity_scale=p.velocity_scale, contact_speed_scale=p.contact_speed_scale,
            acceleration_per_velocity=p.acceleration_per_velocity,
            dwell_s={"detect_error": p.detect_error_s, "detect_pick": p.detect_pick_s,
                     "detect_place": p.detect_place_s, "detect_anomaly": p.detect_anomaly_s,
                     "wait": 0.0},
            sample_spacing_m=p.sample_spacing_m, rrt_time_limit_s=p.rrt_time_limit_s,
            total_time_limit_s=p.total_time_limit_s, rrt_range_rad=p.rrt_range_rad,
            simplify=p.simplify, timing=p.timing,
        )

    def plan(self, design: BrickDesign, task_plan: TaskPlan, world: PlannerWorld,
             seed: int, *, workcell: Workcell | None = None) -> MotionPlan:
        """The motion plan in ``workcell`` (the run's), else in the task plan's cell."""
        began = time.perf_counter()
        if not task_plan.feasible:
            return MotionPlan(found=False, planner=self.name, seed=seed, design=design,
                              failure=f"the task plan is infeasible: {task_plan.reason}",
                              time_s=time.perf_counter() - began)
        cell = workcell if workcell is not None else _cell_of(task_plan)
        if task_plan.cell and task_plan.cell != cell.name:
            raise StageError(f"the task plan was allocated in cell {task_plan.cell!r} but the "
                             f"run's workcell is {cell.name!r}", stage="motion",
                             plugin=self.name)
        if world.name != cell.name:
            raise StageError(f"the collision world models cell {world.name!r} but the task "
                             f"plan is for cell {cell.name!r}", stage="motion",
                             plugin=self.name)
        settings = self.settings()
        moves = self._tool_moves(cell)
        if self.params.probe_first:
            probe = SequentialPlanner(world, task_plan, design, cell,
                                      replace(settings, probe=True), seed, self.name,
                                      moves).run()
            if not probe.found:
                return probe.model_copy(update={"time_s": time.perf_counter() - began})
        result = plan_in_parts(
            lambda: SequentialPlanner(world, task_plan, design, cell, settings, seed,
                                      self.name, moves, began),
            self.params.parts, self.params.workers)
        return result.model_copy(update={"time_s": time.perf_counter() - began})

    def _tool_moves(self, cell: Workcell) -> BoundedMemo[tuple[int, bytes, bytes], Array | None]:
        key = f"{cell.name}|{cell.path}"
        if key not in self._moves:
            self._moves[key] = BoundedMemo(MAX_TOOL_MOVES)
        return self._moves[key]


def _cell_of(task_plan: TaskPlan) -> Workcell:
    """The task plan's cell, where none is handed in: its recorded file when it still exists,
    else by name."""
    if task_plan.cell_file and Path(task_plan.cell_file).exists():
        return Workcell.load(task_plan.cell_file)
    return Workcell.load(resolve_cell(task_plan.cell or None))


__all__ = ["RRTConnectParams", "RRTConnectPlanner"]
