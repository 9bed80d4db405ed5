"""What the search has learnt so far: sub-structures proven dead, why each brick could not
be the last placement of each sub-structure it was tried in, and how often each failed in
the force model (the ordering and the give-up rule read these)."""

from __future__ import annotations

from dataclasses import dataclass, field

from p2p_core.sequencing.evaluator import Outcome

# Why a brick cannot be the last one placed in a sub-structure; rendered to text only for
# the report (most reasons are never read, :mod:`.search_reasons`).
NO_ROOM = "no room for a tool"
DEAD_END = "every order after placing it here fails"
PRESS_FAILS = ("pressing it in breaks the structure, with no support and with each support "
               "point tried")
Reason = str | Outcome


@dataclass
class SearchRecord:
    expanded: int = 0
    backtracks: int = 0
    # sub-structures (bit masks) proven dead: never searched twice
    dead: set[int] = field(default_factory=set)
    # sub-structure -> brick -> why it is not that sub-structure's last placement
    reasons: dict[int, dict[int, Reason]] = field(default_factory=dict)
    # brick -> sub-structures where the force model rejected it (any reason)
    failures: dict[int, int] = field(default_factory=dict)
    # brick -> (sub-structures where its press failed even with supports, the last one)
    press_failures: dict[int, tuple[int, int]] = field(default_factory=dict)
    placed: int = 0  # bit mask of the bricks placed in some sub-structure
    options_time_s: float = 0.0
    options_evaluations: int = 0

    def reject(self, brick: int, state: int, reason: Reason, reasons: dict[int, Reason]) -> None:
        reasons[brick] = reason
        self.failures[brick] = self.failures.get(brick, 0) + 1
        if reason is PRESS_FAILS:
            count = self.press_failures.get(brick, (0, 0))[0]
            self.press_failures[brick] = (count + 1, state)

    def accept(self, brick: int, reasons: dict[int, Reason]) -> None:
        reasons[brick] = DEAD_END
        self.placed |= 1 << brick

    def hopeless(self, give_up_after: int) -> bool:
        """A brick never placed anywhere whose press failed in ``give_up_after`` different
        sub-structures: a heuristic cut-off (like the time budget), not a proof."""
        return bool(give_up_after) and any(
            count >= give_up_after and not self.placed >> brick & 1
            for brick, (count, _) in self.press_failures.items())
