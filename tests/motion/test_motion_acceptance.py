"""Acceptance: published designs through the default planning stages, as `p2p plan` runs them,
and the independent sweep of the scheduled execution at 10 ms in a zero-margin world."""

from __future__ import annotations

import pytest
from motion_cases import strict_backend

from p2p_core.config import P2PConfig
from p2p_core.formats import load_design
from p2p_core.tpg.verify import verify_execution
from p2p_flows.cli.commands.plan import planning_config
from p2p_flows.stages import Stages

from p2p_test_support import structure_path

pytestmark = pytest.mark.slow  # a full plan of a design: a few seconds each


@pytest.mark.parametrize("structure", ["apexmr_faucet_pedestal", "apexmr_vessel",
                                       "apexmr_fish_high_pedestal"])
def test_a_published_design_plans_and_its_schedule_checks_out(structure: str) -> None:
    design = load_design(structure_path(structure)).design
    stages = Stages(planning_config(P2PConfig(), None))
    sequence = stages.sequence(design)
    assert sequence.found, sequence.reason
    plan = stages.allocate(design, sequence)
    assert plan.feasible, plan.reason
    moved = stages.move(design, sequence, plan)  # re-allocated where motion planning fails
    plan, motion = moved.plan, moved.motion
    assert motion.found, motion.failure
    assert len(plan.avoided) == moved.reallocations
    tpg = stages.schedule(plan, motion)
    assert tpg.found, tpg.reason
    world = strict_backend().world(design)
    report = verify_execution(plan, motion, tpg, world, dt_s=0.01)
    assert report.ok, report.summary()
    assert tpg.makespan_tpg_s < motion.sequential_makespan_s


def test_the_probe_reports_every_failing_skill_of_a_plan() -> None:
    from p2p_plugins.motion_ompl import RRTConnectPlanner

    design = load_design(structure_path("apexmr_faucet_pedestal")).design
    stages = Stages(planning_config(P2PConfig(), None))
    plan = stages.allocate(design, stages.sequence(design))
    world = stages.plugin("robot").world(design)
    motion = RRTConnectPlanner().plan(design, plan, world, 0)
    assert not motion.found and len(motion.failures) >= 2
    first = motion.failures[0]
    assert (first.step, first.skill, first.message) == (motion.failed_step, motion.failed_skill,
                                                        motion.failure)
    assert len({f.skill for f in motion.failures}) == len(motion.failures)
    assert not motion.segments  # the probe plans no motion
