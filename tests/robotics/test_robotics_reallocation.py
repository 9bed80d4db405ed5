"""Re-allocation after a motion failure: the failed skill's choice is left out, recorded in
the task plan, and the loop stops when there is nothing else to try."""

from __future__ import annotations

import pytest
from apexmr_sequences import apexmr_sequence

from p2p_core.artifacts import MotionPlan, TaskPlan
from p2p_core.artifacts.motion import SkillFailure
from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.formats import load_design
from p2p_core.robotics.allocation import AllocationOptions, allocate, check_plan
from p2p_core.robotics.allocation.avoid import avoided_choice, move_or_reallocate

from p2p_test_support import structure_path


@pytest.fixture(scope="module")
def faucet(cell):  # type: ignore[no-untyped-def]
    design = load_design(structure_path("apexmr_faucet_pedestal")).design
    sequence = apexmr_sequence("apexmr_faucet_pedestal", design)
    return design, sequence, allocate(design, sequence, cell)


def _failed_on(plan: TaskPlan, skill: str) -> MotionPlan:
    call = next(c for c in plan.skills if c.skill == skill)
    return MotionPlan(found=False, failed_step=call.step, failed_skill=call.id,
                      failed_status="invalid_goal",
                      failure=f"step {call.step}, skill {call.id} ({skill}): in collision")


def test_a_failed_support_is_handed_to_the_other_arm(faucet, cell) -> None:  # type: ignore[no-untyped-def]
    design, sequence, plan = faucet
    motion = _failed_on(plan, "support_bottom")
    choice = avoided_choice(plan, motion)
    assert choice is not None and choice.kind == "support"
    step = next(s for s in plan.steps if s.step == choice.step)
    assert choice.arm == step.support_arm and "in collision" in choice.reason

    again = allocate(design, sequence, cell, AllocationOptions(avoid=(choice,)))
    assert again.feasible and again.avoided == (choice,)
    moved = next(s for s in again.steps if s.step == choice.step)
    assert (moved.support_arm, moved.support_grasp) != (step.support_arm, step.support_grasp)
    assert check_plan(again, design, sequence, cell) == []


def test_a_place_blocked_by_the_supporting_arm_moves_that_support_first(faucet) -> None:  # type: ignore[no-untyped-def]
    _, _, plan = faucet
    supported = next(s for s in plan.steps if s.support_arm is not None)
    place = next(c for c in plan.skills if c.step == supported.step
                 and c.skill in ("place_down", "place_up"))
    failure = SkillFailure(step=place.step, skill=place.id, status="invalid_goal",
                           message="waypoint approach is in collision (too close: arm r2)",
                           blocked_by=supported.support_arm)
    motion = MotionPlan(found=False, failed_step=place.step, failed_skill=place.id,
                        failed_status="invalid_goal", failure=failure.message,
                        failures=(failure,))
    choice = avoided_choice(plan, motion)
    assert choice is not None and choice.kind == "support"
    assert (choice.arm, choice.step, choice.grasp) == (
        supported.support_arm, supported.step, supported.support_grasp)
    # once that support is left out, the place itself is next
    again = avoided_choice(plan.model_copy(update={"avoided": (choice,)}), motion)
    assert again is not None and again.kind == "place" and again.arm == place.arm
    # blocked by something else: the place, as before
    alone = motion.model_copy(update={"failures": (failure.model_copy(
        update={"blocked_by": None}),)})
    other = avoided_choice(plan, alone)
    assert other is not None and other.kind == "place"


def test_a_step_with_no_choice_left_is_infeasible_and_says_why(faucet, cell) -> None:  # type: ignore[no-untyped-def]
    design, sequence, _ = faucet
    both = tuple(AvoidedChoice(step=0, arm=arm, kind="place", reason=f"arm {arm} blocked")
                 for arm in (0, 1))
    again = allocate(design, sequence, cell, AllocationOptions(avoid=both))
    assert not again.feasible
    assert again.reason.startswith("step 0 (brick ")
    assert "no way left to place it" in again.reason and "2 of them for this step" in again.reason
    assert [a.reason for a in again.avoided] == ["arm 0 blocked", "arm 1 blocked"]


def test_the_loop_reallocates_until_the_motions_are_found(faucet) -> None:  # type: ignore[no-untyped-def]
    _, _, plan = faucet
    asked: list[tuple[AvoidedChoice, ...]] = []

    def move(p: TaskPlan) -> MotionPlan:
        return _failed_on(p, "support_bottom") if not p.avoided else MotionPlan(found=True)

    def reallocate(avoid: tuple[AvoidedChoice, ...]) -> TaskPlan:
        asked.append(avoid)
        return plan.model_copy(update={"avoided": avoid})

    result = move_or_reallocate(plan, move, reallocate, rounds=4)
    assert result.motion.found and result.reallocations == 1
    assert len(asked) == 1 and asked[0][0].kind == "support"
    assert result.plan.avoided == asked[0]


