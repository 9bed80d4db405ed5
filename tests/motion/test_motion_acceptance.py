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
    # the allocation's price on approaches from below foresaw what motion planning refused
    assert moved.reallocations == 0
    tpg = stages.schedule(plan, motion)
    assert tpg.found, tpg.reason
    world = strict_backend().world(design)
    report = verify_execution(plan, motion, tpg, world, dt_s=0.01)
    assert report.ok, report.summary()
    assert tpg.makespan_tpg_s < motion.sequential_makespan_s
    assert tpg.homes_skipped > 0  # and the check above holds with them


def test_the_probe_reports_every_failing_skill_of_a_plan() -> None:
    from p2p_core.config import load_config
    from p2p_plugins.motion_ompl import RRTConnectPlanner

    design = load_design(structure_path("apexmr_faucet_pedestal")).design
    # unpriced approaches from below: the faucet's first allocation then fails in motion
    unpriced = load_config(None, overrides=["allocator.params.approach_penalty=0"])
    stages = Stages(planning_config(unpriced, None))
    plan = stages.allocate(design, stages.sequence(design))
    world = stages.plugin("robot").world(design)
    motion = RRTConnectPlanner().plan(design, plan, world, 0)
    assert not motion.found and len(motion.failures) >= 2
    first = motion.failures[0]
    assert (first.step, first.skill, first.message) == (motion.failed_step, motion.failed_skill,
                                                        motion.failure)
    assert len({f.skill for f in motion.failures}) == len(motion.failures)
    assert not motion.segments  # the probe plans no motion


class _BlockedOnceHolding:
    """The world, except that the first straight move of an arm holding a brick is blocked:
    a pick that fails after its brick is already in the tool."""

    def __init__(self, world: object):
        self.inner, self.failed = world, False

    def __getattr__(self, name: str) -> object:
        return getattr(self.inner, name)

    def valid_motion(self, arm: int, q0: object, q1: object,
                     others: bool = True) -> tuple[bool, float]:
        if not self.failed and self.inner.scene.held[arm] is not None:  # type: ignore[attr-defined]
            self.failed = True
            return False, 0.5
        return self.inner.valid_motion(arm, q0, q1, others)  # type: ignore[attr-defined]


def test_the_probe_refills_a_station_whose_pick_failed_after_the_attach() -> None:
    from p2p_core.config import load_config
    from p2p_plugins.motion_ompl import RRTConnectPlanner

    design = load_design(structure_path("apexmr_tower")).design
    stages = Stages(planning_config(load_config(
        None, overrides=["allocator.params.supply_mode=stations"]), 0))
    plan = stages.allocate(design, stages.sequence(design))
    assert plan.feasible, plan.reason
    picks = sorted((c for c in plan.skills if c.skill == "pick"), key=lambda c: c.id)
    first = picks[0]
    assert plan.supply[first.supply].station
    assert any(c.supply == first.supply for c in picks[1:]), "the slot is picked again"
    world = _BlockedOnceHolding(stages.plugin("robot").world(design))
    motion = RRTConnectPlanner().plan(design, plan, world, 0)  # type: ignore[arg-type]
    # the probe carries on past the failed pick; the later picks of that slot find a brick
    # there (without the refill the next attach of that slot had no box to take)
    assert not motion.found
    assert [(f.skill, f.status) for f in motion.failures] == [(first.id, "failed")]
