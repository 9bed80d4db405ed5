"""The executable last placements of one sub-structure, best first, evaluated lazily.

Phase A takes the candidates whose whole step geometry proves (the column argument) at
once; the rest go in sampled chunks, growing while none passes: B, unsupported presses
through the force model; C, presses proven with one support, or place-up held from the
top; D, presses with each of a few support points, evaluated at once.
"""

from __future__ import annotations

from collections.abc import Iterator

from p2p_core.sequencing.budget import Budget
from p2p_core.sequencing.candidates import Candidates
from p2p_core.sequencing.evaluator import Evaluator, Outcome, VariantKey
from p2p_core.sequencing.moves import Candidate, Move
from p2p_core.sequencing.presses import Presses
from p2p_core.sequencing.record import PRESS_FAILS, Reason, SearchRecord
from p2p_core.sequencing.search_settings import SearchSettings
from p2p_core.sequencing.static import StaticJudge


class Expansion:
    def __init__(self, evaluator: Evaluator, static: StaticJudge, settings: SearchSettings,
                 budget: Budget, record: SearchRecord, candidates: Candidates,
                 presses: Presses):
        self.evaluator, self.static, self.settings = evaluator, static, settings
        self.budget, self.record = budget, record
        self.candidates, self.presses = candidates, presses

    def expand(self, state: int) -> Iterator[Move]:
        """The executable last placements of ``state``, best first, evaluated lazily."""
        record = self.record
        record.expanded += 1
        reasons = record.reasons.setdefault(state, {})
        node_margin = self.static_now(state).margin
        waiting = []
        for cand in self.candidates.of(state, reasons):
            if cand.skills.down:
                cand.free_move = self.presses.by_columns(cand, state, node_margin,
                                                         with_support=False)
            decided = self.static.decide(cand.child)
            if isinstance(decided, Outcome):
                cand.static = decided
                if not decided.stable:
                    record.reject(cand.brick, state, decided, reasons)
                    continue
                if cand.free_move is not None:
                    record.accept(cand.brick, reasons)
                    yield cand.free_move
                    continue
            waiting.append(cand)
        size = self.settings.batch_size
        start = 0
        while start < len(waiting):
            chunk = waiting[start:start + size]
            start += size
            size = min(2 * size, self.settings.max_batch_size)
            yield from self._expand_chunk(state, chunk, node_margin, reasons)

    def _expand_chunk(self, state: int, chunk: list[Candidate], node_margin: float,
                      reasons: dict[int, Reason]) -> Iterator[Move]:
        """Phases B to D for one sampled chunk: unsupported presses through the LP, then
        presses proven with one support, then supports through the LP."""
        record, presses = self.record, self.presses
        self._resolve(state, chunk)
        rest = []
        for cand in chunk:
            assert cand.static is not None
            if not cand.static.stable:
                record.reject(cand.brick, state, cand.static, reasons)
                continue
            move = cand.free_move or presses.free_lp_move(cand)
            if move is not None:
                record.accept(cand.brick, reasons)
                yield move
                continue
            rest.append(cand)
        unsolved = []
        for cand in rest:
            move = None
            if cand.skills.down:
                move = presses.by_columns(cand, state, node_margin, with_support=True)
            if move is None and cand.skills.up:
                move = presses.place_up(cand, node_margin)
            if move is not None:
                record.accept(cand.brick, reasons)
                yield move
            elif cand.skills.down:
                unsolved.append(cand)
            else:
                reasons[cand.brick] = "place-up finds no stack above it to hold from the top"
        for cand in unsolved:
            self.budget.check()
            move = presses.with_support(cand, state)
            if move is None:
                record.reject(cand.brick, state, PRESS_FAILS, reasons)
                continue
            record.accept(cand.brick, reasons)
            yield move

    def _resolve(self, state: int, chunk: list[Candidate]) -> None:
        """Evaluate, in as few batches as possible, what ``chunk`` needs for phase B."""
        for _ in range(4):
            keys: list[VariantKey] = []
            for cand in chunk:
                if cand.static is None:
                    decided = self.static.decide(cand.child)
                    if isinstance(decided, Outcome):
                        cand.static = decided
                    else:
                        keys.extend(decided)
                hopeful = cand.static is None or cand.static.stable
                needs_lp = cand.skills.down and cand.free_move is None
                if needs_lp and cand.free_key is None and hopeful:
                    cand.window = self.presses.lp_window(cand, state)
                    cand.free_key = self.presses.key(cand, state, cand.window, None)
                    keys.append(cand.free_key)
            if not keys:
                return
            self.budget.check()
            self.evaluator.evaluate(keys)

    def static_now(self, state: int) -> Outcome:
        """The static verdict of ``state``, evaluating whatever it needs right away."""
        for _ in range(4):
            decided = self.static.decide(state)
            if isinstance(decided, Outcome):
                return decided
            self.budget.check()
            self.evaluator.evaluate(decided)
        raise AssertionError("static verdict needs more than the core and one fallback")