def test_the_loop_stops_when_the_allocator_repeats_a_choice_or_runs_out(faucet) -> None:  # type: ignore[no-untyped-def]
    _, _, plan = faucet
    calls = []

    def move(p: TaskPlan) -> MotionPlan:
        calls.append(p)
        return _failed_on(p, "support_bottom")

    # an allocator that ignores ``avoid`` (and does not record it) makes the same choice:
    # one re-allocation, then stop
    ignoring = move_or_reallocate(plan, move, lambda avoid: plan, rounds=4)
    assert not ignoring.motion.found and ignoring.reallocations == 1 and len(calls) == 2

    # an infeasible re-allocation keeps the last plan and says why in the failure
    stuck = move_or_reallocate(plan, move, lambda avoid: plan.model_copy(
        update={"feasible": False, "reason": "step 3: no way left"}), rounds=4)
    assert stuck.plan is plan and stuck.reallocations == 1
    assert stuck.motion.failure.endswith("re-allocated without that choice: step 3: no way left")

    never = move_or_reallocate(plan, move, lambda avoid: pytest.fail("no rounds"), rounds=0)
    assert never.reallocations == 0


def test_every_failure_a_probe_found_is_left_out_at_once(faucet) -> None:  # type: ignore[no-untyped-def]
    from p2p_core.artifacts.motion import SkillFailure

    _, _, plan = faucet
    supports = [c for c in plan.skills if c.skill.startswith("support")][:2]
    assert len(supports) == 2
    failures = tuple(SkillFailure(step=c.step, skill=c.id, status="invalid_goal",
                                  message=f"step {c.step}: blocked") for c in supports)
    failed = MotionPlan(found=False, failed_step=supports[0].step, failed_skill=supports[0].id,
                        failed_status="invalid_goal", failure=failures[0].message,
                        failures=failures)
    asked: list[tuple[AvoidedChoice, ...]] = []

    def reallocate(avoid: tuple[AvoidedChoice, ...]) -> TaskPlan:
        asked.append(avoid)
        return plan.model_copy(update={"avoided": avoid})

    done = move_or_reallocate(plan, lambda p: failed if not p.avoided else MotionPlan(
        found=True), reallocate, rounds=4)
    assert done.motion.found and done.reallocations == 1
    assert [a.step for a in asked[0]] == [c.step for c in supports]

    # when leaving all out leaves no plan, only the first failure's choice is left out
    asked.clear()

    def strict(avoid: tuple[AvoidedChoice, ...]) -> TaskPlan:
        asked.append(avoid)
        if len(avoid) > 1:
            return plan.model_copy(update={"feasible": False, "reason": "no way left"})
        return plan.model_copy(update={"avoided": avoid})

    done = move_or_reallocate(plan, lambda p: failed if not p.avoided else MotionPlan(
        found=True), strict, rounds=4)
    assert done.motion.found and [len(a) for a in asked] == [2, 1]


def test_a_place_up_is_held_over_another_stack_when_its_own_cannot_be_done(cell) -> None:  # type: ignore[no-untyped-def]
    from p2p_core import registry
    from p2p_core.robotics.allocation.problem import design_offset, make_steps
    from p2p_core.sequencing import SearchSettings, sequence_design

    design = load_design(structure_path("apexmr_faucet_pedestal")).design
    sequence = sequence_design(design, registry.create("stability", "piqp"), 0,
                               SearchSettings(small_press=True, support_from_below_min_layer=7))
    number, up = next((k, s) for k, s in enumerate(sequence.steps) if s.skill == "place_up")
    assert up.press_options, "the faucet's spout is held from the top over several stacks"
    plan = allocate(design, sequence, cell)
    assert plan.feasible and plan.steps[number].press_option is None  # its own press first

    spec = make_steps(design, sequence, design_offset(design, cell), True, {number})[0]
    own = {g.id for g in spec.variants[0][0]}
    assert any({g.id for g in v} - own for v, _ in spec.variants[1:])
    blocked = tuple(AvoidedChoice(step=number, arm=arm, kind="place", grasp=g, reason="blocked")
                    for arm in (0, 1) for g in sorted(own))
    again = allocate(design, sequence, cell, AllocationOptions(avoid=blocked))
    assert again.feasible, again.reason
    option = again.steps[number].press_option
    assert option is not None
    held = up.press_options[option].support
    assert held is not None
    # the support call holds the option's stack, and the independent check agreed
    assert again.checked and check_plan(again, design, sequence, cell) == []


def test_a_reallocation_from_remembered_chains_is_the_one_from_scratch(faucet, cell) -> None:  # type: ignore[no-untyped-def]
    from p2p_core.robotics.allocation.tables import ChainMemo

    design, sequence, plan = faucet
    choice = avoided_choice(plan, _failed_on(plan, "support_bottom"))
    assert choice is not None
    memo = ChainMemo()
    first = allocate(design, sequence, cell, AllocationOptions(chain_memo=memo))
    remembered = allocate(design, sequence, cell,
                          AllocationOptions(chain_memo=memo, avoid=(choice,)))
    scratch = allocate(design, sequence, cell, AllocationOptions(avoid=(choice,)))
    timing = {"time_s", "ik_time_s", "solve_time_s"}
    assert first.model_dump(exclude=timing) == plan.model_dump(exclude=timing)
    assert remembered.feasible
    assert remembered.model_dump(exclude=timing) == scratch.model_dump(exclude=timing)


