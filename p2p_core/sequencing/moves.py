"""What the disassembly search hands around: a :class:`Move` (one assembly step it found)
and a :class:`Candidate` (a brick that may be the last placed in a sub-structure, with what
is known of it so far)."""

from __future__ import annotations

from dataclasses import dataclass

from p2p_core.artifacts.sequence import Skill
from p2p_core.artifacts.stability import SupportPillar
from p2p_core.sequencing.evaluator import Outcome, VariantKey
from p2p_core.sequencing.operability import BrickGeometry, Press, Skills


@dataclass(frozen=True)
class Move:
    """One assembly step: place ``brick`` with ``skill``, pressing at ``press``."""

    brick: int
    skill: Skill
    press: Press
    support: SupportPillar | None
    margin: float
    proof: str
    # other footprints the same proof covers (the allocation may press at any of them),
    # each with its own support (a place-up option is held over its own stack)
    options: tuple[tuple[Press, SupportPillar | None], ...] = ()


@dataclass
class Candidate:
    """``brick`` as the last placement of a sub-structure: ``child`` is the sub-structure
    without it, ``rank`` its place in the order tried; the rest fills in as it is judged
    (the static verdict of ``child``, the press window and its force-model question, a
    move proven without the force model)."""

    brick: int
    rank: int
    skills: Skills
    child: int
    geometry: BrickGeometry
    static: Outcome | None = None
    window: Press | None = None
    free_key: VariantKey | None = None
    free_move: Move | None = None
