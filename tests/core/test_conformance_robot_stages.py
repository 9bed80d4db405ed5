"""The built-in allocator, motion planner, scheduler, robot backends and recovery pass their
stage's conformance suite, as an outside plugin's tests would run it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from p2p_core import registry
from p2p_core.testing.robot_stages import (
    AllocatorConformance,
    MotionPlannerConformance,
    RecoveryConformance,
    RobotBackendConformance,
    SchedulerConformance,
)


@pytest.fixture(scope="module")
def robot() -> Any:
    return registry.create("robot", "pybullet")


@pytest.fixture(scope="module")
def planner() -> Any:
    return registry.create("motion_planner", "rrtconnect")


@pytest.fixture(scope="module")
def scheduler() -> Any:
    return registry.create("scheduler", "tpg")


class TestMilpAllocator(AllocatorConformance):
    @pytest.fixture
    def allocator(self) -> Any:
        return registry.create("allocator", "milp")


class TestRRTConnectPlanner(MotionPlannerConformance):
    pass  # planner and robot: the module's fixtures


class TestTpgScheduler(SchedulerConformance):
    pass


class TestPybulletBackend(RobotBackendConformance):
    pass


class TestTrajectoryExportBackend(RobotBackendConformance):
    @pytest.fixture
    def robot(self, tmp_path: Path) -> Any:
        return registry.create("robot", "trajectory-export",
                               {"out": str(tmp_path / "trajectories.json")})


class TestOperatorRecovery(RecoveryConformance):
    @pytest.fixture
    def recovery(self) -> Any:
        return registry.create("recovery", "operator")
