"""Shared cases for the motion tests: small designs, their task plans, worlds (cached per
process: building them is the slow part)."""

from __future__ import annotations

from functools import lru_cache

from p2p_core.artifacts import MotionPlan, TaskPlan, TemporalPlanGraph
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.formats import load_design
from p2p_core.robotics.allocation import file_order_sequence
from p2p_plugins.alloc_milp import MilpAllocator
from p2p_plugins.motion_ompl import RRTConnectPlanner
from p2p_plugins.robot_pybullet import PybulletBackend, PybulletParams
from p2p_plugins.sched_tpg import TpgScheduler

from p2p_test_support import structure_path


@lru_cache(maxsize=1)
def backend() -> PybulletBackend:
    return PybulletBackend()


@lru_cache(maxsize=1)
def strict_backend() -> PybulletBackend:
    """Zero margins: any contact that is not an allowed one is a collision."""
    return PybulletBackend(PybulletParams(scene_margin_m=0.0, arm_margin_m=0.0))


def tower() -> BrickDesign:
    return load_design(structure_path("apexmr_tower")).design


def two_towers() -> BrickDesign:
    """Two small stacks a few studs apart: both arms place, and can work at once."""
    return BrickDesign(bricks=(
        Brick(h=2, w=4, x=0, y=0, z=0), Brick(h=2, w=4, x=0, y=8, z=0),
        Brick(h=2, w=4, x=0, y=0, z=1), Brick(h=2, w=4, x=0, y=8, z=1),
    ))


def roofed() -> BrickDesign:
    """Brick 1 must go under a fixed 'roof' already on the structure: no tool can press it
    down from above without hitting the roof."""
    return BrickDesign(bricks=(
        Brick(h=2, w=4, x=6, y=0, z=0),
        Brick(h=2, w=4, x=0, y=0, z=0),
        Brick(h=2, w=2, x=0, y=1, z=2, fixed=True),
    ))


def task_plan(design: BrickDesign) -> TaskPlan:
    return MilpAllocator().allocate(design, file_order_sequence(design))


@lru_cache(maxsize=4)
def _planned(name: str, seed: int) -> tuple[BrickDesign, TaskPlan, MotionPlan]:
    design = {"tower": tower, "two_towers": two_towers}[name]()
    plan = task_plan(design)
    motion = RRTConnectPlanner().plan(design, plan, backend().world(design), seed)
    return design, plan, motion


def planned(name: str, seed: int = 0) -> tuple[BrickDesign, TaskPlan, MotionPlan]:
    return _planned(name, seed)


@lru_cache(maxsize=4)
def scheduled(name: str) -> TemporalPlanGraph:
    design, plan, motion = planned(name)
    return TpgScheduler().build(plan, motion, backend().world(design))


def plan_content(motion: MotionPlan) -> list[dict[str, object]]:
    """Every segment of the plan, all but the time planning it took."""
    return [s.model_dump(exclude={"planning_time_s"}) for s in motion.segments]
