"""Plans for the twin tests, made once per process (planning is the slow part)."""

from __future__ import annotations

from functools import lru_cache

from p2p_core.artifacts import MotionPlan, TaskPlan, TemporalPlanGraph
from p2p_core.artifacts.execution import Detection, RecoveryAction
from p2p_core.bricks import Brick, BrickDesign
from p2p_core.config import P2PConfig
from p2p_core.formats import load_design
from p2p_core.robotics.allocation import file_order_sequence
from p2p_flows.cli.commands.plan import planning_config
from p2p_flows.stages import Stages
from p2p_plugins.alloc_milp import MilpAllocator
from p2p_plugins.motion_ompl import RRTConnectPlanner
from p2p_plugins.robot_pybullet import PybulletBackend
from p2p_plugins.sched_tpg import TpgScheduler

from p2p_test_support import structure_path


@lru_cache(maxsize=1)
def backend() -> PybulletBackend:
    return PybulletBackend()


def two_towers() -> BrickDesign:
    """Two small stacks a few studs apart: both arms place, and can work at once."""
    return BrickDesign(bricks=(
        Brick(h=2, w=4, x=0, y=0, z=0), Brick(h=2, w=4, x=0, y=8, z=0),
        Brick(h=2, w=4, x=0, y=0, z=1), Brick(h=2, w=4, x=0, y=8, z=1),
    ))


@lru_cache(maxsize=4)
def small_plan(name: str) -> tuple[BrickDesign, TaskPlan, MotionPlan, TemporalPlanGraph]:
    """``tower`` (apexmr_tower, 5 bricks, one stack) or ``two_towers``: file order, the
    MILP allocator, RRT-Connect and the TPG, all with default settings and seed 0."""
    design = (load_design(structure_path("apexmr_tower")).design if name == "tower"
              else two_towers())
    plan = MilpAllocator().allocate(design, file_order_sequence(design))
    world = backend().world(design)
    motion = RRTConnectPlanner().plan(design, plan, world, 0)
    tpg = TpgScheduler().build(plan, motion, world)
    assert motion.found and tpg.found, (motion.failure, tpg.reason)
    return design, plan, motion, tpg


@lru_cache(maxsize=4)
def full_plan(structure: str) -> tuple[BrickDesign, MotionPlan | None, TemporalPlanGraph | None,
                                       str]:
    """A shared structure through the default planning stages (as ``p2p plan`` runs them);
    the reason when a stage finds no plan."""
    design = load_design(structure_path(structure)).design
    stages = Stages(planning_config(P2PConfig(), None))
    sequence = stages.sequence(design)
    if not sequence.found:
        return design, None, None, f"no sequence: {sequence.reason}"
    plan = stages.allocate(design, sequence)
    if not plan.feasible:
        return design, None, None, f"allocation infeasible: {plan.reason}"
    moved = stages.move(design, sequence, plan)
    plan, motion = moved.plan, moved.motion
    if not motion.found:
        return design, motion, None, f"no motion plan: {motion.failure}"
    tpg = stages.schedule(plan, motion)
    return design, motion, tpg, "" if tpg.found else f"no TPG: {tpg.reason}"


class GiveUp:
    """A recovery that never fixes anything (the run must then fail)."""

    name = "give-up"

    def recover(self, detection: Detection, seed: int) -> RecoveryAction:
        return RecoveryAction(fixed=False, delay_s=1.0, by=self.name)
