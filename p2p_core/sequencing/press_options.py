"""Press options of a found order: once an order is found, every other footprint of an
unsupported place-down, one per side of the brick not yet served, is checked in the force
model (in batches, within the search's time budget: options are a bonus, never a wait);
those that pass are added to the step's options (the allocation may press at any of them,
to grasp the brick from another side)."""

from __future__ import annotations

import time
from dataclasses import replace

from p2p_core.sequencing.budget import Budget
from p2p_core.sequencing.candidates import Candidates
from p2p_core.sequencing.evaluator import Evaluator, VariantKey
from p2p_core.sequencing.moves import Candidate, Move
from p2p_core.sequencing.operability import Press, Skills
from p2p_core.sequencing.presses import Presses
from p2p_core.sequencing.record import SearchRecord
from p2p_core.sequencing.relations import Relations

OPTION_BATCH = 16  # press options checked per force-model batch


class PressOptions:
    def __init__(self, rel: Relations, evaluator: Evaluator, budget: Budget,
                 record: SearchRecord, candidates: Candidates, presses: Presses):
        self.rel, self.evaluator, self.budget, self.record = rel, evaluator, budget, record
        self.candidates, self.presses = candidates, presses

    def added(self, moves: list[Move]) -> list[Move]:
        """``moves`` (assembly order) with every press footprint the force model passes
        added to the options of each unsupported place-down."""
        began = time.perf_counter()
        state = self.rel.fixed
        asked: list[list[tuple[Press, VariantKey]]] = []
        for move in moves:
            state |= 1 << move.brick
            asked.append([])
            if move.skill != "place_down" or move.support is not None:
                continue
            cand = Candidate(move.brick, 0, Skills(down=True, up=False),
                             state & ~(1 << move.brick), self.candidates.geometry_of(move.brick))
            served = {side for p in (move.press, *(o for o, _ in move.options))
                      for side in sides(p, cand)}
            first: dict[str, Press] = {}
            for press, _ in self.presses.windows(cand, state):  # nearest the middle first
                for side in sides(press, cand):
                    if side not in served:
                        first.setdefault(side, press)
            asked[-1] = [(press, self.presses.key(cand, state, press, None))
                         for press in dict.fromkeys(first.values())]
        before = self.evaluator.evaluations
        keys = [key for row in asked for _, key in row]
        for start in range(0, len(keys), OPTION_BATCH):
            if self.budget.expired():
                break
            self.evaluator.evaluate(keys[start:start + OPTION_BATCH])
        self.record.options_time_s = time.perf_counter() - began
        self.record.options_evaluations = self.evaluator.evaluations - before
        return [replace(move, options=(*move.options, *(
            (press, None) for press, key in row
            if (o := self.evaluator.known(key)) and o.stable)))
            for move, row in zip(moves, asked, strict=True)]


def sides(press: Press, cand: Candidate) -> list[str]:
    """The brick's sides a press footprint runs along (a tool grasping that side presses
    there): a 1-wide row along x or y on the brick's edge."""
    xs = [i for i, _ in cand.geometry.cells]
    ys = [j for _, j in cand.geometry.cells]
    found = []
    if press.h == 1:
        found += [s for s, edge in (("-x", min(xs)), ("+x", max(xs))) if press.x == edge]
    if press.w == 1:
        found += [s for s, edge in (("-y", min(ys)), ("+y", max(ys))) if press.y == edge]
    return found
