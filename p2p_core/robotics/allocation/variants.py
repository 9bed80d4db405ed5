"""Which held cell a place-up is pressed at, where the sequence offers several.

A place-up is proven by its support from the top over the stack above the press cell, and
every held cell is proof alike (the sequence's press options). Which one serves best depends
on the arms: the grasp must lie under the cell, and the support goes on top of its stack.
The place columns are built for every variant's grasps (handover and receiving chains
included); :func:`choose_variants` then keeps, per place-up, the sequence's own press while
some arm can place it and another hold it (choices motion planning failed on left out), else
the variant whose cheapest column plus cheapest support of its cell costs least, and only
that variant's columns (cheaper is not faster: another variant can move the whole plan).
The step is then that variant (grasps, support) for the MILP and records it
(``StepSpec.option``, ``TaskStep.press_option``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from p2p_core.artifacts.taskplan import AvoidedChoice
from p2p_core.robotics.allocation.choices import PlaceChoice, SupportChoice, avoids_support
from p2p_core.robotics.allocation.problem import Problem, StepSpec
from p2p_core.robotics.placement import N_SIDES


def choose_variants(problem: Problem, place: list[PlaceChoice],
                    avoid: tuple[AvoidedChoice, ...] = ()) -> list[PlaceChoice]:
    """``place`` with only the chosen variant's columns of each place-up; ``problem.steps``
    (and the support chains under the step's own keys) become the chosen variants."""
    chosen, kept = [], list(place)
    for spec in problem.steps:
        if len(spec.variants) < 2:
            chosen.append(spec)
            continue
        mine = [c for c in place if c.step == spec.step]
        # a column whose approach from below meets a brick (Problem.approach_cost) is the
        # last resort: first the variants without one
        clear = [c for c in mine
                 if not problem.approach_cost(c.arm, ("place", spec.step, c.grasp), spec.step)]
        best = _preferred(problem, spec, clear, avoid)
        if best is None:
            best = _preferred(problem, spec, mine, avoid) or 0
        grasps, support = spec.variants[best]
        ids = {g.id for g in grasps}
        kept = [c for c in kept if c.step != spec.step or c.grasp in ids]
        if best:
            for arm in range(problem.n_arms):
                for side in range(N_SIDES):
                    problem.table.alias(arm, ("support", spec.step, side),
                                        ("support", spec.step, side, best))
        chosen.append(replace(spec, grasps=grasps, support=support, variants=(),
                              option=best - 1 if best else None))
    problem.steps = chosen
    problem._arrays = None
    return kept


def _preferred(problem: Problem, spec: StepSpec, columns: list[PlaceChoice],
               avoid: tuple[AvoidedChoice, ...]) -> int | None:
    """The sequence's own press while these columns can do it; else the cheapest other
    held cell; None where they can do none."""
    costs = [variant_cost(problem, spec, v, columns, avoid) for v in range(len(spec.variants))]
    if np.isfinite(costs[0]):
        return 0
    best = int(np.argmin(costs))
    return best if np.isfinite(costs[best]) else None


def variant_cost(problem: Problem, spec: StepSpec, variant: int, columns: list[PlaceChoice],
                 avoid: tuple[AvoidedChoice, ...] = ()) -> float:
    """The cheapest of the step's columns with that variant's grasps plus the cheapest
    support of its cell by another arm (inf where none)."""
    grasps, _ = spec.variants[variant]
    ids = {g.id for g in grasps}
    suffix = (variant,) if variant else ()

    def hold(arm: int) -> float:
        costs = (SupportChoice(arm, spec.step, side,
                               problem.table.cost(arm, ("support", spec.step, side, *suffix)))
                 for side in range(N_SIDES))
        return min((s.cost for s in costs if not any(avoids_support(a, s) for a in avoid)),
                   default=float("inf"))

    return min((c.cost + hold(b) for c in columns if c.grasp in ids
                for b in range(problem.n_arms) if b != c.arm),
               default=float("inf"))
