"""Task allocation: which arm places, supports and hands over each step, as a MILP.

:func:`allocate` places the design on the plate (moving it where more steps are reachable when
some are not at the centre), lays out the supply, builds the cost tables
(IK of every skill chain), the MILP columns and constraints, solves it with HiGHS, turns the
solution into a :class:`~p2p_core.artifacts.TaskPlan` and checks it independently.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from p2p_core.artifacts.sequence import AssemblySequence, AssemblyStep
from p2p_core.artifacts.taskplan import AvoidedChoice, StepIssue, SupplyBrick, TaskPlan
from p2p_core.bricks import BrickDesign
from p2p_core.errors import DesignError, SolverError
from p2p_core.robotics.allocation.avoid import avoided_issues
from p2p_core.robotics.allocation.checker import Violation, check_plan
from p2p_core.robotics.allocation.choices import Penalties, place_choices, support_choices
from p2p_core.robotics.allocation.diagnose import diagnose
from p2p_core.robotics.allocation.milp import Weights, solve_allocation
from p2p_core.robotics.allocation.obstruction import placed_boxes
from p2p_core.robotics.allocation.plan import build_skills, step_cost_total
from p2p_core.robotics.allocation.problem import (
    Geometry,
    Problem,
    design_offset,
    fit_problem,
    lay_out_supply,
    make_steps,
    request_relays,
    request_targets,
)
from p2p_core.robotics.allocation.siting import (
    SiteOptions,
    below_every_tool,
    blocked_steps,
    candidate_offsets,
    screen_nearest,
)
from p2p_core.robotics.allocation.tables import ChainMemo, ChainTable
from p2p_core.robotics.allocation.variants import choose_variants
from p2p_core.robotics.cell import SupplyMode, Workcell

__all__ = ["AllocationOptions", "Violation", "allocate", "check_plan", "file_order_sequence"]


@dataclass(frozen=True)
class AllocationOptions:
    """Everything the allocation can be told; the plugin's params map onto these."""

    joint_weights: tuple[float, ...] | None = None
    weights: Weights = field(default_factory=Weights)
    penalties: Penalties = field(default_factory=Penalties)
    time_limit_s: float = 10.0
    prune_grasps: bool = True
    match_press: bool = True
    plate_offset: tuple[int, int] | None = None
    spares_per_type: int | None = None
    supply_mode: SupplyMode | None = None  # default: the cell's
    search_placement: bool = True  # move the design if steps are unreachable when centred
    site: SiteOptions = field(default_factory=SiteOptions)
    allocator: str = "milp"
    avoid: tuple[AvoidedChoice, ...] = ()  # choices motion planning failed on (see .avoid)
    chain_memo: ChainMemo | None = None  # chains solved before, for this cell (an allocator's)


def _base_plan(cell: Workcell, offset: tuple[int, int], options: AllocationOptions,
               **fields: object) -> TaskPlan:
    return TaskPlan(
        cell=cell.name, cell_file=str(cell.path or ""), arms=tuple(a.name for a in cell.arms),
        home_q_rad=tuple(tuple(float(v) for v in a.home_q) for a in cell.arms),
        plate_offset_studs=offset, allocator=options.allocator, avoided=options.avoid, **fields,
    )


def check_sequence(design: BrickDesign, sequence: AssemblySequence) -> None:
    """The sequence must belong to this design: a mismatch is bad input, not infeasibility."""
    seen = set()
    for number, step in enumerate(sequence.steps):
        if not 0 <= step.brick < len(design.bricks):
            raise DesignError(f"sequence step {number} names brick {step.brick}, but the design "
                              f"has {len(design.bricks)} bricks")
        if design.bricks[step.brick].fixed:
            raise DesignError(f"sequence step {number} places brick {step.brick}, which is fixed "
                              "in the workcell")
        if step.brick in seen:
            raise DesignError(f"sequence step {number} places brick {step.brick} a second time")
        seen.add(step.brick)


def allocate(design: BrickDesign, sequence: AssemblySequence, cell: Workcell,
             options: AllocationOptions | None = None) -> TaskPlan:
    options = options or AllocationOptions()
    start = time.perf_counter()
    check_sequence(design, sequence)
    offset = options.plate_offset or design_offset(design, cell)

    def infeasible(reason: str, issues: list[StepIssue] | None = None, **more: object) -> TaskPlan:
        return _base_plan(cell, offset, options, feasible=False, reason=reason,
                          issues=tuple(issues or ()), time_s=time.perf_counter() - start, **more)

    if not sequence.found:
        return infeasible(f"the sequence stage found no assembly order: {sequence.reason}")
    if not sequence.steps:
        return infeasible("the sequence has no steps")
    misfit = fit_problem(design, cell, offset)
    if misfit:
        return infeasible(misfit)

    geometry = Geometry(cell)
    problem = build_targets(design, sequence, cell, offset, options, geometry)
    placement = "given" if options.plate_offset else "centred"
    if options.plate_offset is None and options.search_placement:
        problem, placement = site(design, sequence, cell, options, geometry, problem)
    offset = problem.offset
    spares = cell.spec.supply.spares_per_type if options.spares_per_type is None \
        else options.spares_per_type
    mode = options.supply_mode or cell.spec.supply.mode
    supply_problem = lay_out_supply(problem, geometry, spares, mode)
    if not supply_problem:
        request_relays(problem, geometry)
    ik_time = time.perf_counter() - start
    supply = supply_bricks(problem)
    if supply_problem:
        return infeasible(supply_problem, supply=supply, ik_time_s=ik_time, placement=placement)

    place = choose_variants(problem, place_choices(
        problem, options.penalties, options.prune_grasps, options.avoid), options.avoid)
    support = support_choices(problem, options.prune_grasps, options.avoid)
    # avoided choices come from a feasible allocation: a step they empty is empty for them
    issues = (avoided_issues(problem, place, support, options.avoid) if options.avoid
              else diagnose(problem, place, support))
    if issues:
        return infeasible(issues[0].reason, issues, supply=supply, ik_time_s=ik_time,
                          placement=placement)

    solution = solve_allocation(
        len(problem.steps), problem.n_arms, [s.support is not None for s in problem.steps],
        place, support, options.weights, options.time_limit_s, problem.stations,
    )
    if solution.status not in ("optimal", "time_limit"):
        return infeasible(
            f"no assignment satisfies all constraints together (HiGHS: {solution.message})",
            supply=supply, ik_time_s=ik_time, placement=placement,
            solver_status=solution.status,
            n_variables=solution.n_variables, n_constraints=solution.n_constraints,
            solve_time_s=solution.time_s)
    steps, calls, deps = build_skills(problem, solution.place, solution.support)
    plan = _base_plan(
        cell, offset, options, feasible=True, steps=tuple(steps), skills=tuple(calls),
        dependencies=tuple(deps), cost=step_cost_total(steps), objective=solution.objective,
        supply=supply, placement=placement, solver_status=solution.status,
        n_variables=solution.n_variables,
        n_constraints=solution.n_constraints, ik_time_s=ik_time, solve_time_s=solution.time_s,
    )
    violations = check_plan(plan, design, sequence, cell, problem.can_pick)
    if violations:
        raise SolverError(f"the allocation fails its independent check: {violations[0]} "
                          f"(+{len(violations) - 1} more)", stage="allocation",
                          plugin=options.allocator)
    return plan.model_copy(update={"checked": True, "time_s": time.perf_counter() - start})


