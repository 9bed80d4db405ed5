"""The task-allocation MILP (after APEX-MR's ILP), solved with scipy's HiGHS ``milp``.

Binary ``x`` per place choice (arm, step, supply brick, grasp), binary ``y`` per support
choice (arm, step, grasp). The model (APEX-MR's, with a load-balance term per sliding window
``W_k`` of steps and optionally one for the whole plan):

    minimise   sum c x + sum s y + w_win sum_k (zmax_k - zmin_k) + w_all (Zmax - Zmin)
               + w_hand sum_j [the arm picking step j+1's brick places or supports step j]
               + w_cost (Cmax - Cmin)   C_i: the summed costs of arm i's columns
    subject to sum_{i,t,g} x_ijtg = 1                    every step j placed by one arm
               sum_{t,g} x_ijtg + sum_g y_ijg <= 1      an arm never places and supports j
               sum_{i,g} y_ijg = S_j                     S_j = 1 where the sequence asks
               sum_{i,j,g} x_ijtg <= 1                   each single supply brick used once
                                                         (stations are restocked: no limit)
               zmin_k <= sum_{j in W_k} (x_ij + y_ij) <= zmax_k   for every arm i, window k
               Zmin <= sum_j (x_ij + y_ij) <= Zmax                for every arm i

Two formulations of the same model (the same optimum; a test compares them):

- ``windows``: continuous ``zmax_k``, ``zmin_k`` as above, plus ``a_ij`` (which arm places
  step j) for HiGHS to branch on. Its LP relaxation is weak (half an arm on every step
  balances every window for free), so HiGHS branches long: seconds at 36 steps, the time
  limit from about 60.
- ``pairs`` (default, windows of 1 or 2 steps): per step a binary ``u_js`` over its *states*
  ``s`` = (placing arm, supporting arm or none; never the same arm), and per two consecutive
  steps a continuous flow ``f_j,s,s'`` over pairs of states, carrying that window's balance
  penalty ``w_win (max_i - min_i)`` of the arms' work in the two steps as its cost. This is
  the shortest-path network of the window terms: without single-brick capacities its LP
  relaxation is integral, and with them it stays tight, so HiGHS solves 150 steps at the
  root. Longer windows use ``windows``. The hand-off term (``handoff_weight``: the next
  placer is busy in this step, so it cannot pick its brick while this one is placed, and
  the two-arm schedule loses that overlap) is a cost on the same pair flows (``windows``
  linearises it with one continuous ``h`` per step and arm).

A pick from a station has no capacity row, so only the cheapest station column of each
(arm, step) is kept (exact). Brick types match by construction (a step only has columns for
supply bricks of its part).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Literal

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix

from p2p_core.robotics.allocation.choices import PlaceChoice, SupportChoice

Status = Literal["optimal", "time_limit", "infeasible", "error"]


Formulation = Literal["pairs", "windows"]
WorkTerms = Callable[[int], list[tuple[int, float]]]  # arm -> (column, coefficient) terms


@dataclass(frozen=True)
class Weights:
    window: int = 2
    window_weight: float = 20.0
    total_weight: float = 0.0
    formulation: Formulation = "pairs"
    # per pair of consecutive steps whose second brick's picker is busy in the first
    # (placing or supporting): it cannot pick ahead while the other arm places
    handoff_weight: float = 0.0
    # per rad of difference between the arms' summed column costs: their travel
    cost_weight: float = 0.0


@dataclass(frozen=True)
class MilpSolution:
    status: Status
    message: str
    place: dict[int, PlaceChoice]
    support: dict[int, SupportChoice]
    objective: float
    n_variables: int
    n_constraints: int
    time_s: float


class _Rows:
    def __init__(self) -> None:
        self.rows: list[int] = []
        self.cols: list[int] = []
        self.vals: list[float] = []
        self.lower: list[float] = []
        self.upper: list[float] = []

    def add(self, cols: list[int], vals: list[float], lower: float, upper: float) -> None:
        row = len(self.lower)
        self.rows += [row] * len(cols)
        self.cols += cols
        self.vals += vals
        self.lower.append(lower)
        self.upper.append(upper)

    def constraint(self, n_vars: int) -> LinearConstraint:
        matrix = coo_matrix((self.vals, (self.rows, self.cols)),
                            shape=(len(self.lower), n_vars)).tocsr()
        return LinearConstraint(matrix, np.asarray(self.lower), np.asarray(self.upper))


def solve_allocation(
    n_steps: int,
    n_arms: int,
    needs_support: list[bool],
    place: list[PlaceChoice],
    support: list[SupportChoice],
    weights: Weights,
    time_limit_s: float,
    reusable: frozenset[int] = frozenset(),
) -> MilpSolution:
    """``reusable``: supply slots (stations) that any number of steps may pick from."""
    start = time.perf_counter()
    place = _cheapest_reusable(place, reusable)
    window = max(1, min(weights.window, n_steps))
    model = _Model(n_steps, n_arms, needs_support, place, support, weights, reusable)
    if weights.formulation == "pairs" and window <= 2:
        model.pairs(window)
    else:
        model.windows(window)
    n_vars = len(model.cost)
    result = milp(
        np.asarray(model.cost), integrality=np.asarray(model.integer, dtype=float),
        bounds=Bounds(np.zeros(n_vars), np.asarray(model.upper)),
        constraints=model.rows.constraint(n_vars),
        options={"time_limit": float(time_limit_s), "disp": False, "mip_rel_gap": 1e-6},
    )
    elapsed = time.perf_counter() - start
    status = _status(result.status, result.x is not None)
    chosen_place: dict[int, PlaceChoice] = {}
    chosen_support: dict[int, SupportChoice] = {}
    if result.x is not None:
        n_x = len(place)
        for col, c in enumerate(place):
            if result.x[col] > 0.5:
                chosen_place[c.step] = c
        for offset, s in enumerate(support):
            if result.x[n_x + offset] > 0.5:
                chosen_support[s.step] = s
    objective = float(result.fun) if result.x is not None else float("inf")
    return MilpSolution(status, str(result.message), chosen_place, chosen_support, objective,
                        n_vars, len(model.rows.lower), elapsed)


def _cheapest_reusable(place: list[PlaceChoice], reusable: frozenset[int]
                       ) -> list[PlaceChoice]:
    """Columns of single bricks, and per (arm, step, transfer) the cheapest station column:
    no constraint tells stations apart, so the rest can never be better."""
    if not reusable:
        return place
    kept: list[PlaceChoice] = []
    best: dict[tuple[int, int, str], PlaceChoice] = {}
    for c in place:
        if c.supply not in reusable:
            kept.append(c)
        elif (key := (c.arm, c.step, c.transfer)) not in best or c.cost < best[key].cost:
            best[key] = c
    return kept + sorted(best.values(), key=lambda c: (c.step, c.arm, c.transfer))


class _Model:
    """Columns ``x`` then ``y`` (both formulations), then the formulation's own."""

    def __init__(self, n_steps: int, n_arms: int, needs_support: list[bool],
                 place: list[PlaceChoice], support: list[SupportChoice], weights: Weights,
                 reusable: frozenset[int]):
        self.n_steps, self.n_arms, self.needs_support = n_steps, n_arms, needs_support
        self.weights, self.balanced = weights, n_arms > 1
        self.cost: list[float] = [c.cost for c in place] + [s.cost for s in support]
        self.owner: list[int] = [c.arm for c in place] + [s.arm for s in support]
        self.integer: list[int] = [1] * len(self.cost)
        self.upper: list[float] = [1.0] * len(self.cost)
        self.rows = _Rows()
        self.places: dict[tuple[int, int], list[int]] = {}
        self.supports: dict[tuple[int, int], list[int]] = {}
        by_supply: dict[int, list[int]] = {}
        # the arm that picks the brick when ``arm`` places ``step`` (the other arm for a
        # handover), by the cheapest column: the hand-off term asks whether it is free
        self.picker: dict[tuple[int, int], int] = {}
        cheapest: dict[tuple[int, int], float] = {}
        for col, c in enumerate(place):
            self.places.setdefault((c.arm, c.step), []).append(col)
            by_supply.setdefault(c.supply, []).append(col)
            if c.cost < cheapest.get((c.arm, c.step), np.inf):
                cheapest[(c.arm, c.step)], self.picker[(c.arm, c.step)] = c.cost, c.pick_arm
        for offset, s in enumerate(support):
            self.supports.setdefault((s.arm, s.step), []).append(len(place) + offset)
        for supply, cols in by_supply.items():
            if supply not in reusable:
                self.rows.add(cols, [1.0] * len(cols), -np.inf, 1.0)

    def add_column(self, cost: float, integer: bool, upper: float = 1.0) -> int:
        self.cost.append(cost)
        self.integer.append(1 if integer else 0)
        self.upper.append(upper)
        return len(self.cost) - 1

    def _linked(self, cols: list[int], equal_to: list[int]) -> None:
        """sum cols - sum equal_to = 0."""
        self.rows.add([*cols, *equal_to], [1.0] * len(cols) + [-1.0] * len(equal_to), 0.0, 0.0)

    # -- pairs ------------------------------------------------------------------------------

    def states(self, step: int) -> list[tuple[int, int | None]]:
        placers = [i for i in range(self.n_arms) if (i, step) in self.places]
        if not self.needs_support[step]:
            return [(i, None) for i in placers]
        supporters = [k for k in range(self.n_arms) if (k, step) in self.supports]
        return [(i, k) for i in placers for k in supporters if k != i]

    def work(self, state: tuple[int, int | None]) -> np.ndarray:
        vector = np.zeros(self.n_arms)
        vector[state[0]] += 1
        if state[1] is not None:
            vector[state[1]] += 1
        return vector

    def pairs(self, window: int) -> None:
        weight = self.weights.window_weight if self.balanced else 0.0
        states = [self.states(j) for j in range(self.n_steps)]
        u: list[list[int]] = []
        for j, options in enumerate(states):
            alone = [weight * float(np.ptp(self.work(s))) if window == 1 else 0.0
                     for s in options]
            u.append([self.add_column(c, integer=True) for c in alone])
            self.rows.add(u[j], [1.0] * len(u[j]), 1.0, 1.0)
            for arm in range(self.n_arms):
                mine = [u[j][k] for k, s in enumerate(options) if s[0] == arm]
                self._linked(self.places.get((arm, j), []), mine)
                if self.needs_support[j]:
                    held = [u[j][k] for k, s in enumerate(options) if s[1] == arm]
                    self._linked(self.supports.get((arm, j), []), held)
        handoff = self.weights.handoff_weight if self.balanced else 0.0
        if (window == 2 and weight > 0) or handoff > 0:
            for j in range(self.n_steps - 1):
                self._pair_flows(weight if window == 2 else 0.0, handoff, j, states[j],
                                 states[j + 1], u[j], u[j + 1])

        def total(arm: int) -> list[tuple[int, float]]:
            return [(u[j][k], float(self.work(s)[arm]))
                    for j in range(self.n_steps) for k, s in enumerate(states[j])]

        self._total(total)

    def _pair_flows(self, weight: float, handoff: float, step: int,
                    first: list[tuple[int, int | None]], second: list[tuple[int, int | None]],
                    u1: list[int], u2: list[int]) -> None:
        def cost(a: tuple[int, int | None], b: tuple[int, int | None]) -> float:
            busy = handoff if self.picker[(b[0], step + 1)] in a else 0.0
            return weight * float(np.ptp(self.work(a) + self.work(b))) + busy

        flows = [[self.add_column(cost(a, b), integer=False) for b in second] for a in first]
        for k, row in enumerate(flows):
            self._linked(row, [u1[k]])
        for k in range(len(second)):
            self._linked([row[k] for row in flows], [u2[k]])

    # -- windows ----------------------------------------------------------------------------

    def windows(self, window: int) -> None:
        # a_ij = sum_{t,g} x_ijtg: which arm places step j. Redundant, but HiGHS branches on
        # it rather than on thousands of x.
        assigned = {key: self.add_column(0.0, integer=True) for key in sorted(self.places)}
        for key, col in assigned.items():
            self._linked(self.places[key], [col])
        for step in range(self.n_steps):
            cols = [c for (i, j), cs in self.places.items() if j == step for c in cs]
            self.rows.add(cols, [1.0] * len(cols), 1.0, 1.0)
            if self.needs_support[step]:
                cols = [c for (i, j), cs in self.supports.items() if j == step for c in cs]
                self.rows.add(cols, [1.0] * len(cols), 1.0, 1.0)
        for key in set(self.places) | set(self.supports):
            cols = ([assigned[key]] if key in assigned else []) + self.supports.get(key, [])
            self.rows.add(cols, [1.0] * len(cols), -np.inf, 1.0)

        def work(arm: int, steps: range) -> list[tuple[int, float]]:
            cols = []
            for j in steps:
                if (arm, j) in assigned:
                    cols.append((assigned[(arm, j)], 1.0))
                cols += [(c, 1.0) for c in self.supports.get((arm, j), [])]
            return cols

        if self.balanced:
            weight = self.weights.window_weight
            for k in range(self.n_steps - window + 1):
                self._spread(weight, partial(_in_window, work, range(k, k + window)))
            if self.weights.handoff_weight > 0:
                self._handoffs(assigned, work)
        self._total(partial(_in_window, work, range(self.n_steps)))

    def _handoffs(self, assigned: dict[tuple[int, int], int],
                  work: Callable[[int, range], list[tuple[int, float]]]) -> None:
        """h_ij >= busy_ij + picks_i,j+1 - 1 at ``handoff_weight``: arm i places or supports
        step j and picks step j+1's brick (the pairs formulation's term, linearised)."""
        for j in range(self.n_steps - 1):
            for arm in range(self.n_arms):
                picks = [assigned[(i, j + 1)] for i in range(self.n_arms)
                         if (i, j + 1) in assigned and self.picker[(i, j + 1)] == arm]
                busy = [c for c, _ in work(arm, range(j, j + 1))]
                if not picks or not busy:
                    continue
                h = self.add_column(self.weights.handoff_weight, integer=False)
                self.rows.add([*busy, *picks, h], [1.0] * (len(busy) + len(picks)) + [-1.0],
                              -np.inf, 1.0)

    # -- shared -----------------------------------------------------------------------------

    def _spread(self, weight: float, work: WorkTerms) -> None:
        """zmax - zmin over the arms of a linear expression of work, at ``weight``."""
        top = self.add_column(weight, integer=False, upper=np.inf)
        bottom = self.add_column(-weight, integer=False, upper=np.inf)
        for arm in range(self.n_arms):
            terms = work(arm)
            cols = [c for c, _ in terms]
            vals = [v for _, v in terms]
            self.rows.add([*cols, top], [*vals, -1.0], -np.inf, 0.0)
            self.rows.add([*cols, bottom], [*vals, -1.0], 0.0, np.inf)

    def _total(self, work: WorkTerms) -> None:
        if self.balanced and self.weights.total_weight > 0:
            self._spread(self.weights.total_weight, work)
        if self.balanced and self.weights.cost_weight > 0:
            self._spread(self.weights.cost_weight, self._travel)

    def _travel(self, arm: int) -> list[tuple[int, float]]:
        """The arm's summed costs of its place and support columns (a handover's pick is
        counted with its placing arm's column, as the column's cost holds it)."""
        n_choices = len(self.owner)
        return [(col, self.cost[col]) for col in range(n_choices) if self.owner[col] == arm]


def _in_window(work: Callable[[int, range], list[tuple[int, float]]], steps: range, arm: int
               ) -> list[tuple[int, float]]:
    return work(arm, steps)


def _status(code: int, has_solution: bool) -> Status:
    if code == 0:
        return "optimal"
    if code == 1 and has_solution:
        return "time_limit"
    if code == 2:
        return "infeasible"
    return "error"
