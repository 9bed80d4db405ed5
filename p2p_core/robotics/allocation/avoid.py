"""Re-allocation after a motion failure: leave out the choice motion planning failed on.

The allocation's cost tables know reach, joint limits and the plate, not every collision: an
arm can reach a support cell, yet its tool's approach may clip a brick beside it. When the
motion planner fails on a skill, :func:`avoided_choice` turns that skill back into the
allocation choice behind it (which arm, grasp, supply brick or transfer), the allocation
leaves it out of the MILP's columns (before keeping the cheapest grasp of each, so another
grasp of the same arm stays; :func:`~.choices.avoids_place`), and :func:`move_or_reallocate`
repeats allocation and motion planning a few rounds. Every left-out choice is recorded in the task
plan (``TaskPlan.avoided``) with the failure that caused it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from p2p_core.artifacts.motion import MotionPlan
from p2p_core.artifacts.taskplan import AvoidedChoice, SkillCall, StepIssue, TaskPlan
from p2p_core.robotics.allocation.choices import PlaceChoice, SupportChoice, confirmed_blocks
from p2p_core.robotics.allocation.problem import Problem
from p2p_core.robotics.skill_sets import SUPPORT_SKILLS


def avoided_choice(plan: TaskPlan, motion: MotionPlan,
                   already: tuple[AvoidedChoice, ...] = ()) -> AvoidedChoice | None:
    """The allocation choice behind the skill ``motion`` failed on first; None when there
    is none (no failure, or a move no allocation choice decides, such as going home), or
    when it was avoided before (``already`` or ``plan.avoided``: the allocator ignored it)."""
    if motion.found or motion.failed_skill is None:
        return None
    blocked_by = next((f.blocked_by for f in motion.failures
                       if f.skill == motion.failed_skill), None)
    return _avoidable(plan, motion.failed_skill, motion.failure, (*already, *plan.avoided),
                      blocked_by)


def avoided_choices(plan: TaskPlan, motion: MotionPlan,
                    already: tuple[AvoidedChoice, ...] = ()) -> list[AvoidedChoice]:
    """The choices behind every failing skill a probe found (``MotionPlan.failures``), the
    first failure's first; each once, none avoided before."""
    first = avoided_choice(plan, motion, already)
    if first is None:
        return []
    found = [first]
    for failure in motion.failures:
        choice = _avoidable(plan, failure.skill, failure.message,
                            (*already, *plan.avoided, *found), failure.blocked_by)
        if choice is not None:
            found.append(choice)
    return found


def _avoidable(plan: TaskPlan, skill: int, reason: str, before: tuple[AvoidedChoice, ...],
               blocked_by: int | None = None) -> AvoidedChoice | None:
    """The choice to leave out for a failure on ``skill``: the other arm's support of the
    same step where that arm alone was in the way of a place (its hold decides where it
    stands, and another side of it may leave room), else the choice behind the skill."""
    call = next((c for c in plan.skills if c.id == skill), None)
    if call is None:
        return None
    done = {_unreasoned(a) for a in before}
    options = [_choice_of(call, plan)]
    if blocked_by is not None and call.skill in ("place_down", "place_up"):
        options.insert(0, _support_of(plan, call.step, blocked_by))
    for choice in options:
        if choice is not None and choice not in done:
            return choice.model_copy(update={"reason": reason})
    return None


def _support_of(plan: TaskPlan, step: int, arm: int) -> AvoidedChoice | None:
    """``arm``'s hold of ``step`` as the step records it (also a hold kept from the step
    before, which has no support call of its own)."""
    record = next((s for s in plan.steps if s.step == step), None)
    if record is None or record.support_arm != arm:
        return None
    return AvoidedChoice(kind="support", step=step, arm=arm, grasp=record.support_grasp)


def _unreasoned(choice: AvoidedChoice) -> AvoidedChoice:
    return choice.model_copy(update={"reason": ""})


def _choice_of(call: SkillCall, plan: TaskPlan) -> AvoidedChoice | None:
    step = next((s for s in plan.steps if s.step == call.step), None)
    if step is None:
        return None
    base = {"step": call.step, "arm": call.arm}
    if call.skill in SUPPORT_SKILLS:
        return AvoidedChoice(kind="support", grasp=call.grasp, **base)
    if call.skill in ("place_down", "place_up"):
        return AvoidedChoice(kind="place", grasp=call.grasp, **base)
    if call.skill == "pick" and call.role == "":
        return AvoidedChoice(kind="pick", grasp=call.grasp, supply=call.supply, **base)
    if call.role in ("give", "receive"):
        return AvoidedChoice(kind="handover", **base)
    if call.role in ("relay_put", "relay_pick"):
        return AvoidedChoice(kind="relay", **base)
    return None


def avoided_issues(problem: Problem, place: list[PlaceChoice], support: list[SupportChoice],
                   avoid: tuple[AvoidedChoice, ...]) -> list[StepIssue]:
    """Steps left with no way to place (or hold) them once the avoided choices are out."""
    placed = {c.step for c in place}
    held = {s.step for s in support}
    blocked = confirmed_blocks(problem, avoid)
    issues = []
    for spec in problem.steps:
        missing = ("place" if spec.step not in placed else
                   "support" if spec.support is not None and spec.step not in held else "")
        if missing:
            mine = sum(a.step == spec.step for a in avoid)
            also = (", and the other holds from below whose approach meets a brick as that "
                    "failure's did" if (missing, spec.step) in blocked else "")
            issues.append(StepIssue(step=spec.step, brick=spec.brick, reason=(
                f"step {spec.step} (brick {spec.brick}): no way left to {missing} it once the "
                f"{len(avoid)} choices motion planning failed on are left out ({mine} of them "
                f"for this step; TaskPlan.avoided has each failure){also}")))
    return issues


@dataclass(frozen=True)
class Replanned:
    """The last task plan, its motion plan and how many times it was re-allocated."""

    plan: TaskPlan
    motion: MotionPlan
    reallocations: int


def move_or_reallocate(
    plan: TaskPlan,
    move: Callable[[TaskPlan], MotionPlan],
    reallocate: Callable[[tuple[AvoidedChoice, ...]], TaskPlan],
    rounds: int,
) -> Replanned:
    """Plan motions for ``plan``; while they fail on allocation choices, re-allocate
    without them (at most ``rounds`` times): without every choice a probe found failing at
    once, or, where that leaves no plan, without the first. A re-allocation that is
    infeasible ends the loop with the last motion failure, which then says so."""
    motion = move(plan)
    done = 0
    avoid = plan.avoided
    while done < rounds:
        choices = avoided_choices(plan, motion, avoid)
        if not choices:
            break
        again = reallocate((*avoid, *choices))
        done += 1
        if not again.feasible and len(choices) > 1:
            # some later failures may have followed from the first: leave out only that one
            choices = choices[:1]
            again = reallocate((*avoid, *choices))
            done += 1
        avoid = (*avoid, *choices)
        if not again.feasible:
            note = f"; re-allocated without that choice: {again.reason}"
            motion = motion.model_copy(update={"failure": motion.failure + note})
            break
        plan, motion = again, move(again)
    return Replanned(plan, motion, done)