def build_targets(design: BrickDesign, sequence: AssemblySequence, cell: Workcell,
                  offset: tuple[int, int], options: AllocationOptions, geometry: Geometry
                  ) -> Problem:
    """The problem at one offset with the place, support, relay and handover chains solved."""
    weights = None if options.joint_weights is None else np.asarray(options.joint_weights)
    problem = Problem(cell, offset, make_steps(design, sequence, offset, options.match_press),
                      ChainTable(cell, weights, options.chain_memo))
    problem.relay_enabled = cell.spec.relay is not None
    problem.placed = placed_boxes(design, sequence, offset, cell.spec.plate)
    problem.approach_penalty = options.penalties.approach_below
    request_targets(problem, geometry)
    return problem


def site(design: BrickDesign, sequence: AssemblySequence, cell: Workcell,
         options: AllocationOptions, geometry: Geometry, centred: Problem
         ) -> tuple[Problem, str]:
    """Move the design where more steps are reachable (see :mod:`.siting`); the problem
    kept and a sentence on how its offset was chosen."""
    n_arms = len(cell.arms)
    blocked = blocked_steps(centred.table, n_arms, centred.steps)
    if not blocked:
        return centred, "centred"
    weights = None if options.joint_weights is None else np.asarray(options.joint_weights)
    hopeless = {s.step for s in centred.steps if s.step in blocked and below_every_tool(s, cell)}
    best, best_blocked = centred, blocked
    focus, tried, screened = set(blocked) - hopeless, {centred.offset}, 0
    if not focus:
        return centred, (f"centred: {len(blocked)} steps are unreachable there, all holds from "
                         "below too low for the tool at any offset")
    for _ in range(options.site.rounds):
        offsets = [o for o in candidate_offsets(design, cell, centred.offset, options.site)
                   if o not in tried]
        if not offsets or not best_blocked:
            break
        scores = screen_nearest(design, sequence, cell, geometry, offsets, focus,
                                options.match_press, weights, options.site.batch)
        screened += len(scores)
        choice = min(scores, key=lambda o: scores[o])  # nearest first among equals
        if scores[choice] >= len(focus & set(best_blocked)):
            break
        tried.add(choice)
        moved = build_targets(design, sequence, cell, choice, options, geometry)
        moved_blocked = blocked_steps(moved.table, n_arms, moved.steps)
        if len(moved_blocked) < len(best_blocked):
            best, best_blocked = moved, moved_blocked
        focus |= set(moved_blocked) - hopeless
    if best is centred:
        return centred, (f"centred: {len(blocked)} steps are unreachable there and none of "
                         f"{screened} other offsets screened does better")
    return best, (f"searched: {len(blocked)} steps unreachable when centred at "
                  f"{centred.offset}, {len(best_blocked)} at {best.offset} ({screened} offsets "
                  "screened)")


def supply_bricks(problem: Problem) -> tuple[SupplyBrick, ...]:
    restock = problem.cell.spec.supply.restock_s
    return tuple(
        SupplyBrick(id=i, h=p.h, w=p.w, x=p.x, y=p.y, arm=arm, station=i in problem.stations,
                    restock_s=restock if i in problem.stations else 0.0)
        for i, (arm, p) in enumerate(problem.supply))


def file_order_sequence(design: BrickDesign) -> AssemblySequence:
    """The design's movable bricks in file order, each placed down, no supports, nothing
    checked: the fallback when no sequencer is installed and no sequence is given."""
    steps = tuple(
        AssemblyStep(brick=index, skill="place_down", press_x=brick.x, press_y=brick.y,
                     press_side="top", press_h=1, press_w=min(2, brick.w), margin=0.0)
        for index, brick in enumerate(design.bricks) if not brick.fixed
    )
    return AssemblySequence(
        found=True, order=tuple(s.brick for s in steps), steps=steps, sequencer="file_order",
        reason="design file order, every brick placed down, no supports; stability of the "
               "partial structures was not checked",
    )
