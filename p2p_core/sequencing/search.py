"""Assembly by disassembly: depth-first search with partial expansion over sub-structures.

Start from the finished design (fixed bricks stay) and repeatedly remove a brick whose
placement, reversed, is executable; the assembly order is the reverse of the removals.

At each sub-structure the removable bricks are ordered (top layers first, place-down before
place-up, seeded random tie-break) and tried cheapest evidence first:

A. bricks whose whole step is proven by geometry alone (tool room, stud chain, solid columns
   under the structure and under the press) are taken at once, in order;
B. the rest are evaluated a sampled chunk at a time through the stability batch: the
   structure without the brick, and the press with no support; the first that passes is
   expanded, the others of the chunk are kept; the chunk grows when none passes;
C. then steps proven by geometry with one support (a pillar under the press column, or
   place-up held from the top);
D. then the press with each of a few support points near it, evaluated at once.

Sub-structures proven dead are remembered (bit masks), so they are never searched twice; a
time budget bounds the search.

:class:`DisassemblySearch` keeps the frontier (the depth-first stack and the path); each
other job is a module of its own: the candidates and their order (:mod:`.candidates`), the
phases of one expansion (:mod:`.expansion`), presses and supports (:mod:`.presses`), what
the search has learnt (:mod:`.record`), the time budget (:mod:`.budget`), press options of
a found order (:mod:`.press_options`) and the reasons of a failure (:mod:`.search_reasons`).
"""

from __future__ import annotations

import random
import time
from collections.abc import Iterator
from dataclasses import dataclass

from p2p_core.bricks import BrickDesign
from p2p_core.protocols import StabilityChecker
from p2p_core.sequencing.budget import Budget, OutOfTime
from p2p_core.sequencing.candidates import Candidates
from p2p_core.sequencing.evaluator import Evaluator
from p2p_core.sequencing.expansion import Expansion
from p2p_core.sequencing.moves import Move
from p2p_core.sequencing.press_options import OPTION_BATCH, PressOptions
from p2p_core.sequencing.presses import Presses
from p2p_core.sequencing.record import SearchRecord
from p2p_core.sequencing.relations import Relations, build_relations
from p2p_core.sequencing.search_reasons import never_placeable, stuck
from p2p_core.sequencing.search_settings import SearchSettings
from p2p_core.sequencing.static import StaticJudge

__all__ = ["OPTION_BATCH", "DisassemblySearch", "Move", "SearchResult", "SearchSettings"]

# (found, moves, unplaceable bricks with why, reason, timed out)
SearchOutcome = tuple[bool, list[Move], list[tuple[int, str]], str, bool]


@dataclass
class SearchResult:
    found: bool
    moves: list[Move]
    unplaceable: list[tuple[int, str]]
    reason: str
    evaluations: int
    batches: int
    states_expanded: int
    backtracks: int
    timed_out: bool
    time_s: float
    options_time_s: float = 0.0
    options_evaluations: int = 0


class DisassemblySearch:
    """One search over one design; build it, call :meth:`run` once."""

    def __init__(self, design: BrickDesign, checker: StabilityChecker, seed: int,
                 settings: SearchSettings | None = None):
        self.design = design
        self.settings = settings = settings or SearchSettings()
        self.rel: Relations = build_relations(
            design, settings.place_up_clearance_layers,
            settings.support_from_below_min_layer, settings.tool_side,
            settings.top_hold_min_distance_studs, settings.place_up_min_layer,
        )
        self.evaluator = Evaluator(design, checker)
        static = StaticJudge(self.rel, self.evaluator, settings.column_argument)
        self.record = SearchRecord()
        self.budget = Budget(settings.time_budget_s)
        candidates = Candidates(self.rel, random.Random(seed), self.record)
        presses = Presses(self.rel, self.evaluator, settings, self.budget)
        self.expansion = Expansion(self.evaluator, static, settings, self.budget,
                                   self.record, candidates, presses)
        self.options = PressOptions(self.rel, self.evaluator, self.budget, self.record,
                                    candidates, presses)
        self._deepest = 0  # the smallest sub-structure reached (for the failure's reasons)

    def run(self) -> SearchResult:
        start = time.perf_counter()
        self.budget.start()
        try:
            found, moves, unplaceable, reason, timed_out = self._search()
        except OutOfTime:
            found, moves, timed_out = False, [], True
            unplaceable, reason = [], "time budget ran out before the finished design was judged"
        record = self.record
        return SearchResult(
            found=found, moves=moves, unplaceable=unplaceable, reason=reason,
            evaluations=self.evaluator.evaluations, batches=self.evaluator.batches,
            states_expanded=record.expanded, backtracks=record.backtracks,
            timed_out=timed_out, time_s=time.perf_counter() - start,
            options_time_s=record.options_time_s,
            options_evaluations=record.options_evaluations,
        )

    def _search(self) -> SearchOutcome:
        rel = self.rel
        never = never_placeable(rel)
        if never:
            return False, [], never, "some bricks can be placed in no order", False
        full = rel.all
        verdict = self.expansion.static_now(full)
        if not verdict.stable:
            why = verdict.message or "fails in the force model"
            return (False, [], [(b, f"the finished design does not stand here: {why}")
                                for b in verdict.failing],
                    "the finished design is not stable", False)
        if not full & rel.movable:
            return True, [], [], "", False
        try:
            return self._depth_first(full)
        except OutOfTime:
            return (False, [], stuck(rel, self.record, self._deepest, timed_out=True),
                    "time budget ran out", True)

    def _depth_first(self, full: int) -> SearchOutcome:
        """Depth first from ``full``: a sub-structure whose moves all fail is dead (and its
        move off the path), the first with no movable brick left ends the search."""
        rel, record = self.rel, self.record
        stack: list[tuple[int, Iterator[Move]]] = [(full, self.expansion.expand(full))]
        path: list[Move] = []
        self._deepest = full
        while stack:
            state, moves = stack[-1]
            self.budget.check()
            move = next(moves, None)
            if record.hopeless(self.settings.give_up_after):
                break
            if move is None:
                record.dead.add(state)
                stack.pop()
                if path:
                    path.pop()
                    record.backtracks += 1
                continue
            child = state & ~(1 << move.brick)
            if child in record.dead:
                continue
            path.append(move)
            if not child & rel.movable:
                return True, self._with_press_options(path[::-1]), [], "", False
            if child.bit_count() < self._deepest.bit_count():
                self._deepest = child
            stack.append((child, self.expansion.expand(child)))
        if record.hopeless(self.settings.give_up_after):
            limit = self.settings.give_up_after
            return (False, [], stuck(rel, record, self._deepest, timed_out=False),
                    f"gave up: a brick that was never placed failed its press in {limit} "
                    "sub-structures", False)
        return (False, [], stuck(rel, record, self._deepest, timed_out=False),
                "no executable order exists under this model", False)

    def _with_press_options(self, moves: list[Move]) -> list[Move]:
        """``moves`` (assembly order) with every press footprint the force model passes
        added to the options of each unsupported place-down (see ``press_options``)."""
        if self.settings.press_options != "checked":
            return moves
        return self.options.added(moves)
