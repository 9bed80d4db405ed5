"""Which bricks may be the last placed in a sub-structure, in the order they are tried.

A brick is a candidate where its action mask (:func:`.operability.skills`) allows a
place-down or a place-up there. The order: bricks that already failed the force model
somewhere last, then top layers first, place-down before place-up, a seeded random
tie-break.
"""

from __future__ import annotations

import random

from p2p_core.sequencing.moves import Candidate
from p2p_core.sequencing.operability import BrickGeometry, skills
from p2p_core.sequencing.record import NO_ROOM, Reason, SearchRecord
from p2p_core.sequencing.relations import Relations, bits


class Candidates:
    def __init__(self, rel: Relations, rng: random.Random, record: SearchRecord):
        self.rel, self.rng, self.record = rel, rng, record
        self._geometry: dict[int, BrickGeometry] = {}

    def of(self, state: int, reasons: dict[int, Reason]) -> list[Candidate]:
        """The candidates of ``state`` in order; a brick with no room for a tool gets its
        reason in ``reasons`` instead."""
        rel = self.rel
        found = []
        for brick in bits(state & rel.movable):
            can = skills(rel, brick, state)
            if not (can.down or can.up):
                reasons[brick] = NO_ROOM
                continue
            found.append((brick, can))
        self.rng.shuffle(found)
        failures = self.record.failures
        # Bricks that already failed the force model somewhere go last: a brick too weak to
        # press in here is usually too weak one brick later too.
        found.sort(key=lambda bc: (bc[0] in failures, -rel.z[bc[0]], not bc[1].down))
        return [
            Candidate(brick, rank, can, state & ~(1 << brick), self.geometry_of(brick))
            for rank, (brick, can) in enumerate(found)
        ]

    def geometry_of(self, brick: int) -> BrickGeometry:
        geometry = self._geometry.get(brick)
        if geometry is None:
            geometry = self._geometry[brick] = BrickGeometry(self.rel, brick)
        return geometry
