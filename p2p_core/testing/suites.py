"""The conformance suite of every stage, by the stage names of :data:`p2p_core.registry.
GROUPS`: ``SUITES["sequencer"]`` is the class a ``p2p.sequencers`` plugin's tests subclass.
"""

from __future__ import annotations

from p2p_core.testing.conformance import StabilityConformance
from p2p_core.testing.design_stages import (
    GeneratorConformance,
    RankerConformance,
    RepairerConformance,
    SequencerConformance,
)
from p2p_core.testing.renderers import RendererConformance
from p2p_core.testing.robot_stages import (
    AllocatorConformance,
    MotionPlannerConformance,
    RecoveryConformance,
    RobotBackendConformance,
    SchedulerConformance,
)
from p2p_core.testing.trainers import TrainerConformance

SUITES: dict[str, type] = {
    "generator": GeneratorConformance,
    "ranker": RankerConformance,
    "stability": StabilityConformance,
    "repairer": RepairerConformance,
    "sequencer": SequencerConformance,
    "allocator": AllocatorConformance,
    "motion_planner": MotionPlannerConformance,
    "scheduler": SchedulerConformance,
    "robot": RobotBackendConformance,
    "renderer": RendererConformance,
    "recovery": RecoveryConformance,
    "trainer": TrainerConformance,
}

__all__ = [
    "SUITES", "AllocatorConformance", "GeneratorConformance", "MotionPlannerConformance",
    "RankerConformance", "RecoveryConformance", "RendererConformance", "RepairerConformance",
    "RobotBackendConformance", "SchedulerConformance", "SequencerConformance",
    "StabilityConformance", "TrainerConformance",
]