def _blocked_approaches(plan: TaskPlan, design, sequence, cell) -> list[tuple[int, str, int]]:  # type: ignore[no-untyped-def]
    """(step, skill, arm) of the holds from below whose approach joints put a link box
    within the brick clearance of a brick already on the plate."""
    import numpy as np

    from p2p_core.robotics.allocation.obstruction import first_blocking_step, placed_boxes

    placed = placed_boxes(design, sequence, plan.plate_offset_studs, cell.spec.plate)
    blocked = []
    for call in plan.skills:
        if call.skill in ("place_up", "support_bottom"):
            approach = np.array([call.waypoints[0].q_rad])
            if first_blocking_step(cell.arms[call.arm], approach, placed,
                                   cell.spec.skills.brick_clearance_m) <= call.step:
                blocked.append((call.step, call.skill, call.arm))
    return blocked


def test_holds_from_below_whose_approach_meets_a_brick_are_priced_out(faucet, cell) -> None:  # type: ignore[no-untyped-def]
    from p2p_core.robotics.allocation.choices import Penalties

    design, sequence, plan = faucet
    assert _blocked_approaches(plan, design, sequence, cell), "the unpriced plan has some"
    priced = allocate(design, sequence, cell,
                      AllocationOptions(penalties=Penalties(approach_below=30.0)))
    assert priced.feasible, priced.reason
    assert _blocked_approaches(priced, design, sequence, cell) == []
    assert check_plan(priced, design, sequence, cell) == []


def test_a_place_up_whose_own_press_is_blocked_below_takes_a_clear_held_cell(cell) -> None:  # type: ignore[no-untyped-def]
    from p2p_core.config import P2PConfig
    from p2p_core.robotics.allocation.choices import Penalties
    from p2p_flows.cli.commands.plan import planning_config
    from p2p_flows.stages import Stages

    design = load_design(structure_path("apexmr_fish_high_pedestal")).design
    sequence = Stages(planning_config(P2PConfig(), None)).sequence(design)
    plain = allocate(design, sequence, cell)
    priced = allocate(design, sequence, cell,
                      AllocationOptions(penalties=Penalties(approach_below=30.0)))
    blocked = _blocked_approaches(plain, design, sequence, cell)
    ups = [step for step, skill, _ in blocked if skill == "place_up"]
    assert ups, "the fish's own press of some place-up is reached only through bricks"
    moved = [priced.steps[step] for step in ups if priced.steps[step].press_option is not None]
    assert moved and all(plain.steps[s.step].press_option is None for s in moved)
    assert not {(s.step, "place_up") for s in moved} & {
        (step, skill) for step, skill, _ in _blocked_approaches(priced, design, sequence, cell)}
    assert check_plan(priced, design, sequence, cell) == []


def test_a_confirmed_blocked_approach_leaves_its_flagged_siblings_out(faucet, cell) -> None:  # type: ignore[no-untyped-def]
    """Once motion planning confirms a flagged approach from below at a step, every hold
    from below of that step the test flags is left out in the same round (either arm),
    the others stay; with the price off the test is not trusted."""
    from p2p_core.robotics.allocation import build_targets
    from p2p_core.robotics.allocation.choices import Penalties, confirmed_blocks, support_choices
    from p2p_core.robotics.allocation.problem import Geometry

    design, sequence, plan = faucet
    step, _, arm = _blocked_approaches(plan, design, sequence, cell)[0]
    held = next(s for s in plan.steps if s.step == step)
    failed = (AvoidedChoice(step=step, arm=arm, kind="support", grasp=held.support_grasp,
                            reason="waypoint approach is in collision"),)
    options = AllocationOptions(penalties=Penalties(approach_below=30.0))
    problem = build_targets(design, sequence, cell, plan.plate_offset_studs, options,
                            Geometry(cell))

    def holds(avoid: tuple[AvoidedChoice, ...]) -> set[tuple[int, int]]:
        return {(c.arm, c.side) for c in support_choices(problem, False, avoid)
                if c.step == step}

    def flagged(arm: int, side: int) -> bool:
        return bool(problem.approach_cost(arm, ("support", step, side), step))

    every = holds(())
    blocked = {h for h in every if flagged(*h)}
    assert len(blocked) >= 2 and {a for a, _ in blocked} == {0, 1}  # siblings on both arms
    assert confirmed_blocks(problem, failed) == {("support", step)}
    assert holds(failed) == every - blocked and holds(failed)

    problem.approach_penalty = 0.0
    assert confirmed_blocks(problem, failed) == set()
    assert holds(failed) == every - {(arm, held.support_grasp // 7)}
